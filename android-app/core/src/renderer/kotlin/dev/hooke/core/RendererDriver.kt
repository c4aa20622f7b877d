package dev.hooke.core

import dev.hooke.CameraPose
import dev.hooke.HookeException
import dev.hooke.Renderer
import dev.hooke.Simulation

/** Whether the renderer draws the scene, and why not when it does not. */
sealed interface RenderStatus {
    /** No window attached (yet, or it went away). */
    data object NoSurface : RenderStatus

    /** Drawing; [submitMs] is the last frame's CPU time to record and submit. */
    data class Drawing(val submitMs: Double) : RenderStatus

    /** Cannot draw: no GPU, or the window was refused. The simulation still runs and is timed. */
    data class Unavailable(val reason: String) : RenderStatus
}

/**
 * Every call the app makes on the Rust [Renderer], without Android types: created on first
 * use (a missing GPU becomes [RenderStatus.Unavailable], once), attached to a window through a
 * platform call, drawn each frame, and driven by touch (pick then poke, orbit, pinch).
 *
 * The caller owns the native window handle (Android: `HookeSurface.windowFromSurface`) and
 * releases it after [detach], or after [draw] returned with [attached] false (a failed frame
 * detaches). Confined to one thread, like [SimulationSession].
 */
class RendererDriver(private val create: () -> Renderer = { Renderer() }) : AutoCloseable {
    var status: RenderStatus = RenderStatus.NoSurface
        private set

    /** Whether a window is attached (frames go to it). */
    var attached = false
        private set

    private var renderer: Renderer? = null
    private var refused = false

    /** The renderer, made on first use; null where there is no GPU (the reason is in [status]). */
    fun renderer(): Renderer? {
        if (renderer == null && !refused) {
            try {
                renderer = create()
            } catch (e: HookeException) {
                refused = true
                status = RenderStatus.Unavailable(ScreenError.of(e).message)
            }
        }
        return renderer
    }

    /**
     * Attaches a window of [width] x [height] px with [attachWindow] (e.g.
     * `{ r, w, h -> r.attachAndroidWindow(window, w, h) }`). Returns whether it is attached; when
     * not, [status] says why and the caller releases its window handle.
     */
    fun attach(width: Int, height: Int, attachWindow: (Renderer, UInt, UInt) -> Unit): Boolean {
        val r = renderer() ?: return false
        if (width <= 0 || height <= 0) return false
        if (attached) detach()
        try {
            attachWindow(r, width.toUInt(), height.toUInt())
        } catch (e: HookeException) {
            status = RenderStatus.Unavailable(ScreenError.of(e).message)
            return false
        }
        attached = true
        status = RenderStatus.Drawing(0.0)
        return true
    }

    /** The window's new size (rotation, split screen). */
    fun resize(width: Int, height: Int) {
        val r = renderer ?: return
        if (!attached || width <= 0 || height <= 0) return
        try {
            r.resize(width.toUInt(), height.toUInt())
        } catch (e: HookeException) {
            status = RenderStatus.Unavailable(ScreenError.of(e).message)
        }
    }

    /** Drops the window (Android: before `surfaceDestroyed` returns). */
    fun detach() {
        if (!attached) return
        renderer?.detach()
        attached = false
        if (status is RenderStatus.Drawing) status = RenderStatus.NoSurface
    }

    /** One frame of [sim] into the window: the submit ms, or null when none is attached or it failed (then detached). */
    fun draw(sim: Simulation): Double? {
        val r = renderer ?: return null
        if (!attached) return null
        return try {
            r.render(sim).also { status = RenderStatus.Drawing(it) }
        } catch (e: HookeException) {
            detach()
            status = RenderStatus.Unavailable(ScreenError.of(e).message)
            null
        }
    }

    /** One frame of [sim] offscreen (no window: tests, headless runs); null without a GPU. */
    fun drawOffscreen(sim: Simulation, width: Int, height: Int): Double? {
        val r = renderer() ?: return null
        return try {
            r.renderOffscreen(sim, width.toUInt(), height.toUInt())
        } catch (e: HookeException) {
            status = RenderStatus.Unavailable(ScreenError.of(e).message)
            null
        }
    }

    /**
     * A touch at pixel ([x], [y]) of a [width] x [height] view moving at ([vxPx], [vyPx]) px/s
     * (0 for a tap): the body under it (`Renderer.pick`) is poked through [session] ([Poke]).
     * Returns the nodes moved (0 on a miss or without a GPU).
     */
    fun touch(session: SimulationSession, x: Double, y: Double, vxPx: Double, vyPx: Double, width: Double, height: Double): Int {
        val r = renderer ?: return 0
        val sim = session.simulation ?: return 0
        val scene = session.state.scene ?: return 0
        val hit = r.pick(sim, x, y) ?: return 0
        val (vx, vy, vz) = Gestures.dragVelocity(vxPx, vyPx, width, height, scene.extent)
        return session.poke(hit.x, hit.y, hit.z, vx, vy, vz)
    }

    /** A two-finger drag of ([dx], [dy]) px on a [width] x [height] view orbits the camera ([Gestures.orbit]). */
    fun orbit(dx: Double, dy: Double, width: Double, height: Double) {
        val (yaw, pitch) = Gestures.orbit(dx, dy, width, height)
        renderer?.orbit(yaw, pitch)
    }

    /** A pinch whose fingers' spread went [spanRatio] times wider (> 1: closer). */
    fun pinch(spanRatio: Double) {
        renderer?.zoom(Gestures.zoom(1.0, spanRatio))
    }

    /** Back to the scene's default view from the next frame on. */
    fun resetCamera() {
        renderer?.resetCamera()
    }

    fun camera(): CameraPose? = renderer?.camera()

    override fun close() {
        detach()
        renderer?.close()
        renderer = null
    }
}
