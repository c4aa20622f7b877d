package dev.hooke.core

import dev.hooke.MethodChoice
import dev.hooke.MethodGoal
import dev.hooke.formatCount
import dev.hooke.formatLength
import dev.hooke.formatMethod
import dev.hooke.formatMs
import dev.hooke.formatPublished
import dev.hooke.formatRate
import dev.hooke.formatRealtime
import dev.hooke.formatSeconds
import java.util.Locale

/** The timing overlay's lines, as the simulation screen shows them; the numbers are the Rust core's. */
object TimingFormat {
    /** ms with three significant figures where they fit: 0.0123, 1.23, 12.3, 123. */
    fun ms(value: Double): String = formatMs(value)

    /** A rate as an integer in groups of three (12 345), or one decimal below 10. */
    fun rate(value: Double): String = formatRate(value)

    /** A count in groups of three: "2 094 002". */
    fun count(n: Long): String = formatCount(n)

    fun force(t: TimingSnapshot) = "force ${ms(t.force.mean)} ms"

    fun integrate(t: TimingSnapshot) = "integrate ${ms(t.integrate.mean)} ms"

    /** Mean total ms per step, with the window's 95th percentile and maximum. */
    fun total(t: TimingSnapshot) = "total ${ms(t.total.mean)} ms/step (p95 ${ms(t.total.p95)}, max ${ms(t.total.max)})"

    fun rates(t: TimingSnapshot) = "${rate(t.stepsPerSecond)} steps/s · ${rate(t.fps)} FPS"

    /** Simulated seconds per second of stepping: "0.97x real time", "14x real time". */
    fun realtime(factor: Double): String = formatRealtime(factor)

    fun realtime(t: TimingSnapshot) = formatRealtime(t.realtimeFactor)

    /** A length in metres as cm, mm or m, whichever reads best: "3.7 cm", "0.42 mm", "2.0e-06 m". */
    fun length(m: Double): String = formatLength(m)

    /** A method as the pickers name it: "euler", "projective bdf2 multigrid x8" (defaults left out). */
    fun method(c: MethodChoice): String = formatMethod(c)

    /** The applied method and its published error (the Rust core's line). */
    fun published(c: MethodChoice, goal: MethodGoal): String = formatPublished(c, goal)

    /** The work line: springs, nodes and floor tests per step, and the bodies asleep. */
    fun work(w: Work) =
        "per step: ${formatCount(w.springs)} springs · ${formatCount(w.nodes)} nodes · " +
            "${formatCount(w.floorTests)} floor tests · ${w.sleeping}/${w.bodies} asleep"

    /** The scene line: nodes, unique springs and the time step (auto or fixed). */
    fun scene(s: SceneInfo, fixedDt: Boolean) =
        "${formatCount(s.nodes.toLong())} nodes · ${formatCount(s.springs)} springs · dt ${formatSeconds(s.dt)} " +
            "(${if (fixedDt) "fixed" else "auto"}) · t = ${String.format(Locale.ROOT, "%.2f", s.simTime)} s"
}
