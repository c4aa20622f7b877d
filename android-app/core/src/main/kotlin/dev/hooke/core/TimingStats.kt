package dev.hooke.core

import kotlin.math.ceil

/** Mean, extremes and percentiles of one timing over the window, ms. */
data class Summary(val mean: Double, val min: Double, val max: Double, val p50: Double, val p95: Double) {
    companion object {
        /** Of [values] (not empty): nearest-rank percentiles, so every figure is one of the values. */
        fun of(values: DoubleArray): Summary {
            require(values.isNotEmpty()) { "no values" }
            val sorted = values.sortedArray()
            return Summary(
                mean = values.sum() / values.size,
                min = sorted.first(),
                max = sorted.last(),
                p50 = percentile(sorted, 50.0),
                p95 = percentile(sorted, 95.0),
            )
        }

        /** The nearest-rank [p]-th percentile of [sorted] (ascending, not empty): the ceil(p/100 n)-th value. */
        fun percentile(sorted: DoubleArray, p: Double): Double {
            require(sorted.isNotEmpty() && p in 0.0..100.0) { "percentile $p of ${sorted.size} values" }
            val rank = ceil(p / 100.0 * sorted.size).toInt().coerceIn(1, sorted.size)
            return sorted[rank - 1]
        }
    }
}

/** What the timing overlay shows: the window's figures and the total-ms history for the plot. */
data class TimingSnapshot(
    /** Spring forces, ms per step. */
    val force: Summary,
    /** Integrator updates, ms per step. */
    val integrate: Summary,
    /** Whole step (wall time), ms per step. */
    val total: Summary,
    /** Steps per second of stepping time: steps / (sum of steps x total ms) over the window. */
    val stepsPerSecond: Double,
    /**
     * Simulated seconds per second of stepping time over the window (sum of steps x dt over
     * sum of steps x total ms): 1 or more keeps up with real time. NaN when a frame's dt was
     * not recorded.
     */
    val realtimeFactor: Double,
    /** Frames per wall-clock second over the window (0 until two frames are seen). */
    val fps: Double,
    /** Steps in the window's frames. */
    val steps: Long,
    /** Frames in the window. */
    val frames: Int,
    /** Total ms per step of the last [TimingStats.historySize] frames that stepped, oldest first. */
    val history: List<Double>,
)

/**
 * Rolling timing statistics of the frames a simulation steps: a window of the last [window]
 * frames for the overlay's figures and a longer history of total ms per step for its plot.
 *
 * Each frame is one `Simulation.step(frames)` call: its per-step means of force, integrate and
 * total ms, the steps it took and the wall-clock time it ended at. A frame that took no step
 * (dt larger than the frame time) still counts for the FPS but adds no timing. Not thread-safe:
 * one stepping thread records, and [snapshot] hands out an immutable copy.
 */
class TimingStats(val window: Int = 120, val historySize: Int = 240) {
    init {
        require(window >= 2 && historySize >= 1) { "window $window (>= 2), history $historySize (>= 1)" }
    }

    private val force = Ring(window)
    private val integrate = Ring(window)
    private val total = Ring(window)
    private val steps = Ring(window)
    private val simSeconds = Ring(window)
    private val frameNanos = LongRing(window)
    private val history = Ring(historySize)

    /**
     * Records one frame: [forceMs], [integrateMs] and [totalMs] per step (means over the frame),
     * [steps] taken of [dt] s each, and the wall clock [atNanos] (System.nanoTime) when it ended.
     */
    fun record(forceMs: Double, integrateMs: Double, totalMs: Double, steps: Long, atNanos: Long, dt: Double = Double.NaN) {
        require(steps >= 0) { "steps $steps" }
        frameNanos.add(atNanos)
        if (steps == 0L) return
        force.add(forceMs)
        integrate.add(integrateMs)
        total.add(totalMs)
        this.steps.add(steps.toDouble())
        simSeconds.add(steps * dt)
        history.add(totalMs)
    }

    /** Forgets everything (a new scene, a reset). */
    fun clear() {
        listOf(force, integrate, total, steps, simSeconds, history).forEach { it.clear() }
        frameNanos.clear()
    }

    /** The figures now, or null before the first frame that took a step. */
    fun snapshot(): TimingSnapshot? {
        if (total.size == 0) return null
        val stepCounts = steps.values()
        val totals = total.values()
        val stepMs = stepCounts.indices.sumOf { stepCounts[it] * totals[it] }
        val frames = frameNanos.values()
        val span = if (frames.size >= 2) frames.last() - frames.first() else 0L
        return TimingSnapshot(
            force = Summary.of(force.values()),
            integrate = Summary.of(integrate.values()),
            total = Summary.of(totals),
            stepsPerSecond = if (stepMs > 0) stepCounts.sum() * 1000.0 / stepMs else 0.0,
            realtimeFactor = if (stepMs > 0) simSeconds.values().sum() * 1000.0 / stepMs else 0.0,
            fps = if (span > 0) (frames.size - 1) * 1e9 / span else 0.0,
            steps = stepCounts.sum().toLong(),
            frames = frames.size,
            history = history.values().toList(),
        )
    }

    /** A fixed-size ring of doubles, oldest first. */
    private class Ring(val capacity: Int) {
        private val data = DoubleArray(capacity)
        private var next = 0
        var size = 0
            private set

        fun add(v: Double) {
            data[next] = v
            next = (next + 1) % capacity
            if (size < capacity) size++
        }

        fun clear() { next = 0; size = 0 }

        fun values(): DoubleArray = DoubleArray(size) { data[(next - size + it + capacity) % capacity] }
    }

    private class LongRing(val capacity: Int) {
        private val data = LongArray(capacity)
        private var next = 0
        private var size = 0

        fun add(v: Long) {
            data[next] = v
            next = (next + 1) % capacity
            if (size < capacity) size++
        }

        fun clear() { next = 0; size = 0 }

        fun values(): LongArray = LongArray(size) { data[(next - size + it + capacity) % capacity] }
    }
}
