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
                             maxSteps: Int = Int(defaultCellLimits().maxSteps)) -> BenchmarkPlan? {
        guard let table = PaperTables.builtIn.table(number) else { return nil }
        let limits = defaultCellLimits()
        return BenchmarkPlan(table: number, sizes: sizes ?? table.sizes, integrators: table.integrators,
                             backends: table.backends, warmupSteps: Int(limits.warmupSteps),
                             minSteps: Int(limits.minSteps), maxSteps: maxSteps, budget: budget, threads: nil)
    }

    var limits: CellLimits {
        CellLimits(warmupSteps: UInt32(max(warmupSteps, 0)), minSteps: UInt32(max(minSteps, 1)),
                   maxSteps: UInt32(max(maxSteps, 1)), budgetMs: budget * 1000)
    }

    public var cellCount: Int { sizes.count * integrators.count * backends.count }
}

extension CellResult {
    /// The figures of a measured cell.
    public var timing: CellTiming? {
        if case let .measured(t) = self { return t }
        return nil
    }
}

/// Rows are the Rust core's `BenchmarkRow` (a size and an integrator: ours per backend beside
/// the paper's columns); these read it by backend and column.
extension BenchmarkRow {
    /// Our cell for `backend`; nil when it was not run.
    public func cell(_ backend: Backend) -> CellResult? { cells.first { $0.backend == backend }?.result }

    /// Paper ms / ours for `backend` against its counterpart column.
    public func speedup(_ backend: Backend) -> Double? {
        cells.firstIndex { $0.backend == backend }.flatMap { speedups[$0] }
    }

    /// The paper's ms per step by its column name.
    public var paperMs: [String: Double] { Dictionary(paper.map { ($0.column, $0.ms) }, uniquingKeysWith: { a, _ in a }) }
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

    public var title: String { paperTable.title }

    /// The table: size, counts, integrator, ours per backend, the paper's columns, the
    /// speed-up of each backend over its paper counterpart, dt.
    public var textTable: TextTable {
        let paper = paperTable
        let backends = plan.backends
        var header = ["size", "nodes (paper)", "springs: unique / paper count (paper)", "integrator"]
        header += backends.map { "\($0.name) ms" }
        header += paper.columns.map { "paper \($0) ms" }
        header += backends.map { "× \($0.name) vs paper \(paper.column(for: $0))" }
        header.append("dt")
        let alignments: [TextTable.Alignment] = [.left, .right, .right, .left]
            + Array(repeating: .right, count: header.count - 4)
        let body = rows.map { r -> [String] in
            var line = [r.size, "\(r.nodes) (\(r.paperNodes))",
                        "\(r.springs) / \(r.springsPaperCount) (\(r.paperSprings))", r.integrator.name]
            line += backends.map { b in
                switch r.cell(b) {
                case let .measured(t)?: Format.tableMs(t.medianMs)
                case .unavailable?: "n/a"
                case .failed?: "failed"
                case nil: "–"
                }
            }
            let paperMs = r.paperMs
            line += paper.columns.map { Format.tableMs(paperMs[$0]) }
            line += backends.map { Format.speedup(r.speedup($0)) }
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
                let note: String? = switch r.cell(b) {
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
    /// The Rust core builds each row's simulation (the integrator's auto dt, one step a
    /// frame), times each cell (backend swapped in, state reset, warm-up, medians of the
    /// library's own per-step timings) and assembles the row beside the paper's numbers.
    public func run(progress: (BenchmarkProgress) -> Void = { _ in },
                    isCancelled: () -> Bool = { false }) throws -> BenchmarkReport {
        guard PaperTables.builtIn.table(plan.table) != nil else {
            throw HookeError.InvalidConfig(reason: "table \(plan.table): the paper's timing tables are 1 and 3")
        }
        let table = UInt32(plan.table)
        let limits = plan.limits
        var rows: [BenchmarkRow] = []
        var done = 0
        let total = plan.cellCount
        for size in plan.sizes {
            for integrator in plan.integrators {
                let sim = try benchmarkSimulation(table: table, size: size, integrator: integrator,
                                                  threads: plan.threads)
                var cells: [BenchmarkCell] = []
                for backend in plan.backends {
                    if isCancelled() { return report(rows, complete: false, progress: progress, done: done) }
                    progress(BenchmarkProgress(done: done, total: total,
                                               label: "\(size) \(integrator.name) \(backend.name)"))
                    let why = backends.first(where: { $0.backend == backend })?.unavailableReason
                    cells.append(BenchmarkCell(backend: backend, result: benchmarkCell(
                        simulation: sim, backend: backend, unavailable: why, limits: limits)))
                    done += 1
                }
                rows.append(try benchmarkRow(table: table, size: size, integrator: integrator,
                                             simulation: sim, cells: cells))
            }
        }
        return report(rows, complete: true, progress: progress, done: done)
    }

    private func report(_ rows: [BenchmarkRow], complete: Bool, progress: (BenchmarkProgress) -> Void,
                        done: Int) -> BenchmarkReport {
        progress(BenchmarkProgress(done: done, total: plan.cellCount, label: complete ? "done" : "cancelled"))
        return BenchmarkReport(plan: plan, rows: rows, device: device, date: Date(), complete: complete)
    }
}

extension Integrator {
    /// The paper's name for the integrator ("semi_euler", "midpoint", "rk4"); nil for ours alone.
    public var paperName: String? { paperIntegratorKey(integrator: self) }
}

/// The OS and core count ("Linux 6.1 …, 2 cores"); the app prefixes the device model.
public func deviceDescription() -> String {
    let p = ProcessInfo.processInfo
    return "\(p.operatingSystemVersionString), \(p.activeProcessorCount) cores"
}
