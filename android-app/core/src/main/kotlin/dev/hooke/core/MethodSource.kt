package dev.hooke.core

import dev.hooke.HookeException
import dev.hooke.MethodChoice
import dev.hooke.MethodGoal
import dev.hooke.MethodTable
import dev.hooke.ModelKind
import dev.hooke.recommendedMethod

/**
 * Where a new scene's method comes from: the method table's choice for a model, size and goal,
 * or null to keep the integrator the user picked (no table, no scene of that model, or a size
 * the model cannot have, which the scene's own build then reports).
 */
fun interface MethodSource {
    fun lookup(model: ModelKind, resolution: String, goal: MethodGoal): MethodChoice?

    companion object {
        /** No table: every scene keeps the picked integrator. */
        val NONE = MethodSource { _, _, _ -> null }

        /** The table built into the library (`recommendedMethod`); none built in answers null. */
        val BUILT_IN = MethodSource { model, resolution, goal -> orNull { recommendedMethod(model, resolution, goal) } }

        /** [table]'s choices. */
        fun of(table: MethodTable) = MethodSource { model, resolution, goal -> orNull { table.recommended(model, resolution, goal) } }

        private inline fun orNull(lookup: () -> MethodChoice): MethodChoice? = try {
            lookup()
        } catch (e: HookeException) {
            null
        }
    }
}
