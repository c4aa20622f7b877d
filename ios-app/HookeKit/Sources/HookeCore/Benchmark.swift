// The paper's Table 1 (cloth sizes) and Table 3 (multi-body drops) rerun on this device
// through the bindings, beside the paper's Nexus 7 numbers, as `hooke paper` does on a desktop.
import Foundation
import Hooke

/// What to run: a table, some of its sizes, the paper's three integrators, some backends,
/// and how long to time each cell.
public struct BenchmarkPlan: Equatable, Sendable {
    /// 1 (cloth) or 3 (drops).
    public var table: Int
    /// Sizes, a subset of the paper table's (cloth "WxH", drop node counts).
    public var sizes: [String]
    public var integrators: [Integrator]
    public var backends: [Backend]
    /// Steps taken and discarded before timing (first-touch, caches, thread start-up).
    public var warmupSteps: Int
    /// Timed steps per cell: at least `minSteps`, at most `maxSteps`, stopping after
    /// `budget` seconds once `minSteps` are done.
    public var minSteps: Int
    public var maxSteps: Int
    public var budget: TimeInterval
    /// Worker threads of the threaded backends (nil: every core).
    public var threads: UInt32?

    /// The paper's table `number` (all its sizes; pass `sizes` for fewer), with the paper's
    /// integrators and the backends that match its columns: serial, threads and gpu for
    /// Table 1; serial, threads and gpu-hybrid (its GPU-plus-threads split) for Table 3.
    public static func paper(table number: Int, sizes: [String]? = nil, budget: TimeInterval = 0.5,
                             maxSteps: Int = 200) -> BenchmarkPlan? {
        guard let table = PaperTables.builtIn.table(number) else { return nil }
        return BenchmarkPlan(table: number, sizes: sizes ?? table.sizes, integrators: [.euler, .midpoint, .rk4],
                             backends: number == 1 ? [.serial, .threads, .gpu] : [.serial, .threads, .gpuHybrid],
                             warmupSteps: 2, minSteps: 5, maxSteps: maxSteps, budget: budget, threads: nil)
    }

    public var cellCount: Int { sizes.count * integrators.count * backends.count }
}

/// One backend's timing of one row: medians over the timed steps, ms per step.
public struct CellTiming: Equatable, Sendable {
    public var steps: Int
    public var medianMs: Double
    public var minMs: Double
    public var maxMs: Double
    public var forceMs: Double
    public var integrateMs: Double
}

public enum CellResult: Equatable, Sendable {
    case measured(CellTiming)
    /// The backend cannot run here (the library's reason).
    case unavailable(String)
    /// It ran and failed (a blow-up, a refused config).
    case failed(String)

    public var timing: CellTiming? {
        if case let .measured(t) = self { return t }
        return nil
    }
}

/// A size and an integrator: ours per backend beside the paper's columns.
public struct BenchmarkRow: Equatable, Sendable {
    public var table: Int
    public var size: String
    public var nodes: UInt32
    /// Unique springs (ours); the paper counts each twice.
    public var springs: UInt64
    public var paperNodes: Int
    public var paperSprings: Int
    public var integrator: Integrator
    /// The time step the row ran at (the integrator's auto step for the scene), s.
    public var dt: Double
    /// One result per plan backend, in the plan's order.
    public var cells: [Backend: CellResult]
    /// The paper's ms per step by its column name.
    public var paper: [String: Double]

    /// Our springs counted the paper's way (at both ends).
    public var springsPaperCount: UInt64 { 2 * springs }

    /// Paper ms / ours for `backend` against its counterpart column.
    public func speedup(_ backend: Backend, in table: PaperTable) -> Double? {
        guard let ours = cells[backend]?.timing?.medianMs, ours > 0,
              let theirs = paper[table.column(for: backend.name)] else { return nil }
        return theirs / ours
    }
}

/// A finished (or cancelled) run.
public struct BenchmarkReport: Equatable, Sendable {
    public var plan: BenchmarkPlan
    public var rows: [BenchmarkRow]
    /// Where it ran ("iPhone15,2, iOS 17.2, 6 cores").
    public var device: String
    public var date: Date
    /// False when cancelled before the last cell.
    public var complete: Bool

    public var paperTable: PaperTable { PaperTables.builtIn.table(plan.table)! }

    public var title: String {
        plan.table == 1 ? "Table 1: cloth" : "Table 3: multi-body drop"
    }

    /// The table: size, counts, integrator, ours per backend, the paper's columns, the
    /// speed-up of each backend over its paper counterpart, dt.
    public var textTable: TextTable {
        let paper = paperTable
        let backends = plan.backends
        var header = ["size", "nodes (paper)", "springs: unique / paper count (paper)", "integrator"]
        header += backends.map { "\($0.name) ms" }
        header += paper.columns.map { "paper \($0) ms" }
        header += backends.map { "× \($0.name) vs paper \(paper.column(for: $0.name))" }
        header.append("dt")
        let alignments: [TextTable.Alignment] = [.left, .right, .right, .left]
            + Array(repeating: .right, count: header.count - 4)
        let body = rows.map { r -> [String] in
            var line = [r.size, "\(r.nodes) (\(r.paperNodes))",
                        "\(r.springs) / \(r.springsPaperCount) (\(r.paperSprings))", r.integrator.name]
            line += backends.map { b in
                switch r.cells[b] {
                case let .measured(t)?: Format.ms(t.medianMs)
                case .unavailable?: "n/a"
                case .failed?: "failed"
                case nil: "–"
                }
            }
            line += paper.columns.map { Format.ms(r.paper[$0]) }
            line += backends.map { Format.speedup(r.speedup($0, in: paper)) }
            line.append(Format.seconds(r.dt))
            return line
        }
        return TextTable(header: header, alignments: alignments, rows: body)
    }

    /// Why cells show n/a or failed, one line per distinct reason.
    public var notes: [String] {
        var seen: [String] = []
        for r in rows {
            for b in plan.backends {
                let note: String? = switch r.cells[b] {
                case let .unavailable(why)?: "\(b.name): n/a, \(why)"
                case let .failed(why)?: "\(b.name) \(r.size) \(r.integrator.name): failed, \(why)"
                default: nil
                }
                if let n = note, !seen.contains(n) { seen.append(n) }
            }
        }
        return seen
    }

    private var heading: String {
        "\(title), ms per step: this device beside the paper's Nexus 7 (2013)"
    }

    private var footer: [String] {
        var lines = ["Device: \(device). Warm-up \(plan.warmupSteps), then \(plan.minSteps)–\(plan.maxSteps) "
            + "timed steps per cell (median), \(Format.seconds(plan.budget)) budget per cell."]
        if !complete { lines.append("Cancelled before the last cell.") }
        lines += notes
        lines.append("Paper: \(PaperTables.builtIn.source).")
        return lines
    }

    /// Markdown to share: a heading, the table, the notes.
    public var markdown: String {
        "### \(heading)\n\n" + textTable.markdown + "\n" + footer.map { "- \($0)" }.joined(separator: "\n") + "\n"
    }

    /// Monospaced plain text with the same content.
    public var plainText: String {
        "\(heading)\n\n" + textTable.plainText + "\n" + footer.joined(separator: "\n") + "\n"
    }
}

/// Where a run is: cells done of all, and the cell being timed.
public struct BenchmarkProgress: Equatable, Sendable {
    public var done: Int
    public var total: Int
    public var label: String
    public var fraction: Double { total > 0 ? Double(done) / Double(total) : 1 }
}

/// Runs a plan through the bindings. Call `run` off the main actor: the largest cloth
/// takes seconds per cell on a phone.
public struct BenchmarkRunner: Sendable {
    public var plan: BenchmarkPlan
    public var backends: [BackendOption]
    public var device: String

    public init(plan: BenchmarkPlan, backends: [BackendOption] = BackendOption.probe(), device: String = deviceDescription()) {
        self.plan = plan
        self.backends = backends
        self.device = device
    }

    /// Every cell of the plan. `progress` is called before each cell and once at the end;
    /// `isCancelled` is asked between cells (a cancelled report holds the rows finished).
    ///
    /// Each (size, integrator) gets one simulation with the integrator's auto dt and a frame
    /// time of one dt, so `step(frames: 1)` is exactly one step; each backend is hot-swapped
    /// in, the state reset, and the steps timed by the library (`StepReport.totalMs`).
    public func run(progress: (BenchmarkProgress) -> Void = { _ in },
                    isCancelled: () -> Bool = { false }) throws -> BenchmarkReport {
        guard let paper = PaperTables.builtIn.table(plan.table) else {
            throw HookeError.InvalidConfig(reason: "table \(plan.table): the paper's timing tables are 1 and 3")
        }
        let model: ModelKind = plan.table == 1 ? .cloth : .drop
        var rows: [BenchmarkRow] = []
        var done = 0
        let total = plan.cellCount
        for size in plan.sizes {
            guard let index = paper.sizes.firstIndex(of: size) else {
                throw HookeError.InvalidConfig(reason: "size \(size): the paper's are \(paper.sizes.joined(separator: ", "))")
            }
            for integrator in plan.integrators {
                if isCancelled() { return report(rows, complete: false, progress: progress, done: done) }
                var paperMs: [String: Double] = [:]
                if let name = integrator.paperName {
                    for c in paper.columns { paperMs[c] = paper.ms(size: index, integrator: name, column: c) }
                }
                let sim = try timedSimulation(model: model, size: size, integrator: integrator)
                var row = BenchmarkRow(table: plan.table, size: size, nodes: sim.nodeCount(), springs: sim.springCount(),
                                       paperNodes: paper.nodes[index], paperSprings: paper.springsPaper[index],
                                       integrator: integrator, dt: sim.dt(), cells: [:], paper: paperMs)
                for backend in plan.backends {
                    progress(BenchmarkProgress(done: done, total: total,
                                               label: "\(size) \(integrator.name) \(backend.name)"))
                    if isCancelled() {
                        rows.append(row)
                        return report(rows, complete: false, progress: progress, done: done)
                    }
                    row.cells[backend] = time(sim, on: backend)
                    done += 1
                }
                rows.append(row)
            }
        }
        return report(rows, complete: true, progress: progress, done: done)
    }

    private func report(_ rows: [BenchmarkRow], complete: Bool, progress: (BenchmarkProgress) -> Void,
                        done: Int) -> BenchmarkReport {
        progress(BenchmarkProgress(done: done, total: plan.cellCount, label: complete ? "done" : "cancelled"))
        return BenchmarkReport(plan: plan, rows: rows, device: device, date: Date(), complete: complete)
    }

    /// A simulation whose frame is one auto step of `integrator`, on the first CPU backend.
    private func timedSimulation(model: ModelKind, size: String, integrator: Integrator) throws -> Simulation {
        var probe = SceneConfig(model: model, resolution: size, integrator: integrator, backend: .serial,
                                threads: plan.threads)
        probe.reportEnergy = false
        let dt = try Simulation(config: probe).dt()
        var config = probe
        config.dt = dt
        config.frameTime = dt
        let sim = try Simulation(config: config)
        sim.setReportEnergy(on: false)
        return sim
    }

    /// One cell: `backend` swapped in, the state reset, warm-up, then the timed steps.
    private func time(_ sim: Simulation, on backend: Backend) -> CellResult {
        if let why = backends.first(where: { $0.backend == backend })?.unavailableReason { return .unavailable(why) }
        do {
            try sim.setBackend(backend: backend)
            try sim.reset()
            for _ in 0..<plan.warmupSteps { _ = try sim.step(frames: 1) }
            var total: [Double] = []
            var force: [Double] = []
            var integrate: [Double] = []
            let start = Date()
            var calls = 0
            while total.count < plan.maxSteps && calls < 2 * plan.maxSteps
                && (total.count < plan.minSteps || Date().timeIntervalSince(start) < plan.budget) {
                calls += 1
                let r = try sim.step(frames: 1)
                guard r.steps > 0 else { continue }
                total.append(r.totalMs)
                force.append(r.forceMs)
                integrate.append(r.integrateMs)
            }
            guard !total.isEmpty else { return .failed("no step was taken") }
            func median(_ v: [Double]) -> Double { WindowSummary.percentile(sorted: v.sorted(), 0.5) }
            return .measured(CellTiming(steps: total.count, medianMs: median(total), minMs: total.min()!,
                                        maxMs: total.max()!, forceMs: median(force), integrateMs: median(integrate)))
        } catch let HookeError.GpuUnavailable(reason) {
            return .unavailable(reason)
        } catch {
            return .failed(describe(error))
        }
    }
}

extension Integrator {
    /// The paper's name for the integrator ("semi_euler", "midpoint", "rk4"); nil for ours alone.
    public var paperName: String? {
        switch self {
        case .euler: "semi_euler"
        case .midpoint: "midpoint"
        case .rk4: "rk4"
        case .verlet, .implicit, .projective: nil
        }
    }
}

/// The OS and core count ("Linux 6.1 …, 2 cores"); the app prefixes the device model.
public func deviceDescription() -> String {
    let p = ProcessInfo.processInfo
    return "\(p.operatingSystemVersionString), \(p.activeProcessorCount) cores"
}
