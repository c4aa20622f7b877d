package dev.hooke.core

import dev.hooke.HookeException
import dev.hooke.MethodChoice
import dev.hooke.Simulation
import java.nio.ByteBuffer
import java.nio.ByteOrder
import kotlin.math.sqrt

/**
 * The simulation screen without its UI: one [Simulation] built from the pickers' [Selection],
 * the [Transitions] state machine, and the [TimingStats] of the frames it steps. The
 * simulation's frame time is [FramePacer.SUB_FRAME]; each display frame ([frame]) steps as
 * many sub-frames as the [pacer] allows.
 *
 * A newly picked model or size opens with the method [methods] names for the selection's goal
 * (integrator, projective settings and dt; [ScreenState.method] keeps its published errors), and
 * a newly picked goal swaps that goal's method in, keeping the state.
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
    private val methods: MethodSource = MethodSource.BUILT_IN,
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

    /** Frames stepped since the overlay last refreshed; at the limit, the next frame refreshes it. */
    private var framesSinceRefresh = OVERLAY_EVERY_FRAMES

    init {
        if (!open(initial) && initial != Selection()) {
            // The first scene could not be built (say a GPU backend that is missing): the
            // default one always can, and the error stays on screen.
            val error = state.error
            open(Selection())
            if (error != null) fail(error)
        }
    }

    /**
     * Applies the pickers: a new model or resolution builds a new scene (from its initial
     * state, [Phase.IDLE]) with the method table's choice for the goal, a new thread count
     * rebuilds the same selection; a new goal swaps its method in, and a new integrator,
     * projective setting, backend or dt swaps in place, keeping the state and the phase. A
     * choice the library refuses leaves the old one in place and fails with the reason.
     */
    fun select(selection: Selection) {
        val old = state.selection
        if (selection == old) return
        if (selection.model != old.model || selection.resolution != old.resolution) {
            open(selection)
            return
        }
        if (selection.threads != old.threads) {
            rebuild(selection, state.method?.takeIf { selection.runs(it) })
            return
        }
        var wanted = selection
        var method = state.method
        if (selection.goal != old.goal) {
            method = methods.lookup(selection.model, selection.resolution, selection.goal)
            method?.let { wanted = selection.withMethod(it) }
        } else if (method != null && wanted.dt == method.dt && !wanted.runs(method)) {
            // Another integrator or setting by hand: the method's dt belongs to its integrator,
            // so the step goes back to the automatic one.
            wanted = wanted.copy(dt = null)
        }
        val sim = simulation ?: return
        try {
            // The settings first, so that a swap to projective builds its solver once.
            if (wanted.projectiveDiffers(old)) sim.setProjective(wanted.scheme, wanted.globalSolve, wanted.iterations, wanted.anderson)
            if (wanted.integrator != old.integrator) sim.setIntegrator(wanted.integrator)
            if (wanted.backend != old.backend) sim.setBackend(wanted.backend)
            if (wanted.dt != old.dt) sim.setDt(wanted.dt)
        } catch (e: HookeException) {
            // Whatever was swapped before the refusal stays swapped: read it back from the library.
            val now = sim.config()
            val kept = old.copy(
                integrator = now.integrator, backend = now.backend, dt = now.dt, scheme = now.scheme,
                globalSolve = now.globalSolve, iterations = now.iterations, anderson = now.anderson,
            )
            update { it.copy(selection = kept, method = it.method?.takeIf { m -> kept.runs(m) }) }
            fail(ScreenError.of(e))
            return
        }
        update {
            it.copy(selection = wanted, scene = it.scene?.copy(dt = sim.dt()), method = method?.takeIf { m -> wanted.runs(m) })
        }
    }

    fun start() {
        framesSinceRefresh = OVERLAY_EVERY_FRAMES
        go(Action.START)
    }

    /** Pauses; the overlay shows the figures up to the last frame. */
    fun pause() {
        if (state.phase == Phase.RUNNING) refreshOverlay()
        go(Action.PAUSE)
    }

    /** Back to the scene's initial state (keeps the selection), [Phase.IDLE]. */
    fun reset() {
        val sim = simulation ?: return
        try {
            sim.reset()
        } catch (e: HookeException) {
            fail(ScreenError.of(e))
            return
        }
        clearStats()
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
        clearStats()
        subFrames = 0
        update {
            it.copy(
                selection = it.selection.copy(dt = error.suggestedDt),
                // Another dt: the method's published errors no longer describe the run.
                method = null,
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
            pause()
            update { it.copy(pausedForBackground = true) }
        }
    }

    fun onVisible() {
        if (state.pausedForBackground) {
            update { it.copy(pausedForBackground = false) }
            if (state.phase == Phase.PAUSED) start()
        }
    }

    /**
     * One display frame: when running, steps the [pacer]'s number of sub-frames, which the Rust
     * core records into [stats]'s window. Returns the stepping's wall time, ms, or null when not
     * running or when the step failed (then [Phase.FAILED]).
     *
     * The overlay's figures ([ScreenState.timing] and the scene's time, step and work) refresh on
     * the first frame after a start (and each frame until there are figures), then every
     * [OVERLAY_EVERY_FRAMES] frames (4 Hz at 60 Hz), and on pause: a text overlay reads no better at 60 Hz, and reading the window's snapshot and
     * the step's report costs tens of µs on the JVM where a frame's step costs about one.
     */
    fun frame(): Double? {
        if (state.phase != Phase.RUNNING) return null
        val sim = simulation ?: return null
        val frames = pacer.frames
        val stepMs = try {
            sim.advance(frames.toUInt(), stats.frames, stats.secondsAt(nanoTime()))
        } catch (e: HookeException) {
            fail(ScreenError.of(e))
            return null
        }
        subFrames += frames
        pacer.record(stepMs, frames)
        // Until the overlay has figures, each frame looks for them.
        if (++framesSinceRefresh >= OVERLAY_EVERY_FRAMES || state.timing == null) refreshOverlay()
        return stepMs
    }

    /** The overlay's figures from the window and the last step's report (see [frame]). */
    private fun refreshOverlay() {
        framesSinceRefresh = 0
        val report = simulation?.lastReport() ?: return
        update {
            it.copy(
                timing = stats.snapshot(),
                scene = it.scene?.copy(simTime = report.simTime, dt = report.dt, work = Work.of(report)),
            )
        }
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

    /**
     * Builds a new scene for [selection] with the method the table names for its model, size and
     * goal; when there is none, or the library refuses it (say projective on gpu-hybrid), with
     * the selection as picked. On failure keeps the old scene and fails. Returns whether it was built.
     */
    private fun open(selection: Selection): Boolean {
        val method = methods.lookup(selection.model, selection.resolution, selection.goal)
        if (method != null && rebuild(selection.withMethod(method), method, quiet = true)) return true
        return rebuild(selection, null)
    }

    /**
     * Builds [selection]'s scene, running [method] (or none); on failure keeps the old one and
     * fails, unless [quiet]. Returns whether it was built.
     */
    private fun rebuild(selection: Selection, method: MethodChoice?, quiet: Boolean = false): Boolean {
        val sim = try {
            Simulation(selection.toSceneConfig().copy(frameTime = FramePacer.SUB_FRAME))
        } catch (e: HookeException) {
            if (!quiet) fail(ScreenError.of(e))
            return false
        }
        simulation?.close()
        simulation = sim
        clearStats()
        subFrames = 0
        pacer.reset()
        update {
            it.copy(
                selection = selection, phase = Phase.IDLE, error = null, timing = null, scene = sceneInfo(sim),
                pausedForBackground = false, method = method,
            )
        }
        return true
    }

    /** Forgets the frames; the next frame's figures show at once. */
    private fun clearStats() {
        stats.clear()
        framesSinceRefresh = OVERLAY_EVERY_FRAMES
    }

    private inline fun update(change: (ScreenState) -> ScreenState) {
        state = change(state)
        listener(state)
    }

    companion object {
        /** Display frames between refreshes of the overlay's figures: 4 Hz at 60 Hz. */
        const val OVERLAY_EVERY_FRAMES = 15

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
