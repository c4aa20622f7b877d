package dev.hooke.app

import android.app.Application
import android.view.Surface
import android.view.SurfaceHolder
import androidx.lifecycle.AndroidViewModel
import androidx.lifecycle.viewModelScope
import dev.hooke.HookeSurface
import dev.hooke.LogLevel
import dev.hooke.core.RenderStatus
import dev.hooke.core.RendererDriver
import dev.hooke.core.ScreenState
import dev.hooke.core.Selection
import dev.hooke.core.SimulationSession
import dev.hooke.initLogging
import kotlinx.coroutines.CompletableDeferred
import kotlinx.coroutines.CoroutineScope
import kotlinx.coroutines.Dispatchers
import kotlinx.coroutines.ExperimentalCoroutinesApi
import kotlinx.coroutines.SupervisorJob
import kotlinx.coroutines.channels.Channel
import kotlinx.coroutines.flow.MutableStateFlow
import kotlinx.coroutines.flow.StateFlow
import kotlinx.coroutines.flow.asStateFlow
import kotlinx.coroutines.launch

/**
 * The simulation screen's ViewModel: owns the [SimulationSession] and the [RendererDriver] (the
 * Rust renderer), and runs the frame loop, so both survive rotation. Every call on them runs on
 * [confined] (one at a time, on Dispatchers.Default), never on the UI thread, which only posts
 * to it (nothing here waits for it) and reads [state]. The screen paces the loop: it passes each
 * display frame to [onDisplayFrame] while it is started, so a stopped app steps nothing and
 * wakes nothing. The native window of the SurfaceView is acquired and released here.
 */
class SimulationViewModel(app: Application) : AndroidViewModel(app) {
    /** One task at a time touches the session and the renderer. */
    @OptIn(ExperimentalCoroutinesApi::class)
    private val confined = Dispatchers.Default.limitedParallelism(1)
    private val session = CompletableDeferred<SimulationSession>()

    private val _state = MutableStateFlow(ScreenState())
    val state: StateFlow<ScreenState> = _state.asStateFlow()

    private val _renderer = MutableStateFlow<RenderStatus>(RenderStatus.NoSurface)
    val renderer: StateFlow<RenderStatus> = _renderer.asStateFlow()

    // Confined to [confined]:
    private val driver = RendererDriver()
    private var window = 0L
    private var attachedSurface: Surface? = null
    private var redraw = false
    private var sessionForCleanup: SimulationSession? = null

    /**
     * Counts the SurfaceView's surfaces, moved on by each destroy on the UI thread before the
     * detach it posts to [confined] runs: a frame draws only while the window it has is of the
     * current one ([attachedGeneration]). A frame already drawing when the surface goes is safe:
     * we hold our own reference to the ANativeWindow until [releaseWindow], so it presents to an
     * abandoned window, fails, and the driver detaches.
     */
    @Volatile private var surfaceGeneration = 0
    private var attachedGeneration = -1

    /**
     * The latest display frame's vsync time. Conflated: frames that arrive while a long step
     * runs replace each other, so a heavy scene shows as fewer steps a second, never a backlog.
     */
    private val displayFrames = Channel<Long>(Channel.CONFLATED)

    init {
        viewModelScope.launch(confined) {
            initLogging(LogLevel.INFO)
            val s = SimulationSession(listener = { _state.value = it })
            sessionForCleanup = s
            session.complete(s)
            frameLoop(s)
        }
    }

    /**
     * A display frame at [frameTimeNanos] (from the screen's `withFrameNanos`, on the UI
     * thread): hands it to the loop without waiting.
     */
    fun onDisplayFrame(frameTimeNanos: Long) {
        displayFrames.trySend(frameTimeNanos)
    }

    /**
     * For each display frame: steps what the pacer allows for the time since the last one while
     * running, and draws when it stepped or something changed (camera, swaps, a new surface).
     * Between frames it is suspended, not polling.
     */
    private suspend fun frameLoop(s: SimulationSession) {
        for (frameTime in displayFrames) {
            s.pacer.vsync(frameTime)
            val stepped = s.frame() != null
            if (stepped || redraw) draw(s)
        }
    }

    private fun draw(s: SimulationSession) {
        redraw = false
        if (attachedGeneration != surfaceGeneration) return // destroyed; its detach is queued
        val sim = s.simulation ?: return
        driver.draw(sim)
        if (!driver.attached) releaseWindow() // a failed frame detached it
        _renderer.value = driver.status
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
    fun orbit(dx: Double, dy: Double, width: Double, height: Double) = post { driver.orbit(dx, dy, width, height) }

    /** A pinch: [spanRatio] = the fingers' distance now over before (>1: apart, closer). */
    fun zoom(spanRatio: Double) = post { driver.pinch(spanRatio) }

    fun resetCamera() = post { driver.resetCamera() }

    /**
     * A touch at ([x], [y]) px moving at ([vxPx], [vyPx]) px/s (0 for a tap): the renderer
     * picks the body under it and the session pokes it.
     */
    fun touch(x: Double, y: Double, vxPx: Double, vyPx: Double, width: Double, height: Double) = post { s ->
        driver.touch(s, x, y, vxPx, vyPx, width, height)
    }

    /**
     * The SurfaceView's callbacks: attach on create/change, detach on destroy. None waits for
     * [confined], which may be busy for seconds rebuilding a large scene: each posts its work
     * there on [viewModelScope], which outlives the surface.
     */
    val surfaceCallback = object : SurfaceHolder.Callback {
        override fun surfaceCreated(holder: SurfaceHolder) = Unit

        override fun surfaceChanged(holder: SurfaceHolder, format: Int, width: Int, height: Int) {
            val surface = holder.surface
            val generation = surfaceGeneration
            viewModelScope.launch(confined) { attach(surface, width, height, generation) }
        }

        override fun surfaceDestroyed(holder: SurfaceHolder) {
            surfaceGeneration++ // before returning: no frame starts drawing to this window
            viewModelScope.launch(confined) { detach() }
        }
    }

    /** [generation]: the surface's, when its callback came (a stale one is not attached). */
    private fun attach(surface: Surface, width: Int, height: Int, generation: Int) {
        if (width <= 0 || height <= 0 || !surface.isValid || generation != surfaceGeneration) return
        if (driver.attached && attachedSurface === surface) {
            driver.resize(width, height)
        } else {
            detach()
            if (driver.renderer() != null) {
                val w = HookeSurface.windowFromSurface(surface)
                if (w != 0L && driver.attach(width, height) { r, ww, hh -> r.attachAndroidWindow(w.toULong(), ww, hh) }) {
                    window = w
                    attachedSurface = surface
                    attachedGeneration = generation
                } else if (w != 0L) {
                    HookeSurface.releaseWindow(w)
                }
            }
        }
        _renderer.value = driver.status
        redraw = true
    }

    private fun detach() {
        driver.detach()
        releaseWindow()
        _renderer.value = driver.status
    }

    /** After the renderer let go of it (detach, or a failed frame): the window's reference. */
    private fun releaseWindow() {
        if (window == 0L) return
        HookeSurface.releaseWindow(window)
        window = 0L
        attachedSurface = null
    }

    /**
     * The renderer and the session are closed on [confined] after whatever task runs there now
     * (a rebuild, a frame), without the UI thread waiting for it. [viewModelScope] is cancelled
     * by now, so the close runs on a scope of the process's lifetime.
     */
    override fun onCleared() {
        displayFrames.close()
        afterCleared.launch(confined) {
            detach()
            driver.close()
            sessionForCleanup?.close()
            sessionForCleanup = null
        }
    }

    private companion object {
        /** Outlives every ViewModel: the closes that [onCleared] posts. */
        val afterCleared = CoroutineScope(SupervisorJob())
    }
}
