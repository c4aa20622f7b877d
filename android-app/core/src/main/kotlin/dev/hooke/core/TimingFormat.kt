package dev.hooke.core

import dev.hooke.Integrator
import dev.hooke.MethodChoice
import dev.hooke.MethodGoal
import java.util.Locale

/** The timing overlay's lines, as the simulation screen shows them. */
object TimingFormat {
    /** ms with three significant figures where they fit: 0.0123, 1.23, 12.3, 123. */
    fun ms(value: Double): String = when {
        !value.isFinite() -> "–"
        value < 0.1 -> String.format(Locale.ROOT, "%.4f", value)
        value < 1 -> String.format(Locale.ROOT, "%.3f", value)
        value < 10 -> String.format(Locale.ROOT, "%.2f", value)
        value < 100 -> String.format(Locale.ROOT, "%.1f", value)
        else -> String.format(Locale.ROOT, "%.0f", value)
    }

    /** A rate as an integer with thousands separators (12,345), or one decimal below 10. */
    fun rate(value: Double): String = when {
        !value.isFinite() -> "–"
        value < 10 -> String.format(Locale.ROOT, "%.1f", value)
        else -> String.format(Locale.ROOT, "%,.0f", value)
    }

    fun force(t: TimingSnapshot) = "force ${ms(t.force.mean)} ms"

    fun integrate(t: TimingSnapshot) = "integrate ${ms(t.integrate.mean)} ms"

    /** Mean total ms per step, with the window's 95th percentile and maximum. */
    fun total(t: TimingSnapshot) = "total ${ms(t.total.mean)} ms/step (p95 ${ms(t.total.p95)}, max ${ms(t.total.max)})"

    fun rates(t: TimingSnapshot) = "${rate(t.stepsPerSecond)} steps/s · ${rate(t.fps)} FPS"

    /** Simulated seconds per second of stepping: "0.97x real time", "14x real time". */
    fun realtime(factor: Double): String = when {
        !factor.isFinite() -> "– real time"
        factor < 10 -> String.format(Locale.ROOT, "%.2fx real time", factor)
        else -> String.format(Locale.ROOT, "%.0fx real time", factor)
    }

    fun realtime(t: TimingSnapshot) = realtime(t.realtimeFactor)

    /** A length in metres as cm, mm or m, whichever reads best: "3.7 cm", "0.42 mm", "2.0e-06 m". */
    fun length(m: Double): String = when {
        !m.isFinite() -> "–"
        m >= 0.01 -> String.format(Locale.ROOT, "%.1f cm", m * 100)
        m >= 1e-4 -> String.format(Locale.ROOT, "%.2f mm", m * 1000)
        else -> String.format(Locale.ROOT, "%.1e m", m)
    }

    /** A method as the pickers name it: "euler", "projective bdf2 multigrid x8" (defaults left out). */
    fun method(c: MethodChoice): String = if (c.integrator != Integrator.PROJECTIVE) {
        Catalog.name(c.integrator)
    } else {
        listOfNotNull(
            "projective",
            c.scheme?.let(Catalog::name),
            c.globalSolve?.let(Catalog::name),
            c.iterations?.let { "x$it" },
        ).joinToString(" ")
    }

    /**
     * The applied method and its published error, e.g. "real time: projective bdf2 x8 · RMS error
     * 5.0 cm at 1 s (1.6x real time on pixel 8)", with the size it was measured at when that is
     * not the scene's, and a note when the table had no method meeting the goal.
     */
    fun published(c: MethodChoice, goal: MethodGoal): String {
        val at = c.tEnd?.let { String.format(Locale.ROOT, if (it == Math.rint(it)) " at %.0f s" else " at %.2f s", it) } ?: ""
        val machine = c.machine?.let { " on $it" } ?: ""
        val size = if (c.exactSize) "" else " · measured at ${c.resolution}"
        val unmet = if (c.goalMet) "" else " · none met the goal"
        return "${Catalog.name(goal).lowercase()}: ${method(c)} · RMS error ${length(c.rmsErrorM)}$at " +
            "(${realtime(c.realtimeFactor)}$machine)$size$unmet"
    }

    /** The work line: springs, nodes and floor tests per step, and the bodies asleep. */
    fun work(w: Work) = String.format(
        Locale.ROOT, "per step: %,d springs · %,d nodes · %,d floor tests · %d/%d asleep",
        w.springs, w.nodes, w.floorTests, w.sleeping, w.bodies,
    )

    /** The scene line: nodes, unique springs and the time step (auto or fixed). */
    fun scene(s: SceneInfo, fixedDt: Boolean) = String.format(
        Locale.ROOT, "%,d nodes · %,d springs · dt %.2e s (%s) · t = %.2f s",
        s.nodes, s.springs, s.dt, if (fixedDt) "fixed" else "auto", s.simTime,
    )
}
