// Which backends can run on this device, and why the others cannot.
import Foundation
import Hooke

/// A backend as the picker shows it: enabled, or disabled with the library's reason.
public struct BackendOption: Equatable, Hashable, Sendable, Identifiable {
    public var backend: Backend
    /// Why it cannot run here; nil when it can.
    public var unavailableReason: String?

    public var id: String { backend.name }
    public var isAvailable: Bool { unavailableReason == nil }

    public init(backend: Backend, unavailableReason: String? = nil) {
        self.backend = backend
        self.unavailableReason = unavailableReason
    }

    /// Every backend, asking the library: `availableBackends()` says which run; for each
    /// other one a tiny cloth is built on it, and its `GpuUnavailable` (or other) error
    /// gives the reason shown beside the disabled entry.
    public static func probe() -> [BackendOption] {
        let available = Set(availableBackends())
        return Backend.all.map { backend in
            if available.contains(backend) { return BackendOption(backend: backend) }
            let config = SceneConfig(model: .cloth, resolution: "4x4", integrator: .euler, backend: backend)
            do {
                _ = try Simulation(config: config)
                // Listed as unavailable, yet it built: report what the library said.
                return BackendOption(backend: backend, unavailableReason: "not listed by availableBackends()")
            } catch let HookeError.GpuUnavailable(reason) {
                return BackendOption(backend: backend, unavailableReason: reason)
            } catch {
                return BackendOption(backend: backend, unavailableReason: describe(error))
            }
        }
    }
}

/// A short, user-facing line for an error from the library.
public func describe(_ error: Error) -> String {
    guard let e = error as? HookeError else { return "\(error)" }
    switch e {
    case let .InvalidConfig(reason): return "Invalid configuration: \(reason)"
    case let .Unstable(step, time, suggestedDt):
        return "Unstable at step \(step) (t = \(Format.seconds(time))); try dt ≤ \(Format.seconds(suggestedDt))"
    case let .GpuUnavailable(reason): return "GPU unavailable: \(reason)"
    case let .NoMethod(reason): return "No method: \(reason)"
    case let .Internal(reason): return "Internal error: \(reason)"
    }
}
