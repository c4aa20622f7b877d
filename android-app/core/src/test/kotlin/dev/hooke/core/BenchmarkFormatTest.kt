package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.BenchmarkCell
import dev.hooke.CellResult
import dev.hooke.CellTiming
import dev.hooke.Integrator
import dev.hooke.PaperValue
import org.junit.Assert.assertEquals
import org.junit.Test

class BenchmarkFormatTest {
    private val plan = BenchmarkPlan(PaperTableId.TABLE1, sizes = listOf("50x50", "700x500"), integrators = listOf(Integrator.EULER))
    private fun row(size: String, nodes: Int, springs: Long, paperSprings: Long, cells: Map<Backend, CellResult>, paper: Map<String, Double>, dt: Double) =
        BenchmarkRow(
            1u, size, nodes.toUInt(), springs.toULong(), 2uL * springs.toULong(), nodes.toUInt(), paperSprings.toULong(), Integrator.EULER, dt,
            cells.map { (b, c) -> BenchmarkCell(b, c) },
            paper.map { (c, ms) -> PaperValue(c, ms) },
            // As the Rust core pairs them: our backend's column of the paper over our median.
            cells.map { (b, c) -> (c as? CellResult.Measured)?.let { m -> paper[PaperTableId.TABLE1.paperColumn(b)]?.div(m.timing.medianMs) } },
        )

    private fun measured(ms: Double, steps: Int) = CellResult.Measured(CellTiming(steps.toUInt(), ms, ms * 0.9, ms * 1.2, ms * 0.8, ms * 0.2))

    private val result = BenchmarkResult(
        plan,
        listOf(
            row(
                "50x50", 2500, 14502, 29004,
                mapOf(Backend.SERIAL to measured(0.0137, 200), Backend.THREADS to measured(0.5, 200), Backend.GPU to CellResult.Unavailable("no adapter")),
                mapOf("cpu" to 19.475, "threads" to 6.60, "gpu" to 1.827), 2.99e-4,
            ),
            row(
                "700x500", 350000, 2094002, 4188004,
                mapOf(Backend.SERIAL to measured(186.0, 5), Backend.THREADS to CellResult.Failed("unstable"), Backend.GPU to CellResult.Unavailable("no adapter")),
                mapOf("cpu" to 2733.484, "threads" to 586.35, "gpu" to 115.015), 8.72e-6,
            ),
        ),
        device = "Pixel 8",
        complete = true,
    )

    @Test fun numbersAsHookePaperPrintsThem() {
        assertEquals("2733", BenchmarkFormat.ms(2733.484))
        assertEquals("19.48", BenchmarkFormat.ms(19.475))
        assertEquals("6.60", BenchmarkFormat.ms(6.60))
        assertEquals("0.0137", BenchmarkFormat.ms(0.0137))
        assertEquals("–", BenchmarkFormat.ms(null))
        assertEquals("–", BenchmarkFormat.ms(Double.NaN))
        assertEquals("1422×", BenchmarkFormat.speedup(19.475 / 0.0137))
        assertEquals("2.99e-04 s", BenchmarkFormat.dt(2.99e-4))
    }

    @Test fun markdownHasThePapersColumnsBesideOurs() {
        assertEquals(
            """
            ### Table 1: cloth, ms per step: Pixel 8 beside the paper's Nexus 7 (2013)

            | size | nodes (paper) | springs: unique / paper count (paper) | integrator | serial | threads | gpu | paper cpu | paper threads | paper gpu | × serial vs paper cpu | × threads vs paper threads | × gpu vs paper gpu | auto dt |
            |---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|
            | 50x50 | 2500 (2500) | 14502 / 29004 (29004) | euler | 0.0137 | 0.5000 | – | 19.48 | 6.60 | 1.83 | 1422× | 13× | – | 2.99e-04 s |
            | 700x500 | 350000 (350000) | 2094002 / 4188004 (4188004) | euler | 186 | – | – | 2733 | 586 | 115 | 15× | – | – | 8.72e-06 s |

            - gpu not run: no adapter
            - threads 700x500 euler failed: unstable

            """.trimIndent(),
            BenchmarkFormat.markdown(result),
        )
    }

    @Test fun plainTextIsAligned() {
        val lines = BenchmarkFormat.plainText(result).lines()
        assertEquals("Table 1: cloth, ms per step: Pixel 8 beside the paper's Nexus 7 (2013)", lines[0])
        assertEquals("", lines[1])
        val header = lines[2]
        val rule = lines[3]
        assertEquals(rule.length, header.length)
        // Text left-aligned, numbers right-aligned, two spaces between columns.
        assertEquals("50x50        2500 (2500)", lines[4].substring(0, 24))
        assertEquals("700x500  350000 (350000)", lines[5].substring(0, 24))
        // Numbers right-aligned: each row ends at the same column as the rule.
        assertEquals(rule.length, lines[4].length)
        assertEquals(rule.length, lines[5].length)
        assertEquals(lines[4].indexOf("euler"), lines[5].indexOf("euler"))
        assertEquals(listOf("", "gpu not run: no adapter", "threads 700x500 euler failed: unstable", ""), lines.subList(6, lines.size))
    }

    @Test fun sharedTextHasBothTablesAndTheSource() {
        val t3 = result.copy(plan = BenchmarkPlan(PaperTableId.TABLE3), rows = emptyList())
        val text = BenchmarkFormat.share(listOf(result, t3), "Hong et al. 2016")
        assertEquals(2, Regex("^### ", RegexOption.MULTILINE).findAll(text).count())
        assertEquals(true, text.contains("### Table 3: multi-body drop"))
        assertEquals(true, text.contains("| paper cpu | paper threads | paper gpu_threads |"))
        assertEquals(true, text.endsWith("\nPaper: Hong et al. 2016\n"))
    }
}
