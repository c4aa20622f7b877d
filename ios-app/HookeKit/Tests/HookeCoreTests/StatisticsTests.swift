// Rolling statistics on known sequences: exact means, extremes, percentiles, FPS and plot points.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class StatisticsTests: XCTestCase {
    static let allTests = [
        ("testWindowKeepsTheLastValuesOldestFirst", testWindowKeepsTheLastValuesOldestFirst),
        ("testSummaryOfOneToTen", testSummaryOfOneToTen),
        ("testPercentilesInterpolateBetweenRanks", testPercentilesInterpolateBetweenRanks),
        ("testFrameRateFromFrameTimes", testFrameRateFromFrameTimes),
        ("testTimingStatisticsOverAWindow", testTimingStatisticsOverAWindow),
        ("testHistoryPlotPointsAndCeiling", testHistoryPlotPointsAndCeiling),
        ("testRealtimeFactorIsSimulatedTimeOverSteppingTime", testRealtimeFactorIsSimulatedTimeOverSteppingTime),
    ]

    func testRealtimeFactorIsSimulatedTimeOverSteppingTime() {
        var s = TimingStatistics(window: 10)
        XCTAssertNil(s.realtimeFactor)
        // 2 steps of 1/60 s at 4 ms, a frame with no step, 1 step of 1/60 s at 12 ms:
        // 3/60 s simulated in 20 ms of stepping.
        s.record(TimingSample(steps: 2, forceMs: 1, integrateMs: 1, totalMs: 4, stepsPerSecond: 250, dt: 1.0 / 60), at: 0)
        s.record(TimingSample(steps: 0, forceMs: 0, integrateMs: 0, totalMs: 0, stepsPerSecond: 0, dt: 1.0 / 60), at: 0.01)
        s.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 12, stepsPerSecond: 83, dt: 1.0 / 60), at: 0.02)
        XCTAssertEqual(s.realtimeFactor!, 2.5, accuracy: 1e-12)
        // A frame without its dt leaves the factor unknown, not wrong.
        s.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 12, stepsPerSecond: 83), at: 0.03)
        XCTAssertNil(s.realtimeFactor)
        s.clear()
        XCTAssertNil(s.realtimeFactor)
    }

    func testWindowKeepsTheLastValuesOldestFirst() {
        var w = RollingWindow(capacity: 3)
        XCTAssertNil(w.summary)
        XCTAssertNil(w.last)
        for v in [1.0, 2, 3, 4, 5] { w.append(v) }
        XCTAssertEqual(w.values, [3, 4, 5])
        XCTAssertEqual(w.count, 3)
        XCTAssertEqual(w.last, 5)
        w.append(6)
        XCTAssertEqual(w.values, [4, 5, 6])
        XCTAssertEqual(w.summary?.mean, 5)
        w.removeAll()
        XCTAssertTrue(w.isEmpty)
        w.append(7)
        XCTAssertEqual(w.values, [7])
    }

    func testSummaryOfOneToTen() throws {
        // Shuffled on purpose: the summary sorts.
        let s = try XCTUnwrap(WindowSummary([7, 3, 10, 1, 5, 9, 2, 8, 4, 6]))
        XCTAssertEqual(s.count, 10)
        XCTAssertEqual(s.mean, 5.5)
        XCTAssertEqual(s.min, 1)
        XCTAssertEqual(s.max, 10)
        XCTAssertEqual(s.p50, 5.5)
        XCTAssertEqual(s.p95, 9.55, accuracy: 1e-12) // position 0.95 * 9 = 8.55: 9 + 0.55 * (10 - 9)
        XCTAssertNil(WindowSummary([]))
        let one = try XCTUnwrap(WindowSummary([2.5]))
        XCTAssertEqual([one.mean, one.min, one.max, one.p50, one.p95], [2.5, 2.5, 2.5, 2.5, 2.5])
    }

    func testPercentilesInterpolateBetweenRanks() {
        let v = [10.0, 20, 30, 40]
        XCTAssertEqual(WindowSummary.percentile(sorted: v, 0), 10)
        XCTAssertEqual(WindowSummary.percentile(sorted: v, 1), 40)
        XCTAssertEqual(WindowSummary.percentile(sorted: v, 0.5), 25)
        XCTAssertEqual(WindowSummary.percentile(sorted: v, 0.25), 17.5)
        XCTAssertEqual(WindowSummary.percentile(sorted: [1, 2, 3, 4, 100], 0.5), 3)
    }

    func testFrameRateFromFrameTimes() {
        var m = FrameRateMeter(window: 5)
        XCTAssertNil(m.fps)
        m.frame(at: 10)
        XCTAssertNil(m.fps)
        for k in 1...8 { m.frame(at: 10 + Double(k) / 64) } // 64 Hz, exactly representable
        XCTAssertEqual(m.fps, 64) // the window holds the last 5 frames: 4 intervals in 4/64 s
        var stalled = FrameRateMeter(window: 3)
        stalled.frame(at: 1)
        stalled.frame(at: 1)
        XCTAssertNil(stalled.fps)
        // A stall shows up: frames at 0, 0.5, 0.5 + 1/64 in a window of 3.
        var slow = FrameRateMeter(window: 3)
        for t in [0, 0.5, 0.5 + 1.0 / 64] { slow.frame(at: t) }
        XCTAssertEqual(slow.fps!, 2 / (0.5 + 1.0 / 64), accuracy: 1e-12)
    }

    func testTimingStatisticsOverAWindow() throws {
        var s = TimingStatistics(window: 4)
        let totals = [2.0, 4, 6, 8, 10]
        for (k, t) in totals.enumerated() {
            s.record(TimingSample(steps: 10, forceMs: t / 2, integrateMs: t / 4, totalMs: t, stepsPerSecond: 1000 / t,
                                  renderMs: 0.5), at: Double(k) / 32)
        }
        // A frame that took no step counts for FPS only.
        s.record(TimingSample(steps: 0, forceMs: 0, integrateMs: 0, totalMs: 0, stepsPerSecond: 0), at: 5.0 / 32)
        XCTAssertEqual(s.steps, 50)
        XCTAssertEqual(s.history, [4, 6, 8, 10])
        let total = try XCTUnwrap(s.totalMs)
        XCTAssertEqual([total.mean, total.min, total.max, total.p50], [7, 4, 10, 7])
        XCTAssertEqual(total.p95, 9.7, accuracy: 1e-12) // 8 + 0.85 * 2
        XCTAssertEqual(s.forceMs?.mean, 3.5)
        XCTAssertEqual(s.integrateMs?.max, 2.5)
        XCTAssertEqual(s.stepsPerSecond?.min, 100)
        XCTAssertEqual(s.stepsPerSecond!.mean, (250 + 1000.0 / 6 + 125 + 100) / 4, accuracy: 1e-12)
        XCTAssertEqual(s.renderMs?.count, 4)
        XCTAssertEqual(s.fps, 32) // frames at 2/32 ... 5/32: 3 intervals in 3/32 s
        s.clear()
        XCTAssertNil(s.totalMs)
        XCTAssertNil(s.fps)
        XCTAssertEqual(s.steps, 0)
        XCTAssertEqual(s.history, [])
        // From a real StepReport.
        let report = StepReport(steps: 3, dt: 1e-3, forceMs: 0.25, integrateMs: 0.125, totalMs: 0.5,
                                stepsPerSecond: 2000, simTime: 0.003, energy: .nan)
        s.record(TimingSample(report), at: 0)
        XCTAssertEqual(s.totalMs?.mean, 0.5)
        XCTAssertEqual(s.steps, 3)
    }

    func testHistoryPlotPointsAndCeiling() {
        XCTAssertEqual(HistoryPlot.niceCeiling(0.37), 0.5)
        XCTAssertEqual(HistoryPlot.niceCeiling(1), 1)
        XCTAssertEqual(HistoryPlot.niceCeiling(1.2), 2)
        XCTAssertEqual(HistoryPlot.niceCeiling(7), 10)
        XCTAssertEqual(HistoryPlot.niceCeiling(20), 20)
        XCTAssertEqual(HistoryPlot.niceCeiling(0.0042), 0.005, accuracy: 1e-15)
        XCTAssertEqual(HistoryPlot.niceCeiling(0), 1e-3)
        XCTAssertEqual(HistoryPlot.niceCeiling(.nan), 1e-3)
        let plot = HistoryPlot(values: [0.5, 1.0, 0.25], capacity: 5, width: 100, height: 40)
        XCTAssertEqual(plot.ceiling, 1)
        XCTAssertEqual(plot.points.map(\.x), [0, 25, 50])
        XCTAssertEqual(plot.points.map(\.y), [20, 0, 30])
        XCTAssertEqual(HistoryPlot(values: [], capacity: 5, width: 100, height: 40).points.count, 0)
    }
}
