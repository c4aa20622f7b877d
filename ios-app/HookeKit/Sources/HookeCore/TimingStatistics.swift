// Rolling timing statistics for the overlay: force / integrate / total ms per step, steps/s,
// FPS, each over a window of recent frames (mean, min, max, percentiles), and a history
// of total ms per step for the small plot.
import Foundation
import Hooke

/// The last `capacity` values, oldest first once full.
public struct RollingWindow: Equatable, Sendable {
    public let capacity: Int
    private var buffer: [Double] = []
    /// Where the next value goes once the buffer is full.
    private var next = 0

    public init(capacity: Int) {
        precondition(capacity > 0, "a window holds at least one value")
        self.capacity = capacity
        buffer.reserveCapacity(capacity)
    }

    public var count: Int { buffer.count }
    public var isEmpty: Bool { buffer.isEmpty }

    public mutating func append(_ value: Double) {
        if buffer.count < capacity {
            buffer.append(value)
        } else {
            buffer[next] = value
            next = (next + 1) % capacity
        }
    }

    public mutating func removeAll() {
        buffer.removeAll(keepingCapacity: true)
        next = 0
    }

    /// The values, oldest first.
    public var values: [Double] { Array(buffer[next...] + buffer[..<next]) }

    /// The newest value.
    public var last: Double? { buffer.isEmpty ? nil : buffer[(next + buffer.count - 1) % buffer.count] }

    public var summary: WindowSummary? { WindowSummary(buffer) }
}

/// Mean, extremes and percentiles of a set of values.
public struct WindowSummary: Equatable, Sendable {
    public let count: Int
    public let mean: Double
    public let min: Double
    public let max: Double
    /// Median (50th percentile).
    public let p50: Double
    public let p95: Double

    /// The summary of `values`; nil when empty.
    public init?(_ values: [Double]) {
        guard !values.isEmpty else { return nil }
        let sorted = values.sorted()
        count = values.count
        mean = values.reduce(0, +) / Double(values.count)
        min = sorted[0]
        max = sorted[sorted.count - 1]
        p50 = WindowSummary.percentile(sorted: sorted, 0.5)
        p95 = WindowSummary.percentile(sorted: sorted, 0.95)
    }

    /// The `p`-quantile (0...1) of ascending `sorted` values, interpolating linearly between
    /// the two nearest ranks (position p (n - 1); NumPy's default, R's type 7).
    public static func percentile(sorted: [Double], _ p: Double) -> Double {
        precondition(!sorted.isEmpty && p >= 0 && p <= 1)
        let position = p * Double(sorted.count - 1)
        let lo = Int(position.rounded(.down))
        let hi = Swift.min(lo + 1, sorted.count - 1)
        return sorted[lo] + (position - Double(lo)) * (sorted[hi] - sorted[lo])
    }
}

/// Frames per second from the times at which frames were shown: frames in the window minus
/// one, over the time they span.
public struct FrameRateMeter: Equatable, Sendable {
    private var times: RollingWindow

    public init(window: Int) { times = RollingWindow(capacity: window) }

    /// A frame shown at `time` (seconds, any monotonic clock).
    public mutating func frame(at time: TimeInterval) { times.append(time) }

    public mutating func removeAll() { times.removeAll() }

    /// Nil until two frames, or when they share one time.
    public var fps: Double? {
        let t = times.values
        guard t.count >= 2, let first = t.first, let last = t.last, last > first else { return nil }
        return Double(t.count - 1) / (last - first)
    }
}

/// One frame's timings (a `StepReport`, plus the renderer's submit time when it drew).
public struct TimingSample: Equatable, Sendable {
    public var steps: UInt32
    public var forceMs: Double
    public var integrateMs: Double
    public var totalMs: Double
    public var stepsPerSecond: Double
    /// The time step, s (nil when not known: the real-time factor is then unknown too).
    public var dt: Double?
    public var renderMs: Double?

    public init(steps: UInt32, forceMs: Double, integrateMs: Double, totalMs: Double, stepsPerSecond: Double,
                dt: Double? = nil, renderMs: Double? = nil) {
        self.steps = steps
        self.forceMs = forceMs
        self.integrateMs = integrateMs
        self.totalMs = totalMs
        self.stepsPerSecond = stepsPerSecond
        self.dt = dt
        self.renderMs = renderMs
    }

    public init(_ report: StepReport, renderMs: Double? = nil) {
        self.init(steps: report.steps, forceMs: report.forceMs, integrateMs: report.integrateMs,
                  totalMs: report.totalMs, stepsPerSecond: report.stepsPerSecond, dt: report.dt, renderMs: renderMs)
    }
}

/// The overlay's numbers: every field a summary over the last `window` frames that took a step.
public struct TimingStatistics: Equatable, Sendable {
    public let window: Int
    private var force: RollingWindow
    private var integrate: RollingWindow
    private var total: RollingWindow
    private var stepRate: RollingWindow
    /// Per frame: simulated seconds (steps x dt; NaN when dt is not known) and seconds of stepping.
    private var simulated: RollingWindow
    private var stepping: RollingWindow
    private var render: RollingWindow
    private var frames: FrameRateMeter
    /// Steps taken since the last clear.
    public private(set) var steps: UInt64 = 0

    /// `window` frames (default 120: two seconds at 60 Hz).
    public init(window: Int = 120) {
        self.window = window
        force = RollingWindow(capacity: window)
        integrate = RollingWindow(capacity: window)
        total = RollingWindow(capacity: window)
        stepRate = RollingWindow(capacity: window)
        simulated = RollingWindow(capacity: window)
        stepping = RollingWindow(capacity: window)
        render = RollingWindow(capacity: window)
        frames = FrameRateMeter(window: window)
    }

    /// A frame at `time` (s, monotonic). Frames that took no step (a dt longer than the
    /// frame) count for FPS only: their per-step times are undefined.
    public mutating func record(_ sample: TimingSample, at time: TimeInterval) {
        frames.frame(at: time)
        if let r = sample.renderMs { render.append(r) }
        guard sample.steps > 0 else { return }
        steps += UInt64(sample.steps)
        force.append(sample.forceMs)
        integrate.append(sample.integrateMs)
        total.append(sample.totalMs)
        stepRate.append(sample.stepsPerSecond)
        simulated.append(Double(sample.steps) * (sample.dt ?? .nan))
        stepping.append(Double(sample.steps) * sample.totalMs / 1000)
    }

    public mutating func clear() {
        force.removeAll()
        integrate.removeAll()
        total.removeAll()
        stepRate.removeAll()
        simulated.removeAll()
        stepping.removeAll()
        render.removeAll()
        frames.removeAll()
        steps = 0
    }

    public var forceMs: WindowSummary? { force.summary }
    public var integrateMs: WindowSummary? { integrate.summary }
    public var totalMs: WindowSummary? { total.summary }
    public var stepsPerSecond: WindowSummary? { stepRate.summary }
    public var renderMs: WindowSummary? { render.summary }
    public var fps: Double? { frames.fps }
    /// Simulated seconds per second of stepping over the window (1 or more keeps up with real
    /// time); nil before a step, or when a frame's dt was not known.
    public var realtimeFactor: Double? {
        let sim = simulated.values.reduce(0, +)
        let wall = stepping.values.reduce(0, +)
        guard sim.isFinite, wall > 0 else { return nil }
        return sim / wall
    }
    /// Total ms per step of the frames in the window, oldest first: the plot's data.
    public var history: [Double] { total.values }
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
