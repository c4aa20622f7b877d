package dev.hooke.app

import android.os.Bundle
import androidx.activity.ComponentActivity
import androidx.activity.compose.setContent
import androidx.activity.viewModels
import androidx.compose.foundation.isSystemInDarkTheme
import androidx.compose.foundation.layout.Box
import androidx.compose.foundation.layout.fillMaxSize
import androidx.compose.foundation.layout.padding
import androidx.compose.material3.Icon
import androidx.compose.material3.MaterialTheme
import androidx.compose.material3.NavigationBar
import androidx.compose.material3.NavigationBarItem
import androidx.compose.material3.Scaffold
import androidx.compose.material3.Text
import androidx.compose.material3.darkColorScheme
import androidx.compose.material3.lightColorScheme
import androidx.compose.runtime.Composable
import androidx.compose.runtime.getValue
import androidx.compose.runtime.mutableIntStateOf
import androidx.compose.runtime.saveable.rememberSaveable
import androidx.compose.runtime.setValue
import androidx.compose.ui.Modifier
import androidx.compose.ui.platform.testTag

/**
 * The one activity: a simulation tab and a benchmark tab. Rotation recreates it; the
 * ViewModels (and so the simulation and the renderer) survive. Out of sight (onStop) the
 * simulation pauses, and resumes when it comes back (onStart).
 */
class MainActivity : ComponentActivity() {
    private val simulation: SimulationViewModel by viewModels()
    private val benchmark: BenchmarkViewModel by viewModels()

    override fun onCreate(savedInstanceState: Bundle?) {
        super.onCreate(savedInstanceState)
        setContent {
            MaterialTheme(colorScheme = if (isSystemInDarkTheme()) darkColorScheme() else lightColorScheme()) {
                HookeApp(simulation, benchmark)
            }
        }
    }

    override fun onStart() {
        super.onStart()
        simulation.onVisible()
    }

    override fun onStop() {
        simulation.onHidden()
        super.onStop()
    }
}

@Composable
fun HookeApp(simulation: SimulationViewModel, benchmark: BenchmarkViewModel) {
    var tab by rememberSaveable { mutableIntStateOf(0) }
    Scaffold(
        bottomBar = {
            NavigationBar {
                NavigationBarItem(
                    selected = tab == 0,
                    onClick = { tab = 0 },
                    icon = { Icon(TabIcons.simulation, contentDescription = null) },
                    label = { Text("Simulation") },
                    modifier = Modifier.testTag("tab-simulation"),
                )
                NavigationBarItem(
                    selected = tab == 1,
                    onClick = {
                        simulation.pause() // a benchmark wants the cores to itself
                        tab = 1
                    },
                    icon = { Icon(TabIcons.benchmark, contentDescription = null) },
                    label = { Text("Benchmark") },
                    modifier = Modifier.testTag("tab-benchmark"),
                )
            }
        },
    ) { padding ->
        Box(Modifier.fillMaxSize().padding(padding)) {
            when (tab) {
                0 -> SimulationScreen(simulation)
                else -> BenchmarkScreen(benchmark)
            }
        }
    }
}
