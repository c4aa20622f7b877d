package dev.hooke.core

import dev.hooke.HookeException
import dev.hooke.Simulation
import dev.hooke.StepReport
import java.nio.ByteBuffer
import java.nio.ByteOrder
import kotlin.math.sqrt

/**
 * The simulation screen without its UI: one [Simulation] built from the pickers' [Selection],
 * the [Transitions] state machine, and the [TimingStats] of the frames it steps. The
 * simulation's frame time is [FramePacer.SUB_FRAME]; each display frame ([frame]) steps as
 * many sub-frames as the [pacer] allows.
 *
 * Confined to one thread (the app's stepping thread): the UI posts each call there, so a long
 * step never blocks it; [state] is an immutable value that any thread may read, and [listener]
 * hears every change. Errors from the library never escape: they become [Phase.FAILED] with a
 * [ScreenError] (an Unstable one offers [applySuggestedDt]).
 */
class SimulationSession(
    initial: Selection = Selection(),
    backends: List<BackendOption> = Backends.probe(),
    private val nanoTime: () -> Long = System::nanoTime,
    val stats: TimingStats = TimingStats(),
    val pacer: FramePacer = FramePacer(),
    private val listener: (ScreenState) -> Unit = {},
) : AutoCloseable {
    @Volatile
    var state: ScreenState = ScreenState(selection = initial, backends = backends)
        private set

    /** The simulation the renderer draws; null only after [close]. */
    var simulation: Simulation? = null
        private set

    /** Sub-frames ([FramePacer.SUB_FRAME] s each) stepped since the scene was built or reset. */
    var subFrames: Long = 0
        private set

    init {
        if (!rebuild(initial) && initial != Selection()) {
            // The first scene could not be built (say a GPU backend that is missing): the
            // default one always can, and the error stays on screen.
            val error = state.error
            rebuild(Selection())
            if (error != null) fail(error)
        }
    }

    /**
     * Applies the pickers: a new model, resolution or thread count builds a new scene (from
     * its initial state, [Phase.IDLE]); a new integrator, backend or dt swaps it in place,
     * keeping the state and the phase. A choice the library refuses leaves the old one in
     * place and fails with the reason.
     */
    fun select(selection: Selection) {
        val old = state.selection
        if (selection == old) return
        if (selection.model != old.model || selection.resolution != old.resolution || selection.threads != old.threads) {
            rebuild(selection)
            return
        }
        val sim = simulation ?: return
        try {
            if (selection.integrator != old.integrator) sim.setIntegrator(selection.integrator)
            if (selection.backend != old.backend) sim.setBackend(selection.backend)
            if (selection.dt != old.dt) sim.setDt(selection.dt)
        } catch (e: HookeException) {
            // Whatever was swapped before the refusal stays swapped: read it back from the library.
            val now = sim.config()
            update { it.copy(selection = old.copy(integrator = now.integrator, backend = now.backend, dt = now.dt)) }
            fail(ScreenError.of(e))
            return
        }
        update { it.copy(selection = selection, scene = it.scene?.copy(dt = sim.dt())) }
    }

    fun start() = go(Action.START)

    fun pause() = go(Action.PAUSE)

    /** Back to the scene's initial state (keeps the selection), [Phase.IDLE]. */
    fun reset() {
        val sim = simulation ?: return
        try {
            sim.reset()
        } catch (e: HookeException) {
            fail(ScreenError.of(e))
            return
        }
        stats.clear()
        subFrames = 0
        update { it.copy(phase = Phase.IDLE, error = null, timing = null, scene = it.scene?.copy(simTime = 0.0)) }
    }

    /** After an Unstable failure: starts again from the initial state at the suggested dt. */
    fun applySuggestedDt() {
        val error = state.error as? ScreenError.Unstable ?: return
        val next = Transitions.next(state.phase, Action.APPLY_SUGGESTED_DT, error) ?: return
        val sim = simulation ?: return
        try {
            sim.reset()
            sim.setDt(error.suggestedDt)
        } catch (e: HookeException) {
            fail(ScreenError.of(e))
            return
        }
        stats.clear()
        subFrames = 0
        update {
            it.copy(
                selection = it.selection.copy(dt = error.suggestedDt),
                phase = next,
                error = null,
                timing = null,
                scene = it.scene?.copy(dt = sim.dt(), simTime = 0.0),
            )
        }
    }

    /** Closes the error: an Unstable state is reset ([Phase.IDLE]); otherwise back where it was, paused. */
    fun dismiss() {
        val s = state
        val next = Transitions.next(s.phase, Action.DISMISS, s.error, s.before) ?: return
        if (s.error is ScreenError.Unstable) {
            reset()
            return
        }
        update { it.copy(phase = next, error = null) }
    }

    /** The app left the screen: a running simulation pauses, and [onVisible] resumes it. */
    fun onHidden() {
        if (state.phase == Phase.RUNNING) {
            go(Action.PAUSE)
            update { it.copy(pausedForBackground = true) }
        }
    }

    fun onVisible() {
        if (state.pausedForBackground) {
            update { it.copy(pausedForBackground = false) }
            if (state.phase == Phase.PAUSED) go(Action.START)
        }
    }

    /**
     * One display frame: when running, steps the [pacer]'s number of sub-frames and records the
     * timings. Returns the report, or null when not running or when the step failed (then
     * [Phase.FAILED]).
     */
    fun frame(): StepReport? {
        if (state.phase != Phase.RUNNING) return null
        val sim = simulation ?: return null
        val frames = pacer.frames
        val report = try {
            sim.step(frames.toUInt())
        } catch (e: HookeException) {
            fail(ScreenError.of(e))
            return null
        }
        subFrames += frames
        pacer.record(report.totalMs * report.steps.toDouble(), frames)
        stats.record(report.forceMs, report.integrateMs, report.totalMs, report.steps.toLong(), nanoTime())
        update {
            it.copy(
                timing = stats.snapshot(),
                scene = it.scene?.copy(simTime = report.simTime, dt = report.dt, work = Work.of(report)),
            )
        }
        return report
    }

    /**
     * A touch at the world point ([x], [y], [z]) (from `Renderer.pick`) moving at the world
     * velocity ([vx], [vy], [vz]) m/s: pokes the nodes near it (see [Poke]). Returns the nodes moved.
     */
    fun poke(x: Double, y: Double, z: Double, vx: Double, vy: Double, vz: Double): Int {
        val sim = simulation ?: return 0
        val scene = state.scene ?: return 0
        val p = Poke.of(state.selection, scene, vx, vy, vz)
        return try {
            sim.poke(x, y, z, p.radius, p.impulseX, p.impulseY, p.impulseZ).toInt()
        } catch (e: HookeException) {
            0 // a non-finite pick; nothing to poke
        }
    }

    override fun close() {
        simulation?.close()
        simulation = null
    }

    private fun go(action: Action) {
        val next = Transitions.next(state.phase, action, state.error, state.before) ?: return
        update { it.copy(phase = next, pausedForBackground = false) }
    }

    private fun fail(error: ScreenError) {
        update {
            val before = if (it.phase == Phase.FAILED) it.before else it.phase
            it.copy(phase = Phase.FAILED, error = error, before = before, pausedForBackground = false)
        }
    }

    /** Builds [selection]'s scene; on failure keeps the old one and fails. Returns whether it was built. */
    private fun rebuild(selection: Selection): Boolean {
        val sim = try {
            Simulation(selection.toSceneConfig().copy(frameTime = FramePacer.SUB_FRAME))
        } catch (e: HookeException) {
            fail(ScreenError.of(e))
            return false
        }
        simulation?.close()
        simulation = sim
        stats.clear()
        subFrames = 0
        pacer.reset()
        update {
            it.copy(selection = selection, phase = Phase.IDLE, error = null, timing = null, scene = sceneInfo(sim), pausedForBackground = false)
        }
        return true
    }

    private inline fun update(change: (ScreenState) -> ScreenState) {
        state = change(state)
        listener(state)
    }

    companion object {
        /** The scene's counts, time step and size (the diagonal of its bounding box, m). */
        fun sceneInfo(sim: Simulation): SceneInfo {
            val pos = ByteBuffer.wrap(sim.positionsBytes()).order(ByteOrder.LITTLE_ENDIAN).asFloatBuffer()
            val lo = DoubleArray(3) { Double.POSITIVE_INFINITY }
            val hi = DoubleArray(3) { Double.NEGATIVE_INFINITY }
            for (i in 0 until pos.limit()) {
                val v = pos.get(i).toDouble()
                lo[i % 3] = minOf(lo[i % 3], v)
                hi[i % 3] = maxOf(hi[i % 3], v)
            }
            val extent = if (pos.limit() >= 3) sqrt((0..2).sumOf { (hi[it] - lo[it]) * (hi[it] - lo[it]) }) else 0.0
            return SceneInfo(
                nodes = sim.nodeCount().toInt(),
                springs = sim.springCount().toLong(),
                triangles = sim.triangleCount().toInt(),
                dt = sim.dt(),
                simTime = sim.step(0u).simTime,
                extent = extent,
            )
        }
    }
}
