// An opt-in soak through the FFI on the JVM: HOOKE_SOAK_FRAMES frames (tests/kotlin/run.sh runs it
// when that is set; 100000 for the published figures) of the 50x50 cloth and of the drop scene with
// sleeping on, each on its own simulation. Resident memory after 1,000 frames and at the end must
// agree within 1 MB, and the state must stay finite. run.sh gives the JVM a fixed, pre-touched heap,
// so garbage does not move RSS, and runs it interpreted (-Xint): with the JIT on, RSS rose 10 MB
// over the first 20,000 frames of the cloth (compiled code and the compilers' arenas) and then
// moved by a few MB whenever a loop was recompiled; interpreted, what could move RSS is native
// memory, the library's and the bindings'.
package dev.hooke.test

import dev.hooke.*

/** VmRSS of this process, MB. */
private fun rssMb(): Double {
    val line = java.io.File("/proc/self/status").readLines().first { it.startsWith("VmRSS:") }
    return line.split(Regex("\\s+"))[1].toDouble() / 1024.0
}

private fun settledRssMb(): Double {
    repeat(3) { System.gc() }
    return rssMb()
}

fun main() {
    val frames = System.getenv("HOOKE_SOAK_FRAMES")?.toIntOrNull() ?: 100_000
    require(frames > 1_000) { "HOOKE_SOAK_FRAMES must be above 1000" }
    var failed = false
    for ((model, resolution) in listOf(ModelKind.CLOTH to "50x50", ModelKind.DROP to "3858")) {
        Simulation(config(model, resolution).copy(reportEnergy = false)).use { sim ->
            val t0 = System.nanoTime()
            var steps = 0L
            var report = sim.step(0u)
            var early = 0.0
            for (frame in 1..frames) {
                report = sim.step(1u)
                steps += report.steps.toLong()
                if (frame == 1_000) early = settledRssMb()
                if (frame % 20_000 == 0) println("soak: $model frame $frame: RSS %.2f MB".format(settledRssMb()))
            }
            val end = settledRssMb()
            val finite = floats(sim.positionsBytes()).all { it.isFinite() }
            val seconds = (System.nanoTime() - t0) / 1e9
            val flat = end - early <= 1.0
            println(
                "soak: %s %s, %,d frames (%,d steps, %.1f s simulated) in %.0f s: RSS %.2f MB after 1,000 frames, %.2f MB at the end (%+.2f MB); %d of %d bodies asleep; state %s"
                    .format(model, resolution, frames, steps, report.simTime, seconds, early, end, end - early,
                        report.sleepingBodies.toInt(), report.bodies.toInt(), if (finite) "finite" else "NOT finite"),
            )
            if (!flat || !finite) failed = true
        }
    }
    if (failed) {
        println("soak: FAILED (memory grew by more than 1 MB or the state is not finite)")
        kotlin.system.exitProcess(1)
    }
}
