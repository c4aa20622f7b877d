// FFI figures on the JVM (printed, not asserted): bulk positions as bytes, and one app frame's overhead.
// Run by tests/kotlin/run.sh after the JUnit tests.
package dev.hooke.test

import dev.hooke.*

private fun median(xs: List<Double>) = xs.sorted()[xs.size / 2]
private fun percentile(xs: List<Double>, p: Double) = xs.sorted()[((xs.size - 1) * p).toInt()]

fun main() {
    // About 1M floats: a 578x577 cloth has 333,506 nodes = 1,000,518 floats (4.0 MB).
    Simulation(config(ModelKind.CLOTH, "578x577")).use { sim ->
        val floats = 3 * sim.nodeCount().toInt()
        val cross = mutableListOf<Double>()
        val decode = mutableListOf<Double>()
        repeat(40) { i ->
            val t0 = System.nanoTime()
            val bytes = sim.positionsBytes()
            val t1 = System.nanoTime()
            val f = floats(bytes)
            val t2 = System.nanoTime()
            check(f.size == floats)
            if (i >= 10) { // after JIT warm-up
                cross += (t1 - t0) / 1e6
                decode += (t2 - t0) / 1e6
            }
        }
        println("bench: positionsBytes() for %,d floats (%.1f MB): median %.2f ms, p90 %.2f ms; with decode to FloatArray: median %.2f ms"
            .format(floats, floats * 4 / 1e6, median(cross), percentile(cross, 0.9), median(decode)))
    }

    // One app frame on the 50x50 cloth (auto dt): wall time of step(1) seen from Kotlin, less the
    // stepping the report measured inside Rust (steps x total_ms). What remains is the FFI call, the
    // lock, the report (with or without its energy pass) and the record's trip back.
    for (energy in listOf(false, true)) {
        Simulation(config(ModelKind.CLOTH, "50x50").copy(reportEnergy = energy)).use { sim ->
            repeat(120) { sim.step(1u) }
            val overhead = mutableListOf<Double>()
            val frame = mutableListOf<Double>()
            var steps = 0u
            repeat(600) {
                val t0 = System.nanoTime()
                val r = sim.step(1u)
                val wall = (System.nanoTime() - t0) / 1e3
                overhead += wall - r.steps.toDouble() * r.totalMs * 1e3
                frame += wall
                steps = r.steps
            }
            val empty = mutableListOf<Double>()
            repeat(3000) { i ->
                val t0 = System.nanoTime()
                sim.step(0u)
                if (i >= 1000) empty += (System.nanoTime() - t0) / 1e3
            }
            val call = mutableListOf<Double>()
            repeat(3000) { i ->
                val t0 = System.nanoTime()
                sim.nodeCount()
                if (i >= 1000) call += (System.nanoTime() - t0) / 1e3
            }
            if (energy) println("bench: a bare FFI call (nodeCount) median %.1f us".format(median(call)))
            println(("bench: one frame of cloth 50x50, report_energy=%s (%d steps of %.3e s): median %.0f us wall; " +
                "overhead beyond the stepping median %.1f us, p90 %.1f us; step(0) round trip median %.1f us")
                .format(energy, steps.toInt(), sim.dt(), median(frame), median(overhead), percentile(overhead, 0.9), median(empty)))
        }
    }

    // One app frame with drawing: step(1) + its report + renderer.renderOffscreen (record and submit
    // one frame, the previous one waited for, as a swap chain would), timed from Kotlin, against the
    // Rust-side timing of the same work in the same frame: the stepping (steps x total_ms, measured
    // inside Simulation.step around the run) plus the whole renderOffscreen call (its return value,
    // measured from its first line to its last). What remains is the FFI cost of the frame: the two
    // calls through JNA, the locks, building and returning the report. Cloth 50x50, 320x240 frames.
    if (Backend.GPU !in availableBackends()) {
        println("bench: app frame with render: skipped (no GPU adapter)")
        return
    }
    Renderer().use { renderer ->
        for (backend in listOf(Backend.SERIAL, Backend.GPU)) for (energy in listOf(false, true)) {
            Simulation(config(ModelKind.CLOTH, "50x50", backend = backend).copy(reportEnergy = energy)).use { sim ->
                repeat(60) { sim.step(1u); renderer.renderOffscreen(sim, 320u, 240u) }
                val wall = mutableListOf<Double>()
                val inner = mutableListOf<Double>()
                val overhead = mutableListOf<Double>()
                repeat(400) {
                    val t0 = System.nanoTime()
                    val r = sim.step(1u)
                    val renderMs = renderer.renderOffscreen(sim, 320u, 240u)
                    val w = (System.nanoTime() - t0) / 1e3
                    val rust = (r.steps.toDouble() * r.totalMs + renderMs) * 1e3
                    wall += w
                    inner += rust
                    overhead += w - rust
                }
                println(("bench: app frame (step(1) + report + renderOffscreen 320x240), cloth 50x50 on %s, report_energy=%s: " +
                    "median %.0f us from Kotlin, %.0f us inside Rust (ratio %.3f); FFI overhead median %.1f us, p10 %.1f us, p90 %.1f us (budget 50 us)")
                    .format(backend.name.lowercase(), energy, median(wall), median(inner), median(wall) / median(inner),
                        median(overhead), percentile(overhead, 0.1), percentile(overhead, 0.9)))
            }
        }
    }
}
