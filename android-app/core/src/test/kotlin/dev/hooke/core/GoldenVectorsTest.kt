package dev.hooke.core

import dev.hooke.appCoreGoldenVectors
import java.io.File
import org.junit.Assert.assertEquals
import org.junit.Assert.assertTrue
import org.junit.Test

/**
 * The golden vectors (rust/hooke-ffi/golden/app-core.tsv, which the Rust tests and HookeCore's
 * tests assert too) through this app's own wrappers: TimingStats, TimingFormat, BenchmarkFormat.
 */
class GoldenVectorsTest {
    private val table = appCoreGoldenVectors()

    private fun number(s: String): Double? = when (s) {
        "none" -> null
        "nan" -> Double.NaN
        else -> s.toDouble()
    }

    /** The total ms of one frame per sample, through the window the overlay reads. */
    private fun totals(samples: String): Summary {
        val stats = TimingStats(window = 120)
        samples.split(' ').forEachIndexed { i, v -> stats.record(0.0, 0.0, v.toDouble(), 1, i * 16_000_000L) }
        return stats.snapshot()!!.total
    }

    @Test fun theLibrarysTableIsTheRepositorysFile() {
        // test-jvm.sh runs from the repository root; elsewhere the file may not be reachable.
        val file = File("rust/hooke-ffi/golden/app-core.tsv")
        if (file.exists()) assertEquals(file.readText(), table)
    }

    @Test fun everyVectorGivesItsExpectedOutput() {
        var checked = 0
        for (line in table.lines().filter { it.isNotBlank() && !it.startsWith("#") }) {
            val (kind, input, want) = line.split('\t').also { assertEquals(line, 3, it.size) }
            val got = when (kind) {
                "ms" -> TimingFormat.ms(number(input) ?: Double.NaN)
                "table_ms" -> BenchmarkFormat.ms(number(input))
                "rate" -> TimingFormat.rate(number(input) ?: Double.NaN)
                "count" -> TimingFormat.count(input.toLong())
                "speedup" -> BenchmarkFormat.speedup(number(input))
                "realtime" -> TimingFormat.realtime(number(input) ?: Double.NaN)
                "length" -> TimingFormat.length(input.toDouble())
                "seconds" -> BenchmarkFormat.dt(input.toDouble())
                "summary" -> {
                    val s = totals(input)
                    val w = want.split(' ').map { it.toDouble() }
                    assertEquals(line, w[0], s.count.toDouble(), 0.0)
                    listOf(s.mean, s.min, s.max, s.p50, s.p95).forEachIndexed { i, g -> assertEquals(line, w[i + 1], g, 1e-12 * w[i + 1]) }
                    want
                }
                "summary_ms" -> totals(input).let { "mean ${TimingFormat.ms(it.mean)} p95 ${TimingFormat.ms(it.p95)}" }
                else -> throw AssertionError("unknown kind in $line")
            }
            assertEquals(line, want, got)
            checked++
        }
        assertTrue("only $checked vectors", checked >= 40)
    }
}
