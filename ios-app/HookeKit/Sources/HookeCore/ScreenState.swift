// The simulation screen's state: what is selected, whether it runs, and what went wrong.
import Foundation
import Hooke

/// Why the screen stopped, from the library's typed error.
public enum ScreenError: Equatable, Sendable, CustomStringConvertible {
    /// The state blew up at `step`; `suggestedDt` (s) is the library's smaller step to try.
    case unstable(step: UInt64, time: Double, suggestedDt: Double)
    case gpuUnavailable(reason: String)
    case invalidConfig(reason: String)
    /// The method table had no answer (the screen keeps the picked integrator instead).
    case noMethod(reason: String)
    case `internal`(reason: String)

    public init(_ error: Error) {
        switch error as? HookeError {
        case let .Unstable(step, time, suggestedDt)?: self = .unstable(step: step, time: time, suggestedDt: suggestedDt)
        case let .GpuUnavailable(reason)?: self = .gpuUnavailable(reason: reason)
        case let .InvalidConfig(reason)?: self = .invalidConfig(reason: reason)
        case let .NoMethod(reason)?: self = .noMethod(reason: reason)
        case let .Internal(reason)?: self = .internal(reason: reason)
        case nil: self = .internal(reason: "\(error)")
        }
    }

    /// The step the library suggests after a blow-up (the "apply" action's value).
    public var suggestedDt: Double? {
        if case let .unstable(_, _, dt) = self { return dt }
        return nil
    }

    public var description: String {
        switch self {
        case let .unstable(step, time, dt):
            "Unstable at step \(step) (t = \(Format.seconds(time))). Suggested dt: \(Format.seconds(dt))"
        case let .gpuUnavailable(reason): "GPU unavailable: \(reason)"
        case let .invalidConfig(reason): "Invalid configuration: \(reason)"
        case let .noMethod(reason): "No method: \(reason)"
        case let .internal(reason): "Internal error: \(reason)"
        }
    }
}

/// Where the screen is.
public enum Phase: Equatable, Sendable {
    /// A simulation is built and at rest (after building, a model change or reset).
    case idle
    case running
    case paused
    /// Stopped by an error: reset (or, for a blow-up, apply the suggested dt) to go on.
    case failed(ScreenError)
}

/// Everything the simulation screen shows apart from the picture and the timings.
public struct ScreenState: Equatable, Sendable {
    /// What the pickers show (always what the simulation really runs).
    public internal(set) var selection: Selection
    public internal(set) var phase: Phase = .idle
    /// Every backend, the unavailable ones with the reason.
    public internal(set) var backends: [BackendOption]
    /// The time step, s: the user's (after applying a suggestion), or the auto one.
    public internal(set) var dt: Double?
    /// Whether `dt` is the automatic one.
    public internal(set) var dtIsAuto = true
    /// Nodes and unique springs of the simulation; 0 when none could be built.
    public internal(set) var nodes: UInt32 = 0
    public internal(set) var springs: UInt64 = 0
    /// A refused change (an unavailable backend, a swap the library declined): shown, not fatal.
    public internal(set) var notice: String?
    /// Paused by going to the background (so coming back resumes).
    public internal(set) var pausedByBackground = false
    /// The method table's choice the simulation runs (opened with it, or the goal picked since),
    /// with its published errors; nil once the integrator, its settings or dt are changed by hand.
    public internal(set) var method: MethodChoice?

    public init(selection: Selection, backends: [BackendOption]) {
        self.selection = selection
        self.backends = backends
    }

    public var isRunning: Bool { phase == .running }
    public var canStart: Bool { phase == .idle || phase == .paused }
    public var canPause: Bool { phase == .running }
    public var error: ScreenError? {
        if case let .failed(e) = phase { return e }
        return nil
    }

    /// The dt offered after a blow-up, for the "apply" button.
    public var suggestedDt: Double? { error?.suggestedDt }

    public func option(_ backend: Backend) -> BackendOption? { backends.first { $0.backend == backend } }
}
