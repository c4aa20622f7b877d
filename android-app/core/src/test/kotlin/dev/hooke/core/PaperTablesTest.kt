package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.Integrator
import kotlin.test.assertFailsWith
import org.junit.Assert.assertEquals
import org.junit.Assert.assertNull
import org.junit.Assert.assertTrue
import org.junit.Test

class PaperTablesTest {
    private val paper = PaperData.load()

    @Test fun table1HasTheClothSizesAndTheNexus7Numbers() {
        val t = paper.table1
        assertEquals(listOf("50x50", "70x70", "100x100", "200x200", "500x400", "700x500"), t.sizes)
        assertEquals(listOf(2500, 4900, 10000, 40000, 200000, 350000), t.nodes)
        assertEquals(29004L, t.springsPaper[0])
        assertEquals(4188004L, t.springsPaper[5])
        assertEquals(listOf("cpu", "threads", "gpu"), t.columns)
        assertEquals(19.475, t.ms("50x50", Integrator.EULER, "cpu")!!, 0.0)
        assertEquals(6.60, t.ms("50x50", Integrator.EULER, "threads")!!, 0.0)
        assertEquals(1.827, t.ms("50x50", Integrator.EULER, "gpu")!!, 0.0)
        assertEquals(2852.775, t.ms("700x500", Integrator.MIDPOINT, "cpu")!!, 0.0)
        assertEquals(115.649, t.ms("700x500", Integrator.RK4, "gpu")!!, 0.0)
        assertNull(t.ms("50x50", Integrator.VERLET, "cpu"))
        assertTrue(paper.source.contains("Nexus 7"))
    }

    @Test fun table3HasTheDropNodeCounts() {
        val t = paper.table3
        assertEquals(listOf("3858", "4737", "7282", "10223", "20587", "38233"), t.sizes)
        assertEquals(listOf("cpu", "threads", "gpu_threads"), t.columns)
        assertEquals(72951L, t.springsPaper[0])
        assertEquals(33.43, t.ms("3858", Integrator.EULER, "cpu")!!, 0.0)
        assertEquals(130.84, t.ms("38233", Integrator.MIDPOINT, "gpu_threads")!!, 0.0)
        assertFailsWith<IllegalArgumentException> { t.ms("50x50", Integrator.EULER, "cpu") }
    }

    @Test fun thePickersNamesComeFromTheLibrary() {
        assertEquals(listOf("backward-euler", "bdf2", "midpoint", "tr-bdf2"), Catalog.schemes.map(Catalog::name))
        assertEquals(listOf("euler", "midpoint", "rk4", "verlet", "implicit", "projective"), Catalog.integrators.map(Catalog::name))
        assertEquals("semi-implicit Euler", Catalog.label(Integrator.EULER))
    }

    @Test fun ourBackendsMeetThePapersColumns() {
        assertEquals(listOf(Backend.SERIAL, Backend.THREADS, Backend.GPU), PaperTableId.TABLE1.backends)
        assertEquals(listOf(Backend.SERIAL, Backend.THREADS, Backend.GPU_HYBRID), PaperTableId.TABLE3.backends)
        assertEquals("cpu", PaperTableId.TABLE3.paperColumn(Backend.SERIAL))
        assertEquals("threads", PaperTableId.TABLE1.paperColumn(Backend.PAPER_MUTEX))
        assertEquals("gpu", PaperTableId.TABLE1.paperColumn(Backend.GPU_HYBRID))
        assertEquals("gpu_threads", PaperTableId.TABLE3.paperColumn(Backend.GPU))
        assertEquals(PaperTableId.TABLE3, PaperTableId.of(3))
        assertFailsWith<IllegalArgumentException> { PaperTableId.of(2) }
    }

    @Test fun theTablesNameTheirIntegratorsAndTitles() {
        assertEquals(listOf(Integrator.EULER, Integrator.MIDPOINT, Integrator.RK4), PAPER_INTEGRATORS)
        assertEquals("Table 1: cloth", PaperTableId.TABLE1.title)
        assertEquals("Table 3: multi-body drop", PaperTableId.TABLE3.title)
        assertEquals("semi_euler", paperIntegratorKey(Integrator.EULER))
        assertNull(paperIntegratorKey(Integrator.PROJECTIVE))
        assertEquals(listOf(6.60, 13.12, 21.98, 76.10, 349.11, 586.35), paper.table1.ms.getValue("semi_euler").getValue("threads"))
    }
}
