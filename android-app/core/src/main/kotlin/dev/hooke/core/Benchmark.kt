package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.BenchmarkCell
import dev.hooke.CellLimits
import dev.hooke.CellResult
import dev.hooke.HookeException
import dev.hooke.Integrator
import dev.hooke.benchmarkCell
import dev.hooke.benchmarkRow
import dev.hooke.benchmarkSimulation
import dev.hooke.defaultCellLimits

private val LIMITS: CellLimits by lazy { defaultCellLimits() }

/**
 * What to rerun of one of the paper's tables: its sizes, integrators and our backends, and how
 * long each cell is timed (at most [maxSteps] steps, stopping after [budgetMs] once [minSteps]
 * are timed, after [warmupSteps] untimed; the Rust core's defaults, which are `hooke paper`'s).
 */
data class BenchmarkPlan(
    val table: PaperTableId,
    /** The paper's sizes to run (default all of them). */
    val sizes: List<String>? = null,
    val integrators: List<Integrator> = PAPER_INTEGRATORS,
    val backends: List<Backend> = table.backends,
    val maxSteps: Int = LIMITS.maxSteps.toInt(),
    val minSteps: Int = LIMITS.minSteps.toInt(),
    val budgetMs: Double = LIMITS.budgetMs,
    /** Worker threads of the threaded backends; null = every core. */
    val threads: UInt? = null,
    val warmupSteps: Int = LIMITS.warmupSteps.toInt(),
) {
    init {
        require(maxSteps >= 1 && minSteps in 1..maxSteps && budgetMs >= 0 && warmupSteps >= 0) {
            "steps $minSteps..$maxSteps, budget $budgetMs ms, warm-up $warmupSteps"
        }
    }

    internal val limits: CellLimits
        get() = CellLimits(warmupSteps.toUInt(), minSteps.toUInt(), maxSteps.toUInt(), budgetMs)
}

/** A row of the rerun table (the Rust core builds it): a size and an integrator, ours beside the paper's. */
typealias BenchmarkRow = dev.hooke.BenchmarkRow

/** Our cell for [backend], or null when it was not run. */
fun BenchmarkRow.cell(backend: Backend): CellResult? = cells.firstOrNull { it.backend == backend }?.result

/** The paper's ms over ours for [backend]'s column, or null where either is missing. */
fun BenchmarkRow.speedup(backend: Backend): Double? = cells.indexOfFirst { it.backend == backend }.let { if (it < 0) null else speedups[it] }

/** The paper's ms per step by its column, in its order. */
val BenchmarkRow.paperMs: Map<String, Double> get() = paper.associate { it.column to it.ms }

/** A rerun table: the rows done so far ([complete] false when cancelled). */
data class BenchmarkResult(val plan: BenchmarkPlan, val rows: List<BenchmarkRow>, val device: String, val complete: Boolean)

/** How far a run is: [done] of [total] cells, the one running now named by [label]. */
data class BenchmarkProgress(val done: Int, val total: Int, val label: String)

/**
 * Reruns the paper's Tables 1 and 3 through the bindings. The Rust core builds each row's
 * simulation, times each cell and assembles the row; this loop reports progress and stops
 * between cells when cancelled.
 */
class BenchmarkRunner(private val paper: PaperData = PaperData.load()) {
    /**
     * Runs [plan]. Backends that [backends] marks unavailable get an unavailable cell with the
     * reason; [progress] hears each cell start; [cancelled] is polled before each cell (a
     * cancelled run returns the rows done, with `complete = false`).
     *
     * @throws IllegalArgumentException for a size that is not one of the paper's.
     * @throws HookeException when a size's scene cannot be built.
     */
    fun run(
        plan: BenchmarkPlan,
        backends: List<BackendOption> = Backends.probe(),
        device: String = "",
        progress: (BenchmarkProgress) -> Unit = {},
        cancelled: () -> Boolean = { false },
    ): BenchmarkResult {
        val table = paper.table(plan.table)
        val sizes = plan.sizes ?: table.sizes
        sizes.forEach { table.indexOf(it) }
        val number = plan.table.number.toUInt()
        val limits = plan.limits
        val total = sizes.size * plan.integrators.size * plan.backends.size
        var done = 0
        val rows = ArrayList<BenchmarkRow>()
        for (size in sizes) {
            for (integrator in plan.integrators) {
                benchmarkSimulation(number, size, integrator, plan.threads).use { sim ->
                    val cells = ArrayList<BenchmarkCell>()
                    for (backend in plan.backends) {
                        if (cancelled()) return BenchmarkResult(plan, rows, device, complete = false)
                        progress(BenchmarkProgress(done, total, "$size ${Catalog.name(integrator)} ${Catalog.name(backend)}"))
                        val reason = backends.firstOrNull { it.backend == backend }?.reason
                        cells += BenchmarkCell(backend, benchmarkCell(sim, backend, reason, limits))
                        done++
                    }
                    rows += benchmarkRow(number, size, integrator, sim, cells)
                }
            }
        }
        progress(BenchmarkProgress(done, total, "done"))
        return BenchmarkResult(plan, rows, device, complete = true)
    }
}
