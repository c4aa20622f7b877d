package dev.hooke.app

import android.view.SurfaceView
import androidx.compose.foundation.gestures.awaitEachGesture
import androidx.compose.foundation.gestures.awaitFirstDown
import androidx.compose.foundation.gestures.calculatePan
import androidx.compose.foundation.gestures.calculateZoom
import androidx.compose.foundation.horizontalScroll
import androidx.compose.foundation.layout.Arrangement
import androidx.compose.foundation.layout.Box
import androidx.compose.foundation.layout.Column
import androidx.compose.foundation.layout.Row
import androidx.compose.foundation.layout.fillMaxSize
import androidx.compose.foundation.layout.fillMaxWidth
import androidx.compose.foundation.layout.padding
import androidx.compose.foundation.layout.size
import androidx.compose.foundation.rememberScrollState
import androidx.compose.foundation.shape.RoundedCornerShape
import androidx.compose.material3.Button
import androidx.compose.material3.Card
import androidx.compose.material3.CardDefaults
import androidx.compose.material3.MaterialTheme
import androidx.compose.material3.OutlinedButton
import androidx.compose.material3.Surface
import androidx.compose.material3.Text
import androidx.compose.material3.TextButton
import androidx.compose.runtime.Composable
import androidx.compose.runtime.LaunchedEffect
import androidx.compose.runtime.getValue
import androidx.compose.runtime.withFrameNanos
import androidx.compose.ui.Alignment
import androidx.compose.ui.Modifier
import androidx.compose.ui.geometry.Offset
import androidx.compose.ui.graphics.Color
import androidx.compose.ui.input.pointer.PointerInputScope
import androidx.compose.ui.input.pointer.pointerInput
import androidx.compose.ui.platform.testTag
import androidx.compose.ui.text.font.FontFamily
import androidx.compose.ui.unit.dp
import androidx.compose.ui.unit.sp
import androidx.compose.ui.viewinterop.AndroidView
import androidx.lifecycle.Lifecycle
import androidx.lifecycle.compose.LocalLifecycleOwner
import androidx.lifecycle.compose.collectAsStateWithLifecycle
import androidx.lifecycle.repeatOnLifecycle
import dev.hooke.Integrator
import dev.hooke.core.Action
import dev.hooke.core.Catalog
import dev.hooke.core.Phase
import dev.hooke.core.RenderStatus
import dev.hooke.core.ScreenError
import dev.hooke.core.ScreenState
import dev.hooke.core.TimingFormat
import java.util.Locale

/**
 * The simulation: pickers, the SurfaceView the Rust renderer draws, the timing overlay with
 * its history plot, start/pause/reset, and the error card (an Unstable one offers its dt).
 */
@Composable
fun SimulationScreen(vm: SimulationViewModel) {
    val state by vm.state.collectAsStateWithLifecycle()
    val renderer by vm.renderer.collectAsStateWithLifecycle()
    val lifecycle = LocalLifecycleOwner.current.lifecycle
    LaunchedEffect(vm, lifecycle) {
        // The display paces the frame loop (Choreographer, through Compose's frame clock), and
        // only while the activity is started: stopped, nothing is stepped, drawn or woken.
        lifecycle.repeatOnLifecycle(Lifecycle.State.STARTED) {
            while (true) withFrameNanos(vm::onDisplayFrame)
        }
    }
    Column(Modifier.fillMaxSize()) {
        Pickers(state, vm)
        Box(Modifier.weight(1f).fillMaxWidth()) {
            AndroidView(
                factory = { context -> SurfaceView(context).apply { holder.addCallback(vm.surfaceCallback) } },
                modifier = Modifier.fillMaxSize(),
            )
            // Touch over the surface: one finger pokes, two fingers orbit and pinch to zoom.
            Box(Modifier.fillMaxSize().testTag("surface").pointerInput(Unit) { touchGestures(vm) })
            TimingOverlay(state, Modifier.align(Alignment.TopStart).padding(8.dp))
            RendererNote(renderer, Modifier.align(Alignment.BottomCenter).padding(8.dp))
        }
        ErrorCard(state, vm)
        Controls(state, vm)
    }
}

@Composable
private fun Pickers(state: ScreenState, vm: SimulationViewModel) {
    val sel = state.selection
    val ready = state.scene != null
    Row(
        Modifier.fillMaxWidth().horizontalScroll(rememberScrollState()).padding(8.dp),
        horizontalArrangement = Arrangement.spacedBy(8.dp),
    ) {
        Picker("model", Catalog.name(sel.model), Catalog.models.map { Choice(it, Catalog.name(it)) }, "picker-model", ready) {
            vm.select(sel.withModel(it))
        }
        Picker("resolution", sel.resolution, Catalog.resolutions(sel.model).map { Choice(it, it) }, "picker-resolution", ready) {
            vm.select(sel.copy(resolution = it))
        }
        Picker("goal", Catalog.name(sel.goal), Catalog.goals.map { Choice(it, Catalog.name(it)) }, "picker-goal", ready) {
            vm.select(sel.copy(goal = it))
        }
        Picker("integrator", Catalog.name(sel.integrator), Catalog.integrators.map { Choice(it, Catalog.name(it)) }, "picker-integrator", ready) {
            vm.select(sel.copy(integrator = it))
        }
        if (sel.integrator == Integrator.PROJECTIVE) {
            // Null settings are the library's defaults.
            Picker("scheme", sel.scheme?.let(Catalog::name) ?: "default", Catalog.schemes.map { Choice(it, Catalog.name(it)) }, "picker-scheme", ready) {
                vm.select(sel.copy(scheme = it))
            }
            Picker(
                "solve", sel.globalSolve?.let(Catalog::name) ?: "default",
                Catalog.globalSolves(sel.model).map { Choice(it, Catalog.name(it)) }, "picker-solve", ready,
            ) {
                vm.select(sel.copy(globalSolve = it))
            }
            Picker("iterations", sel.iterations?.toString() ?: "default", Catalog.iterations.map { Choice(it, it.toString()) }, "picker-iterations", ready) {
                vm.select(sel.copy(iterations = it))
            }
        }
        Picker(
            "backend", Catalog.name(sel.backend),
            state.backends.map { Choice(it.backend, Catalog.name(it.backend), it.reason) },
            "picker-backend", ready,
        ) {
            vm.select(sel.copy(backend = it))
        }
    }
}

@Composable
private fun TimingOverlay(state: ScreenState, modifier: Modifier) {
    val text = Color(0xFFECEFF1)
    Surface(color = Color.Black.copy(alpha = 0.55f), shape = RoundedCornerShape(8.dp), modifier = modifier) {
        Column(Modifier.padding(8.dp)) {
            val style = MaterialTheme.typography.bodySmall.copy(fontFamily = FontFamily.Monospace, fontSize = 12.sp, color = text)
            state.scene?.let {
                Text(TimingFormat.scene(it, fixedDt = state.selection.dt != null), style = style, modifier = Modifier.testTag("scene-info"))
            }
            state.method?.let {
                Text(TimingFormat.published(it, state.selection.goal), style = style, modifier = Modifier.testTag("method"))
            }
            val t = state.timing
            if (t == null) {
                Text(if (state.phase == Phase.RUNNING) "stepping…" else "no timings yet: start", style = style, modifier = Modifier.testTag("timing-none"))
            } else {
                Text(TimingFormat.force(t), style = style, modifier = Modifier.testTag("timing-force"))
                Text(TimingFormat.integrate(t), style = style, modifier = Modifier.testTag("timing-integrate"))
                Text(TimingFormat.total(t), style = style, modifier = Modifier.testTag("timing-total"))
                Text(TimingFormat.rates(t), style = style, modifier = Modifier.testTag("timing-rate"))
                Text(TimingFormat.realtime(t), style = style, modifier = Modifier.testTag("timing-realtime"))
                state.scene?.work?.let { Text(TimingFormat.work(it), style = style, modifier = Modifier.testTag("timing-work")) }
                HistoryPlot(t.history, Modifier.padding(top = 4.dp).size(180.dp, 40.dp))
            }
        }
    }
}

@Composable
private fun RendererNote(status: RenderStatus, modifier: Modifier) {
    val text = when (status) {
        is RenderStatus.Unavailable -> "Not drawn: ${status.reason} (the simulation still runs and is timed)"
        RenderStatus.NoSurface -> return
        is RenderStatus.Drawing -> return
    }
    Surface(color = MaterialTheme.colorScheme.surfaceVariant, shape = RoundedCornerShape(8.dp), modifier = modifier.testTag("renderer-note")) {
        Text(text, style = MaterialTheme.typography.bodySmall, modifier = Modifier.padding(8.dp))
    }
}

@Composable
private fun ErrorCard(state: ScreenState, vm: SimulationViewModel) {
    val error = state.error ?: return
    if (state.phase != Phase.FAILED) return
    Card(
        colors = CardDefaults.cardColors(containerColor = MaterialTheme.colorScheme.errorContainer),
        modifier = Modifier.fillMaxWidth().padding(8.dp).testTag("error"),
    ) {
        Column(Modifier.padding(12.dp)) {
            Text(error.message, color = MaterialTheme.colorScheme.onErrorContainer)
            Row(horizontalArrangement = Arrangement.spacedBy(8.dp)) {
                if (error is ScreenError.Unstable && state.can(Action.APPLY_SUGGESTED_DT)) {
                    Button(onClick = vm::applySuggestedDt, modifier = Modifier.testTag("apply-dt")) {
                        Text(String.format(Locale.ROOT, "Apply dt = %.2e s", error.suggestedDt))
                    }
                }
                TextButton(onClick = vm::dismiss, modifier = Modifier.testTag("dismiss")) { Text("Dismiss") }
            }
        }
    }
}

@Composable
private fun Controls(state: ScreenState, vm: SimulationViewModel) {
    Row(
        Modifier.fillMaxWidth().padding(8.dp),
        horizontalArrangement = Arrangement.spacedBy(8.dp),
        verticalAlignment = Alignment.CenterVertically,
    ) {
        if (state.phase == Phase.RUNNING) {
            Button(onClick = vm::pause, modifier = Modifier.testTag("pause")) { Text("Pause") }
        } else {
            Button(
                onClick = vm::start,
                enabled = state.scene != null && state.can(Action.START),
                modifier = Modifier.testTag("start"),
            ) { Text(if (state.phase == Phase.PAUSED) "Resume" else "Start") }
        }
        OutlinedButton(onClick = vm::reset, enabled = state.scene != null, modifier = Modifier.testTag("reset")) { Text("Reset") }
        TextButton(onClick = vm::resetCamera, modifier = Modifier.testTag("reset-camera")) { Text("Reset view") }
    }
}

/**
 * One finger: a tap pokes upward, a drag pokes along its motion (every 50 ms). Two fingers:
 * their mean motion orbits the camera and their spread zooms.
 */
private suspend fun PointerInputScope.touchGestures(vm: SimulationViewModel) {
    awaitEachGesture {
        val down = awaitFirstDown(requireUnconsumed = false)
        val w = size.width.toDouble()
        val h = size.height.toDouble()
        var multi = false
        var moved = false
        var last = down.position
        var lastTime = down.uptimeMillis
        var lastPoke = down.uptimeMillis
        while (true) {
            val event = awaitPointerEvent()
            val pressed = event.changes.filter { it.pressed }
            if (pressed.isEmpty()) break
            if (pressed.size >= 2) {
                multi = true
                val pan = event.calculatePan()
                val zoom = event.calculateZoom()
                if (pan != Offset.Zero) vm.orbit(pan.x.toDouble(), pan.y.toDouble(), w, h)
                if (zoom != 1f) vm.zoom(zoom.toDouble())
            } else if (!multi) {
                val c = pressed[0]
                if ((c.position - down.position).getDistance() > viewConfiguration.touchSlop) moved = true
                val ms = (c.uptimeMillis - lastTime).coerceAtLeast(1L)
                if (moved && c.uptimeMillis - lastPoke >= 50) {
                    val v = (c.position - last) / (ms / 1000f)
                    vm.touch(c.position.x.toDouble(), c.position.y.toDouble(), v.x.toDouble(), v.y.toDouble(), w, h)
                    lastPoke = c.uptimeMillis
                }
                last = c.position
                lastTime = c.uptimeMillis
            }
            event.changes.forEach { it.consume() }
        }
        if (!multi && !moved) vm.touch(down.position.x.toDouble(), down.position.y.toDouble(), 0.0, 0.0, w, h)
    }
}
