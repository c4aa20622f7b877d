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

/**
 * The simulation screen's ViewModel: owns the [SimulationSession] and the [RendererDriver] (the
 * Rust renderer), and runs the frame loop, so both survive rotation. Every call on them runs on
 * [confined] (one at a time, on Dispatchers.Default), never on the UI thread; the UI posts to it
 * and reads [state]. The native window of the SurfaceView is acquired and released here.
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
        if (driver.attached && attachedSurface === surface) {
            driver.resize(width, height)
        } else {
            detach()
            if (driver.renderer() != null) {
                val w = HookeSurface.windowFromSurface(surface)
                if (w != 0L && driver.attach(width, height) { r, ww, hh -> r.attachAndroidWindow(w.toULong(), ww, hh) }) {
                    window = w
                    attachedSurface = surface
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

    override fun onCleared() {
        runBlocking(confined) {
            detach()
            driver.close()
            sessionForCleanup?.close()
        }
    }
}
