package dev.hooke.core

import dev.hooke.GlobalSolve
import dev.hooke.Integrator
import dev.hooke.MethodChoice
import dev.hooke.MethodGoal
import dev.hooke.Scheme
import dev.hooke.timingPercentile
import dev.hooke.timingSummary
import kotlin.test.assertFailsWith
import org.junit.Assert.assertEquals
import org.junit.Assert.assertNull
import org.junit.Assert.assertTrue
import org.junit.Test

class TimingStatsTest {
    private val ms = 1_000_000L

    private fun summary(mean: Double, min: Double, max: Double, p50: Double, p95: Double, count: Int) =
        Summary(count.toUInt(), mean, min, max, p50, p95)

    @Test fun summaryOfAKnownSequence() {
        // Nearest-rank percentiles (the Rust core's one definition), the textbook example: 15, 20, 35, 40, 50.
        val values = listOf(40.0, 15.0, 50.0, 20.0, 35.0)
        assertEquals(15.0, timingPercentile(values, 5.0)!!, 0.0)
        assertEquals(20.0, timingPercentile(values, 30.0)!!, 0.0)
        assertEquals(20.0, timingPercentile(values, 40.0)!!, 0.0)
        assertEquals(35.0, timingPercentile(values, 50.0)!!, 0.0)
        assertEquals(50.0, timingPercentile(values, 100.0)!!, 0.0)
        assertEquals(15.0, timingPercentile(values, 0.0)!!, 0.0)
        assertNull(timingPercentile(values, 101.0))
        assertNull(timingSummary(emptyList()))
        assertEquals(summary(mean = 32.0, min = 15.0, max = 50.0, p50 = 35.0, p95 = 50.0, count = 5), timingSummary(values))
    }

    @Test fun framesGiveMeansRatesAndFps() {
        val stats = TimingStats(window = 8)
        assertNull(stats.snapshot())
        val steps = longArrayOf(1, 2, 1, 1, 1)
        for (i in 0 until 5) {
            // force 1..5, integrate 0.5..2.5, total 2..10 ms per step; a frame every 20 ms.
            stats.record(forceMs = i + 1.0, integrateMs = 0.5 * (i + 1), totalMs = 2.0 * (i + 1), steps = steps[i], atNanos = 20 * ms * i)
        }
        val s = stats.snapshot()!!
        assertEquals(summary(mean = 3.0, min = 1.0, max = 5.0, p50 = 3.0, p95 = 5.0, count = 5), s.force)
        assertEquals(summary(mean = 1.5, min = 0.5, max = 2.5, p50 = 1.5, p95 = 2.5, count = 5), s.integrate)
        assertEquals(summary(mean = 6.0, min = 2.0, max = 10.0, p50 = 6.0, p95 = 10.0, count = 5), s.total)
        // 6 steps in 2 + 2*4 + 6 + 8 + 10 = 34 ms of stepping.
        assertEquals(6000.0 / 34.0, s.stepsPerSecond, 1e-12)
        // 5 frames over 80 ms: 4 intervals of 20 ms.
        assertEquals(50.0, s.fps, 1e-9)
        assertEquals(6L, s.steps)
        assertEquals(5, s.frames)
        assertEquals(listOf(2.0, 4.0, 6.0, 8.0, 10.0), s.history)
    }

    @Test fun theWindowRollsAndTheHistoryIsTheWindow() {
        val stats = TimingStats(window = 4)
        assertEquals(4, stats.historySize)
        for (i in 1..6) stats.record(0.0, 0.0, i.toDouble(), 1, i * 10 * ms)
        val s = stats.snapshot()!!
        assertEquals(summary(mean = 4.5, min = 3.0, max = 6.0, p50 = 4.0, p95 = 6.0, count = 4), s.total)
        assertEquals(listOf(3.0, 4.0, 5.0, 6.0), s.history)
        assertEquals(4, s.frames)
        assertEquals(100.0, s.fps, 1e-9) // frames at 30, 40, 50, 60 ms
        assertEquals(1000.0 * 4 / 18, s.stepsPerSecond, 1e-12)
    }

    @Test fun framesWithoutStepsCountOnlyForFps() {
        val stats = TimingStats(window = 10)
        stats.record(1.0, 1.0, 4.0, 2, 0)
        stats.record(9.0, 9.0, 99.0, 0, 25 * ms)
        stats.record(1.0, 1.0, 2.0, 2, 50 * ms)
        val s = stats.snapshot()!!
        assertEquals(summary(mean = 3.0, min = 2.0, max = 4.0, p50 = 2.0, p95 = 4.0, count = 2), s.total)
        assertEquals(40.0, s.fps, 1e-9)
        assertEquals(3, s.frames)
        assertEquals(4L, s.steps)
        assertEquals(4000.0 / 12.0, s.stepsPerSecond, 1e-12)
        stats.clear()
        assertNull(stats.snapshot())
    }

    @Test fun theRealtimeFactorIsSimulatedTimeOverSteppingTime() {
        val stats = TimingStats(window = 10)
        // 2 steps of 1/60 s at 4 ms, a frame with no step, 1 step of 1/60 s at 12 ms:
        // 3/60 s simulated in 20 ms of stepping.
        stats.record(1.0, 1.0, 4.0, 2, 0, dt = 1.0 / 60)
        stats.record(0.0, 0.0, 0.0, 0, 10 * ms, dt = 1.0 / 60)
        stats.record(1.0, 1.0, 12.0, 1, 20 * ms, dt = 1.0 / 60)
        assertEquals(2.5, stats.snapshot()!!.realtimeFactor, 1e-12)
        // A frame recorded without its dt leaves the factor unknown, not wrong.
        stats.record(1.0, 1.0, 12.0, 1, 30 * ms)
        assertTrue(stats.snapshot()!!.realtimeFactor.isNaN())
    }

    @Test fun oneFrameHasNoFpsYet() {
        val stats = TimingStats()
        assertEquals(120, stats.window)
        stats.record(0.25, 0.125, 0.5, 4, 123)
        val s = stats.snapshot()!!
        assertEquals(0.0, s.fps, 0.0)
        assertEquals(2000.0, s.stepsPerSecond, 1e-12)
        assertEquals(summary(0.5, 0.5, 0.5, 0.5, 0.5, count = 1), s.total)
        assertFailsWith<IllegalArgumentException> { TimingStats(window = 1) }
    }
}

class TimingFormatTest {
    @Test fun overlayLines() {
        val stats = TimingStats()
        stats.record(0.01234, 0.5, 1.5, 10, 0)
        stats.record(0.01234, 0.5, 2.5, 10, 20_000_000)
        val t = stats.snapshot()!!
        assertEquals("force 0.0123 ms", TimingFormat.force(t))
        assertEquals("integrate 0.500 ms", TimingFormat.integrate(t))
        assertEquals("total 2.00 ms/step (p95 2.50, max 2.50)", TimingFormat.total(t))
        assertEquals("500 steps/s · 50 FPS", TimingFormat.rates(t))
        assertEquals("12.3", TimingFormat.ms(12.34))
        assertEquals("123", TimingFormat.ms(123.4))
        assertEquals("12 345", TimingFormat.rate(12345.4))
        assertEquals("9.5", TimingFormat.rate(9.49))
        val scene = SceneInfo(nodes = 2500, springs = 14502, triangles = 4802, dt = 2.99e-4, simTime = 1.5, extent = 1.41)
        assertEquals("2 500 nodes · 14 502 springs · dt 2.99e-04 s (auto) · t = 1.50 s", TimingFormat.scene(scene, fixedDt = false))
        assertEquals(
            "per step: 14 502 springs · 2 498 nodes · 0 floor tests · 0/1 asleep",
            TimingFormat.work(Work(springs = 14502, nodes = 2498, floorTests = 0, sleeping = 0, bodies = 1)),
        )
        assertEquals("0.97x real time", TimingFormat.realtime(0.9712))
        assertEquals("14x real time", TimingFormat.realtime(14.4))
        assertEquals("– real time", TimingFormat.realtime(Double.NaN))
        assertEquals("3.7 cm", TimingFormat.length(0.0372))
        assertEquals("0.42 mm", TimingFormat.length(4.2e-4))
        assertEquals("2.0e-06 m", TimingFormat.length(2e-6))
    }

    @Test fun methodLines() {
        val projective = MethodChoice(
            integrator = Integrator.PROJECTIVE, scheme = Scheme.BDF2, globalSolve = null, iterations = 8u, anderson = true,
            dt = 1.0 / 60, rmsErrorM = 0.0372, maxErrorM = 0.11, comErrorM = 0.0087, realtimeFactor = 1.6,
            machine = "pixel 8", tEnd = 1.0, resolution = "50x50", nodes = 2500uL, exactSize = true, goalMet = true,
        )
        assertEquals("projective bdf2 x8", TimingFormat.method(projective))
        assertEquals(
            "real time: projective bdf2 x8 · RMS error 3.7 cm at 1 s (1.60x real time on pixel 8)",
            TimingFormat.published(projective, MethodGoal.REAL_TIME),
        )
        val euler = projective.copy(
            integrator = Integrator.EULER, scheme = null, iterations = null, anderson = null, machine = null, tEnd = 0.5,
            realtimeFactor = 0.4, exactSize = false, resolution = "20x20", goalMet = false,
        )
        assertEquals("euler", TimingFormat.method(euler))
        assertEquals(
            "accurate: euler · RMS error 3.7 cm at 0.50 s (0.40x real time) · measured at 20x20 · none met the goal",
            TimingFormat.published(euler, MethodGoal.ACCURATE),
        )
        assertEquals("projective multigrid", TimingFormat.method(projective.copy(scheme = null, iterations = null, globalSolve = GlobalSolve.MULTIGRID)))
    }
}
