package dev.hooke.core

/**
 * How much simulated time one display frame steps. The session's simulation advances in
 * sub-frames of [SUB_FRAME] s (1/600 s, `SceneConfig.frameTime`); each display frame steps as
 * many as fit in [budgetMs] of stepping time, and no more than the display time since the last
 * frame ([vsync]; at most [maxFrames], 10: a 60 Hz frame). A light scene runs in real time on any
 * refresh rate; a heavy one runs slower than real time but still returns to the UI within about
 * one sub-frame's work, so pause, swaps and touches stay prompt.
 */
class FramePacer(val budgetMs: Double = 12.0, val maxFrames: Int = 10) {
    init {
        require(budgetMs > 0 && maxFrames >= 1) { "budget $budgetMs ms, at most $maxFrames frames" }
    }

    /** Sub-frames that fit the stepping budget. */
    private var affordable = 1

    /** Sub-frames the display time since the last [vsync] allows ([maxFrames] without one). */
    private var realTime = maxFrames
    private var lastVsync = 0L
    private var seenVsync = false

    /** Display time not yet turned into sub-frames, s (less than one sub-frame once used). */
    private var carry = 0.0

    /** Sub-frames the next display frame steps. */
    val frames: Int
        get() = minOf(affordable, realTime)

    /**
     * A display frame at [frameTimeNanos] (the vsync time, `Choreographer`'s or Compose's
     * `withFrameNanos`): real time allows the sub-frames that fit in the time since the last
     * one, the remainder carried to the next. After a gap of more than [maxFrames] sub-frames
     * (frames dropped, the app stopped) it steps [maxFrames] and forgets the rest, so a pause
     * is not caught up in one burst.
     */
    fun vsync(frameTimeNanos: Long) {
        if (seenVsync && frameTimeNanos > lastVsync) {
            carry += (frameTimeNanos - lastVsync) / 1e9
            // The epsilon keeps exactly ten sub-frames in a 60 Hz frame despite rounding.
            val due = ((carry + 1e-9) / SUB_FRAME).toLong()
            if (due > maxFrames) {
                realTime = maxFrames
                carry = 0.0
            } else {
                realTime = due.toInt().coerceAtLeast(1)
                carry = (carry - realTime * SUB_FRAME).coerceAtLeast(0.0)
            }
        }
        seenVsync = true
        lastVsync = frameTimeNanos
    }

    /** After a display frame stepped [framesStepped] sub-frames in [stepMs] ms of stepping. */
    fun record(stepMs: Double, framesStepped: Int) {
        if (framesStepped <= 0 || !stepMs.isFinite() || stepMs < 0) return
        val perFrame = stepMs / framesStepped
        affordable = if (perFrame <= 0) maxFrames else (budgetMs / perFrame).toInt().coerceIn(1, maxFrames)
    }

    /** Back to one sub-frame (a new scene); the display's clock goes on. */
    fun reset() {
        affordable = 1
    }

    companion object {
        /** The simulation's frame time, s: a tenth of a 60 Hz display frame. */
        const val SUB_FRAME = 1.0 / 600
    }
}
