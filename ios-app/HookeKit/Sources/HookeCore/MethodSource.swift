// Where a new scene's method comes from: the method table's choice for a model, size and goal.
import Foundation
import Hooke

/// The method table's choice for a model, size and goal, or nil to keep the integrator the
/// user picked (no table, no scene of that model, or a size the model cannot have, which the
/// scene's own build then reports).
public struct MethodSource: Sendable {
    public let lookup: @Sendable (ModelKind, String, MethodGoal) -> MethodChoice?

    public init(_ lookup: @escaping @Sendable (ModelKind, String, MethodGoal) -> MethodChoice?) {
        self.lookup = lookup
    }

    /// No table: every scene keeps the picked integrator.
    public static let none = MethodSource { _, _, _ in nil }

    /// The table built into the library (`recommendedMethod`); none built in answers nil.
    public static let builtIn = MethodSource { model, resolution, goal in
        try? recommendedMethod(model: model, resolution: resolution, goal: goal)
    }

    /// `table`'s choices.
    public static func of(_ table: MethodTable) -> MethodSource {
        MethodSource { model, resolution, goal in try? table.recommended(model: model, resolution: resolution, goal: goal) }
    }
}
