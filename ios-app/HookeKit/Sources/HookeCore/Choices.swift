// What the simulation screen lets the user pick: model, resolution, integrator, backend.
// Foundation only (no UIKit/SwiftUI): built and tested on Linux with the generated bindings.
import Foundation
import Hooke

extension ModelKind {
    /// Every model, in picker order.
    public static let all: [ModelKind] = [.cloth, .box, .sphere, .torus, .drop]

    /// The name the CLI and the Android app use ("cloth", "box", ...).
    public var name: String {
        switch self {
        case .cloth: "cloth"
        case .box: "box"
        case .sphere: "sphere"
        case .torus: "torus"
        case .drop: "drop"
        }
    }

    /// The resolutions the picker offers: cloth W x H, tet bodies small/medium/large,
    /// drop node counts (the paper's Table 3 sizes).
    public var resolutions: [String] {
        switch self {
        case .cloth: ["20x20", "50x50", "70x70", "100x100", "200x200", "500x400", "700x500"]
        case .box, .sphere, .torus: ["small", "medium", "large"]
        case .drop: PaperTables.builtIn.table3.sizes
        }
    }

    /// The resolution picked when the model is chosen.
    public var defaultResolution: String {
        switch self {
        case .cloth: "50x50"
        case .drop: "3858"
        case .box, .sphere, .torus: "small"
        }
    }

    public init?(name: String) {
        guard let m = ModelKind.all.first(where: { $0.name == name.lowercased() }) else { return nil }
        self = m
    }
}

extension Integrator {
    /// Every integrator, in picker order (the library's list).
    public static let all: [Integrator] = allIntegrators()

    /// The CLI's name ("euler" is semi-implicit Euler), from the library.
    public var name: String { integratorName(integrator: self) }

    /// A label for pickers and tables, from the library.
    public var label: String { integratorLabel(integrator: self) }

    public init?(name: String) {
        guard let i = Integrator.all.first(where: { $0.name == name.lowercased() }) else { return nil }
        self = i
    }
}

extension Scheme {
    /// Every scheme, in picker order (the library's list).
    public static let all: [Scheme] = projectiveSchemes()

    /// The CLI's name ("backward-euler", "bdf2", "midpoint", "tr-bdf2"), from the library.
    public var name: String { schemeName(scheme: self) }
}

extension GlobalSolve {
    /// The CLI's name ("direct", "chebyshev", "multigrid").
    public var name: String {
        switch self {
        case .direct: "direct"
        case .chebyshev: "chebyshev"
        case .multigrid: "multigrid"
        }
    }

    /// The solves `model` can use: multigrid needs the cloth's regular grid.
    public static func all(for model: ModelKind) -> [GlobalSolve] {
        model == .cloth ? [.direct, .chebyshev, .multigrid] : [.direct, .chebyshev]
    }
}

extension MethodGoal {
    /// Every goal, in picker order.
    public static let all: [MethodGoal] = [.accurate, .realTime]

    /// The picker's label.
    public var label: String {
        switch self {
        case .accurate: "Accurate"
        case .realTime: "Real time"
        }
    }
}

/// Local/global iterations per projective step offered by the picker.
public let projectiveIterationChoices: [UInt32] = [1, 2, 5, 10, 20, 50]

extension Backend {
    /// Every backend, CPU ones first.
    public static let all: [Backend] = [.serial, .threads, .paperMutex, .gpu, .gpuHybrid]

    /// The CLI's name ("paper-mutex", "gpu-hybrid", ...).
    public var name: String {
        switch self {
        case .serial: "serial"
        case .threads: "threads"
        case .paperMutex: "paper-mutex"
        case .gpu: "gpu"
        case .gpuHybrid: "gpu-hybrid"
        }
    }

    public var isGpu: Bool { self == .gpu || self == .gpuHybrid }

    public init?(name: String) {
        guard let b = Backend.all.first(where: { $0.name == name.lowercased() }) else { return nil }
        self = b
    }
}

/// One choice of model, resolution, integrator and backend: what the pickers show.
public struct Selection: Equatable, Hashable, Sendable, CustomStringConvertible {
    public var model: ModelKind
    public var resolution: String
    public var integrator: Integrator
    public var backend: Backend
    /// Projective dynamics' settings; nil: the library's default.
    public var scheme: Scheme?
    public var globalSolve: GlobalSolve?
    public var iterations: UInt32?
    public var anderson: Bool?
    /// What a newly picked model or size opens with: the method table's choice for this goal.
    public var goal: MethodGoal

    /// Cloth 50x50, semi-implicit Euler, threads: the paper's first row on the parallel CPU backend.
    public static let standard = Selection(model: .cloth, resolution: "50x50", integrator: .euler, backend: .threads)

    public init(model: ModelKind, resolution: String, integrator: Integrator, backend: Backend,
                scheme: Scheme? = nil, globalSolve: GlobalSolve? = nil, iterations: UInt32? = nil,
                anderson: Bool? = nil, goal: MethodGoal = .realTime) {
        self.model = model
        self.resolution = resolution
        self.integrator = integrator
        self.backend = backend
        self.scheme = scheme
        self.globalSolve = globalSolve
        self.iterations = iterations
        self.anderson = anderson
        self.goal = goal
    }

    /// The selection named by launch arguments `-hooke.model NAME -hooke.resolution R
    /// -hooke.integrator NAME -hooke.backend NAME` (the UI test starts the app this way),
    /// each defaulting to `base`'s. An unknown name is an error naming the argument; other
    /// `-hooke.` arguments are left to their readers.
    public init(arguments: [String], base: Selection = .standard) throws {
        self = base
        var modelChosen = false
        var resolutionChosen = false
        var i = 0
        while i < arguments.count {
            let key = arguments[i]
            guard key.hasPrefix("-hooke.") else { i += 1; continue }
            guard i + 1 < arguments.count else { throw SelectionError.missingValue(key) }
            let value = arguments[i + 1]
            switch key {
            case "-hooke.model":
                guard let m = ModelKind(name: value) else { throw SelectionError.unknown(key, value) }
                model = m
                modelChosen = true
            case "-hooke.resolution":
                resolution = value
                resolutionChosen = true
            case "-hooke.integrator":
                guard let v = Integrator(name: value) else { throw SelectionError.unknown(key, value) }
                integrator = v
            case "-hooke.backend":
                guard let v = Backend(name: value) else { throw SelectionError.unknown(key, value) }
                backend = v
            default:
                i += 1 // another part of the app's argument (e.g. -hooke.benchmarkSizes)
                continue
            }
            i += 2
        }
        if modelChosen && !resolutionChosen && !model.resolutions.contains(resolution) {
            resolution = model.defaultResolution
        }
    }

    /// The selection with another model, keeping the resolution only when the new model
    /// offers it (and a multigrid solve only for the cloth).
    public func with(model: ModelKind) -> Selection {
        var s = self
        s.model = model
        if !model.resolutions.contains(resolution) { s.resolution = model.defaultResolution }
        if let solve = globalSolve, !GlobalSolve.all(for: model).contains(solve) { s.globalSolve = nil }
        return s
    }

    /// This selection running `choice`'s integrator and projective settings (its dt is the
    /// session's to apply).
    public func with(method choice: MethodChoice) -> Selection {
        var s = self
        s.integrator = choice.integrator
        s.scheme = choice.scheme
        s.globalSolve = choice.globalSolve
        s.iterations = choice.iterations
        s.anderson = choice.anderson
        return s
    }

    /// Whether this selection at `dt` runs `choice` as published (so its errors describe it).
    public func runs(_ choice: MethodChoice, dt: Double?) -> Bool { with(method: choice) == self && dt == choice.dt }

    /// Whether the two differ in projective dynamics' settings.
    public func projectiveDiffers(from other: Selection) -> Bool {
        scheme != other.scheme || globalSolve != other.globalSolve || iterations != other.iterations
            || anderson != other.anderson
    }

    /// The FFI config: this selection with the scene's defaults; `dt` nil is the auto step.
    public func config(dt: Double? = nil) -> SceneConfig {
        SceneConfig(model: model, resolution: resolution, integrator: integrator, backend: backend, dt: dt,
                    scheme: scheme, globalSolve: globalSolve, iterations: iterations, anderson: anderson)
    }

    public var description: String { "\(model.name) \(resolution), \(integrator.name), \(backend.name)" }
}

/// A launch argument that names no model, integrator or backend.
public enum SelectionError: Error, Equatable, CustomStringConvertible {
    case unknown(String, String)
    case missingValue(String)

    public var description: String {
        switch self {
        case let .unknown(key, value): "\(key) \(value): unknown"
        case let .missingValue(key): "\(key): missing value"
        }
    }
}
