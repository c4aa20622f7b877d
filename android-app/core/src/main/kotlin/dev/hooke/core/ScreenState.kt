package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.HookeException
import dev.hooke.MethodChoice
import java.util.Locale

/** Where the simulation screen is. */
enum class Phase {
    /** A scene is built at its initial state and not stepping. */
    IDLE,
    /** Stepping one frame per display frame. */
    RUNNING,
    /** Stopped mid-run (by the user, or because the app went out of sight). */
    PAUSED,
    /** The last call failed; [ScreenState.error] says why and what can be done. */
    FAILED,
}

/** What the user asked for; [Transitions.next] says where each leads. */
enum class Action { START, PAUSE, RESET, FAIL, APPLY_SUGGESTED_DT, DISMISS, REBUILD }

/**
 * The screen's transition table, kept apart from the simulation so it reads (and is tested)
 * on its own. `null`: the action is not offered in that phase (the UI disables it).
 *
 * | from \ action | START | PAUSE | RESET | FAIL | APPLY_SUGGESTED_DT | DISMISS | REBUILD |
 * |---|---|---|---|---|---|---|---|
 * | IDLE    | RUNNING | –      | IDLE | FAILED | –       | –        | IDLE |
 * | RUNNING | –       | PAUSED | IDLE | FAILED | –       | –        | IDLE |
 * | PAUSED  | RUNNING | –      | IDLE | FAILED | –       | –        | IDLE |
 * | FAILED  | –       | –      | IDLE | FAILED | RUNNING (Unstable only) | IDLE or PAUSED | IDLE |
 */
object Transitions {
    fun next(from: Phase, action: Action, error: ScreenError? = null, before: Phase = Phase.IDLE): Phase? =
        when (action) {
            Action.START -> if (from == Phase.IDLE || from == Phase.PAUSED) Phase.RUNNING else null
            Action.PAUSE -> if (from == Phase.RUNNING) Phase.PAUSED else null
            Action.RESET, Action.REBUILD -> Phase.IDLE
            Action.FAIL -> Phase.FAILED
            Action.APPLY_SUGGESTED_DT -> if (from == Phase.FAILED && error is ScreenError.Unstable) Phase.RUNNING else null
            Action.DISMISS -> when {
                from != Phase.FAILED -> null
                // A blown-up state is thrown away; any other failure left the simulation as it was.
                error is ScreenError.Unstable || before == Phase.IDLE -> Phase.IDLE
                else -> Phase.PAUSED
            }
        }
}

/** A failure as the screen shows it, from the library's typed [HookeException]. */
sealed class ScreenError {
    abstract val message: String

    /** The state blew up at [step] (time [time], s); [suggestedDt] (s) is offered to apply. */
    data class Unstable(val step: Long, val time: Double, val suggestedDt: Double) : ScreenError() {
        override val message: String
            get() = String.format(Locale.ROOT, "Unstable at step %d (t = %.4f s); try dt = %.3e s", step, time, suggestedDt)
    }

    data class InvalidConfig(val reason: String) : ScreenError() {
        override val message: String get() = "Invalid config: $reason"
    }

    data class GpuUnavailable(val reason: String) : ScreenError() {
        override val message: String get() = "GPU unavailable: $reason"
    }

    data class NoMethod(val reason: String) : ScreenError() {
        override val message: String get() = "No method: $reason"
    }

    data class Internal(val reason: String) : ScreenError() {
        override val message: String get() = "Internal error: $reason"
    }

    companion object {
        fun of(e: HookeException): ScreenError = when (e) {
            is HookeException.Unstable -> Unstable(e.step.toLong(), e.time, e.suggestedDt)
            is HookeException.InvalidConfig -> InvalidConfig(e.reason)
            is HookeException.GpuUnavailable -> GpuUnavailable(e.reason)
            is HookeException.NoMethod -> NoMethod(e.reason)
            is HookeException.Internal -> Internal(e.reason)
        }
    }
}

/** The scene as built: counts and the time step in use. */
data class SceneInfo(
    val nodes: Int,
    val springs: Long,
    val triangles: Int,
    val dt: Double,
    val simTime: Double,
    val extent: Double,
    /** What the last frame's steps did, per step (what the scene skipped shows here). */
    val work: Work? = null,
)

/** Work per step and sleeping bodies from the last [dev.hooke.StepReport]. */
data class Work(val springs: Long, val nodes: Long, val floorTests: Long, val sleeping: Int, val bodies: Int) {
    companion object {
        fun of(r: dev.hooke.StepReport) = Work(
            springs = r.springsEvaluated.toLong(),
            nodes = r.nodesIntegrated.toLong(),
            floorTests = r.collisionTests.toLong(),
            sleeping = r.sleepingBodies.toInt(),
            bodies = r.bodies.toInt(),
        )
    }
}

/** Everything the simulation screen draws, as one immutable value. */
data class ScreenState(
    val selection: Selection = Selection(),
    val phase: Phase = Phase.IDLE,
    /** Set in [Phase.FAILED]. */
    val error: ScreenError? = null,
    /** The phase the failure interrupted (where DISMISS may return). */
    val before: Phase = Phase.IDLE,
    val backends: List<BackendOption> = emptyList(),
    val scene: SceneInfo? = null,
    val timing: TimingSnapshot? = null,
    /** Paused because the app left the screen (resumes when it comes back). */
    val pausedForBackground: Boolean = false,
    /**
     * The method table's choice the scene runs (opened with it, or the goal picked since), with
     * its published errors; null once the integrator, its settings or dt are changed by hand.
     */
    val method: MethodChoice? = null,
) {
    fun can(action: Action): Boolean = Transitions.next(phase, action, error, before) != null

    /** The backend option for [backend] (enabled or with its reason). */
    fun option(backend: Backend): BackendOption? = backends.firstOrNull { it.backend == backend }
}
