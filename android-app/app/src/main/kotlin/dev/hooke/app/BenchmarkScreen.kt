package dev.hooke.app

import android.content.Intent
import androidx.compose.foundation.horizontalScroll
import androidx.compose.foundation.layout.Arrangement
import androidx.compose.foundation.layout.Column
import androidx.compose.foundation.layout.Row
import androidx.compose.foundation.layout.fillMaxSize
import androidx.compose.foundation.layout.fillMaxWidth
import androidx.compose.foundation.layout.padding
import androidx.compose.foundation.rememberScrollState
import androidx.compose.foundation.verticalScroll
import androidx.compose.material3.Button
import androidx.compose.material3.ExperimentalMaterial3Api
import androidx.compose.material3.FilterChip
import androidx.compose.material3.LinearProgressIndicator
import androidx.compose.material3.MaterialTheme
import androidx.compose.material3.OutlinedButton
import androidx.compose.material3.Text
import androidx.compose.runtime.Composable
import androidx.compose.runtime.getValue
import androidx.compose.ui.Modifier
import androidx.compose.ui.platform.LocalContext
import androidx.compose.ui.platform.testTag
import androidx.compose.ui.text.font.FontFamily
import androidx.compose.ui.unit.dp
import androidx.compose.ui.unit.sp
import androidx.lifecycle.compose.collectAsStateWithLifecycle
import dev.hooke.core.BenchmarkFormat
import dev.hooke.core.Catalog
import dev.hooke.core.PaperTableId

/**
 * The paper's Table 1 (cloth) or Table 3 (drops) rerun on this phone beside its Nexus 7
 * numbers: pick the sizes and backends, run (off the UI thread), read, share as text.
 */
@OptIn(ExperimentalMaterial3Api::class)
@Composable
fun BenchmarkScreen(vm: BenchmarkViewModel) {
    val s by vm.state.collectAsStateWithLifecycle()
    val paper by vm.paper.collectAsStateWithLifecycle()
    val context = LocalContext.current
    Column(Modifier.fillMaxSize().verticalScroll(rememberScrollState()).padding(12.dp), verticalArrangement = Arrangement.spacedBy(8.dp)) {
        Text("The paper's tables on ${s.device}", style = MaterialTheme.typography.titleMedium)
        Row(horizontalArrangement = Arrangement.spacedBy(8.dp)) {
            for (t in PaperTableId.entries) {
                FilterChip(
                    selected = s.table == t,
                    onClick = { vm.pickTable(t) },
                    label = { Text(t.title) },
                    enabled = !s.running,
                    modifier = Modifier.testTag("table-${t.number}"),
                )
            }
        }
        Text("Sizes", style = MaterialTheme.typography.labelLarge)
        Row(Modifier.horizontalScroll(rememberScrollState()), horizontalArrangement = Arrangement.spacedBy(8.dp)) {
            for (size in s.sizes[s.table].orEmpty()) {
                FilterChip(
                    selected = size in s.picked[s.table].orEmpty(),
                    onClick = { vm.toggleSize(size) },
                    label = { Text(size) },
                    enabled = !s.running,
                    modifier = Modifier.testTag("size-$size"),
                )
            }
        }
        Text("Backends (beside the paper's columns)", style = MaterialTheme.typography.labelLarge)
        Row(Modifier.horizontalScroll(rememberScrollState()), horizontalArrangement = Arrangement.spacedBy(8.dp)) {
            for (b in vm.offered(s.table)) {
                val reason = s.options.firstOrNull { it.backend == b }?.reason
                FilterChip(
                    selected = b in s.backends && reason == null,
                    onClick = { vm.toggleBackend(b) },
                    label = { Text("${Catalog.name(b)} vs ${s.table.paperColumn(b)}") },
                    enabled = !s.running && reason == null,
                    modifier = Modifier.testTag("backend-${Catalog.name(b)}"),
                )
            }
        }
        for (o in s.options.filter { it.reason != null && it.backend in vm.offered(s.table) }) {
            Text("${Catalog.name(o.backend)}: ${o.reason}", style = MaterialTheme.typography.bodySmall, color = MaterialTheme.colorScheme.error)
        }
        Row(horizontalArrangement = Arrangement.spacedBy(8.dp)) {
            if (s.running) {
                Button(onClick = vm::cancel, modifier = Modifier.testTag("bench-cancel")) { Text("Cancel") }
            } else {
                Button(onClick = vm::runBenchmark, enabled = paper != null && s.sizes.isNotEmpty(), modifier = Modifier.testTag("bench-run")) { Text("Run ${s.table.title.substringBefore(':')}") }
            }
            OutlinedButton(
                onClick = {
                    val send = Intent(Intent.ACTION_SEND).apply {
                        type = "text/plain"
                        putExtra(Intent.EXTRA_SUBJECT, "Hooke: the paper's tables on ${s.device}")
                        putExtra(Intent.EXTRA_TEXT, vm.shareText())
                    }
                    context.startActivity(Intent.createChooser(send, "Share the tables"))
                },
                enabled = s.results.isNotEmpty() && !s.running,
                modifier = Modifier.testTag("bench-share"),
            ) { Text("Share") }
        }
        s.progress?.takeIf { s.running }?.let { p ->
            LinearProgressIndicator(progress = { if (p.total > 0) p.done.toFloat() / p.total else 0f }, modifier = Modifier.fillMaxWidth())
            Text("${p.done} / ${p.total}: ${p.label}", style = MaterialTheme.typography.bodySmall)
        }
        s.error?.let { Text(it, color = MaterialTheme.colorScheme.error, modifier = Modifier.testTag("bench-error")) }
        for (t in PaperTableId.entries) {
            val result = s.results[t] ?: continue
            Text(
                BenchmarkFormat.plainText(result),
                fontFamily = FontFamily.Monospace,
                fontSize = 10.sp,
                softWrap = false,
                modifier = Modifier.horizontalScroll(rememberScrollState()).testTag("bench-table-${t.number}"),
            )
        }
    }
}
