package dev.hooke.app

import android.app.Application
import android.view.Surface
import android.view.SurfaceHolder
import androidx.lifecycle.AndroidViewModel
import androidx.lifecycle.viewModelScope
import dev.hooke.HookeException
import dev.hooke.HookeSurface
import dev.hooke.LogLevel
import dev.hooke.Renderer
import dev.hooke.core.Gestures
import dev.hooke.core.ScreenError
import dev.hooke.core.ScreenState
import dev.hooke.core.Selection
import dev.hooke.core.SimulationSession
import dev.hooke.initLogging
import kotlinx.coroutines.CompletableDeferred
import kotlinx.coroutines.Dispatchers
import kotlinx.coroutines.ExperimentalCoroutinesApi
import kotlinx.coroutines.currentCoroutineContext
import kotlinx.coroutines.delay
import kotlinx.coroutines.flow.MutableStateFlow
import kotlinx.coroutines.flow.StateFlow
import kotlinx.coroutines.flow.asStateFlow
import kotlinx.coroutines.isActive
import kotlinx.coroutines.launch
import kotlinx.coroutines.runBlocking
import kotlinx.coroutines.yield

/** Whether the Rust renderer draws the scene, and why not when it does not. */
sealed interface RendererStatus {
    data object NoSurface : RendererStatus
    data class Drawing(val submitMs: Double) : RendererStatus
    data class Unavailable(val reason: String) : RendererStatus
}

/**
 * The simulation screen's ViewModel: owns the [SimulationSession] and the [Renderer], and runs
 * the frame loop, so both survive rotation. Every call on them runs on [confined] (one at a
 * time, on Dispatchers.Default), never on the UI thread; the UI posts to it and reads [state].
 */
class SimulationViewModel(app: Application) : AndroidViewModel(app) {
    /** One task at a time touches the session and the renderer. */
    @OptIn(ExperimentalCoroutinesApi::class)
    private val confined = Dispatchers.Default.limitedParallelism(1)
    private val session = CompletableDeferred<SimulationSession>()

    private val _state = MutableStateFlow(ScreenState())
    val state: StateFlow<ScreenState> = _state.asStateFlow()

    private val _renderer = MutableStateFlow<RendererStatus>(RendererStatus.NoSurface)
    val renderer: StateFlow<RendererStatus> = _renderer.asStateFlow()

    // Confined to [confined]:
    private var gpu: Renderer? = null
    private var window = 0L
    private var attachedSurface: Surface? = null
    private var redraw = false
    private var sessionForCleanup: SimulationSession? = null

    init {
        viewModelScope.launch(confined) {
            initLogging(LogLevel.INFO)
            val s = SimulationSession(listener = { _state.value = it })
            sessionForCleanup = s
            session.complete(s)
            frameLoop(s)
        }
    }

    /** Steps and draws one frame every 1/60 s while running; redraws on demand otherwise. */
    private suspend fun frameLoop(s: SimulationSession) {
        val frameNanos = 1_000_000_000L / 60
        while (currentCoroutineContext().isActive) {
            val start = System.nanoTime()
            val stepped = s.frame() != null
            if (stepped || redraw) draw(s)
            val spare = frameNanos - (System.nanoTime() - start)
            if (spare > 1_000_000) delay(spare / 1_000_000) else yield()
        }
    }

    private fun draw(s: SimulationSession) {
        redraw = false
        val r = gpu ?: return
        val sim = s.simulation ?: return
        if (window == 0L) return
        try {
            _renderer.value = RendererStatus.Drawing(r.render(sim))
        } catch (e: HookeException) {
            _renderer.value = RendererStatus.Unavailable(ScreenError.of(e).message)
            detach()
        }
    }

    private fun post(block: (SimulationSession) -> Unit) {
        viewModelScope.launch(confined) {
            val s = session.await()
            block(s)
            redraw = true
        }
    }

    fun select(selection: Selection) = post { it.select(selection) }
    fun start() = post { it.start() }
    fun pause() = post { it.pause() }
    fun reset() = post { it.reset() }
    fun applySuggestedDt() = post { it.applySuggestedDt() }
    fun dismiss() = post { it.dismiss() }
    fun onVisible() = post { it.onVisible() }
    fun onHidden() = post { it.onHidden() }

    /** A two-finger drag of ([dx], [dy]) px on a [width] x [height] view orbits the camera. */
    fun orbit(dx: Double, dy: Double, width: Double, height: Double) = post {
        val (yaw, pitch) = Gestures.orbit(dx, dy, width, height)
        gpu?.orbit(yaw, pitch)
    }

    /** A pinch: [spanRatio] = the fingers' distance now over before (>1: apart, closer). */
    fun zoom(spanRatio: Double) = post { gpu?.zoom(Gestures.zoom(1.0, spanRatio)) }

    fun resetCamera() = post { gpu?.resetCamera() }

    /**
     * A touch at ([x], [y]) px moving at ([vxPx], [vyPx]) px/s (0 for a tap): the renderer
     * picks the body under it and the session pokes it.
     */
    fun touch(x: Double, y: Double, vxPx: Double, vyPx: Double, width: Double, height: Double) = post { s ->
        val r = gpu ?: return@post
        val sim = s.simulation ?: return@post
        val scene = s.state.scene ?: return@post
        val hit = try {
            r.pick(sim, x, y)
        } catch (e: HookeException) {
            null
        } ?: return@post
        val (vx, vy, vz) = Gestures.dragVelocity(vxPx, vyPx, width, height, scene.extent)
        s.poke(hit.x, hit.y, hit.z, vx, vy, vz)
    }

    /** The SurfaceView's callbacks: attach on create/change, detach (synchronously) on destroy. */
    val surfaceCallback = object : SurfaceHolder.Callback {
        override fun surfaceCreated(holder: SurfaceHolder) = Unit

        override fun surfaceChanged(holder: SurfaceHolder, format: Int, width: Int, height: Int) {
            val surface = holder.surface
            viewModelScope.launch(confined) { attach(surface, width, height) }
        }

        override fun surfaceDestroyed(holder: SurfaceHolder) {
            // The window must not be drawn to once this returns: wait for the frame in flight.
            runBlocking(confined) { detach() }
        }
    }

    private fun attach(surface: Surface, width: Int, height: Int) {
        if (width <= 0 || height <= 0 || !surface.isValid) return
        if (window != 0L && attachedSurface === surface) {
            gpu?.resize(width.toUInt(), height.toUInt())
            redraw = true
            return
        }
        detach()
        val r = gpu ?: try {
            Renderer().also { gpu = it }
        } catch (e: HookeException) {
            _renderer.value = RendererStatus.Unavailable(ScreenError.of(e).message)
            return
        }
        val w = HookeSurface.windowFromSurface(surface)
        if (w == 0L) {
            _renderer.value = RendererStatus.Unavailable("the surface has no native window")
            return
        }
        try {
            r.attachAndroidWindow(w.toULong(), width.toUInt(), height.toUInt())
        } catch (e: HookeException) {
            HookeSurface.releaseWindow(w)
            _renderer.value = RendererStatus.Unavailable(ScreenError.of(e).message)
            return
        }
        window = w
        attachedSurface = surface
        _renderer.value = RendererStatus.Drawing(0.0)
        redraw = true
    }

    private fun detach() {
        if (window == 0L) return
        try {
            gpu?.detach()
        } catch (e: HookeException) {
            // Detaching a lost surface: nothing more to release on the renderer's side.
        }
        HookeSurface.releaseWindow(window)
        window = 0L
        attachedSurface = null
        if (_renderer.value is RendererStatus.Drawing) _renderer.value = RendererStatus.NoSurface
    }

    override fun onCleared() {
        runBlocking(confined) {
            detach()
            gpu?.close()
            gpu = null
            sessionForCleanup?.close()
        }
    }
}
