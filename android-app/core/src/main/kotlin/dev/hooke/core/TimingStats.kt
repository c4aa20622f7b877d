package dev.hooke.core

import dev.hooke.FrameTiming
import dev.hooke.TimingWindow
import dev.hooke.defaultTimingWindow

/**
 * Mean, extremes and nearest-rank percentiles of one timing over the window, ms: the Rust
 * core's `TimingSummary`, so that both apps show the same p95 for the same frames.
 */
typealias Summary = dev.hooke.TimingSummary

/** What the timing overlay shows: the Rust core's `TimingSnapshot` in this app's types. */
data class TimingSnapshot(
    /** Spring forces, ms per step. */
    val force: Summary,
    /** Integrator updates, ms per step. */
    val integrate: Summary,
    /** Whole step (wall time), ms per step. */
    val total: Summary,
    /** Steps per second of stepping time: steps / (sum of steps x total ms) over the window. */
    val stepsPerSecond: Double,
    /** Simulated seconds per second of stepping time over the window; NaN when a frame's dt was not recorded. */
    val realtimeFactor: Double,
    /** Frames per wall-clock second over the window (0 until two frames are seen). */
    val fps: Double,
    /** Steps in the window's frames. */
    val steps: Long,
    /** Frames in the window. */
    val frames: Int,
    /** Total ms per step of the window's frames that stepped, oldest first. */
    val history: List<Double>,
) {
    companion object {
        fun of(s: dev.hooke.TimingSnapshot) = TimingSnapshot(
            s.force, s.integrate, s.total, s.stepsPerSecond, s.realtimeFactor ?: Double.NaN, s.fps ?: 0.0,
            s.steps.toLong(), s.frames.toInt(), s.history,
        )
    }
}

/**
 * Rolling timing statistics of the frames a simulation steps, kept by the Rust core's
 * `TimingWindow` (the last [window] frames; the plot's history is the same window).
 *
 * Each frame is one `Simulation.step(frames)` call: its per-step means of force, integrate and
 * total ms, the steps it took and the wall-clock time of the frame. A frame that took no step
 * still counts for the FPS but adds no timing. `Simulation.advance` records a frame straight into
 * [frames] inside Rust (nothing crosses the FFI for it); [record] is for frames stepped elsewhere.
 * One stepping thread records; [snapshot] may be called from any thread (the Rust window locks)
 * and hands out an immutable copy.
 */
class TimingStats(val window: Int = defaultTimingWindow().toInt()) : AutoCloseable {
    init {
        require(window >= 2) { "window $window (>= 2)" }
    }

    /** The Rust window the frames go into (`Simulation.advance(frames, this, at)`). */
    val frames = TimingWindow(window.toUInt())

    /** The first frame's clock: times go to Rust as seconds since it, exact in a double. */
    @Volatile private var originNanos: Long? = null

    /** Frames of total ms per step that [TimingSnapshot.history] holds (the window). */
    val historySize: Int get() = window

    /**
     * Records one frame: [forceMs], [integrateMs] and [totalMs] per step (means over the frame),
     * [steps] taken of [dt] s each (NaN: unknown), and the wall clock [atNanos] (System.nanoTime)
     * when it ended.
     */
    fun record(forceMs: Double, integrateMs: Double, totalMs: Double, steps: Long, atNanos: Long, dt: Double = Double.NaN) {
        require(steps >= 0) { "steps $steps" }
        val frame = FrameTiming(steps.toULong(), forceMs, integrateMs, totalMs, dt.takeIf { it.isFinite() }, null)
        frames.record(frame, secondsAt(atNanos))
    }

    /** The window's time of the wall clock [atNanos] (System.nanoTime): seconds since the first frame. */
    fun secondsAt(atNanos: Long): Double {
        val origin = originNanos ?: atNanos.also { originNanos = it }
        return (atNanos - origin) / 1e9
    }

    /** Forgets everything (a new scene, a reset). */
    fun clear() {
        frames.clear()
        originNanos = null
    }

    /** The figures now, or null before the first frame that took a step. */
    fun snapshot(): TimingSnapshot? = frames.snapshot()?.let(TimingSnapshot::of)

    override fun close() = frames.close()
}
