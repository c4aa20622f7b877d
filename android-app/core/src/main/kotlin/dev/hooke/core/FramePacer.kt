package dev.hooke.core

/**
 * How much simulated time one display frame steps. The session's simulation advances in
 * sub-frames of [SUB_FRAME] s (1/600 s, `SceneConfig.frameTime`); each display frame steps as
 * many as fit in [budgetMs] of stepping time, at most [maxFrames] (10: real time at 60 Hz).
 * A light scene runs in real time; a heavy one runs slower than real time but still returns
 * to the UI within about one sub-frame's work, so pause, swaps and touches stay prompt.
 */
class FramePacer(val budgetMs: Double = 12.0, val maxFrames: Int = 10) {
    init {
        require(budgetMs > 0 && maxFrames >= 1) { "budget $budgetMs ms, at most $maxFrames frames" }
    }

    /** Sub-frames the next display frame steps. */
    var frames: Int = 1
        private set

    /** After a display frame stepped [framesStepped] sub-frames in [stepMs] ms of stepping. */
    fun record(stepMs: Double, framesStepped: Int) {
        if (framesStepped <= 0 || !stepMs.isFinite() || stepMs < 0) return
        val perFrame = stepMs / framesStepped
        frames = if (perFrame <= 0) maxFrames else (budgetMs / perFrame).toInt().coerceIn(1, maxFrames)
    }

    /** Back to one sub-frame (a new scene). */
    fun reset() {
        frames = 1
    }

    companion object {
        /** The simulation's frame time, s: a tenth of a 60 Hz display frame. */
        const val SUB_FRAME = 1.0 / 600
    }
}
