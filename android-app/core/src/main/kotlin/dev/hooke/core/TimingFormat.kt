package dev.hooke.core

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
