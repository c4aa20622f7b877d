// Timing statistics (the Rust core's window) on known sequences: exact means, extremes,
// nearest-rank percentiles, FPS, copies, and the plot's points.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class StatisticsTests: XCTestCase {
    static let allTests = [
        ("testSummaryOfOneToTen", testSummaryOfOneToTen),
        ("testPercentilesAreNearestRank", testPercentilesAreNearestRank),
        ("testFrameRateFromFrameTimes", testFrameRateFromFrameTimes),
        ("testTimingStatisticsOverAWindow", testTimingStatisticsOverAWindow),
        ("testCopiesAreIndependent", testCopiesAreIndependent),
        ("testHistoryPlotPointsAndCeiling", testHistoryPlotPointsAndCeiling),
        ("testRealtimeFactorIsSimulatedTimeOverSteppingTime", testRealtimeFactorIsSimulatedTimeOverSteppingTime),
    ]

    func testRealtimeFactorIsSimulatedTimeOverSteppingTime() {
        var s = TimingStatistics(window: 10)
        XCTAssertNil(s.realtimeFactor)
        // 2 steps of 1/60 s at 4 ms, a frame with no step, 1 step of 1/60 s at 12 ms:
        // 3/60 s simulated in 20 ms of stepping.
        s.record(TimingSample(steps: 2, forceMs: 1, integrateMs: 1, totalMs: 4, dt: 1.0 / 60), at: 0)
        s.record(TimingSample(steps: 0, forceMs: 0, integrateMs: 0, totalMs: 0, dt: 1.0 / 60), at: 0.01)
        s.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 12, dt: 1.0 / 60), at: 0.02)
        XCTAssertEqual(s.realtimeFactor!, 2.5, accuracy: 1e-12)
        // A frame without its dt leaves the factor unknown, not wrong.
        s.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 12), at: 0.03)
        XCTAssertNil(s.realtimeFactor)
        s.clear()
        XCTAssertNil(s.realtimeFactor)
    }

    func testSummaryOfOneToTen() throws {
        // Shuffled on purpose: the summary sorts.
        let s = try XCTUnwrap(WindowSummary([7, 3, 10, 1, 5, 9, 2, 8, 4, 6]))
        XCTAssertEqual(s.count, 10)
        XCTAssertEqual(s.mean, 5.5)
        XCTAssertEqual(s.min, 1)
        XCTAssertEqual(s.max, 10)
        XCTAssertEqual(s.p50, 5) // nearest rank: the 5th of 10
        XCTAssertEqual(s.p95, 10) // the ceil(9.5) = 10th
        XCTAssertNil(WindowSummary([]))
        let one = try XCTUnwrap(WindowSummary([2.5]))
        XCTAssertEqual([one.mean, one.min, one.max, one.p50, one.p95], [2.5, 2.5, 2.5, 2.5, 2.5])
    }

    func testPercentilesAreNearestRank() {
        // The textbook example: 15, 20, 35, 40, 50 (any order).
        let v = [40.0, 15, 50, 20, 35]
        XCTAssertEqual(timingPercentile(values: v, p: 0), 15)
        XCTAssertEqual(timingPercentile(values: v, p: 5), 15)
        XCTAssertEqual(timingPercentile(values: v, p: 30), 20)
        XCTAssertEqual(timingPercentile(values: v, p: 40), 20)
        XCTAssertEqual(timingPercentile(values: v, p: 50), 35)
        XCTAssertEqual(timingPercentile(values: v, p: 100), 50)
        XCTAssertNil(timingPercentile(values: v, p: 101))
        XCTAssertNil(timingPercentile(values: [], p: 50))
    }

    func testFrameRateFromFrameTimes() {
        var s = TimingStatistics(window: 5)
        let frame = TimingSample(steps: 1, forceMs: 0.5, integrateMs: 0.25, totalMs: 1)
        XCTAssertNil(s.fps)
        s.record(frame, at: 10)
        XCTAssertNil(s.fps)
        for k in 1...8 { s.record(frame, at: 10 + Double(k) / 64) } // 64 Hz, exactly representable
        XCTAssertEqual(s.fps, 64) // the window holds the last 5 frames: 4 intervals in 4/64 s
        var stalled = TimingStatistics(window: 3)
        stalled.record(frame, at: 1)
        stalled.record(frame, at: 1)
        XCTAssertNil(stalled.fps)
        // A stall shows up: frames at 0, 0.5, 0.5 + 1/64 in a window of 3.
        var slow = TimingStatistics(window: 3)
        for t in [0, 0.5, 0.5 + 1.0 / 64] { slow.record(frame, at: t) }
        XCTAssertEqual(slow.fps!, 2 / (0.5 + 1.0 / 64), accuracy: 1e-12)
    }

    func testTimingStatisticsOverAWindow() throws {
        var s = TimingStatistics(window: 4)
        XCTAssertEqual(TimingStatistics().window, 120)
        let totals = [2.0, 4, 6, 8, 10]
        for (k, t) in totals.enumerated() {
            s.record(TimingSample(steps: 10, forceMs: t / 2, integrateMs: t / 4, totalMs: t, renderMs: 0.5),
                     at: Double(k) / 32)
        }
        // A frame that took no step counts for FPS only.
        s.record(TimingSample(steps: 0, forceMs: 0, integrateMs: 0, totalMs: 0), at: 5.0 / 32)
        XCTAssertEqual(s.steps, 50)
        XCTAssertEqual(s.history, [4, 6, 8, 10])
        let total = try XCTUnwrap(s.totalMs)
        XCTAssertEqual([total.mean, total.min, total.max, total.p50, total.p95], [7, 4, 10, 6, 10])
        XCTAssertEqual(s.forceMs?.mean, 3.5)
        XCTAssertEqual(s.integrateMs?.max, 2.5)
        // Each frame's own rate: 1000 / its total ms per step.
        XCTAssertEqual(s.stepsPerSecond?.min, 100)
        XCTAssertEqual(s.stepsPerSecond!.mean, (250 + 1000.0 / 6 + 125 + 100) / 4, accuracy: 1e-12)
        // 40 steps over 10 × (4 + 6 + 8 + 10) ms of stepping.
        XCTAssertEqual(s.snapshot!.stepsPerSecond, 40_000.0 / 280, accuracy: 1e-9)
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

    func testCopiesAreIndependent() {
        // A snapshot holds a copy: recording into the session's value must not change it.
        var a = TimingStatistics(window: 4)
        a.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 2), at: 0)
        let b = a
        a.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 4), at: 0.1)
        XCTAssertEqual(b.history, [2])
        XCTAssertEqual(a.history, [2, 4])
        XCTAssertNotEqual(a, b)
        var c = b
        c.record(TimingSample(steps: 1, forceMs: 1, integrateMs: 1, totalMs: 4), at: 0.1)
        XCTAssertEqual(c, a)
        XCTAssertEqual(b.history, [2])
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
