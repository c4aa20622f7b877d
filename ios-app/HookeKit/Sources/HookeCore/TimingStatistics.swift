// The overlay's timing statistics: the Rust core's `TimingWindow` (force / integrate / total
// ms per step over the last frames, nearest-rank percentiles, steps/s, FPS, the real-time
// factor and the plot's history), held in a value type so that a snapshot is a copy; and the
// history plot's geometry for SwiftUI.
import Foundation
import Hooke

/// Mean, extremes and nearest-rank percentiles of a set of values (the Rust core's).
public typealias WindowSummary = TimingSummary

extension TimingSummary {
    /// The summary of `values`; nil when empty.
    public init?(_ values: [Double]) {
        guard let s = timingSummary(values: values) else { return nil }
        self = s
    }
}

/// One frame's timings (a `StepReport`, plus the renderer's submit time when it drew).
public struct TimingSample: Equatable, Sendable {
    public var steps: UInt32
    public var forceMs: Double
    public var integrateMs: Double
    public var totalMs: Double
    /// The time step, s (nil when not known: the real-time factor is then unknown too).
    public var dt: Double?
    public var renderMs: Double?

    public init(steps: UInt32, forceMs: Double, integrateMs: Double, totalMs: Double,
                dt: Double? = nil, renderMs: Double? = nil) {
        self.steps = steps
        self.forceMs = forceMs
        self.integrateMs = integrateMs
        self.totalMs = totalMs
        self.dt = dt
        self.renderMs = renderMs
    }

    public init(_ report: StepReport, renderMs: Double? = nil) {
        self.init(steps: report.steps, forceMs: report.forceMs, integrateMs: report.integrateMs,
                  totalMs: report.totalMs, dt: report.dt, renderMs: renderMs)
    }
}

/// The overlay's numbers over the last `window` frames that took a step.
public struct TimingStatistics: Equatable, Sendable {
    public let window: Int
    /// The Rust window; copied before a write when another copy of this value shares it.
    private var frames: TimingWindow
    /// The figures as of the last `record`, `clear` or `refresh` (one FFI call then, not one per
    /// figure read).
    public private(set) var snapshot: TimingSnapshot?

    /// `window` frames (default: the Rust core's, 120: two seconds at 60 Hz; at least 2).
    public init(window: Int = Int(defaultTimingWindow())) {
        precondition(window >= 2 && window <= Int(UInt32.max), "a timing window holds at least two frames")
        self.window = window
        // Cannot throw: the only refusal is a window under 2, ruled out above.
        frames = try! TimingWindow(window: UInt32(window))
    }

    private mutating func unique() {
        if !isKnownUniquelyReferenced(&frames) { frames = frames.copy() }
    }

    /// A frame at `time` (s, monotonic). Frames that took no step (a dt longer than the
    /// frame) count for FPS only: their per-step times are undefined.
    public mutating func record(_ sample: TimingSample, at time: TimeInterval) {
        unique()
        frames.record(frame: FrameTiming(steps: UInt64(sample.steps), forceMs: sample.forceMs,
                                         integrateMs: sample.integrateMs, totalMs: sample.totalMs,
                                         dt: sample.dt, renderMs: sample.renderMs), atSeconds: time)
        snapshot = frames.snapshot()
    }

    /// The window for `Simulation.advance` to record a frame into inside Rust (nothing crosses
    /// the FFI for it); `refresh()` then brings `snapshot` up to date. Copies of this value share
    /// the window but read only their own `snapshot`, so they do not see those frames.
    public mutating func windowForRecording() -> TimingWindow {
        unique()
        return frames
    }

    /// `snapshot` from the frames recorded so far.
    public mutating func refresh() {
        snapshot = frames.snapshot()
    }

    public mutating func clear() {
        unique()
        frames.clear()
        snapshot = nil
    }

    /// Steps taken since the last clear.
    public var steps: UInt64 { snapshot?.totalSteps ?? 0 }
    public var forceMs: WindowSummary? { snapshot?.force }
    public var integrateMs: WindowSummary? { snapshot?.integrate }
    public var totalMs: WindowSummary? { snapshot?.total }
    /// Each frame's own steps/s (1000 / its total ms per step).
    public var stepsPerSecond: WindowSummary? { snapshot?.stepRate }
    public var renderMs: WindowSummary? { snapshot?.render }
    public var fps: Double? { snapshot?.fps }
    /// Simulated seconds per second of stepping over the window (1 or more keeps up with real
    /// time); nil before a step, or when a frame's dt was not known.
    public var realtimeFactor: Double? { snapshot?.realtimeFactor }
    /// Total ms per step of the frames in the window, oldest first: the plot's data.
    public var history: [Double] { snapshot?.history ?? [] }

    public static func == (a: TimingStatistics, b: TimingStatistics) -> Bool {
        a.window == b.window && a.snapshot == b.snapshot
    }
}

/// The history plot's geometry, so that the SwiftUI `Path` only joins the points.
public struct HistoryPlot: Equatable, Sendable {
    /// Points in a `width` x `height` box, y down (UIKit/SwiftUI), oldest at x = 0.
    public let points: [(x: Double, y: Double)]
    /// The value at the top of the box (a 1-2-5 step at or above the largest value).
    public let ceiling: Double

    /// `values` spread over `capacity` slots (so the line grows from the left until the
    /// window is full), scaled to `ceiling` = the 1-2-5 value at or above their maximum.
    public init(values: [Double], capacity: Int, width: Double, height: Double) {
        let top = HistoryPlot.niceCeiling(values.max() ?? 0)
        ceiling = top
        let slots = Double(Swift.max(capacity - 1, 1))
        points = values.enumerated().map { i, v in
            (x: Double(i) / slots * width, y: height - Swift.min(Swift.max(v, 0) / top, 1) * height)
        }
    }

    /// The smallest of 1, 2, 5 x 10^k at or above `value` (1e-3 for nothing positive).
    public static func niceCeiling(_ value: Double) -> Double {
        guard value.isFinite, value > 0 else { return 1e-3 }
        let decade = pow(10, (log10(value)).rounded(.down))
        for m in [1.0, 2, 5, 10] where m * decade >= value * (1 - 1e-12) { return m * decade }
        return 10 * decade
    }

    public static func == (a: HistoryPlot, b: HistoryPlot) -> Bool {
        a.ceiling == b.ceiling && a.points.count == b.points.count
            && zip(a.points, b.points).allSatisfy { $0.x == $1.x && $0.y == $1.y }
    }
}
