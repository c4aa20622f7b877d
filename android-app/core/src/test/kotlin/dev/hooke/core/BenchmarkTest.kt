package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.CellResult
import dev.hooke.Integrator
import kotlin.test.assertFailsWith
import org.junit.Assert.assertEquals
import org.junit.Assert.assertFalse
import org.junit.Assert.assertTrue
import org.junit.Test

class BenchmarkTest {
    private val runner = BenchmarkRunner()
    private val backends get() = SimulationSessionTest.BACKENDS

    @Test fun table1Cloth50x50OnSerialAndThreads() {
        val plan = BenchmarkPlan(
            PaperTableId.TABLE1, sizes = listOf("50x50"),
            backends = listOf(Backend.SERIAL, Backend.THREADS, Backend.GPU), maxSteps = 20, budgetMs = 150.0, threads = 2u,
        )
        val progress = ArrayList<BenchmarkProgress>()
        val result = runner.run(plan, backends, device = "JVM test", progress = { progress += it })
        assertTrue(result.complete)
        assertEquals(listOf(Integrator.EULER, Integrator.MIDPOINT, Integrator.RK4), result.rows.map { it.integrator })
        assertEquals(BenchmarkProgress(9, 9, "done"), progress.last())
        assertEquals("50x50 euler serial", progress.first().label)
        for (r in result.rows) {
            assertEquals(2500u, r.nodes)
            assertEquals(14502uL, r.springs)
            assertEquals(29004uL, r.springsPaperCount)
            assertEquals(2500u, r.paperNodes)
            assertEquals(29004uL, r.paperSprings) // the paper's count is twice the unique springs
            for (b in listOf(Backend.SERIAL, Backend.THREADS)) {
                val c = (r.cell(b) as CellResult.Measured).timing
                assertTrue("$b $c", c.steps in 5u..20u && c.medianMs > 0 && c.minMs <= c.medianMs && c.forceMs > 0 && c.integrateMs > 0)
                assertTrue("$b $c", c.forceMs + c.integrateMs <= c.medianMs * 1.05)
                assertTrue("$b $c", c.medianMs < 50.0) // 2,500 nodes: well under the paper's 19 ms serial
                assertEquals(r.paperMs["cpu"]!! / (r.cell(Backend.SERIAL) as CellResult.Measured).timing.medianMs, r.speedup(Backend.SERIAL)!!, 1e-9)
            }
            val gpu = backends.first { it.backend == Backend.GPU }
            if (!gpu.available) assertEquals(CellResult.Unavailable(gpu.reason!!), r.cell(Backend.GPU))
        }
        val (euler, midpoint, rk4) = result.rows
        assertEquals(mapOf("cpu" to 19.475, "threads" to 6.60, "gpu" to 1.827), euler.paperMs)
        assertEquals(mapOf("cpu" to 20.377, "threads" to 7.03, "gpu" to 1.735), midpoint.paperMs)
        assertEquals(mapOf("cpu" to 23.954, "threads" to 7.94, "gpu" to 1.688), rk4.paperMs)
        // Each row runs at its integrator's automatic step: midpoint's is the smallest (explicit
        // midpoint barely tolerates the cloth's light damping), RK4's the largest.
        assertTrue("${result.rows.map { it.dt }}", midpoint.dt < euler.dt && euler.dt < rk4.dt)
        assertTrue("${euler.dt}", euler.dt in 1e-5..1e-3)

        val md = BenchmarkFormat.markdown(result)
        assertTrue(md, md.startsWith("### Table 1: cloth, ms per step: JVM test beside the paper's Nexus 7 (2013)\n"))
        assertTrue(md, md.contains(
            "| size | nodes (paper) | springs: unique / paper count (paper) | integrator | serial | threads | gpu | paper cpu | paper threads | paper gpu | × serial vs paper cpu | × threads vs paper threads | × gpu vs paper gpu | auto dt |\n",
        ))
        assertTrue(md, md.contains("| 50x50 | 2500 (2500) | 14502 / 29004 (29004) | euler | "))
        assertTrue(md, md.contains(" | 19.48 | 6.60 | 1.83 | "))
        assertTrue(md, md.contains(" | 20.38 | 7.03 | 1.74 | "))
        assertTrue(md, md.contains(" | 23.95 | 7.94 | 1.69 | "))
        val euler_serial = BenchmarkFormat.ms((euler.cell(Backend.SERIAL) as CellResult.Measured).timing.medianMs)
        assertTrue(md, md.contains("| euler | $euler_serial | "))
        if (!backends.first { it.backend == Backend.GPU }.available) assertTrue(md, md.contains("\n- gpu not run: GPU unavailable: "))
        println(md)
    }

    @Test fun table3SmallestDrop() {
        val plan = BenchmarkPlan(PaperTableId.TABLE3, sizes = listOf("3858"), integrators = listOf(Integrator.EULER), backends = listOf(Backend.SERIAL, Backend.GPU_HYBRID), maxSteps = 10, budgetMs = 100.0)
        val result = runner.run(plan, backends)
        val r = result.rows.single()
        assertTrue("${r.nodes}", r.nodes.toInt() in 3800..3950) // sized to the paper's 3,858
        assertEquals(3858u, r.paperNodes)
        assertEquals(72951uL, r.paperSprings)
        assertTrue("${r.springs}", r.springs.toLong() in 20000L..26000L) // tet edges: about 6 per node
        assertEquals(mapOf("cpu" to 33.43, "threads" to 24.94, "gpu_threads" to 10.93), r.paperMs)
        val c = (r.cell(Backend.SERIAL) as CellResult.Measured).timing
        assertTrue("$c", c.steps in 5u..10u && c.medianMs > 0)
        val text = BenchmarkFormat.plainText(result)
        assertTrue(text, text.contains("paper gpu_threads"))
        assertTrue(text, text.lines().any { Regex("""^3858 +${r.nodes} \(3858\) +${r.springs} / ${r.springsPaperCount} \(72951\)  euler """).containsMatchIn(it) })
    }

    @Test fun aCancelledRunStopsAndSaysSo() {
        val plan = BenchmarkPlan(PaperTableId.TABLE1, sizes = listOf("50x50"), backends = listOf(Backend.SERIAL), maxSteps = 5)
        var cells = 0
        val result = runner.run(plan, backends, progress = { cells++ }, cancelled = { cells >= 2 })
        assertFalse(result.complete)
        // Cancelled once midpoint's cell has started: it is finished, then the run stops before rk4.
        assertEquals(listOf(Integrator.EULER, Integrator.MIDPOINT), result.rows.map { it.integrator })
        assertEquals(5u, (result.rows[1].cell(Backend.SERIAL) as CellResult.Measured).timing.steps)
        assertTrue(BenchmarkFormat.notes(result).contains("cancelled after 2 rows"))
    }

    @Test fun onlyThePapersSizesAreOffered() {
        val e = assertFailsWith<IllegalArgumentException> { runner.run(BenchmarkPlan(PaperTableId.TABLE1, sizes = listOf("64x64")), backends) }
        assertTrue(e.message!!, e.message!!.contains("50x50, 70x70"))
        assertFailsWith<IllegalArgumentException> { BenchmarkPlan(PaperTableId.TABLE1, maxSteps = 0) }
    }
}
