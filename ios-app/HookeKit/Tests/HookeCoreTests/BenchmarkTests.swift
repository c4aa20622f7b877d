// A short run of the paper's tables through the bindings: the rows, the paper's numbers
// beside ours, and the shareable table with the paper's columns.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class BenchmarkTests: XCTestCase {
    static let allTests = [
        ("testTable1Cloth50x50SerialAndThreads", testTable1Cloth50x50SerialAndThreads),
        ("testTable3SmallestDrop", testTable3SmallestDrop),
        ("testCancelKeepsTheFinishedRows", testCancelKeepsTheFinishedRows),
        ("testPlansOfThePaper", testPlansOfThePaper),
    ]

    let backends = BackendOption.probe()

    func short(_ table: Int, _ sizes: [String], _ backends: [Backend], _ integrators: [Integrator] = [.euler, .midpoint, .rk4]) -> BenchmarkPlan {
        var plan = BenchmarkPlan.paper(table: table, sizes: sizes)!
        plan.backends = backends
        plan.integrators = integrators
        plan.warmupSteps = 1
        plan.minSteps = 5
        plan.maxSteps = 12
        plan.budget = 0.02
        return plan
    }

    func testTable1Cloth50x50SerialAndThreads() throws {
        let plan = short(1, ["50x50"], [.serial, .threads, .gpu])
        var seen: [BenchmarkProgress] = []
        let report = try BenchmarkRunner(plan: plan, backends: backends, device: "test machine").run { seen.append($0) }
        XCTAssertTrue(report.complete)
        XCTAssertEqual(seen.count, 10) // one before each of 9 cells, one at the end
        XCTAssertEqual(seen.last, BenchmarkProgress(done: 9, total: 9, label: "done"))
        XCTAssertEqual(seen.first?.label, "50x50 euler serial")
        XCTAssertEqual(report.rows.map(\.integrator), [.euler, .midpoint, .rk4])
        let paper = report.paperTable
        for (k, row) in report.rows.enumerated() {
            let what = row.integrator.name
            XCTAssertEqual(row.size, "50x50")
            XCTAssertEqual(row.nodes, 2500)
            XCTAssertEqual(row.springs, 14502)
            XCTAssertEqual(row.springsPaperCount, 29004)
            XCTAssertEqual(row.paperNodes, 2500)
            XCTAssertEqual(row.paperSprings, 29004)
            XCTAssertTrue(row.dt > 0 && row.dt < 1e-2, what)
            let name = ["semi_euler", "midpoint", "rk4"][k]
            XCTAssertEqual(row.paperMs, ["cpu": paper.ms(size: 0, integrator: name, column: "cpu")!,
                                       "threads": paper.ms(size: 0, integrator: name, column: "threads")!,
                                       "gpu": paper.ms(size: 0, integrator: name, column: "gpu")!])
            for b in [Backend.serial, .threads] {
                let t = try XCTUnwrap(row.cell(b)?.timing, "\(what) \(b.name): \(String(describing: row.cell(b)))")
                XCTAssertTrue((5...12).contains(t.steps), "\(t.steps)")
                XCTAssertTrue(t.minMs > 0 && t.minMs <= t.medianMs && t.medianMs <= t.maxMs, "\(t)")
                XCTAssertTrue(t.forceMs > 0 && t.forceMs <= t.maxMs, "\(t)")
                XCTAssertEqual(row.speedup(b)!, row.paperMs[paper.column(for: b)]! / t.medianMs, accuracy: 1e-12)
            }
            if let why = backends.first(where: { $0.backend == .gpu })!.unavailableReason {
                XCTAssertEqual(row.cell(.gpu), .unavailable(reason: why))
                XCTAssertNil(row.speedup(.gpu))
            }
        }
        XCTAssertEqual(report.rows[0].paperMs["cpu"], 19.475)
        // The table: the paper's columns beside ours.
        let table = report.textTable
        XCTAssertEqual(table.header, ["size", "nodes (paper)", "springs: unique / paper count (paper)", "integrator",
                                      "serial ms", "threads ms", "gpu ms", "paper cpu ms", "paper threads ms", "paper gpu ms",
                                      "× serial vs paper cpu", "× threads vs paper threads", "× gpu vs paper gpu", "dt"])
        XCTAssertEqual(table.rows.count, 3)
        let first = table.rows[0]
        XCTAssertEqual(Array(first[0..<4]), ["50x50", "2500 (2500)", "14502 / 29004 (29004)", "euler"])
        XCTAssertEqual(first[4], Format.tableMs(report.rows[0].cell(.serial)!.timing!.medianMs))
        XCTAssertEqual(Array(first[7..<10]), ["19.48", "6.60", "1.83"])
        XCTAssertEqual(table.rows[2][7], "23.95") // rk4 cpu 23.954
        let md = report.markdown
        XCTAssertTrue(md.hasPrefix("### Table 1: cloth, ms per step: this device beside the paper's Nexus 7 (2013)\n\n"))
        XCTAssertTrue(md.contains("| size | nodes (paper) | springs: unique / paper count (paper) | integrator | serial ms |"))
        XCTAssertTrue(md.contains("| 50x50 | 2500 (2500) | 14502 / 29004 (29004) | euler | "))
        XCTAssertTrue(md.contains("- Device: test machine."))
        XCTAssertTrue(md.contains("Paper: Hong, Jeon, Yum, Lee (2016)"))
        if !backends.first(where: { $0.backend == .gpu })!.isAvailable {
            XCTAssertTrue(md.contains("| n/a |"))
            XCTAssertTrue(report.notes.first!.hasPrefix("gpu: n/a, "))
        }
        let plain = report.plainText.split(separator: "\n").map(String.init) // heading, header, rule, rows
        XCTAssertTrue(plain[1].hasPrefix("size   nodes (paper)  springs: unique / paper count (paper)  integrator"), plain[1])
        XCTAssertNotNil(plain[3].range(of: #"^50x50 +2500 \(2500\) +14502 / 29004 \(29004\)  euler  +[0-9.]+  +(n/a|[0-9.]+)"#,
                                       options: .regularExpression), plain[3])
        print(report.markdown)
    }

    func testTable3SmallestDrop() throws {
        let plan = short(3, ["3858"], [.serial, .threads], [.euler])
        let report = try BenchmarkRunner(plan: plan, backends: backends, device: "test machine").run()
        let row = try XCTUnwrap(report.rows.first)
        XCTAssertEqual(report.rows.count, 1)
        XCTAssertEqual(row.paperNodes, 3858)
        XCTAssertEqual(row.paperSprings, 72951)
        XCTAssertEqual(abs(Double(row.nodes) - 3858) / 3858, 0, accuracy: 0.1, "drop 3858 has \(row.nodes) nodes")
        XCTAssertTrue(row.springs > UInt64(row.nodes))
        XCTAssertEqual(row.paperMs, ["cpu": 33.43, "threads": 24.94, "gpu_threads": 10.93])
        XCTAssertEqual(row.paper.map(\.column), ["cpu", "threads", "gpu_threads"])
        XCTAssertNotNil(row.cell(.serial)?.timing)
        XCTAssertNotNil(row.cell(.threads)?.timing)
        XCTAssertEqual(report.textTable.header[6...8], ["paper cpu ms", "paper threads ms", "paper gpu_threads ms"])
        XCTAssertTrue(report.markdown.hasPrefix("### Table 3: multi-body drop, ms per step"))
        print(report.markdown)
    }

    func testCancelKeepsTheFinishedRows() throws {
        let plan = short(1, ["50x50"], [.serial], [.euler, .midpoint, .rk4])
        var cells = 0
        let report = try BenchmarkRunner(plan: plan, backends: backends, device: "d").run(
            progress: { if $0.label != "done" && $0.label != "cancelled" { cells += 1 } },
            isCancelled: { cells >= 2 })
        XCTAssertFalse(report.complete)
        // Asked before each cell: midpoint's had started when the flag went up, rk4's had not.
        XCTAssertEqual(report.rows.map(\.integrator), [.euler, .midpoint])
        XCTAssertNotNil(report.rows[0].cell(.serial)?.timing)
        XCTAssertNotNil(report.rows[1].cell(.serial)?.timing)
        XCTAssertTrue(report.markdown.contains("Cancelled before the last cell."))
        XCTAssertThrowsError(try BenchmarkRunner(plan: short(1, ["64x64"], [.serial]), backends: backends).run())
    }

    func testPlansOfThePaper() {
        let t1 = BenchmarkPlan.paper(table: 1)!
        XCTAssertEqual(t1.sizes.count, 6)
        XCTAssertEqual(t1.backends, [.serial, .threads, .gpu])
        XCTAssertEqual(t1.integrators, [.euler, .midpoint, .rk4])
        XCTAssertEqual(t1.cellCount, 54)
        XCTAssertEqual(BenchmarkPlan.paper(table: 3)!.backends, [.serial, .threads, .gpuHybrid])
        XCTAssertNil(BenchmarkPlan.paper(table: 2))
    }
}
