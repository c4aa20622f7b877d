// FFI figures on the JVM (printed, not asserted): bulk positions as bytes, and one app frame's FFI overhead.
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

    // One app frame on the 50x50 cloth (auto dt), as android-app's SimulationSession.frame()
    // makes it: advance(1) into the overlay's TimingWindow (the frame recorded inside Rust), and
    // every OVERLAY_EVERY frames the overlay's refresh (lastReport() and the window's snapshot()).
    // Timed from Kotlin, less the stepping measured inside Rust (advance's return value): what
    // remains is the frame's FFI cost (the calls through JNA, the lock, the report, the record and,
    // on refresh frames, the two records' trip back). Beside it, rounds alternating with it, the
    // frame as the apps made it before advance: step(1) returning its StepReport, the report sent
    // back in TimingWindow.record, and a snapshot every frame.
    val overlayEvery = 15 // SimulationSession.OVERLAY_EVERY_FRAMES
    for (energy in listOf(false, true)) {
        Simulation(config(ModelKind.CLOTH, "50x50").copy(reportEnergy = energy)).use { sim ->
            TimingWindow(defaultTimingWindow()).use { window ->
                val origin = System.nanoTime()
                val app = mutableListOf<Double>()
                val before = mutableListOf<Double>()
                val frame = mutableListOf<Double>()
                repeat(7) { round ->
                    repeat(600) { i ->
                        val t0 = System.nanoTime()
                        val stepMs = sim.advance(1u, window, (t0 - origin) / 1e9)
                        if (i % overlayEvery == 0) check(sim.lastReport() != null && window.snapshot() != null)
                        val wall = (System.nanoTime() - t0) / 1e3
                        if (round > 0) { app += wall - stepMs * 1e3; frame += wall } // round 0: JIT warm-up
                    }
                    repeat(600) {
                        val t0 = System.nanoTime()
                        val r = sim.step(1u)
                        window.record(FrameTiming(r.steps.toULong(), r.forceMs, r.integrateMs, r.totalMs, r.dt, null), (t0 - origin) / 1e9)
                        check(window.snapshot() != null)
                        if (round > 0) before += (System.nanoTime() - t0) / 1e3 - r.steps.toDouble() * r.totalMs * 1e3
                    }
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
                println(("bench: one app frame of cloth 50x50, report_energy=%s (advance(1) + the overlay's refresh every %d frames): " +
                    "median %.0f us wall; FFI overhead beyond the stepping median %.1f us, p90 %.1f us, mean %.1f us (budget 30 us); " +
                    "before advance (step(1) + record + snapshot each frame): median %.1f us, p90 %.1f us; step(0) round trip median %.1f us")
                    .format(energy, overlayEvery, median(frame), median(app), percentile(app, 0.9), app.average(),
                        median(before), percentile(before, 0.9), median(empty)))
            }
        }
    }

    // One app frame with drawing: advance(1) + renderer.renderOffscreen (record and submit one
    // frame, the previous one waited for, as a swap chain would), timed from Kotlin, against the
    // Rust-side timing of the same work in the same frame: the stepping (advance's return value,
    // measured inside Rust around the run) plus the whole renderOffscreen call (its return value,
    // measured from its first line to its last). What remains is the FFI cost of the frame: the two
    // calls through JNA, the locks, building the report and recording the frame. Cloth 50x50, 320x240.
    if (Backend.GPU !in availableBackends()) {
        println("bench: app frame with render: skipped (no GPU adapter)")
        return
    }
    Renderer().use { renderer ->
        for (backend in listOf(Backend.SERIAL, Backend.GPU)) for (energy in listOf(false, true)) {
            Simulation(config(ModelKind.CLOTH, "50x50", backend = backend).copy(reportEnergy = energy)).use { sim ->
                val window = TimingWindow(defaultTimingWindow())
                repeat(60) { sim.step(1u); renderer.renderOffscreen(sim, 320u, 240u) }
                val wall = mutableListOf<Double>()
                val inner = mutableListOf<Double>()
                val overhead = mutableListOf<Double>()
                repeat(400) {
                    val t0 = System.nanoTime()
                    val stepMs = sim.advance(1u, window, t0 / 1e9)
                    val renderMs = renderer.renderOffscreen(sim, 320u, 240u)
                    val w = (System.nanoTime() - t0) / 1e3
                    val rust = (stepMs + renderMs) * 1e3
                    wall += w
                    inner += rust
                    overhead += w - rust
                }
                println(("bench: app frame (advance(1) + renderOffscreen 320x240), cloth 50x50 on %s, report_energy=%s: " +
                    "median %.0f us from Kotlin, %.0f us inside Rust (ratio %.3f); FFI overhead median %.1f us, p10 %.1f us, p90 %.1f us (budget 50 us)")
                    .format(backend.name.lowercase(), energy, median(wall), median(inner), median(wall) / median(inner),
                        median(overhead), percentile(overhead, 0.1), percentile(overhead, 0.9)))
                window.close()
            }
        }
    }
}
