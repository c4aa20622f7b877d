package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.Integrator
import dev.hooke.ModelKind

/** The paper's two timing tables: Table 1 (cloth) and Table 3 (multi-body drops). */
enum class PaperTableId(val number: Int, val jsonKey: String, val model: ModelKind, val title: String) {
    TABLE1(1, "table1_cloth", ModelKind.CLOTH, "Table 1: cloth"),
    TABLE3(3, "table3_mass_spring", ModelKind.DROP, "Table 3: multi-body drop");

    /** The paper's column that our [backend] is compared with (as `hooke paper` pairs them). */
    fun paperColumn(backend: Backend): String = when (backend) {
        Backend.SERIAL -> "cpu"
        Backend.THREADS, Backend.PAPER_MUTEX -> "threads"
        Backend.GPU, Backend.GPU_HYBRID -> if (this == TABLE1) "gpu" else "gpu_threads"
    }

    /** Our backends in the paper's column order: serial, threads, then the GPU one it measured. */
    val backends: List<Backend>
        get() = listOf(Backend.SERIAL, Backend.THREADS, if (this == TABLE1) Backend.GPU else Backend.GPU_HYBRID)

    companion object {
        fun of(number: Int): PaperTableId =
            entries.firstOrNull { it.number == number }
                ?: throw IllegalArgumentException("table $number: the paper's timing tables are 1 and 3")
    }
}

/** The paper's name of an integrator in its tables, or null for ours that it did not run. */
fun paperIntegratorKey(integrator: Integrator): String? = when (integrator) {
    Integrator.EULER -> "semi_euler"
    Integrator.MIDPOINT -> "midpoint"
    Integrator.RK4 -> "rk4"
    else -> null
}

/** The three integrators the paper timed, in its order. */
val PAPER_INTEGRATORS = listOf(Integrator.EULER, Integrator.MIDPOINT, Integrator.RK4)

/**
 * One of the paper's tables: its sizes (the SceneConfig resolution strings: "50x50" for cloth,
 * a node count for drops), node and spring counts (springs counted at both ends, as the paper
 * does) and ms per step on a Nexus 7 (2013) by integrator and column.
 */
data class PaperTable(
    val id: PaperTableId,
    val sizes: List<String>,
    val nodes: List<Int>,
    val springsPaper: List<Long>,
    /** Paper integrator key ("semi_euler", "midpoint", "rk4") -> column ("cpu", ...) -> ms per size. */
    val ms: Map<String, Map<String, List<Double>>>,
) {
    /** The paper's columns in its order (cpu, threads, gpu or gpu_threads). */
    val columns: List<String> get() = ms.values.firstOrNull()?.keys?.toList() ?: emptyList()

    fun indexOf(size: String): Int = sizes.indexOf(size).also {
        require(it >= 0) { "size $size: the paper's sizes in ${id.title} are ${sizes.joinToString()}" }
    }

    /** The paper's ms per step, or null where it has no such cell. */
    fun ms(size: String, integrator: Integrator, column: String): Double? {
        val key = paperIntegratorKey(integrator) ?: return null
        return ms[key]?.get(column)?.getOrNull(indexOf(size))
    }
}

/** The paper's Tables 1 and 3, read from `hong2016-tables.json` (the file `hooke paper` embeds). */
data class PaperData(val source: String, val table1: PaperTable, val table3: PaperTable) {
    fun table(id: PaperTableId): PaperTable = if (id == PaperTableId.TABLE1) table1 else table3

    companion object {
        /** The resource name of the tables on the classpath (the Gradle build and test-jvm.sh put it there). */
        const val RESOURCE = "/hong2016-tables.json"

        /** Reads the tables from the classpath resource [RESOURCE]. */
        fun load(): PaperData {
            val stream = PaperData::class.java.getResourceAsStream(RESOURCE)
                ?: throw IllegalStateException("$RESOURCE is not on the classpath")
            return parse(stream.use { it.readBytes().toString(Charsets.UTF_8) })
        }

        /**
         * Parses the JSON of `rust/hooke-cli/src/hong2016-tables.json`.
         *
         * @throws IllegalArgumentException for malformed JSON or a missing or mis-sized field.
         */
        fun parse(json: String): PaperData {
            val root = Json.parse(json).asMap("the root")
            return PaperData(
                source = root["source"] as? String ?: "",
                table1 = table(root, PaperTableId.TABLE1),
                table3 = table(root, PaperTableId.TABLE3),
            )
        }

        private fun table(root: Map<String, Any?>, id: PaperTableId): PaperTable {
            val t = root[id.jsonKey].asMap(id.jsonKey)
            val nodes = t["nodes"].asNumbers("${id.jsonKey}.nodes").map { it.toInt() }
            val sizes = if (id == PaperTableId.TABLE1) {
                (t["grid"] as? List<*>)?.map { it as? String ?: "" }
                    ?: throw IllegalArgumentException("${id.jsonKey}.grid missing")
            } else {
                nodes.map { it.toString() }
            }
            val springs = t["springs_paper"].asNumbers("${id.jsonKey}.springs_paper").map { it.toLong() }
            val ms = t["ms"].asMap("${id.jsonKey}.ms").mapValues { (integ, cols) ->
                cols.asMap("${id.jsonKey}.ms.$integ").mapValues { (col, v) ->
                    v.asNumbers("${id.jsonKey}.ms.$integ.$col").also {
                        require(it.size == sizes.size) { "${id.jsonKey}.ms.$integ.$col has ${it.size} values for ${sizes.size} sizes" }
                    }
                }
            }
            require(nodes.size == sizes.size && springs.size == sizes.size) { "${id.jsonKey}: sizes, nodes and springs differ in length" }
            return PaperTable(id, sizes, nodes, springs, ms)
        }

        @Suppress("UNCHECKED_CAST")
        private fun Any?.asMap(what: String): Map<String, Any?> =
            this as? Map<String, Any?> ?: throw IllegalArgumentException("$what: expected an object")

        private fun Any?.asNumbers(what: String): List<Double> =
            (this as? List<*>)?.map { it as? Double ?: throw IllegalArgumentException("$what: expected numbers") }
                ?: throw IllegalArgumentException("$what: expected an array")
    }
}
