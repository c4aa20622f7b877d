// The benchmark screen: reruns the paper's Table 1 (cloth) or Table 3 (drops) on this
// device through HookeCore's BenchmarkRunner, on a thread of its own, and shows the table beside
// the paper's Nexus 7 numbers, shareable as markdown.
import Hooke
import HookeCore
import SwiftUI
import UIKit

@MainActor
final class BenchmarkModel: ObservableObject {
    @Published var table = 1
    /// The sizes to run (the largest cloths take minutes on a phone: off by default).
    @Published var sizes: Set<String> = ["50x50", "70x70", "100x100"]
    @Published private(set) var progress: BenchmarkProgress? = nil
    @Published private(set) var report: BenchmarkReport? = nil
    @Published private(set) var failure: String? = nil
    /// Receives the runner thread's progress and result on the main actor.
    private var task: Task<Void, Never>?
    private let cancelled = CancelFlag()

    var isRunning: Bool { task != nil }

    /// `-hooke.benchmarkSizes 50x50,70x70` (the UI test runs the smallest row) picks the sizes.
    init(arguments: [String] = ProcessInfo.processInfo.arguments) {
        if let i = arguments.firstIndex(of: "-hooke.benchmarkSizes"), i + 1 < arguments.count {
            sizes = Set(arguments[i + 1].split(separator: ",").map(String.init))
        }
    }

    var allSizes: [String] { PaperTables.builtIn.table(table)?.sizes ?? [] }

    func include(_ size: String, _ on: Bool) {
        if on {
            sizes.insert(size)
        } else {
            sizes.remove(size)
        }
    }

    func choose(table: Int) {
        self.table = table
        sizes = Set(allSizes.prefix(3))
    }

    private enum Event: Sendable {
        case progress(BenchmarkProgress)
        case finished(Result<BenchmarkReport, Error>)
    }

    /// Runs the plan on a thread of its own: minutes of blocking work in the library, which
    /// would hold one of Swift concurrency's few cooperative threads for all that time. Progress
    /// and the result come back to the main actor in order.
    func run() {
        guard task == nil,
              let plan = BenchmarkPlan.paper(table: table, sizes: allSizes.filter(sizes.contains), budget: 0.5)
        else { return }
        let device = "\(UIDevice.current.model), \(UIDevice.current.systemName) \(UIDevice.current.systemVersion), "
            + "\(ProcessInfo.processInfo.activeProcessorCount) cores"
        let flag = cancelled
        flag.set(false)
        failure = nil
        report = nil
        let (events, sink) = AsyncStream.makeStream(of: Event.self)
        let thread = Thread {
            // The runner probes the backends (building GPU simulations): here too, not on main.
            let runner = BenchmarkRunner(plan: plan, device: device)
            let result = Result {
                try runner.run(progress: { sink.yield(.progress($0)) }, isCancelled: { flag.get() })
            }
            sink.yield(.finished(result))
            sink.finish()
        }
        thread.name = "hooke.benchmark"
        thread.qualityOfService = .userInitiated
        thread.stackSize = 8 << 20 // as the step thread: scene builds and GPU setup run here
        task = Task { [weak self] in
            for await event in events {
                guard let self else { return }
                switch event {
                case let .progress(p):
                    self.progress = p
                case let .finished(.success(r)):
                    self.report = r
                case let .finished(.failure(e)):
                    self.failure = describe(e)
                }
            }
            self?.task = nil
            self?.progress = nil
        }
        thread.start()
    }

    func cancel() { cancelled.set(true) }
}

/// A flag the runner's thread reads and the main actor sets.
final class CancelFlag: @unchecked Sendable {
    private let lock = NSLock()
    private var value = false
    func set(_ v: Bool) { lock.lock(); value = v; lock.unlock() }
    func get() -> Bool { lock.lock(); defer { lock.unlock() }; return value }
}

struct BenchmarkScreen: View {
    @EnvironmentObject var bench: BenchmarkModel
    @EnvironmentObject var simulation: SimulationModel

    var body: some View {
        NavigationStack {
            List {
                Section("Paper table") {
                    Picker("Table", selection: Binding(get: { bench.table }, set: { bench.choose(table: $0) })) {
                        Text("1: cloth").tag(1)
                        Text("3: multi-body drop").tag(3)
                    }
                    .pickerStyle(.segmented)
                    ForEach(bench.allSizes, id: \.self) { size in
                        Toggle(size, isOn: Binding(get: { bench.sizes.contains(size) },
                                                   set: { bench.include(size, $0) }))
                    }
                    if bench.isRunning {
                        if let p = bench.progress {
                            ProgressView(value: p.fraction) { Text(p.label).font(.caption) }
                        }
                        Button("Cancel", role: .cancel) { bench.cancel() }
                    } else {
                        Button("Run on this device") {
                            simulation.pause() // one thing at a time on the cores
                            bench.run()
                        }
                        .disabled(bench.sizes.isEmpty)
                        .accessibilityIdentifier("button.runBenchmark")
                    }
                    if let f = bench.failure { Text(f).foregroundStyle(.red).font(.footnote) }
                }
                if let report = bench.report {
                    Section(report.title) {
                        ReportTable(table: report.textTable)
                        ForEach(report.notes, id: \.self) { Text($0).font(.caption2).foregroundStyle(.secondary) }
                        Text("Device: \(report.device)").font(.caption2).foregroundStyle(.secondary)
                    }
                }
            }
            .navigationTitle("Benchmark")
            .toolbar {
                if let report = bench.report {
                    ShareLink(item: report.markdown, subject: Text("Hooke: \(report.title)"),
                              message: Text(report.plainText)) {
                        Label("Share", systemImage: "square.and.arrow.up")
                    }
                    .accessibilityIdentifier("button.share")
                }
            }
        }
    }
}

/// A TextTable as a scrollable grid (ours and the paper's columns side by side).
struct ReportTable: View {
    var table: TextTable

    var body: some View {
        ScrollView(.horizontal) {
            Grid(alignment: .leading, horizontalSpacing: 12, verticalSpacing: 4) {
                GridRow {
                    ForEach(table.header.indices, id: \.self) { c in
                        Text(table.header[c]).font(.caption2.bold()).gridColumnAlignment(alignment(c))
                    }
                }
                Divider()
                ForEach(table.rows.indices, id: \.self) { r in
                    GridRow {
                        ForEach(table.rows[r].indices, id: \.self) { c in
                            Text(table.rows[r][c]).font(.caption.monospacedDigit())
                        }
                    }
                }
            }
            .padding(.vertical, 4)
        }
        .accessibilityIdentifier("benchmark.table")
    }

    private func alignment(_ column: Int) -> HorizontalAlignment {
        table.alignments[column] == .right ? .trailing : .leading
    }
}
