package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.Integrator
import dev.hooke.LogLevel
import dev.hooke.ModelKind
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
    }

    /** A clock that moves 1/60 s a frame. */
    private class Clock {
        var now = 0L
        fun tick(): Long { now += 16_666_667; return now }
    }

    private fun session(selection: Selection = Selection(), states: MutableList<ScreenState>? = null, clock: Clock = Clock()) =
        SimulationSession(selection, BACKENDS, clock::tick, TimingStats(window = 30)) { states?.add(it) }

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
            repeat(3) { steps += s.frame()!!.steps.toLong() }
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
            s.pause()
            assertEquals(Phase.PAUSED, s.state.phase)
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
}
