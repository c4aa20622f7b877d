package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.HookeException
import dev.hooke.Integrator
import dev.hooke.Simulation

/**
 * What to rerun of one of the paper's tables: its sizes, integrators and our backends, and how
 * long each cell is timed (at most [maxSteps] steps, stopping after [budgetMs] once [minSteps]
 * are timed; as `hooke paper` does, with the same defaults).
 */
data class BenchmarkPlan(
    val table: PaperTableId,
    /** The paper's sizes to run (default all of them). */
    val sizes: List<String>? = null,
    val integrators: List<Integrator> = PAPER_INTEGRATORS,
    val backends: List<Backend> = table.backends,
    val maxSteps: Int = 200,
    val minSteps: Int = 5,
    val budgetMs: Double = 400.0,
    /** Worker threads of the threaded backends; null = every core. */
    val threads: UInt? = null,
) {
    init {
        require(maxSteps >= 1 && minSteps in 1..maxSteps && budgetMs >= 0) { "steps $minSteps..$maxSteps, budget $budgetMs ms" }
    }
}

/** One timed cell: a size, an integrator and a backend. */
sealed class Cell {
    /** Medians over the timed steps, ms per step (the library's own StepReport timings). */
    data class Measured(val ms: Double, val minMs: Double, val forceMs: Double, val integrateMs: Double, val steps: Int) : Cell()

    /** The backend cannot run on this device. */
    data class Unavailable(val reason: String) : Cell()

    /** The run failed (an unstable state, a refused config). */
    data class Failed(val reason: String) : Cell()
}

/** A row of the rerun table: a size and an integrator, ours beside the paper's. */
data class BenchmarkRow(
    val table: PaperTableId,
    val size: String,
    val nodes: Int,
    /** Unique springs (the paper counts each at both ends: [springsPaperCount]). */
    val springs: Long,
    val paperNodes: Int,
    val paperSprings: Long,
    val integrator: Integrator,
    /** The integrator's automatic time step for this scene, s. */
    val autoDt: Double,
    /** Ours, by backend, in the plan's order. */
    val cells: Map<Backend, Cell>,
    /** The paper's ms per step by its column (cpu, threads, gpu / gpu_threads), in its order. */
    val paper: Map<String, Double>,
) {
    val springsPaperCount: Long get() = 2 * springs

    /** The paper's ms over ours for [backend]'s column, or null where either is missing. */
    fun speedup(backend: Backend): Double? {
        val ours = (cells[backend] as? Cell.Measured)?.ms ?: return null
        val theirs = paper[table.paperColumn(backend)] ?: return null
        return if (ours > 0) theirs / ours else null
    }
}

/** A rerun table: the rows done so far ([complete] false when cancelled). */
data class BenchmarkResult(val plan: BenchmarkPlan, val rows: List<BenchmarkRow>, val device: String, val complete: Boolean)

/** How far a run is: [done] of [total] cells, the one running now named by [label]. */
data class BenchmarkProgress(val done: Int, val total: Int, val label: String)

/**
 * Reruns the paper's Tables 1 and 3 through the bindings: for each size a `Simulation` of the
 * paper's scene (the benchmark cloth, or the drop scene at that node count), for each
 * integrator and backend the median ms per step of `step(1)` calls.
 *
 * Each size is built twice: once to read each integrator's automatic time step, then once
 * with `dt = frameTime =` the smallest of them, so that every `step(1)` takes exactly one step
 * (stable for all three integrators: each runs at or below its own automatic step) and the
 * per-step timings are the library's own. Each backend starts from the initial state (reset),
 * takes one untimed warm-up step, then is timed; energy reporting is off while timing.
 */
class BenchmarkRunner(
    private val paper: PaperData = PaperData.load(),
    private val nanoTime: () -> Long = System::nanoTime,
) {
    /**
     * Runs [plan]. Backends that [backends] marks unavailable get an [Cell.Unavailable] cell
     * with the reason; [progress] hears each cell start; [cancelled] is polled between steps
     * (a cancelled run returns the rows done, with `complete = false`).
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
        val total = sizes.size * plan.integrators.size * plan.backends.size
        var done = 0
        val rows = ArrayList<BenchmarkRow>()
        for (size in sizes) {
            val base = Selection(model = plan.table.model, resolution = size, threads = plan.threads).toSceneConfig()
            val autoDt = LinkedHashMap<Integrator, Double>()
            val (nodes, springs) = Simulation(base).use { probe ->
                for (i in plan.integrators) {
                    probe.setIntegrator(i)
                    autoDt[i] = probe.dt()
                }
                probe.nodeCount().toInt() to probe.springCount().toLong()
            }
            val dt = autoDt.values.minOrNull() ?: continue
            Simulation(base.copy(dt = dt, frameTime = dt, reportEnergy = false)).use { sim ->
                for (integrator in plan.integrators) {
                    val cells = LinkedHashMap<Backend, Cell>()
                    for (backend in plan.backends) {
                        if (cancelled()) return BenchmarkResult(plan, rows, device, complete = false)
                        progress(BenchmarkProgress(done, total, "$size ${Catalog.name(integrator)} ${Catalog.name(backend)}"))
                        val reason = backends.firstOrNull { it.backend == backend }?.reason
                        cells[backend] = if (reason != null) Cell.Unavailable(reason) else time(sim, integrator, backend, plan, cancelled)
                        done++
                    }
                    val i = table.indexOf(size)
                    rows += BenchmarkRow(
                        table = plan.table,
                        size = size,
                        nodes = nodes,
                        springs = springs,
                        paperNodes = table.nodes[i],
                        paperSprings = table.springsPaper[i],
                        integrator = integrator,
                        autoDt = autoDt.getValue(integrator),
                        cells = cells,
                        paper = table.columns.mapNotNull { c -> table.ms(size, integrator, c)?.let { c to it } }.toMap(),
                    )
                }
            }
        }
        progress(BenchmarkProgress(done, total, "done"))
        return BenchmarkResult(plan, rows, device, complete = true)
    }

    /** Times one cell on [sim] (one step per `step(1)`); a library error becomes a failed or unavailable cell. */
    private fun time(sim: Simulation, integrator: Integrator, backend: Backend, plan: BenchmarkPlan, cancelled: () -> Boolean): Cell {
        try {
            sim.setIntegrator(integrator)
            sim.setBackend(backend)
            sim.reset()
            sim.step(1u) // warm caches, scratch buffers and the thread pool
            val total = ArrayList<Double>()
            val force = ArrayList<Double>()
            val integ = ArrayList<Double>()
            val start = nanoTime()
            var calls = 0
            while (total.size < plan.maxSteps && calls++ < 4 * plan.maxSteps) {
                val r = sim.step(1u)
                if (r.steps == 0u) continue
                total += r.totalMs
                force += r.forceMs
                integ += r.integrateMs
                if (total.size >= plan.minSteps && ((nanoTime() - start) / 1e6 > plan.budgetMs || cancelled())) break
            }
            if (total.isEmpty()) return Cell.Failed("no step was taken")
            return Cell.Measured(median(total), total.min(), median(force), median(integ), total.size)
        } catch (e: HookeException.GpuUnavailable) {
            return Cell.Unavailable(e.reason)
        } catch (e: HookeException) {
            return Cell.Failed(ScreenError.of(e).message)
        }
    }

    companion object {
        /** The median (the mean of the middle two for an even count). */
        fun median(values: List<Double>): Double {
            require(values.isNotEmpty()) { "no values" }
            val s = values.sorted()
            val n = s.size
            return if (n % 2 == 1) s[n / 2] else (s[n / 2 - 1] + s[n / 2]) / 2
        }
    }
}
