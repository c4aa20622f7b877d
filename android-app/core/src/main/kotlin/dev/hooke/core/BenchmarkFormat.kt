package dev.hooke.core

import dev.hooke.CellResult
import dev.hooke.formatSeconds
import dev.hooke.formatSpeedup
import dev.hooke.formatTableMs

/**
 * A rerun table as text: markdown (to share) or aligned plain text (for a monospace view), with
 * the columns of `hooke paper`: size, nodes, springs, integrator, our ms per step by backend,
 * the paper's Nexus 7 ms by its column, the paper's time over ours, and the automatic dt.
 */
object BenchmarkFormat {
    /** ms as `hooke paper` prints them: 2733, 19.48, 0.0137; a dash for none (the Rust core's). */
    fun ms(value: Double?): String = formatTableMs(value)

    /** The paper's time over ours: "12×" from 10, "1.5×" below. */
    fun speedup(value: Double?): String = formatSpeedup(value)

    fun dt(value: Double): String = formatSeconds(value)

    fun title(result: BenchmarkResult): String {
        val where = result.device.ifEmpty { "this device" }
        return "${result.plan.table.title}, ms per step: $where beside the paper's Nexus 7 (2013)"
    }

    /** The header row: ours by backend, the paper's columns, then paper / ours by backend. */
    fun headers(result: BenchmarkResult): List<String> {
        val plan = result.plan
        val backends = plan.backends.map(Catalog::name)
        val paperCols = paperColumns(result)
        return listOf("size", "nodes (paper)", "springs: unique / paper count (paper)", "integrator") +
            backends +
            paperCols.map { "paper $it" } +
            plan.backends.map { "× ${Catalog.name(it)} vs paper ${plan.table.paperColumn(it)}" } +
            listOf("auto dt")
    }

    fun cells(result: BenchmarkResult): List<List<String>> = result.rows.map { r ->
        listOf(
            r.size,
            "${r.nodes} (${r.paperNodes})",
            "${r.springs} / ${r.springsPaperCount} (${r.paperSprings})",
            Catalog.name(r.integrator),
        ) +
            result.plan.backends.map { b -> ms((r.cell(b) as? CellResult.Measured)?.timing?.medianMs) } +
            paperColumns(result).map { c -> ms(r.paperMs[c]) } +
            result.plan.backends.map { b -> speedup(r.speedup(b)) } +
            listOf(dt(r.dt))
    }

    /** Why some cells are dashes: "gpu: reason" once per backend and reason. */
    fun notes(result: BenchmarkResult): List<String> =
        result.rows.flatMap { r ->
            r.cells.mapNotNull { cell ->
                val b = cell.backend
                when (val c = cell.result) {
                    is CellResult.Unavailable -> "${Catalog.name(b)} not run: ${c.reason}"
                    is CellResult.Failed -> "${Catalog.name(b)} ${r.size} ${Catalog.name(r.integrator)} failed: ${c.reason}"
                    is CellResult.Measured -> null
                }
            }
        }.distinct() + if (result.complete) emptyList() else listOf("cancelled after ${result.rows.size} rows")

    fun markdown(result: BenchmarkResult): String {
        val h = headers(result)
        val sb = StringBuilder("### ${title(result)}\n\n")
        sb.append(h.joinToString(" | ", "| ", " |")).append('\n')
        sb.append(h.indices.joinToString("|", "|", "|") { if (it == 0 || it == 3) "---" else "---:" }).append('\n')
        for (row in cells(result)) sb.append(row.joinToString(" | ", "| ", " |")).append('\n')
        val notes = notes(result)
        if (notes.isNotEmpty()) sb.append('\n').append(notes.joinToString("\n") { "- $it" }).append('\n')
        return sb.toString()
    }

    /** Space-aligned columns (text left-aligned, numbers right-aligned), for a monospace font. */
    fun plainText(result: BenchmarkResult): String {
        val h = headers(result)
        val rows = cells(result)
        val widths = h.indices.map { c -> (listOf(h[c]) + rows.map { it[c] }).maxOf { it.length } }
        fun line(cells: List<String>) = cells.indices.joinToString("  ") { c ->
            if (c == 0 || c == 3) cells[c].padEnd(widths[c]) else cells[c].padStart(widths[c])
        }.trimEnd()
        val sb = StringBuilder(title(result)).append("\n\n")
        sb.append(line(h)).append('\n')
        sb.append(widths.joinToString("  ") { "-".repeat(it) }).append('\n')
        for (row in rows) sb.append(line(row)).append('\n')
        val notes = notes(result)
        if (notes.isNotEmpty()) sb.append('\n').append(notes.joinToString("\n")).append('\n')
        return sb.toString()
    }

    /** Both tables (or any list) as one text to share: markdown, with the paper's citation. */
    fun share(results: List<BenchmarkResult>, source: String): String =
        results.joinToString("\n") { markdown(it) } + if (source.isEmpty()) "" else "\nPaper: $source\n"

    private fun paperColumns(result: BenchmarkResult): List<String> =
        result.rows.firstOrNull()?.paper?.map { it.column }
            ?: result.plan.backends.map { result.plan.table.paperColumn(it) }.distinct()
}
