package dev.hooke.core

import dev.hooke.ModelKind
import dev.hooke.SceneConfig
import dev.hooke.Simulation
import dev.hooke.Vector3
import java.nio.ByteBuffer
import java.nio.ByteOrder
import kotlin.math.PI
import kotlin.math.sqrt
import org.junit.Assert.assertEquals
import org.junit.Assert.assertTrue
import org.junit.Test

class TouchTest {
    private fun floats(bytes: ByteArray): FloatArray {
        val out = FloatArray(bytes.size / 4)
        ByteBuffer.wrap(bytes).order(ByteOrder.LITTLE_ENDIAN).asFloatBuffer().get(out)
        return out
    }

    @Test fun gesturesMapPixelsToCameraMoves() {
        val (yaw, pitch) = Gestures.orbit(dx = 1080.0, dy = 0.0, width = 1080.0, height = 1920.0)
        assertEquals(-PI, yaw, 1e-12)
        assertEquals(0.0, pitch, 0.0)
        assertEquals(PI / 4, Gestures.orbit(0.0, 960.0, 1080.0, 1920.0).second, 1e-12)
        assertEquals(0.0 to 0.0, Gestures.orbit(5.0, 5.0, 0.0, 100.0))
        assertEquals(0.5, Gestures.zoom(200.0, 400.0), 0.0) // fingers apart: closer
        assertEquals(1.0, Gestures.zoom(0.0, 400.0), 0.0)
        assertEquals(Triple(1.0, -0.5, 0.0), Gestures.dragVelocity(1000.0, 500.0, 1000.0, 2000.0, extent = 1.0))
    }

    @Test fun aTapGivesTheClothUnderTheFingerTheTapSpeed() {
        // A weightless 50x50 cloth at rest: one step after a tap at its centre, the momentum
        // added is the poke's impulse and the node under the finger moves at about TAP_SPEED.
        val dt = 1e-4
        val config = SceneConfig(
            model = ModelKind.CLOTH, resolution = "50x50", integrator = dev.hooke.Integrator.EULER,
            backend = dev.hooke.Backend.SERIAL, gravity = Vector3(0.0, 0.0, 0.0), dt = dt, frameTime = dt,
        )
        Simulation(config).use { sim ->
            val scene = SimulationSession.sceneInfo(sim)
            assertEquals(sqrt(2.0), scene.extent, 1e-6) // flat 1 m x 1 m
            val poke = Poke.of(Selection(), scene, 0.0, 0.0, 0.0)
            assertEquals(0.08 * sqrt(2.0), poke.radius, 1e-6)
            assertEquals(0.0, poke.impulseX, 0.0)
            val before = floats(sim.positionsBytes())
            val centre = 3 * (24 * 50 + 24) // node (24, 24), near the middle
            val moved = sim.poke(before[centre].toDouble(), 0.0, before[centre + 2].toDouble(), poke.radius, poke.impulseX, poke.impulseY, poke.impulseZ)
            assertTrue("$moved", moved > 80u) // a disc of radius 5.5 node spacings
            assertEquals(1u, sim.step(1u).steps)
            val after = floats(sim.positionsBytes())
            val nodeMass = 0.1 / (49.0 * 49.0)
            var momentumY = 0.0
            var fastest = 0.0
            for (i in 0 until 2500) {
                val vy = (after[3 * i + 1] - before[3 * i + 1]) / dt
                momentumY += nodeMass * vy
                fastest = maxOf(fastest, vy)
            }
            assertEquals(poke.impulseY, momentumY, 1e-3 * poke.impulseY)
            assertEquals(Poke.TAP_SPEED, fastest, 0.15 * Poke.TAP_SPEED)
        }
    }

    @Test fun fastDragsAreClamped() {
        val scene = SceneInfo(nodes = 700, springs = 3000, triangles = 100, dt = 1e-3, simTime = 0.0, extent = 0.5)
        val slow = Poke.of(Selection(model = ModelKind.BOX), scene, 1.0, 0.0, 0.0)
        val fast = Poke.of(Selection(model = ModelKind.BOX), scene, 0.0, 0.0, 100.0)
        assertEquals(Poke.MAX_SPEED * slow.impulseX, fast.impulseZ, 1e-12)
        assertEquals(0.04, fast.radius, 1e-12)
    }
}
