package dev.hooke.core

import kotlin.math.PI
import org.junit.Assert.assertEquals
import org.junit.Assert.assertFalse
import org.junit.Assert.assertNull
import org.junit.Assert.assertTrue
import org.junit.Assume.assumeTrue
import org.junit.Test

/**
 * The renderer calls of the app on the real library, offscreen (lavapipe on Linux). Where no
 * GPU adapter exists, the driver must say so and the rest is skipped.
 */
class RendererDriverTest {
    private val w = 320
    private val h = 240

    private fun withDriver(block: (RendererDriver, SimulationSession) -> Unit) {
        SimulationSession(Selection(), SimulationSessionTest.BACKENDS).use { session ->
            RendererDriver().use { driver ->
                if (driver.renderer() == null) {
                    val status = driver.status as RenderStatus.Unavailable
                    assertTrue(status.reason, status.reason.startsWith("GPU unavailable: "))
                    assumeTrue("no GPU adapter: ${status.reason}", false)
                }
                block(driver, session)
            }
        }
    }

    @Test fun aTapOnTheDrawnClothPokesIt() = withDriver { driver, session ->
        val ms = driver.drawOffscreen(session.simulation!!, w, h)!!
        assertTrue("$ms", ms >= 0.0)
        val before = session.simulation!!.positionsBytes()
        // The default camera frames the space the cloth will hang in, so the flat cloth at
        // the start covers a band of the view: touch where a scan of the pixels first sees it.
        val r = driver.renderer()!!
        val sim = session.simulation!!
        val hit = (0 until h step 8).asSequence().flatMap { y -> (0 until w step 8).asSequence().map { x -> x to y } }
            .firstOrNull { (x, y) -> r.pick(sim, x.toDouble(), y.toDouble()) != null }
        assertTrue("no pixel of the view sees the cloth", hit != null)
        val moved = driver.touch(session, hit!!.first.toDouble(), hit.second.toDouble(), 0.0, 0.0, w.toDouble(), h.toDouble())
        assertTrue("$moved", moved > 20)
        session.start()
        session.frame()
        assertFalse(before.contentEquals(session.simulation!!.positionsBytes()))
        // A corner pixel sees no cloth.
        assertEquals(0, driver.touch(session, 0.0, 0.0, 0.0, 0.0, w.toDouble(), h.toDouble()))
    }

    @Test fun orbitPinchAndResetMoveTheCamera() = withDriver { driver, session ->
        val sim = session.simulation!!
        driver.drawOffscreen(sim, w, h)
        val start = driver.camera()!!
        driver.orbit(dx = w / 4.0, dy = 0.0, width = w.toDouble(), height = h.toDouble())
        val turned = driver.camera()!!
        // A quarter of the width turns an eighth of a turn (yaw is kept in [0, 2 pi)).
        val turn = ((turned.yaw - start.yaw) % (2 * PI) + 3 * PI) % (2 * PI) - PI
        assertEquals(-PI / 4, turn, 1e-9)
        assertEquals(start.pitch, turned.pitch, 1e-12)
        driver.pinch(2.0) // fingers twice as far apart: half the distance
        assertEquals(start.distance / 2, driver.camera()!!.distance, 1e-9 * start.distance)
        driver.resetCamera()
        driver.drawOffscreen(sim, w, h)
        val back = driver.camera()!!
        assertEquals(start.yaw, back.yaw, 1e-12)
        assertEquals(start.distance, back.distance, 1e-12 * start.distance)
    }

    @Test fun aWindowThatIsNotThereIsRefusedWithTheReason() = withDriver { driver, session ->
        // No Android window on Linux (and a null one anywhere): refused, said, not attached.
        assertFalse(driver.attach(w, h) { r, ww, hh -> r.attachAndroidWindow(0uL, ww, hh) })
        val status = driver.status as RenderStatus.Unavailable
        assertTrue(status.reason, status.reason.startsWith("Invalid config: "))
        assertFalse(driver.attached)
        assertNull(driver.draw(session.simulation!!))
    }
}
