// The apps' shared logic as exported (timing statistics, number formats, the paper's tables and
// the benchmark rows), through the generated Swift bindings. The same cases as
// tests/kotlin/AppCoreTest.kt.
import Foundation
import Hooke
import XCTest

final class AppCoreTests: XCTestCase {
    static let allTests = [
        ("testATimingWindowSummarisesItsLastFrames", testATimingWindowSummarisesItsLastFrames),
        ("testNumbersFormatOneWay", testNumbersFormatOneWay),
        ("testThePapersTablesAndTheirErrors", testThePapersTablesAndTheirErrors),
        ("testABenchmarkRowIsBuiltFromItsCells", testABenchmarkRowIsBuiltFromItsCells),
    ]

    func testATimingWindowSummarisesItsLastFrames() throws {
        XCTAssertEqual(defaultTimingWindow(), 120)
        let w = try TimingWindow(window: 3)
        XCTAssertNil(w.snapshot())
        for i in 1...4 {
            w.record(frame: FrameTiming(steps: 2, forceMs: Double(i) * 0.5, integrateMs: Double(i) * 0.25,
                                        totalMs: Double(i), dt: 1e-3, renderMs: nil), atSeconds: Double(i) * 0.25)
        }
        let s = try XCTUnwrap(w.snapshot())
        XCTAssertEqual(s.history, [2, 3, 4])
        XCTAssertEqual(s.total, TimingSummary(count: 3, mean: 3, min: 2, max: 4, p50: 3, p95: 4))
        XCTAssertEqual(s.fps!, 4, accuracy: 1e-9)
        XCTAssertEqual(s.steps, 6)
        XCTAssertEqual(s.totalSteps, 8)
        XCTAssertEqual(s.realtimeFactor!, 6.0 / 18, accuracy: 1e-12)
        let copy = w.copy()
        w.clear()
        XCTAssertNil(w.snapshot())
        XCTAssertEqual(copy.snapshot()?.frames, 3)
        XCTAssertThrowsError(try TimingWindow(window: 1)) { e in
            guard case HookeError.InvalidConfig = e else { return XCTFail("\(e)") }
        }
        XCTAssertEqual(timingPercentile(values: (1...20).map(Double.init), p: 95), 19)
        XCTAssertNil(timingSummary(values: []))
    }

    func testNumbersFormatOneWay() {
        XCTAssertEqual(formatMs(value: 0.01234), "0.0123")
        XCTAssertEqual(formatMs(value: nil), "–")
        XCTAssertEqual(formatTableMs(value: 19.475), "19.48")
        XCTAssertEqual(formatRate(value: 12345.4), "12 345")
        XCTAssertEqual(formatCount(value: 2_094_002), "2 094 002")
        XCTAssertEqual(formatSpeedup(value: 1.54), "1.5×")
        XCTAssertEqual(formatRealtime(factor: .nan), "– real time")
        XCTAssertEqual(formatLength(metres: 2e-6), "2.0e-06 m")
        XCTAssertEqual(formatSeconds(value: 2.99e-4), "2.99e-04 s")
        XCTAssertGreaterThanOrEqual(appCoreGoldenVectors().split(separator: "\n").filter { $0.hasPrefix("ms\t") }.count, 5)
    }

    func testThePapersTablesAndTheirErrors() throws {
        let tables = try paperTables()
        XCTAssertEqual(tables.map(\.number), [1, 3])
        XCTAssertEqual(tables[0].model, .cloth)
        XCTAssertEqual(tables[0].columns, ["cpu", "threads", "gpu"])
        XCTAssertEqual(tables[1].backends, [.serial, .threads, .gpuHybrid])
        XCTAssertEqual(try paperMs(table: 1, size: "50x50", integrator: .euler, column: "cpu"), 19.475)
        XCTAssertNil(try paperMs(table: 1, size: "50x50", integrator: .projective, column: "cpu"))
        XCTAssertThrowsError(try paperMs(table: 1, size: "64x64", integrator: .euler, column: "cpu")) { e in
            guard case HookeError.InvalidConfig = e else { return XCTFail("\(e)") }
        }
        XCTAssertThrowsError(try paperTable(number: 2))
        XCTAssertEqual(paperColumn(table: 3, backend: .gpu), "gpu_threads")
        XCTAssertEqual(paperIntegratorKey(integrator: .rk4), "rk4")
        XCTAssertTrue(try paperSource().contains("Nexus 7"))
    }

    func testABenchmarkRowIsBuiltFromItsCells() throws {
        let sim = try benchmarkSimulation(table: 1, size: "50x50", integrator: .euler, threads: 2)
        let limits = CellLimits(warmupSteps: 1, minSteps: 3, maxSteps: 5, budgetMs: 0)
        let serial = benchmarkCell(simulation: sim, backend: .serial, unavailable: nil, limits: limits)
        guard case let .measured(t) = serial else { return XCTFail("\(serial)") }
        XCTAssertTrue((3...5).contains(t.steps) && t.minMs <= t.medianMs && t.medianMs <= t.maxMs, "\(t)")
        let skipped = benchmarkCell(simulation: sim, backend: .gpu, unavailable: "not here", limits: limits)
        XCTAssertEqual(skipped, .unavailable(reason: "not here"))
        let row = try benchmarkRow(table: 1, size: "50x50", integrator: .euler, simulation: sim,
                                   cells: [BenchmarkCell(backend: .serial, result: serial),
                                           BenchmarkCell(backend: .gpu, result: skipped)])
        XCTAssertEqual(row.nodes, 2500)
        XCTAssertEqual(row.paperSprings, 29004)
        XCTAssertEqual(row.paper.map(\.column), ["cpu", "threads", "gpu"])
        XCTAssertEqual(row.speedups[0]!, 19.475 / t.medianMs, accuracy: 1e-9)
        XCTAssertNil(row.speedups[1])
        XCTAssertThrowsError(try benchmarkSimulation(table: 3, size: "50x50", integrator: .euler, threads: nil))
        XCTAssertEqual(defaultCellLimits().maxSteps, 200)
    }
}
