// The apps' shared logic as exported (timing statistics, number formats, the paper's tables and
// the benchmark rows), through the generated Kotlin bindings. Run by tests/kotlin/run.sh.
package dev.hooke.test

import dev.hooke.*
import kotlin.test.assertFailsWith
import org.junit.Assert.assertEquals
import org.junit.Assert.assertNull
import org.junit.Assert.assertTrue
import org.junit.Test

class AppCoreTest {
    @Test fun aTimingWindowSummarisesItsLastFrames() {
        assertEquals(120u, defaultTimingWindow())
        val w = TimingWindow(3u)
        assertNull(w.snapshot())
        for (i in 1..4) w.record(FrameTiming(2uL, i * 0.5, i * 0.25, i.toDouble(), 1e-3, null), i * 0.25)
        val s = w.snapshot()!!
        assertEquals(listOf(2.0, 3.0, 4.0), s.history)
        assertEquals(TimingSummary(3u, 3.0, 2.0, 4.0, 3.0, 4.0), s.total)
        assertEquals(4.0, s.fps!!, 1e-9)
        assertEquals(6uL, s.steps)
        assertEquals(8uL, s.totalSteps)
        assertEquals(6.0 / 18.0, s.realtimeFactor!!, 1e-12)
        val copy = w.copy()
        w.clear()
        assertNull(w.snapshot())
        assertEquals(3u, copy.snapshot()!!.frames)
        assertFailsWith<HookeException.InvalidConfig> { TimingWindow(1u) }
        assertEquals(19.0, timingPercentile((1..20).map { it.toDouble() }, 95.0)!!, 0.0)
        assertNull(timingSummary(emptyList()))
    }

    @Test fun numbersFormatOneWay() {
        assertEquals("0.0123", formatMs(0.01234))
        assertEquals("–", formatMs(null))
        assertEquals("19.48", formatTableMs(19.475))
        assertEquals("12 345", formatRate(12345.4))
        assertEquals("2 094 002", formatCount(2_094_002))
        assertEquals("1.5×", formatSpeedup(1.54))
        assertEquals("– real time", formatRealtime(Double.NaN))
        assertEquals("2.0e-06 m", formatLength(2e-6))
        assertEquals("2.99e-04 s", formatSeconds(2.99e-4))
        assertTrue(appCoreGoldenVectors().lines().count { it.startsWith("ms\t") } >= 5)
    }

    @Test fun thePapersTablesAndTheirErrors() {
        val (t1, t3) = paperTables()
        assertEquals(listOf(1u, 3u), listOf(t1.number, t3.number))
        assertEquals(ModelKind.CLOTH, t1.model)
        assertEquals(listOf("cpu", "threads", "gpu"), t1.columns)
        assertEquals(listOf(Backend.SERIAL, Backend.THREADS, Backend.GPU_HYBRID), t3.backends)
        assertEquals(19.475, paperMs(1u, "50x50", Integrator.EULER, "cpu")!!, 0.0)
        assertNull(paperMs(1u, "50x50", Integrator.PROJECTIVE, "cpu"))
        assertFailsWith<HookeException.InvalidConfig> { paperMs(1u, "64x64", Integrator.EULER, "cpu") }
        assertFailsWith<HookeException.InvalidConfig> { paperTable(2u) }
        assertEquals("gpu_threads", paperColumn(3u, Backend.GPU))
        assertEquals("rk4", paperIntegratorKey(Integrator.RK4))
        assertTrue(paperSource().contains("Nexus 7"))
    }

    @Test fun aBenchmarkRowIsBuiltFromItsCells() {
        benchmarkSimulation(1u, "50x50", Integrator.EULER, 2u).use { sim ->
            val limits = CellLimits(1u, 3u, 5u, 0.0)
            val serial = benchmarkCell(sim, Backend.SERIAL, null, limits)
            val t = (serial as CellResult.Measured).timing
            assertTrue("$t", t.steps in 3u..5u && t.minMs <= t.medianMs && t.medianMs <= t.maxMs)
            val skipped = benchmarkCell(sim, Backend.GPU, "not here", limits)
            assertEquals(CellResult.Unavailable("not here"), skipped)
            val row = benchmarkRow(1u, "50x50", Integrator.EULER, sim, listOf(BenchmarkCell(Backend.SERIAL, serial), BenchmarkCell(Backend.GPU, skipped)))
            assertEquals(2500u, row.nodes)
            assertEquals(29004uL, row.paperSprings)
            assertEquals(listOf("cpu", "threads", "gpu"), row.paper.map { it.column })
            assertEquals(19.475 / t.medianMs, row.speedups[0]!!, 1e-9)
            assertNull(row.speedups[1])
        }
        assertFailsWith<HookeException.InvalidConfig> { benchmarkSimulation(3u, "50x50", Integrator.EULER, null) }
        assertEquals(200u, defaultCellLimits().maxSteps)
    }
}
