package dev.hooke.core

import dev.hooke.ModelKind
import kotlin.math.PI
import kotlin.math.min
import kotlin.math.sqrt

/**
 * A poke's radius and impulse for a touch moving at a world velocity: the radius is 8% of the
 * scene's size, and the impulse gives the nodes under the finger about that velocity (the
 * library spreads it with weights 1 - d/radius, so the momentum added is exactly the impulse).
 * A tap (no motion) flicks upward at [TAP_SPEED].
 */
data class Poke(val radius: Double, val impulseX: Double, val impulseY: Double, val impulseZ: Double) {
    companion object {
        /** m/s: a tap's upward flick. */
        const val TAP_SPEED = 1.5

        /** m/s: faster drags are clamped to this. */
        const val MAX_SPEED = 5.0

        /** Cloth: kg/m² (SceneConfig.density default); tet bodies: kg/m³. */
        private const val CLOTH_AREAL_DENSITY = 0.1
        private const val TET_DENSITY = 200.0

        fun of(selection: Selection, scene: SceneInfo, vx: Double, vy: Double, vz: Double): Poke {
            val radius = maxOf(0.08 * scene.extent, 1e-3)
            var (x, y, z) = Triple(vx, vy, vz)
            var speed = sqrt(x * x + y * y + z * z)
            if (!(speed > 1e-9) || !speed.isFinite()) {
                x = 0.0; y = TAP_SPEED; z = 0.0; speed = TAP_SPEED
            }
            val scale = min(speed, MAX_SPEED) / speed
            // The weighted mass under the finger: a disc of cloth, or half a ball of a body
            // (the finger lands on its surface); the cone weights average about 1/3.
            val mass = if (selection.model == ModelKind.CLOTH) {
                CLOTH_AREAL_DENSITY * PI * radius * radius
            } else {
                0.5 * TET_DENSITY * 4.0 / 3.0 * PI * radius * radius * radius
            } / 3.0
            return Poke(radius, mass * x * scale, mass * y * scale, mass * z * scale)
        }
    }
}

/** Touch gestures as camera and poke inputs (the view's pixels to the renderer's units). */
object Gestures {
    /**
     * Orbit angles (radians) for a two-finger drag of ([dx], [dy]) pixels on a [width] x [height]
     * view: dragging across the whole width turns half a turn, the whole height a quarter.
     */
    fun orbit(dx: Double, dy: Double, width: Double, height: Double): Pair<Double, Double> {
        if (width <= 0 || height <= 0) return 0.0 to 0.0
        return (-dx / width * PI) to (dy / height * PI / 2)
    }

    /** The renderer's zoom factor (camera distance multiplier) for a pinch from [previousSpan] to [span] px. */
    fun zoom(previousSpan: Double, span: Double): Double =
        if (previousSpan > 0 && span > 0) previousSpan / span else 1.0

    /**
     * A finger's screen velocity ([vxPx], [vyPx]) px/s as a world velocity, m/s, with the scene's
     * [extent] spanning the view's shorter side and screen right/up taken as world +x/+y (the
     * default camera's view; close enough for a poke).
     */
    fun dragVelocity(vxPx: Double, vyPx: Double, widthPx: Double, heightPx: Double, extent: Double): Triple<Double, Double, Double> {
        val side = min(widthPx, heightPx)
        if (side <= 0) return Triple(0.0, 0.0, 0.0)
        val metresPerPx = extent / side
        return Triple(vxPx * metresPerPx, -vyPx * metresPerPx, 0.0)
    }
}
