package dev.hooke.app

import androidx.compose.foundation.Canvas
import androidx.compose.foundation.layout.Box
import androidx.compose.foundation.layout.Column
import androidx.compose.material3.DropdownMenu
import androidx.compose.material3.DropdownMenuItem
import androidx.compose.material3.MaterialTheme
import androidx.compose.material3.OutlinedButton
import androidx.compose.material3.Text
import androidx.compose.runtime.Composable
import androidx.compose.runtime.getValue
import androidx.compose.runtime.mutableStateOf
import androidx.compose.runtime.remember
import androidx.compose.runtime.setValue
import androidx.compose.ui.Modifier
import androidx.compose.ui.graphics.Color
import androidx.compose.ui.graphics.Path
import androidx.compose.ui.graphics.drawscope.Stroke
import androidx.compose.ui.graphics.vector.ImageVector
import androidx.compose.ui.graphics.vector.path
import androidx.compose.ui.platform.testTag
import androidx.compose.ui.unit.dp

/** One entry of a [Picker]: disabled, with the reason shown, when [reason] is set. */
data class Choice<T>(val value: T, val label: String, val reason: String? = null)

/**
 * A labelled button that opens a menu of [choices]. Tags: the button `tag`, each entry
 * `tag-label` (the instrumented test picks by these).
 */
@Composable
fun <T> Picker(
    title: String,
    current: String,
    choices: List<Choice<T>>,
    tag: String,
    enabled: Boolean = true,
    onPick: (T) -> Unit,
) {
    var open by remember { mutableStateOf(false) }
    Box {
        OutlinedButton(onClick = { open = true }, enabled = enabled, modifier = Modifier.testTag(tag)) {
            Column {
                Text(title, style = MaterialTheme.typography.labelSmall)
                Text(current, style = MaterialTheme.typography.bodyMedium)
            }
        }
        DropdownMenu(expanded = open, onDismissRequest = { open = false }) {
            for (c in choices) {
                DropdownMenuItem(
                    text = {
                        Column {
                            Text(c.label)
                            c.reason?.let {
                                Text(it, style = MaterialTheme.typography.bodySmall, color = MaterialTheme.colorScheme.error)
                            }
                        }
                    },
                    onClick = {
                        open = false
                        onPick(c.value)
                    },
                    enabled = c.reason == null,
                    modifier = Modifier.testTag("$tag-${c.label}"),
                )
            }
        }
    }
}

/** Total ms per step over the last frames, as a line scaled to its maximum. */
@Composable
fun HistoryPlot(values: List<Double>, modifier: Modifier = Modifier, color: Color = Color(0xFF80CBC4)) {
    Canvas(modifier.testTag("timing-plot")) {
        val max = values.maxOrNull() ?: return@Canvas
        if (values.size < 2 || !(max > 0)) return@Canvas
        val path = Path()
        values.forEachIndexed { i, v ->
            val x = i * size.width / (values.size - 1)
            val y = size.height * (1f - (v / max).toFloat())
            if (i == 0) path.moveTo(x, y) else path.lineTo(x, y)
        }
        drawLine(color.copy(alpha = 0.4f), start = androidx.compose.ui.geometry.Offset(0f, size.height), end = androidx.compose.ui.geometry.Offset(size.width, size.height))
        drawPath(path, color, style = Stroke(width = 1.5.dp.toPx()))
    }
}

/** The two tab icons, drawn here so that no icon library is needed. */
object TabIcons {
    /** A hanging cloth: a sagging grid line under two pins. */
    val simulation: ImageVector = ImageVector.Builder("simulation", 24.dp, 24.dp, 24f, 24f).apply {
        path(fill = null, stroke = androidx.compose.ui.graphics.SolidColor(Color.Black), strokeLineWidth = 2f) {
            moveTo(3f, 5f)
            curveTo(8f, 12f, 16f, 12f, 21f, 5f)
            moveTo(3f, 5f)
            lineTo(4f, 19f)
            moveTo(21f, 5f)
            lineTo(20f, 19f)
            moveTo(4f, 19f)
            curveTo(9f, 22f, 15f, 22f, 20f, 19f)
        }
    }.build()

    /** A bar chart. */
    val benchmark: ImageVector = ImageVector.Builder("benchmark", 24.dp, 24.dp, 24f, 24f).apply {
        path(fill = androidx.compose.ui.graphics.SolidColor(Color.Black)) {
            moveTo(4f, 20f); lineTo(4f, 12f); lineTo(8f, 12f); lineTo(8f, 20f); close()
            moveTo(10f, 20f); lineTo(10f, 6f); lineTo(14f, 6f); lineTo(14f, 20f); close()
            moveTo(16f, 20f); lineTo(16f, 9f); lineTo(20f, 9f); lineTo(20f, 20f); close()
        }
    }.build()
}
