package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.Integrator
import dev.hooke.ModelKind
import dev.hooke.paperMs
import dev.hooke.paperSource
import dev.hooke.paperTable

/** The paper's two timing tables: Table 1 (cloth) and Table 3 (multi-body drops). */
enum class PaperTableId(val number: Int, val model: ModelKind) {
    TABLE1(1, ModelKind.CLOTH),
    TABLE3(3, ModelKind.DROP);

    /** "Table 1: cloth", "Table 3: multi-body drop". */
    val title: String get() = PaperData.builtIn.table(this).title

    /** The paper's column that our [backend] is compared with (as `hooke paper` pairs them). */
    fun paperColumn(backend: Backend): String = dev.hooke.paperColumn(number.toUInt(), backend)

    /** Our backends in the paper's column order: serial, threads, then the GPU one it measured. */
    val backends: List<Backend> get() = PaperData.builtIn.table(this).backends

    companion object {
        fun of(number: Int): PaperTableId =
            entries.firstOrNull { it.number == number }
                ?: throw IllegalArgumentException("table $number: the paper's timing tables are 1 and 3")
    }
}

/** The paper's name of an integrator in its tables, or null for ours that it did not run. */
fun paperIntegratorKey(integrator: Integrator): String? = dev.hooke.paperIntegratorKey(integrator)

/** The three integrators the paper timed, in its order. */
val PAPER_INTEGRATORS: List<Integrator> by lazy { PaperData.builtIn.table1.integrators }

/**
 * One of the paper's tables, as the Rust core parses it (the data `hooke paper` prints): its
 * sizes (the SceneConfig resolution strings), node and spring counts (springs counted at both
 * ends, as the paper does) and ms per step on a Nexus 7 (2013) by integrator and column.
 */
class PaperTable(val id: PaperTableId, private val table: dev.hooke.PaperTable) {
    val title: String get() = table.title
    val sizes: List<String> get() = table.sizes
    val nodes: List<Int> = table.nodes.map { it.toInt() }
    val springsPaper: List<Long> = table.springsPaper.map { it.toLong() }
    val backends: List<Backend> get() = table.backends
    val integrators: List<Integrator> get() = table.integrators

    /** The paper's columns in its order (cpu, threads, gpu or gpu_threads). */
    val columns: List<String> get() = table.columns

    /** Paper integrator key ("semi_euler", ...) -> column ("cpu", ...) -> ms per size. */
    val ms: Map<String, Map<String, List<Double>>> get() = table.ms

    fun indexOf(size: String): Int = sizes.indexOf(size).also {
        require(it >= 0) { "size $size: the paper's sizes in ${id.title} are ${sizes.joinToString()}" }
    }

    /** The paper's ms per step, or null where it has no such cell. */
    fun ms(size: String, integrator: Integrator, column: String): Double? {
        indexOf(size)
        return paperMs(id.number.toUInt(), size, integrator, column)
    }
}

/** The paper's Tables 1 and 3 and their citation, from the Rust core (the data `hooke paper` embeds). */
class PaperData(val source: String, val table1: PaperTable, val table3: PaperTable) {
    fun table(id: PaperTableId): PaperTable = if (id == PaperTableId.TABLE1) table1 else table3

    companion object {
        /** Read once: the tables are built into the library. */
        val builtIn: PaperData by lazy {
            PaperData(
                paperSource(),
                PaperTable(PaperTableId.TABLE1, paperTable(1u)),
                PaperTable(PaperTableId.TABLE3, paperTable(3u)),
            )
        }

        /** The built-in tables. */
        fun load(): PaperData = builtIn
    }
}
