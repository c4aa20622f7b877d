// The generated Kotlin bindings (package dev.hooke) against the release library, on the JVM.
// Run by tests/kotlin/run.sh (make test-kotlin).
package dev.hooke.test

import dev.hooke.*
import java.io.ByteArrayInputStream
import java.nio.ByteBuffer
import java.nio.ByteOrder
import java.util.concurrent.CyclicBarrier
import java.util.concurrent.atomic.AtomicReference
import javax.imageio.ImageIO
import kotlin.concurrent.thread
import kotlin.test.assertFailsWith
import org.junit.Assert.assertArrayEquals
import org.junit.Assert.assertEquals
import org.junit.Assert.assertTrue
import org.junit.BeforeClass
import org.junit.Test

/** A config with the apps' defaults: auto dt, 1/60 s frames. */
fun config(
    model: ModelKind,
    resolution: String,
    integrator: Integrator = Integrator.EULER,
    backend: Backend = Backend.SERIAL,
) = SceneConfig(model = model, resolution = resolution, integrator = integrator, backend = backend)

/** Little-endian f32 bytes as floats. */
fun floats(bytes: ByteArray): FloatArray {
    val out = FloatArray(bytes.size / 4)
    ByteBuffer.wrap(bytes).order(ByteOrder.LITTLE_ENDIAN).asFloatBuffer().get(out)
    return out
}

/** Little-endian u32 bytes as ints. */
fun ints(bytes: ByteArray): IntArray {
    val out = IntArray(bytes.size / 4)
    ByteBuffer.wrap(bytes).order(ByteOrder.LITTLE_ENDIAN).asIntBuffer().get(out)
    return out
}

/** Whether the GPU backends run here; under CI=true (lavapipe installed) they must. */
fun gpuAvailable(): Boolean {
    val have = Backend.GPU in availableBackends()
    if (!have && System.getenv("CI") == "true") throw AssertionError("CI=true and no GPU adapter (install lavapipe)")
    return have
}

/** The body's orange in the renderer's frames: red well above green, green above blue. */
fun isMesh(rgb: Int): Boolean {
    val r = (rgb shr 16) and 0xff
    val g = (rgb shr 8) and 0xff
    val b = rgb and 0xff
    return r > 40 && r > g + 20 && g >= b
}

/** A method table in the study's format (a fixture: the tests do not depend on the built-in one). */
val METHODS_FIXTURE = """
{ "generated_by": "fixture", "machine": "fixture machine", "threads": 2, "t_end": 1.0,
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

val MODELS = listOf(
    ModelKind.CLOTH to "12x10",
    ModelKind.BOX to "small",
    ModelKind.SPHERE to "small",
    ModelKind.TORUS to "small",
    ModelKind.DROP to "400",
)

class SimulationTest {
    companion object {
        @BeforeClass @JvmStatic fun logging() {
            initLogging(LogLevel.WARN)
            initLogging(LogLevel.WARN) // a second call only sets the level
        }
    }

    @Test fun everyModelIntegratorAndBackendSteps() {
        val backends = availableBackends()
        assertTrue(backends.containsAll(listOf(Backend.SERIAL, Backend.THREADS, Backend.PAPER_MUTEX)))
        assertEquals(gpuAvailable(), backends.containsAll(listOf(Backend.GPU, Backend.GPU_HYBRID)))
        for ((model, res) in MODELS) for (integrator in Integrator.values()) for (backend in backends) {
            if (backend == Backend.GPU && integrator == Integrator.IMPLICIT) {
                // No device program for implicit Euler: a typed refusal naming the pair.
                val e = assertFailsWith<HookeException.InvalidConfig> { Simulation(config(model, res, integrator, backend)) }
                assertTrue(e.reason, e.reason.contains("implicit") && e.reason.contains("gpu"))
                continue
            }
            if (integrator == Integrator.PROJECTIVE && (backend == Backend.GPU_HYBRID || backend == Backend.GPU)) {
                // gpu-hybrid's device work is a force evaluation projective never makes; the device
                // has no direct solve (the default). Both are typed refusals naming the pair.
                val e = assertFailsWith<HookeException.InvalidConfig> { Simulation(config(model, res, integrator, backend)) }
                val named = if (backend == Backend.GPU) "direct" else "gpu-hybrid"
                assertTrue(e.reason, e.reason.contains("projective") && e.reason.contains(named))
                continue
            }
            Simulation(config(model, res, integrator, backend)).use { sim ->
                val r = sim.step(1u)
                val what = "$model $res $integrator $backend: $r"
                assertTrue(what, r.steps > 0u && r.simTime > 0.0 && r.energy.isFinite())
                // On gpu the passes run back to back on the device: no force/integrate split (NaN).
                val split = if (backend == Backend.GPU) r.forceMs.isNaN() && r.integrateMs.isNaN() else r.forceMs >= 0.0 && r.integrateMs >= 0.0
                assertTrue(what, r.totalMs > 0.0 && split && r.stepsPerSecond > 0.0 && r.realtimeFactor > 0.0)
                // Projective reports its iterations (by default TR-BDF2's 10 in each of two stages); the explicit integrators have none.
                if (integrator == Integrator.PROJECTIVE) assertEquals(what, 20u, r.iterations)
                if (integrator != Integrator.PROJECTIVE && integrator != Integrator.IMPLICIT) assertEquals(what, 0u, r.iterations)
                assertTrue(what, floats(sim.positionsBytes()).all { it.isFinite() })
                assertEquals(integrator, sim.config().integrator)
            }
        }
    }

    @Test fun bytesDecodeToNodesAndValidTriangles() {
        for ((model, res) in MODELS) Simulation(config(model, res)).use { sim ->
            val n = sim.nodeCount().toInt()
            val pos = floats(sim.positionsBytes())
            assertEquals("$model", 3 * n, pos.size)
            val tri = ints(sim.triangleIndicesBytes())
            assertEquals("$model", 3 * sim.triangleCount().toInt(), tri.size)
            assertTrue("$model", tri.isNotEmpty() && tri.all { it in 0 until n })
            assertTrue("$model", sim.springCount() > 0uL)
        }
        // The cloth starts flat: node (i, j) at (i h, 0, j h), h = 1/(W-1).
        Simulation(config(ModelKind.CLOTH, "12x10")).use { sim ->
            val pos = floats(sim.positionsBytes())
            val h = 1.0f / 11
            assertEquals(120u, sim.nodeCount())
            assertEquals(5 * h, pos[3 * (2 * 12 + 5)], 1e-6f)
            assertEquals(0f, pos[3 * (2 * 12 + 5) + 1], 0f)
            assertEquals(2 * h, pos[3 * (2 * 12 + 5) + 2], 1e-6f)
        }
    }

    @Test fun hotSwapsKeepTheState() {
        Simulation(config(ModelKind.CLOTH, "16x16")).use { sim ->
            sim.step(3u)
            for (backend in availableBackends()) {
                val before = sim.positionsBytes()
                sim.setBackend(backend)
                assertArrayEquals("$backend", before, sim.positionsBytes())
                assertEquals(backend, sim.config().backend)
                sim.step(1u)
            }
            sim.setBackend(Backend.SERIAL) // projective does not run on gpu-hybrid, listed last
            for (integrator in Integrator.values()) {
                val before = sim.positionsBytes()
                val time = sim.step(0u).simTime
                sim.setIntegrator(integrator)
                assertArrayEquals("$integrator", before, sim.positionsBytes())
                assertEquals(time, sim.step(0u).simTime, 0.0)
                sim.step(1u)
            }
            sim.reset()
            Simulation(config(ModelKind.CLOTH, "16x16")).use { fresh ->
                assertArrayEquals(fresh.positionsBytes(), sim.positionsBytes())
            }
            assertEquals(0.0, sim.step(0u).simTime, 0.0)
        }
    }

    @Test fun projectiveReportsItsIterationsHotSwapsAndRefusesBadSettings() {
        Simulation(config(ModelKind.CLOTH, "20x20", Integrator.PROJECTIVE)).use { sim ->
            assertEquals(1.0 / 60, sim.dt(), 1e-8) // auto dt: one display frame
            val r = sim.step(2u)
            assertEquals(2u, r.steps)
            assertEquals(20u, r.iterations) // TR-BDF2: 10 in each of its two stages
            assertEquals(0u, r.linearIterations) // the direct solve has no inner iterations
            // Simulated seconds per wall second of the stepping.
            assertEquals(r.dt / (r.totalMs * 1e-3), r.realtimeFactor, 1e-9 * r.realtimeFactor)
            assertEquals(0.0, sim.step(0u).realtimeFactor, 0.0)
            sim.setProjective(Scheme.MIDPOINT, GlobalSolve.CHEBYSHEV, 6u, null)
            val c = sim.step(1u)
            assertTrue("$c", c.iterations == 6u && c.linearIterations > 0u && c.realtimeFactor > 0.0)
            assertEquals(GlobalSolve.CHEBYSHEV, sim.config().globalSolve)
            // Refused settings name the field and change nothing.
            val before = sim.config()
            val e = assertFailsWith<HookeException.InvalidConfig> { sim.setProjective(null, null, 0u, null) }
            assertTrue(e.reason, e.reason.contains("iterations"))
            assertFailsWith<HookeException.InvalidConfig> { sim.setProjective(null, null, 100001u, null) }
            assertEquals(before, sim.config())
        }
        // Hot swaps to and from projective keep positions and time.
        Simulation(config(ModelKind.BOX, "small")).use { sim ->
            sim.step(3u)
            for (integrator in listOf(Integrator.PROJECTIVE, Integrator.RK4, Integrator.PROJECTIVE, Integrator.EULER)) {
                val before = sim.positionsBytes()
                val time = sim.step(0u).simTime
                sim.setIntegrator(integrator)
                assertArrayEquals("$integrator", before, sim.positionsBytes())
                assertEquals(time, sim.step(0u).simTime, 0.0)
                val r = sim.step(1u)
                assertTrue("$integrator: $r", r.simTime > time)
                assertEquals("$integrator: $r", integrator == Integrator.PROJECTIVE, r.iterations > 0u)
            }
            val e = assertFailsWith<HookeException.InvalidConfig> { sim.setProjective(null, GlobalSolve.MULTIGRID, null, null) }
            assertTrue(e.reason, e.reason.contains("global_solve") && e.reason.contains("multigrid"))
        }
        val box = config(ModelKind.BOX, "small", Integrator.PROJECTIVE)
        for (bad in listOf(box.copy(globalSolve = GlobalSolve.MULTIGRID), box.copy(iterations = 0u), box.copy(iterations = 100001u))) {
            assertFailsWith<HookeException.InvalidConfig>("$bad") { Simulation(bad).close() }
        }
        // A bad pair: projective on gpu-hybrid is refused by name (GPU unavailable without an adapter).
        val hybrid = config(ModelKind.CLOTH, "10x10", Integrator.PROJECTIVE, Backend.GPU_HYBRID)
        if (gpuAvailable()) {
            val e = assertFailsWith<HookeException.InvalidConfig> { Simulation(hybrid) }
            assertTrue(e.reason, e.reason.contains("projective") && e.reason.contains("gpu-hybrid"))
        } else {
            assertFailsWith<HookeException.GpuUnavailable> { Simulation(hybrid) }
        }
    }

    @Test fun theMethodTableNamesAMethodPerGoalAndTheNearestSize() {
        val table = MethodTable.fromJson(METHODS_FIXTURE)
        assertEquals("fixture machine", table.machine())
        assertEquals(1.0, table.recommended(ModelKind.CLOTH, "20x20", MethodGoal.ACCURATE).tEnd!!, 0.0)
        assertEquals(listOf("20x20", "50x50"), table.resolutions(ModelKind.CLOTH))
        val accurate = table.recommended(ModelKind.CLOTH, "50x50", MethodGoal.ACCURATE)
        assertEquals(Integrator.VERLET, accurate.integrator)
        assertTrue(accurate.exactSize && accurate.goalMet)
        assertEquals(0.012, accurate.rmsErrorM, 0.0)
        val realtime = table.recommended(ModelKind.CLOTH, "50x50", MethodGoal.REAL_TIME)
        assertEquals(Integrator.PROJECTIVE, realtime.integrator)
        assertEquals(Scheme.BDF2, realtime.scheme)
        assertEquals(GlobalSolve.MULTIGRID, realtime.globalSolve)
        assertEquals(8u, realtime.iterations)
        assertEquals(1.6, realtime.realtimeFactor, 0.0)
        // 30x30 (900 nodes) is not listed: 20x20 (400) is nearer than 50x50 (2500).
        val near = table.recommended(ModelKind.CLOTH, "30x30", MethodGoal.REAL_TIME)
        assertEquals("20x20", near.resolution)
        assertTrue(!near.exactSize && near.goalMet)
        assertEquals(Integrator.RK4, near.integrator)
        // Nothing runs in real time for the box: the faster of the others, said so.
        val box = table.recommended(ModelKind.BOX, "large", MethodGoal.REAL_TIME)
        assertTrue(!box.exactSize && !box.goalMet)
        assertEquals(Integrator.IMPLICIT, box.integrator)
        // Typed errors: a resolution the model cannot have, a model the table lacks, bad JSON.
        val e = assertFailsWith<HookeException.InvalidConfig> { table.recommended(ModelKind.BOX, "huge", MethodGoal.ACCURATE) }
        assertTrue(e.reason, e.reason.contains("huge"))
        assertFailsWith<HookeException.NoMethod> { table.recommended(ModelKind.TORUS, "small", MethodGoal.ACCURATE) }
        val bad = assertFailsWith<HookeException.InvalidConfig> { MethodTable.fromJson(METHODS_FIXTURE.replace("\"rk4\"", "\"rk5\"")) }
        assertTrue(bad.reason, bad.reason.contains("integrator"))
        // The built-in table (the published studies) answers for every model, at its exact sizes.
        val builtIn = recommendedMethod(ModelKind.CLOTH, "50x50", MethodGoal.ACCURATE)
        assertTrue("$builtIn", builtIn.exactSize && builtIn.goalMet && builtIn.rmsErrorM > 0.0)
        for (model in ModelKind.values()) {
            val r = recommendedMethod(model, "", MethodGoal.REAL_TIME)
            assertTrue("$model: $r", r.dt > 0.0 && r.realtimeFactor > 0.0)
        }
        // A choice applied to a config runs it, at the choice's dt.
        val applied = applyMethod(config(ModelKind.CLOTH, "30x30"), realtime)
        assertEquals(Integrator.PROJECTIVE, applied.integrator)
        assertEquals(GlobalSolve.MULTIGRID, applied.globalSolve)
        Simulation(applied).use { sim ->
            assertEquals(realtime.dt, sim.dt(), 1e-8) // dt is kept in f32
            val r = sim.step(1u)
            assertTrue("$r", r.iterations == 8u && r.linearIterations > 0u)
        }
        table.close()
    }

    @Test fun framesAdvanceTheFrameTime() {
        Simulation(config(ModelKind.CLOTH, "10x10").copy(dt = 1e-3)).use { sim ->
            var steps = 0u
            repeat(6) { steps += sim.step(1u).steps }
            assertEquals(100u, steps) // 0.1 s in steps of 1 ms
            assertEquals(1e-3, sim.dt(), 1e-9)
            assertTrue(sim.step(0u).energy.isFinite())
            sim.setReportEnergy(false)
            assertTrue(sim.step(1u).energy.isNaN())
            sim.setDt(null)
            assertTrue(sim.dt() > 0.0 && sim.dt() <= 1.0 / 60)
        }
        Simulation(config(ModelKind.BOX, "small").copy(frameTime = 0.01)).use { sim ->
            // Simulated time is kept within half a step of frames x frame time.
            assertEquals(0.05, sim.step(5u).simTime, sim.dt() / 2 + 1e-9)
            assertEquals(0.5, sim.step(45u).simTime, sim.dt() / 2 + 1e-9)
        }
    }

    @Test fun parameterChangesAndPokesKeepTheState() {
        Simulation(config(ModelKind.TORUS, "small")).use { sim ->
            sim.step(2u)
            val before = sim.positionsBytes()
            sim.setStiffnessScale(3.0)
            sim.setDamping(2e-3)
            sim.setDrag(0.2)
            sim.setGravity(0.0, -1.62, 0.0)
            assertArrayEquals(before, sim.positionsBytes())
            assertEquals(6.0e4, sim.config().stiffness!!, 1e-6)
            assertEquals(Vector3(0.0, -1.62, 0.0), sim.config().gravity)
            sim.step(2u)
            assertFailsWith<HookeException.InvalidConfig> { sim.setStiffnessScale(Double.NaN) }
            assertFailsWith<HookeException.InvalidConfig> { sim.setDamping(-1.0) }
            assertFailsWith<HookeException.InvalidConfig> { sim.setDrag(Double.POSITIVE_INFINITY) }
            assertFailsWith<HookeException.InvalidConfig> { sim.setGravity(0.0, Double.NaN, 0.0) }
        }
        Simulation(config(ModelKind.CLOTH, "20x20").copy(gravity = Vector3(0.0, 0.0, 0.0))).use { sim ->
            val e0 = sim.step(0u).energy
            val moved = sim.poke(0.5, 0.0, 0.5, 0.2, 0.0, 1e-3, 0.0)
            assertTrue("$moved", moved > 10u)
            assertTrue(sim.step(1u).energy > e0)
            assertEquals(0u, sim.poke(5.0, 5.0, 5.0, 0.1, 0.0, 1.0, 0.0))
            assertFailsWith<HookeException.InvalidConfig> { sim.poke(0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0) }
            assertFailsWith<HookeException.InvalidConfig> { sim.poke(Double.NaN, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0) }
        }
    }

    @Test fun aRestingBodySleepsCostsNothingAndAPokeWakesIt() {
        Simulation(config(ModelKind.BOX, "small").copy(reportEnergy = false)).use { sim ->
            val n = sim.nodeCount().toULong()
            val moving = sim.step(1u)
            assertEquals(n, moving.nodesIntegrated)
            assertEquals(n, moving.collisionTests)
            assertEquals(sim.springCount(), moving.springsEvaluated)
            assertEquals(0u, moving.sleepingBodies)
            assertEquals(1u, moving.bodies)
            var frames = 0
            while (sim.step(1u).sleepingBodies == 0u) {
                frames++
                assertTrue("no rest after $frames frames", frames < 900)
            }
            val asleep = sim.step(10u)
            assertEquals(0uL, asleep.springsEvaluated)
            assertEquals(0uL, asleep.nodesIntegrated)
            // Poke the top of the box: it wakes and the work comes back.
            val pos = floats(sim.positionsBytes())
            val top = (0 until sim.nodeCount().toInt()).maxBy { pos[3 * it + 1] }
            val moved = sim.poke(pos[3 * top].toDouble(), pos[3 * top + 1].toDouble(), pos[3 * top + 2].toDouble(), 0.05, 0.0, -1e-2, 0.0)
            assertTrue(moved > 0u)
            val woken = sim.step(1u)
            assertEquals(0u, woken.sleepingBodies)
            assertEquals(n, woken.nodesIntegrated)
        }
    }

    @Test fun hostileConfigsAreTypedExceptions() {
        val cloth = config(ModelKind.CLOTH, "10x10")
        val bad = listOf(
            config(ModelKind.CLOTH, "0x0"), config(ModelKind.CLOTH, "1x50"), config(ModelKind.CLOTH, "-5x5"),
            config(ModelKind.CLOTH, "NaNxNaN"), config(ModelKind.CLOTH, "50"), config(ModelKind.CLOTH, "99999999x99999999"),
            config(ModelKind.CLOTH, "100000x100000"), config(ModelKind.CLOTH, "18446744073709551616x2"),
            config(ModelKind.BOX, "huge"), config(ModelKind.SPHERE, "0"), config(ModelKind.TORUS, "-1"),
            config(ModelKind.DROP, "0"), config(ModelKind.DROP, "-3858"), config(ModelKind.DROP, "999999999999"),
            config(ModelKind.DROP, "3858.5"),
            cloth.copy(stiffness = Double.NaN), cloth.copy(stiffness = -50.0), cloth.copy(stiffness = 0.0),
            cloth.copy(stiffness = 1e30), config(ModelKind.BOX, "small").copy(stiffness = Double.NaN),
            cloth.copy(damping = -1.0), cloth.copy(damping = Double.NaN), cloth.copy(density = 0.0),
            config(ModelKind.SPHERE, "small").copy(density = -200.0), cloth.copy(drag = Double.POSITIVE_INFINITY),
            config(ModelKind.BOX, "small").copy(gravity = Vector3(0.0, Double.NaN, 0.0)),
            cloth.copy(dt = -1e-3), cloth.copy(dt = 0.0), cloth.copy(dt = Double.NaN), cloth.copy(dt = 1e-300),
            cloth.copy(dt = 1e-12), cloth.copy(frameTime = 0.0), cloth.copy(frameTime = -1.0),
            cloth.copy(frameTime = Double.POSITIVE_INFINITY),
            cloth.copy(backend = Backend.THREADS, threads = 0u), cloth.copy(backend = Backend.PAPER_MUTEX, threads = 100000u),
        )
        for (c in bad) {
            val e = assertFailsWith<HookeException.InvalidConfig>("$c") { Simulation(c).close() }
            assertTrue("$c", e.reason.isNotEmpty())
        }
        Simulation(cloth).use { sim ->
            for (dt in listOf(-1.0, 0.0, Double.NaN, Double.POSITIVE_INFINITY, 1e-12)) {
                assertFailsWith<HookeException.InvalidConfig>("$dt") { sim.setDt(dt) }
            }
            assertFailsWith<HookeException.InvalidConfig> { sim.step(UInt.MAX_VALUE) }
            sim.step(1u) // still usable
        }
    }

    @Test fun gpuBackendsMatchSerialAndHotSwapBothWays() {
        if (!gpuAvailable()) {
            // No adapter: typed refusals, and the running backend is kept.
            for (backend in listOf(Backend.GPU, Backend.GPU_HYBRID)) {
                val e = assertFailsWith<HookeException.GpuUnavailable> { Simulation(config(ModelKind.CLOTH, "10x10", backend = backend)) }
                assertTrue(e.reason.isNotEmpty())
                Simulation(config(ModelKind.CLOTH, "10x10")).use { sim ->
                    assertFailsWith<HookeException.GpuUnavailable> { sim.setBackend(backend) }
                    assertEquals(Backend.SERIAL, sim.config().backend)
                    sim.step(1u)
                }
            }
            assertFailsWith<HookeException.GpuUnavailable> { Renderer() }
            return
        }
        // The same steps on the GPU land within f32 round-off of serial.
        for (integrator in listOf(Integrator.EULER, Integrator.RK4, Integrator.VERLET)) {
            val want = Simulation(config(ModelKind.CLOTH, "16x16", integrator)).use { it.step(5u); floats(it.positionsBytes()) }
            for (backend in listOf(Backend.GPU, Backend.GPU_HYBRID)) Simulation(config(ModelKind.CLOTH, "16x16", integrator, backend)).use { sim ->
                sim.step(5u)
                val got = floats(sim.positionsBytes())
                val worst = got.indices.maxOf { kotlin.math.abs(got[it] - want[it]) }
                assertTrue("$integrator $backend: off by $worst m", worst < 1e-4f)
            }
        }
        // CPU -> gpu -> CPU -> gpu-hybrid -> gpu: every swap keeps positions and time, every leg steps.
        Simulation(config(ModelKind.BOX, "small", Integrator.VERLET)).use { sim ->
            sim.step(2u)
            for (backend in listOf(Backend.GPU, Backend.THREADS, Backend.GPU_HYBRID, Backend.GPU, Backend.SERIAL)) {
                val before = sim.positionsBytes()
                val time = sim.step(0u).simTime
                sim.setBackend(backend)
                assertArrayEquals("$backend", before, sim.positionsBytes())
                assertEquals(time, sim.step(0u).simTime, 0.0)
                assertTrue("$backend", sim.step(2u).simTime > time)
            }
            sim.setBackend(Backend.GPU)
            assertFailsWith<HookeException.InvalidConfig> { sim.setIntegrator(Integrator.IMPLICIT) }
            assertEquals(Integrator.VERLET, sim.config().integrator)
            assertEquals(Backend.GPU, sim.config().backend)
            sim.setIntegrator(Integrator.MIDPOINT)
            sim.setDrag(0.2)
            assertTrue(sim.poke(0.0, 0.5, 0.0, 10.0, 0.0, 1e-3, 0.0) > 0u)
            sim.step(1u)
            sim.reset()
            assertEquals(0.0, sim.step(0u).simTime, 0.0)
            sim.setBackend(Backend.SERIAL)
            sim.setIntegrator(Integrator.IMPLICIT)
            assertFailsWith<HookeException.InvalidConfig> { sim.setBackend(Backend.GPU) }
            assertEquals(Backend.SERIAL, sim.config().backend)
        }
    }

    @Test fun rendererDrawsPngsPicksAndRefusesOtherPlatformsSurfaces() {
        if (!gpuAvailable()) return // gpuBackendsMatchSerialAndHotSwapBothWays checks the refusal
        Renderer().use { renderer ->
            assertFailsWith<HookeException.InvalidConfig> { renderer.attachAndroidWindow(0x1000uL, 64u, 64u) }
            assertFailsWith<HookeException.InvalidConfig> { renderer.attachMetalLayer(0x1000uL, 64u, 64u) }
            assertFailsWith<HookeException.InvalidConfig> { renderer.resize(0u, 10u) }
            renderer.detach()
            for (backend in listOf(Backend.SERIAL, Backend.GPU)) Simulation(config(ModelKind.SPHERE, "small", Integrator.VERLET, backend)).use { sim ->
                sim.step(10u)
                assertEquals(0.0, renderer.render(sim), 0.0) // no surface attached: nothing drawn
                val png = renderer.renderPng(sim, 160u, 120u)
                assertArrayEquals(byteArrayOf(0x89.toByte(), 'P'.code.toByte(), 'N'.code.toByte(), 'G'.code.toByte(), 13, 10, 26, 10), png.copyOf(8))
                val ihdr = ByteBuffer.wrap(png, 16, 8) // IHDR: width, height, big-endian
                assertEquals(160, ihdr.int)
                assertEquals(120, ihdr.int)
                val img = ImageIO.read(ByteArrayInputStream(png))
                assertEquals(160, img.width)
                assertEquals(120, img.height)
                var mesh = 0
                for (y in 0 until img.height) for (x in 0 until img.width) if (isMesh(img.getRGB(x, y))) mesh++
                assertTrue("$backend: $mesh mesh pixels", mesh > 300)
                assertTrue("$backend: the corner is background", !isMesh(img.getRGB(0, 0)))
                val hit = renderer.pick(sim, 80.0, 60.0) ?: throw AssertionError("$backend: the touch missed the sphere")
                assertTrue(sim.poke(hit.x, hit.y, hit.z, 0.05, 0.0, 1e-3, 0.0) > 0u)
                assertEquals(null, renderer.pick(sim, 1.0, 1.0))
                assertTrue(renderer.renderOffscreen(sim, 160u, 120u) > 0.0)
            }
            val pose = renderer.camera()
            renderer.orbit(0.4, -0.2)
            renderer.zoom(0.5)
            assertEquals(pose.distance / 2, renderer.camera().distance, 1e-9)
            renderer.resetCamera()
            Simulation(config(ModelKind.SPHERE, "small")).use { renderer.renderPng(it, 8u, 8u) }
            assertEquals(pose, renderer.camera())
        }
    }

    @Test fun tooLargeAStepIsUnstableWithASuggestion() {
        Simulation(config(ModelKind.CLOTH, "30x30").copy(dt = 0.01)).use { sim ->
            val e = assertFailsWith<HookeException.Unstable> { repeat(100) { sim.step(1u) } }
            assertTrue("$e", e.step > 0uL && e.suggestedDt < 0.01 && e.suggestedDt > 0.0)
            sim.reset()
            sim.setDt(null)
            sim.step(5u)
        }
    }

    @Test fun closeReleasesTheObject() {
        val sim = Simulation(config(ModelKind.CLOTH, "10x10"))
        sim.step(1u)
        sim.close()
        sim.close() // twice is harmless
        assertFailsWith<IllegalStateException> { sim.step(1u) }
    }

    @Test fun twoThreadsShareOneSimulation() {
        val gpu = gpuAvailable()
        Simulation(config(ModelKind.CLOTH, "20x20")).use { sim ->
            val barrier = CyclicBarrier(2)
            val failure = AtomicReference<Throwable?>(null)
            val workers = (0 until 2).map { t ->
                thread {
                    try {
                        barrier.await()
                        repeat(25) {
                            sim.step(1u)
                            assertEquals(12 * 400, sim.positionsBytes().size)
                            if (t == 1) {
                                sim.setBackend(Backend.THREADS)
                                sim.setIntegrator(Integrator.VERLET)
                                if (gpu) sim.setBackend(Backend.GPU)
                                sim.setBackend(Backend.SERIAL)
                            }
                        }
                    } catch (e: Throwable) {
                        failure.set(e)
                    }
                }
            }
            workers.forEach { it.join() }
            failure.get()?.let { throw it }
            assertEquals(50.0 / 60, sim.step(0u).simTime, 1e-3)
        }
    }
}
