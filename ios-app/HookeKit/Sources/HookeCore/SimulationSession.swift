// The simulation screen's logic: owns the `Simulation`, applies the user's actions, steps
// one display frame per tick and keeps the timing statistics. A newly picked model or size
// opens with the method table's choice for the selection's goal, and a newly picked goal swaps
// its method in. Thread-safe (one lock), but an action may take seconds (a new scene is built,
// a backend swapped in, under the lock), so the app calls it only from its own step thread and
// hands the snapshots to the main actor.
import Foundation
import Hooke

/// What the screen draws from: the state, the statistics and the plot data, copied.
public struct SessionSnapshot: Equatable, Sendable {
    public var state: ScreenState
    public var statistics: TimingStatistics
    /// The last frame's report (nil before the first step or after a reset).
    public var lastReport: StepReport?

    /// A snapshot of `state` with no timings (e.g. what a screen shows before its session exists).
    public init(state: ScreenState, statistics: TimingStatistics = TimingStatistics(), lastReport: StepReport? = nil) {
        self.state = state
        self.statistics = statistics
        self.lastReport = lastReport
    }
}

public final class SimulationSession: @unchecked Sendable {
    private let lock = NSLock()
    // Everything below is guarded by `lock`.
    private let methods: MethodSource
    private var simulation: Simulation?
    private var state: ScreenState
    private var statistics: TimingStatistics
    private var lastReport: StepReport?
    /// The dt the user applied (nil: auto); kept across integrator and backend swaps.
    private var userDt: Double?
    /// Counts the actions that change what a step means (everything but pause/start), so a
    /// tick whose step an action overtook is dropped.
    private var generation: UInt64 = 0

    /// A session on `selection` (built at once, with the method `methods` names for it; a
    /// failure shows as the `failed` phase). `backends` defaults to asking the library; a
    /// selection naming an unavailable backend falls back to `threads` (or `serial`) with a notice.
    public init(selection: Selection = .standard, backends: [BackendOption] = BackendOption.probe(),
                statisticsWindow: Int = 120, methods: MethodSource = .builtIn) {
        self.methods = methods
        var s = selection
        var notice: String?
        if let o = backends.first(where: { $0.backend == s.backend }), let why = o.unavailableReason {
            let fallback = backends.first { $0.backend == .threads && $0.isAvailable } != nil ? Backend.threads : .serial
            notice = "\(s.backend.name) is unavailable (\(why)); using \(fallback.name)"
            s.backend = fallback
        }
        state = ScreenState(selection: s, backends: backends)
        statistics = TimingStatistics(window: statisticsWindow)
        rebuild()
        state.notice = notice ?? state.notice
    }

    public var snapshot: SessionSnapshot { locked { snapshotUnlocked() } }

    /// Runs `body` with the simulation (for the renderer, picking and poking), if there is one.
    /// The session's lock is not held meanwhile (`Simulation` locks itself), so a long draw
    /// does not hold up the buttons.
    public func withSimulation<T>(_ body: (Simulation) throws -> T) rethrows -> T? {
        guard let sim = locked({ simulation }) else { return nil }
        return try body(sim)
    }

    // MARK: actions (each returns the new snapshot)

    /// Changes the selection: a new model or resolution builds a new simulation with the method
    /// table's choice for the goal (a running screen keeps running); a new goal swaps its
    /// method in, and a new integrator, projective setting or backend is hot-swapped, keeping
    /// the state. An unavailable backend is refused with its reason as the notice.
    @discardableResult
    public func select(_ wanted: Selection) -> SessionSnapshot {
        changed {
            state.notice = nil
            if let o = state.option(wanted.backend), let why = o.unavailableReason {
                state.notice = "\(wanted.backend.name) is unavailable: \(why)"
                return snapshotUnlocked()
            }
            let old = state.selection
            if wanted.model != old.model || wanted.resolution != old.resolution || simulation == nil {
                let wasRunning = state.phase == .running
                state.selection = wanted
                rebuild()
                if wasRunning && simulation != nil { state.phase = .running }
                return snapshotUnlocked()
            }
            guard let sim = simulation else { return snapshotUnlocked() }
            var wanted = wanted
            var method: MethodChoice?
            if wanted.goal != old.goal {
                state.selection.goal = wanted.goal
                method = methods.lookup(wanted.model, wanted.resolution, wanted.goal)
                if let m = method { wanted = wanted.with(method: m) }
                state.method = nil
            }
            // The settings first, so that a swap to projective builds its solver once.
            if wanted.projectiveDiffers(from: old) {
                do {
                    try sim.setProjective(scheme: wanted.scheme, globalSolve: wanted.globalSolve,
                                          iterations: wanted.iterations, anderson: wanted.anderson)
                    state.selection.scheme = wanted.scheme
                    state.selection.globalSolve = wanted.globalSolve
                    state.selection.iterations = wanted.iterations
                    state.selection.anderson = wanted.anderson
                    if wanted.integrator == .projective { statistics.clear() }
                } catch {
                    state.notice = describe(error)
                    method = nil
                }
            }
            if wanted.integrator != old.integrator {
                do {
                    try sim.setIntegrator(integrator: wanted.integrator)
                    state.selection.integrator = wanted.integrator
                    statistics.clear()
                } catch {
                    state.notice = describe(error)
                    method = nil
                }
            }
            if let m = method {
                do {
                    try sim.setDt(dt: m.dt)
                    userDt = m.dt
                    state.method = m
                } catch {
                    state.notice = describe(error)
                }
            } else if let applied = state.method, userDt == applied.dt, !state.selection.runs(applied, dt: userDt) {
                // The method's dt belongs to its integrator: back to the automatic one.
                do {
                    try sim.setDt(dt: nil)
                    userDt = nil
                } catch {
                    state.notice = describe(error)
                }
            }
            if wanted.backend != old.backend {
                do {
                    try sim.setBackend(backend: wanted.backend)
                    state.selection.backend = wanted.backend
                    statistics.clear()
                } catch {
                    state.notice = describe(error)
                }
            }
            refreshDt()
            return snapshotUnlocked()
        }
    }

    @discardableResult
    public func start() -> SessionSnapshot {
        locked {
            if state.canStart && simulation != nil {
                state.phase = .running
                state.pausedByBackground = false
            }
            return snapshotUnlocked()
        }
    }

    @discardableResult
    public func pause() -> SessionSnapshot {
        changed {
            if state.phase == .running { state.phase = .paused }
            state.pausedByBackground = false
            return snapshotUnlocked()
        }
    }

    /// Back to the initial state, at rest; after a failure this clears it (rebuilding when
    /// there was no simulation or the library asks for it).
    @discardableResult
    public func reset() -> SessionSnapshot {
        changed {
            resetUnlocked()
            return snapshotUnlocked()
        }
    }

    /// After a blow-up: sets the suggested dt, resets and runs again. Does nothing in any
    /// other phase.
    @discardableResult
    public func applySuggestedDt() -> SessionSnapshot {
        changed {
            guard let dt = state.suggestedDt, let sim = simulation else { return snapshotUnlocked() }
            do {
                try sim.setDt(dt: dt)
                userDt = dt
                try sim.reset()
                statistics.clear()
                lastReport = nil
                state.phase = .running
                refreshDt()
            } catch {
                state.phase = .failed(ScreenError(error))
            }
            return snapshotUnlocked()
        }
    }

    /// Sets the time step, s (nil: back to the automatic one), keeping the state and the
    /// phase; a refused step is a notice and changes nothing.
    @discardableResult
    public func setDt(_ dt: Double?) -> SessionSnapshot {
        changed {
            state.notice = nil
            if let sim = simulation {
                do {
                    try sim.setDt(dt: dt)
                    userDt = dt
                } catch {
                    state.notice = describe(error)
                }
                refreshDt()
            }
            return snapshotUnlocked()
        }
    }

    /// The app left the screen (background, inactive): a running simulation pauses.
    @discardableResult
    public func enterBackground() -> SessionSnapshot {
        changed {
            if state.phase == .running {
                state.phase = .paused
                state.pausedByBackground = true
            }
            return snapshotUnlocked()
        }
    }

    /// The app is visible again: resumes what going to the background paused.
    @discardableResult
    public func enterForeground() -> SessionSnapshot {
        locked {
            if state.pausedByBackground && state.phase == .paused { state.phase = .running }
            state.pausedByBackground = false
            return snapshotUnlocked()
        }
    }

    /// One display frame at `time` (s, monotonic): when running, steps `frames` frames, which the
    /// Rust core records into the statistics' window (`renderMs`: the last frame's renderer submit
    /// time, if it drew); a blow-up or other error moves to `failed`. Not running: nothing.
    /// `refresh` false leaves the statistics' figures and `lastReport` as they were (the frame is
    /// still recorded): the app refreshes them only for the snapshots it publishes, since reading
    /// them costs more than the step's crossing.
    ///
    /// The step runs outside the session's lock, so actions from the main actor never wait
    /// for a long frame; a result that an action overtook (pause, reset, a swap, a new model)
    /// is not shown (a new model's statistics are a new window, so its frames never mix in).
    @discardableResult
    public func tick(frames: UInt32 = 1, at time: TimeInterval, renderMs: Double? = nil,
                     refresh: Bool = true) -> SessionSnapshot {
        let started: (Simulation, TimingWindow, UInt64)? = locked {
            guard state.phase == .running, let sim = simulation else { return nil }
            return (sim, statistics.windowForRecording(), generation)
        }
        guard let (sim, window, seen) = started else { return snapshot }
        let result = Result { () throws -> Double in
            if let ms = renderMs { window.recordRender(renderMs: ms) }
            return try sim.advance(frames: frames, timing: window, atSeconds: time)
        }
        return locked {
            guard generation == seen, state.phase == .running else { return snapshotUnlocked() }
            switch result {
            case .success:
                if refresh { refreshUnlocked() }
            case let .failure(error):
                state.phase = .failed(ScreenError(error))
                refreshUnlocked()
            }
            return snapshotUnlocked()
        }
    }

    /// The snapshot with the statistics and the last report read afresh (after ticks that did
    /// not refresh them).
    public func refreshedSnapshot() -> SessionSnapshot {
        locked {
            refreshUnlocked()
            return snapshotUnlocked()
        }
    }

    // MARK: internals (lock held)

    /// Runs `body` under the lock; every action goes through here, and all but the reads
    /// move `generation` on (see `tick`).
    private func locked<T>(_ body: () throws -> T) rethrows -> T {
        lock.lock()
        defer { lock.unlock() }
        return try body()
    }

    private func changed<T>(_ body: () throws -> T) rethrows -> T {
        try locked {
            generation &+= 1
            return try body()
        }
    }

    private func refreshUnlocked() {
        statistics.refresh()
        lastReport = simulation?.lastReport()
    }

    private func snapshotUnlocked() -> SessionSnapshot {
        SessionSnapshot(state: state, statistics: statistics, lastReport: lastReport)
    }

    /// Builds the simulation for the selection with the method the table names for its model,
    /// size and goal (and that method's dt); when there is none, or the library refuses it (say
    /// projective on gpu-hybrid), as picked at the auto dt. A failure leaves none and the
    /// `failed` phase.
    private func rebuild() {
        let picked = state.selection
        if let m = methods.lookup(picked.model, picked.resolution, picked.goal),
           build(picked.with(method: m), dt: m.dt, method: m, failing: false) {
            return
        }
        build(picked, dt: nil, method: nil, failing: true)
    }

    /// Builds `selection` at `dt` running `method`; on failure leaves no simulation and, when
    /// `failing`, the `failed` phase. Returns whether it was built.
    @discardableResult
    private func build(_ selection: Selection, dt: Double?, method: MethodChoice?, failing: Bool) -> Bool {
        simulation = nil
        // A new window, not a cleared one: a frame of the old simulation still in flight goes
        // into the old window.
        statistics = TimingStatistics(window: statistics.window)
        lastReport = nil
        do {
            let sim = try Simulation(config: selection.config(dt: dt))
            sim.setReportEnergy(on: false)
            simulation = sim
            state.selection = selection
            userDt = dt
            state.method = method
            state.phase = .idle
            state.nodes = sim.nodeCount()
            state.springs = sim.springCount()
            refreshDt()
            return true
        } catch {
            guard failing else { return false }
            userDt = nil
            state.method = nil
            state.phase = .failed(ScreenError(error))
            state.nodes = 0
            state.springs = 0
            refreshDt()
            return false
        }
    }

    private func resetUnlocked() {
        state.notice = nil
        state.pausedByBackground = false
        guard let sim = simulation else { return rebuild() }
        do {
            try sim.reset()
            statistics.clear()
            lastReport = nil
            state.phase = .idle
        } catch {
            rebuild()
        }
        refreshDt()
    }

    /// After every change: the time step shown, and the method only while the simulation
    /// still runs it as published.
    private func refreshDt() {
        state.dt = simulation?.dt()
        state.dtIsAuto = userDt == nil
        if let m = state.method, !state.selection.runs(m, dt: userDt) { state.method = nil }
    }
}
