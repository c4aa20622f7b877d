package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.GlobalSolve
import dev.hooke.Integrator
import dev.hooke.LogLevel
import dev.hooke.MethodGoal
import dev.hooke.MethodTable
import dev.hooke.ModelKind
import dev.hooke.Scheme
import dev.hooke.StepReport
import dev.hooke.initLogging
import org.junit.Assert.assertArrayEquals
import org.junit.Assert.assertEquals
import org.junit.Assert.assertNotNull
import org.junit.Assert.assertNull
import org.junit.Assert.assertTrue
import org.junit.BeforeClass
import org.junit.Test

class SimulationSessionTest {
    companion object {
        val BACKENDS: List<BackendOption> by lazy { Backends.probe() }

        @BeforeClass @JvmStatic fun logging() = initLogging(LogLevel.ERROR)

        /** A method table in the study's format: two cloth sizes and the small box (no real-time method). */
        const val METHODS = """
{ "machine": "fixture machine", "t_end": 1.0,
  "scenes": [
    { "model": "cloth", "resolution": "20x20", "nodes": 400,
      "baseline": { "integrator": "euler", "dt": 0.0003, "rms_error_m": 0.01, "max_error_m": 0.03, "com_error_m": 0.004, "realtime_factor": 9.0 },
      "accurate": { "integrator": "verlet", "dt": 0.0006, "rms_error_m": 0.012, "max_error_m": 0.04, "com_error_m": 0.005, "realtime_factor": 14.0 },
      "realtime": { "integrator": "rk4", "dt": 0.001, "rms_error_m": 0.002, "max_error_m": 0.005, "com_error_m": 0.001, "realtime_factor": 3.5 } },
    { "model": "cloth", "resolution": "50x50", "nodes": 2500,
      "baseline": { "integrator": "euler", "dt": 0.00012, "rms_error_m": 0.0365, "max_error_m": 0.11, "com_error_m": 0.0087, "realtime_factor": 0.4 },
      "accurate": { "integrator": "verlet", "dt": 0.0004, "rms_error_m": 0.012, "max_error_m": 0.04, "com_error_m": 0.005, "realtime_factor": 0.9 },
      "realtime": { "integrator": "projective", "scheme": "bdf2", "global_solve": "multigrid", "iterations": 8, "anderson": true,
                    "dt": 0.016667, "rms_error_m": 0.05, "max_error_m": 0.2, "com_error_m": 0.01, "realtime_factor": 1.6 } },
    { "model": "box", "resolution": "small", "nodes": 707,
      "baseline": { "integrator": "euler", "dt": 0.000242, "rms_error_m": 0.02, "max_error_m": 0.05, "com_error_m": 0.01, "realtime_factor": 0.3 },
      "accurate": { "integrator": "implicit", "dt": 0.001, "rms_error_m": 0.025, "max_error_m": 0.06, "com_error_m": 0.012, "realtime_factor": 0.8 },
      "realtime": null }
  ] }
"""
    }

    /** A clock that moves 1/60 s a frame. */
    private class Clock {
        var now = 0L
        fun tick(): Long { now += 16_666_667; return now }
    }

    /** A session; with no method table unless [methods] names one, so that scenes keep the picked integrator. */
    private fun session(
        selection: Selection = Selection(),
        states: MutableList<ScreenState>? = null,
        clock: Clock = Clock(),
        methods: MethodSource = MethodSource.NONE,
    ) = SimulationSession(selection, BACKENDS, clock::tick, TimingStats(window = 30), methods = methods) { states?.add(it) }

    /** Frames until one takes a step (projective steps 1/60 s, ten of the session's sub-frames). */
    private fun SimulationSession.steppingFrame(): StepReport {
        repeat(20) {
            frame() ?: throw AssertionError("not running: ${state.error}")
            val r = simulation!!.lastReport()!!
            if (r.steps > 0u) return r
        }
        throw AssertionError("no step in 20 frames")
    }

    @Test fun backendsSayWhyTheyAreMissing() {
        assertEquals(Catalog.backends, BACKENDS.map { it.backend })
        for (b in listOf(Backend.SERIAL, Backend.THREADS, Backend.PAPER_MUTEX)) assertTrue("$b", BACKENDS.first { it.backend == b }.available)
        for (o in BACKENDS.filter { !it.available }) {
            assertTrue("${o.backend}: ${o.reason}", o.reason!!.startsWith("GPU unavailable: ") && o.reason.length > 20)
        }
    }

    @Test fun startStepPauseResumeReset() {
        val states = ArrayList<ScreenState>()
        session(states = states).use { s ->
            assertEquals(Phase.IDLE, s.state.phase)
            val scene = s.state.scene!!
            assertEquals(2500, scene.nodes)
            assertEquals(14502L, scene.springs)
            assertEquals(2 * 49 * 49, scene.triangles)
            assertEquals(0.0, scene.simTime, 0.0)
            assertNull(s.frame()) // idle: no step
            s.start()
            assertEquals(Phase.RUNNING, s.state.phase)
            var steps = 0L
            repeat(3) {
                val stepMs = s.frame()!!
                val r = s.simulation!!.lastReport()!!
                assertEquals(r.steps.toDouble() * r.totalMs, stepMs, 1e-12)
                steps += r.steps.toLong()
            }
            // The overlay showed the first frame's figures at once, and holds them between refreshes.
            assertEquals(1, s.state.timing!!.frames)
            // A pause shows the figures up to the last frame.
            s.pause()
            assertEquals(Phase.PAUSED, s.state.phase)
            val t = s.state.timing!!
            assertEquals(3, t.frames)
            assertEquals(steps, t.steps)
            assertEquals(60.0, t.fps, 1e-3)
            assertTrue("$t", t.total.mean > 0 && t.force.mean > 0 && t.integrate.mean > 0 && t.stepsPerSecond > 0)
            assertTrue("$t", t.force.mean + t.integrate.mean <= t.total.mean * 1.01)
            // The work line: every spring, every node but the two pins, no floor, awake.
            assertEquals(Work(springs = 14502, nodes = 2498, floorTests = 0, sleeping = 0, bodies = 1), s.state.scene!!.work)
            // Each display frame steps the pacer's sub-frames of 1/600 s.
            assertTrue("${s.subFrames}", s.subFrames >= 3)
            assertEquals(s.subFrames * FramePacer.SUB_FRAME, s.state.scene!!.simTime, scene.dt / 2 + 1e-9)
            assertNull(s.frame())
            s.start()
            val before = s.subFrames
            s.frame()
            assertTrue(s.subFrames > before)
            assertEquals(s.subFrames * FramePacer.SUB_FRAME, s.state.scene!!.simTime, scene.dt / 2 + 1e-9)
            s.reset()
            assertEquals(Phase.IDLE, s.state.phase)
            assertNull(s.state.timing)
            assertEquals(0.0, s.state.scene!!.simTime, 0.0)
            assertEquals(0L, s.subFrames)
            assertEquals(0.0, s.simulation!!.step(0u).simTime, 0.0)
            // The listener heard each change, ending with the one on screen.
            assertEquals(s.state, states.last())
            assertEquals(listOf(Phase.RUNNING, Phase.PAUSED, Phase.RUNNING, Phase.IDLE), states.map { it.phase }.distinctAdjacent().drop(1))
        }
    }

    @Test fun theOverlayRefreshesEveryFifteenFramesWhileEveryFrameIsRecorded() {
        session().use { s ->
            s.start()
            val shown = ArrayList<Int>()
            repeat(1 + 2 * SimulationSession.OVERLAY_EVERY_FRAMES) {
                assertNotNull(s.frame())
                shown += s.state.timing!!.frames
            }
            val every = SimulationSession.OVERLAY_EVERY_FRAMES
            assertEquals(List(every) { 1 } + List(every) { 1 + every } + listOf(30), shown) // the window holds 30
            // The window itself holds every frame that stepped (the session's window is 30).
            assertEquals(30, s.stats.snapshot()!!.frames)
            assertEquals(s.simulation!!.lastReport()!!.simTime, s.state.scene!!.simTime, 0.0)
        }
    }

    private fun <T> List<T>.distinctAdjacent(): List<T> = filterIndexed { i, v -> i == 0 || this[i - 1] != v }

    @Test fun swapsKeepTheStateAndNewScenesStartIdle() {
        session().use { s ->
            s.start()
            repeat(2) { s.frame() }
            val before = s.simulation!!.positionsBytes()
            s.select(s.state.selection.copy(integrator = Integrator.RK4, backend = Backend.THREADS))
            assertEquals(Phase.RUNNING, s.state.phase)
            assertEquals(Integrator.RK4, s.simulation!!.config().integrator)
            assertEquals(Backend.THREADS, s.simulation!!.config().backend)
            assertArrayEquals(before, s.simulation!!.positionsBytes())
            assertEquals(s.simulation!!.dt(), s.state.scene!!.dt, 0.0)
            s.frame()
            s.select(s.state.selection.withModel(ModelKind.BOX))
            assertEquals(Phase.IDLE, s.state.phase)
            assertEquals(Selection(model = ModelKind.BOX, resolution = "small", integrator = Integrator.RK4, backend = Backend.THREADS), s.state.selection)
            assertTrue("${s.state.scene}", s.state.scene!!.nodes in 600..800) // near the paper's 700
            assertNull(s.state.timing)
        }
    }

    @Test fun anUnstableRunOffersTheSuggestedDtAndRunsWithIt() {
        session(Selection(resolution = "30x30", dt = 0.01)).use { s ->
            s.start()
            var frames = 0
            while (s.state.phase == Phase.RUNNING && frames < 200) { s.frame(); frames++ }
            assertEquals(Phase.FAILED, s.state.phase)
            val e = s.state.error as ScreenError.Unstable
            assertTrue("$e", e.step > 0 && e.suggestedDt > 0 && e.suggestedDt < 0.01)
            assertEquals(Phase.RUNNING, s.state.before)
            assertTrue(s.state.can(Action.APPLY_SUGGESTED_DT))
            assertNull(s.frame())
            s.applySuggestedDt()
            assertEquals(Phase.RUNNING, s.state.phase)
            assertNull(s.state.error)
            assertEquals(e.suggestedDt, s.state.selection.dt!!, 0.0)
            assertEquals(e.suggestedDt, s.simulation!!.dt(), 1e-6 * e.suggestedDt) // the library keeps dt in f32
            assertEquals(s.simulation!!.dt(), s.state.scene!!.dt, 0.0)
            assertEquals(0.0, s.state.scene!!.simTime, 0.0)
            while (s.subFrames < 600) assertNotNull("at ${s.subFrames}: ${s.state.error}", s.frame()) // a second stays stable
            s.pause()
            assertEquals(s.subFrames * FramePacer.SUB_FRAME, s.state.scene!!.simTime, e.suggestedDt / 2 + 1e-9)
        }
    }

    @Test fun dismissingAnUnstableErrorStartsOver() {
        session(Selection(resolution = "30x30", dt = 0.01)).use { s ->
            s.start()
            repeat(200) { s.frame() }
            assertEquals(Phase.FAILED, s.state.phase)
            s.dismiss()
            assertEquals(Phase.IDLE, s.state.phase)
            assertEquals(0.0, s.simulation!!.step(0u).simTime, 0.0)
            assertEquals(0.01, s.state.selection.dt!!, 0.0)
        }
    }

    @Test fun refusedChoicesKeepTheOldSceneAndSayWhy() {
        session().use { s ->
            s.start()
            s.frame()
            s.select(s.state.selection.copy(resolution = "0x0"))
            assertEquals(Phase.FAILED, s.state.phase)
            assertTrue("${s.state.error}", s.state.error is ScreenError.InvalidConfig)
            assertEquals("50x50", s.state.selection.resolution)
            assertEquals(2500u, s.simulation!!.nodeCount())
            s.dismiss()
            assertEquals(Phase.PAUSED, s.state.phase)
            s.select(s.state.selection.copy(dt = -1.0))
            assertTrue("${s.state.error}", s.state.error is ScreenError.InvalidConfig)
            assertNull(s.state.selection.dt)
            s.dismiss()
            for (o in s.state.backends.filter { !it.available }) {
                s.select(s.state.selection.copy(backend = o.backend))
                assertEquals(ScreenError.GpuUnavailable::class, s.state.error!!::class)
                assertEquals(Backend.SERIAL, s.state.selection.backend)
                assertEquals(Backend.SERIAL, s.simulation!!.config().backend)
                s.dismiss()
                assertEquals(Phase.PAUSED, s.state.phase)
            }
            s.start()
            assertNotNull(s.frame())
        }
    }

    @Test fun aRefusedBackendSwapKeepsTheRunningOne() {
        // Implicit Euler has no program on the gpu backend: refused by name where a GPU runs,
        // and GPU unavailable where none does. Either way the serial run goes on.
        session(Selection(integrator = Integrator.IMPLICIT)).use { s ->
            s.start()
            s.frame()
            val before = s.simulation!!.positionsBytes()
            s.select(s.state.selection.copy(backend = Backend.GPU))
            assertEquals(Phase.FAILED, s.state.phase)
            val e = s.state.error!!
            assertTrue("$e", e is ScreenError.InvalidConfig || e is ScreenError.GpuUnavailable)
            assertEquals(Backend.SERIAL, s.state.selection.backend)
            assertEquals(Integrator.IMPLICIT, s.state.selection.integrator)
            assertEquals(Backend.SERIAL, s.simulation!!.config().backend)
            assertArrayEquals(before, s.simulation!!.positionsBytes())
            s.dismiss()
            assertEquals(Phase.PAUSED, s.state.phase)
            s.start()
            assertNotNull(s.frame())
        }
    }

    @Test fun aMissingBackendAtStartFallsBackToTheDefaultScene() {
        val missing = BACKENDS.firstOrNull { !it.available } ?: return // every backend runs here
        session(Selection(model = ModelKind.SPHERE, backend = missing.backend)).use { s ->
            assertEquals(Phase.FAILED, s.state.phase)
            assertEquals(missing.reason, s.state.error!!.message)
            assertEquals(Selection(), s.state.selection)
            assertEquals(2500, s.state.scene!!.nodes)
            s.dismiss()
            assertEquals(Phase.IDLE, s.state.phase)
        }
    }

    @Test fun goingOutOfSightPausesAndComingBackResumes() {
        session().use { s ->
            s.start()
            s.onHidden()
            assertEquals(Phase.PAUSED, s.state.phase)
            assertTrue(s.state.pausedForBackground)
            assertNull(s.frame())
            s.onVisible()
            assertEquals(Phase.RUNNING, s.state.phase)
            // Paused by the user: stays paused.
            s.pause()
            s.onHidden()
            s.onVisible()
            assertEquals(Phase.PAUSED, s.state.phase)
        }
    }

    @Test fun aTapPokesTheCloth() {
        session().use { s ->
            val moved = s.poke(0.5, 0.0, 0.5, 0.0, 0.0, 0.0)
            assertTrue("$moved", moved > 50)
            assertEquals(0, s.poke(5.0, 5.0, 5.0, 0.0, 0.0, 0.0))
            assertEquals(0, s.poke(Double.NaN, 0.0, 0.0, 0.0, 0.0, 0.0))
        }
    }

    @Test fun projectiveRunsSwapsItsSettingsAndRefusesGpuHybrid() {
        session(Selection(resolution = "20x20", integrator = Integrator.PROJECTIVE)).use { s ->
            assertEquals(1.0 / 60, s.state.scene!!.dt, 1e-8) // auto dt: one display frame
            s.start()
            val r = s.steppingFrame()
            assertEquals(20u, r.iterations) // the default TR-BDF2: 10 in each of its two stages
            assertTrue("$r", r.realtimeFactor > 0)
            val t = s.state.timing!!
            assertTrue("$t", t.realtimeFactor > 0 && t.realtimeFactor.isFinite())
            // New settings swap in place, keeping the state.
            val before = s.simulation!!.positionsBytes()
            s.select(s.state.selection.copy(scheme = Scheme.MIDPOINT, iterations = 5u, globalSolve = GlobalSolve.CHEBYSHEV))
            assertEquals(Phase.RUNNING, s.state.phase)
            assertArrayEquals(before, s.simulation!!.positionsBytes())
            assertEquals(Scheme.MIDPOINT, s.simulation!!.config().scheme)
            assertEquals(5u, s.steppingFrame().iterations)
            // gpu-hybrid cannot run projective: refused by name (GPU unavailable without an adapter).
            s.select(s.state.selection.copy(backend = Backend.GPU_HYBRID))
            assertEquals(Phase.FAILED, s.state.phase)
            val e = s.state.error!!
            assertTrue("$e", (e is ScreenError.InvalidConfig && e.reason.contains("gpu-hybrid")) || e is ScreenError.GpuUnavailable)
            assertEquals(Backend.SERIAL, s.state.selection.backend)
            assertEquals(Integrator.PROJECTIVE, s.simulation!!.config().integrator)
            s.dismiss()
            // Back to an explicit integrator, keeping the state.
            val kept = s.simulation!!.positionsBytes()
            s.select(s.state.selection.copy(integrator = Integrator.VERLET))
            assertArrayEquals(kept, s.simulation!!.positionsBytes())
            s.start()
            assertEquals(0u, s.steppingFrame().iterations)
        }
    }

    @Test fun aNewModelOrSizeOpensWithTheTablesMethodForTheGoal() {
        val table = MethodTable.fromJson(METHODS)
        val realtime = table.recommended(ModelKind.CLOTH, "50x50", MethodGoal.REAL_TIME)
        session(Selection(goal = MethodGoal.REAL_TIME), methods = MethodSource.of(table)).use { s ->
            // The first scene opens with the table's real-time method for cloth 50x50.
            val sel = s.state.selection
            assertEquals(Integrator.PROJECTIVE, sel.integrator)
            assertEquals(GlobalSolve.MULTIGRID, sel.globalSolve)
            assertEquals(8u, sel.iterations)
            assertEquals(0.016667, sel.dt!!, 0.0)
            assertEquals(realtime, s.state.method)
            assertEquals(GlobalSolve.MULTIGRID, s.simulation!!.config().globalSolve)
            s.start()
            val r = s.steppingFrame()
            assertTrue("$r", r.iterations == 8u && r.linearIterations > 0u && r.realtimeFactor > 0)
            // Another goal swaps its method in, keeping the state and the phase.
            val before = s.simulation!!.positionsBytes()
            s.select(s.state.selection.copy(goal = MethodGoal.ACCURATE))
            assertEquals(Phase.RUNNING, s.state.phase)
            assertArrayEquals(before, s.simulation!!.positionsBytes())
            assertEquals(Integrator.VERLET, s.simulation!!.config().integrator)
            assertEquals(0.0004, s.state.selection.dt!!, 0.0)
            assertEquals(Integrator.VERLET, s.state.method!!.integrator)
            // Picked by hand: the published errors no longer describe the run.
            s.select(s.state.selection.copy(integrator = Integrator.RK4))
            assertNull(s.state.method)
            // ... and the method's dt, which belongs to its integrator, goes back to auto.
            assertNull(s.state.selection.dt)
            assertNull(s.simulation!!.config().dt)
            // A new model opens with its method (the small box, exact) ...
            s.select(s.state.selection.withModel(ModelKind.BOX))
            assertEquals(Phase.IDLE, s.state.phase)
            assertEquals(Integrator.IMPLICIT, s.state.selection.integrator)
            assertTrue(s.state.method!!.exactSize)
            // ... and a size the table lacks with the nearest one's.
            s.select(s.state.selection.copy(resolution = "large"))
            assertEquals("large", s.state.selection.resolution)
            assertTrue(s.state.scene!!.nodes > 2000)
            assertEquals("small", s.state.method!!.resolution)
            assertTrue(!s.state.method!!.exactSize)
            // No box method runs in real time: the faster one, marked as not meeting the goal.
            s.select(s.state.selection.copy(goal = MethodGoal.REAL_TIME))
            assertTrue(!s.state.method!!.goalMet)
            // A model the table lacks keeps the picked integrator, with no method shown.
            s.select(s.state.selection.withModel(ModelKind.TORUS))
            assertNull(s.state.method)
            assertEquals(Integrator.IMPLICIT, s.simulation!!.config().integrator)
            assertEquals(Phase.IDLE, s.state.phase)
        }
    }

    @Test fun aMethodTheLibraryRefusesOpensTheSceneAsPicked() {
        // A step so small that a frame would take millions: the library refuses it.
        val table = MethodTable.fromJson(METHODS.replace("\"dt\": 0.016667", "\"dt\": 1e-9"))
        session(Selection(goal = MethodGoal.REAL_TIME), methods = MethodSource.of(table)).use { s ->
            assertEquals(Phase.IDLE, s.state.phase)
            assertNull(s.state.error)
            assertNull(s.state.method)
            assertEquals(Selection(goal = MethodGoal.REAL_TIME), s.state.selection)
            assertEquals(Integrator.EULER, s.simulation!!.config().integrator)
        }
    }
}
