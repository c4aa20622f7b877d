// The simulation screen's state machine against the real library: start, pause, reset,
// hot swaps, refused backends, lifecycle, and a blow-up recovered with the suggested dt.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class SessionTests: XCTestCase {
    static let allTests = [
        ("testBackendsAreProbedWithReasons", testBackendsAreProbedWithReasons),
        ("testStartPauseResetAndTicks", testStartPauseResetAndTicks),
        ("testTicksThatDoNotRefreshStillRecordEveryFrame", testTicksThatDoNotRefreshStillRecordEveryFrame),
        ("testSwapsKeepTheStateAndModelChangesRebuild", testSwapsKeepTheStateAndModelChangesRebuild),
        ("testUnavailableBackendIsRefusedWithItsReason", testUnavailableBackendIsRefusedWithItsReason),
        ("testBackgroundPausesAndForegroundResumes", testBackgroundPausesAndForegroundResumes),
        ("testBlowUpOffersTheSuggestedDtAndApplyingItRunsAgain", testBlowUpOffersTheSuggestedDtAndApplyingItRunsAgain),
        ("testInvalidSelectionFailsTypedAndResetRecovers", testInvalidSelectionFailsTypedAndResetRecovers),
        ("testTouchPokesThroughTheSession", testTouchPokesThroughTheSession),
        ("testTicksOnOneThreadWhileActionsArriveOnAnother", testTicksOnOneThreadWhileActionsArriveOnAnother),
        ("testProjectiveRunsSwapsItsSettingsAndRefusesGpuHybrid", testProjectiveRunsSwapsItsSettingsAndRefusesGpuHybrid),
        ("testANewModelOrSizeOpensWithTheTablesMethodForTheGoal", testANewModelOrSizeOpensWithTheTablesMethodForTheGoal),
        ("testAMethodTheLibraryRefusesOpensTheSceneAsPicked", testAMethodTheLibraryRefusesOpensTheSceneAsPicked),
    ]

    /// A method table in the study's format: two cloth sizes and the small box (no real-time method).
    static let methods = """
    { "machine": "fixture machine", "t_end": 1.0,
      "scenes": [
        { "model": "cloth", "resolution": "20x20", "nodes": 400,
          "baseline": { "integrator": "euler", "dt": 0.0003, "rms_error_m": 0.01, "max_error_m": 0.03, "com_error_m": 0.004, "realtime_factor": 9.0 },
          "accurate": { "integrator": "verlet", "dt": 0.0006, "rms_error_m": 0.012, "max_error_m": 0.04, "com_error_m": 0.005, "realtime_factor": 14.0 },
          "realtime": { "integrator": "rk4", "dt": 0.001, "rms_error_m": 0.002, "max_error_m": 0.005, "com_error_m": 0.001, "realtime_factor": 3.5 } },
        { "model": "cloth", "resolution": "50x50", "nodes": 2500,
          "baseline": { "integrator": "euler", "dt": 0.00012, "rms_error_m": 0.0365, "max_error_m": 0.11, "com_error_m": 0.0087, "realtime_factor": 0.4 },
          "accurate": { "integrator": "verlet", "dt": 0.0004, "rms_error_m": 0.012, "max_error_m": 0.04, "com_error_m": 0.005, "realtime_factor": 0.9 },
          "realtime": { "integrator": "projective", "scheme": "bdf2", "global_solve": "multigrid", "iterations": 8, "anderson": true,
                        "dt": 0.016667, "rms_error_m": 0.05, "max_error_m": 0.2, "com_error_m": 0.01, "realtime_factor": 1.6 } },
        { "model": "box", "resolution": "small", "nodes": 707,
          "baseline": { "integrator": "euler", "dt": 0.000242, "rms_error_m": 0.02, "max_error_m": 0.05, "com_error_m": 0.01, "realtime_factor": 0.3 },
          "accurate": { "integrator": "implicit", "dt": 0.001, "rms_error_m": 0.025, "max_error_m": 0.06, "com_error_m": 0.012, "realtime_factor": 0.8 },
          "realtime": null }
      ] }
    """

    override class func setUp() { initLogging(level: .error) }

    let backends = BackendOption.probe()
    var clock = 0.0

    func tick(_ s: SimulationSession, _ n: Int = 1) -> SessionSnapshot {
        var snap = s.snapshot
        for _ in 0..<n {
            clock += 1.0 / 64
            snap = s.tick(at: clock)
        }
        return snap
    }

    func testTicksThatDoNotRefreshStillRecordEveryFrame() throws {
        let s = SimulationSession(selection: .standard, backends: backends, statisticsWindow: 8, methods: .none)
        s.start()
        let first = tick(s)
        XCTAssertEqual(first.statistics.history.count, 1)
        let report = try XCTUnwrap(first.lastReport)
        // As the app's loop does between the snapshots it publishes: the frames go into the
        // window inside Rust, and the figures shown stay as they were.
        for _ in 0..<3 {
            clock += 1.0 / 64
            let snap = s.tick(at: clock, renderMs: 2.5, refresh: false)
            XCTAssertEqual(snap.statistics, first.statistics)
            XCTAssertEqual(snap.lastReport?.simTime, report.simTime)
        }
        let now = s.refreshedSnapshot()
        XCTAssertEqual(now.statistics.history.count, 4)
        XCTAssertEqual(now.statistics.fps, 64)
        XCTAssertEqual(now.statistics.renderMs?.count, 3)
        XCTAssertGreaterThan(try XCTUnwrap(now.lastReport).simTime, report.simTime)
    }

    func testBackendsAreProbedWithReasons() {
        let available = availableBackends()
        XCTAssertEqual(backends.map(\.backend), Backend.all)
        for o in backends {
            XCTAssertEqual(o.isAvailable, available.contains(o.backend), o.backend.name)
            if let why = o.unavailableReason { XCTAssertFalse(why.isEmpty, o.backend.name) }
        }
        XCTAssertTrue([Backend.serial, .threads, .paperMutex].allSatisfy { b in backends.first { $0.backend == b }!.isAvailable })
        // What the library itself says for each unavailable one.
        for o in backends where !o.isAvailable {
            do {
                _ = try Simulation(config: SceneConfig(model: .cloth, resolution: "4x4", integrator: .euler, backend: o.backend))
                XCTFail("\(o.backend.name) built")
            } catch let HookeError.GpuUnavailable(reason) {
                XCTAssertEqual(o.unavailableReason, reason)
            } catch {
                XCTFail("\(error)")
            }
        }
    }

    func testStartPauseResetAndTicks() throws {
        let s = SimulationSession(selection: .standard, backends: backends, statisticsWindow: 8, methods: .none)
        var snap = s.snapshot
        XCTAssertEqual(snap.state.phase, .idle)
        XCTAssertEqual(snap.state.selection, .standard)
        XCTAssertEqual(snap.state.nodes, 2500)
        XCTAssertEqual(snap.state.springs, 14502) // the paper's 29,004 counted once
        XCTAssertTrue(snap.state.dtIsAuto)
        let dt = try XCTUnwrap(snap.state.dt)
        XCTAssertTrue(dt > 0 && dt <= 1.0 / 60)
        XCTAssertTrue(snap.state.canStart && !snap.state.canPause)
        XCTAssertEqual(tick(s).statistics.steps, 0, "idle: a tick does not step")

        XCTAssertEqual(s.start().state.phase, .running)
        snap = tick(s, 3)
        let report = try XCTUnwrap(snap.lastReport)
        // One frame is 1/60 s of simulated time in steps of dt.
        XCTAssertEqual(Double(report.steps), (1.0 / 60 / dt).rounded(), accuracy: 1)
        XCTAssertEqual(report.simTime, 3.0 / 60, accuracy: dt / 2 + 1e-9)
        // The work line: every spring, every node but the two pins, no floor, awake.
        XCTAssertEqual(Format.work(report), "per step: 14 502 springs · 2 498 nodes · 0 floor tests · 0/1 asleep")
        XCTAssertEqual(snap.statistics.history.count, 3)
        XCTAssertEqual(snap.statistics.totalMs?.count, 3)
        XCTAssertTrue(snap.statistics.totalMs!.min > 0)
        XCTAssertTrue(snap.statistics.forceMs!.mean <= snap.statistics.totalMs!.mean)
        XCTAssertEqual(snap.statistics.fps, 64)
        XCTAssertTrue(snap.statistics.stepsPerSecond!.mean > 0)

        XCTAssertEqual(s.pause().state.phase, .paused)
        XCTAssertEqual(tick(s, 2).statistics.history.count, 3, "paused: no step")
        XCTAssertEqual(s.start().state.phase, .running)
        XCTAssertEqual(tick(s).statistics.history.count, 4)
        XCTAssertEqual(s.pause().state.canStart, true)

        snap = s.reset()
        XCTAssertEqual(snap.state.phase, .idle)
        XCTAssertNil(snap.lastReport)
        XCTAssertEqual(snap.statistics.history, [])
        let fresh = try Simulation(config: Selection.standard.config())
        XCTAssertEqual(s.withSimulation { $0.positionsBytes() }, fresh.positionsBytes())
    }

    func testSwapsKeepTheStateAndModelChangesRebuild() throws {
        let s = SimulationSession(selection: .standard, backends: backends, methods: .none)
        s.start()
        _ = tick(s, 2)
        let before = try XCTUnwrap(s.withSimulation { $0.positionsBytes() })
        var wanted = Selection.standard
        wanted.integrator = .rk4
        wanted.backend = .serial
        var snap = s.select(wanted)
        XCTAssertEqual(snap.state.selection, wanted)
        XCTAssertEqual(snap.state.phase, .running, "a hot swap keeps running")
        XCTAssertNil(snap.state.notice)
        XCTAssertEqual(s.withSimulation { $0.positionsBytes() }, before, "a hot swap keeps the state")
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, .rk4)
        XCTAssertEqual(s.withSimulation { $0.config().backend }, .serial)
        XCTAssertEqual(snap.statistics.history, [], "new timings for the new pair")
        XCTAssertTrue(tick(s).lastReport!.steps > 0)

        // A new model builds a new simulation; running stays running.
        snap = s.select(wanted.with(model: .torus))
        XCTAssertEqual(snap.state.selection.model, .torus)
        XCTAssertEqual(snap.state.selection.resolution, "small")
        XCTAssertEqual(snap.state.phase, .running)
        XCTAssertEqual(snap.state.nodes, s.withSimulation { $0.nodeCount() })
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, .rk4)
        let torusSmall = snap.state.nodes
        s.pause()
        var small = snap.state.selection
        small.resolution = "medium"
        snap = s.select(small)
        XCTAssertEqual(snap.state.phase, .idle, "a paused screen rebuilt is at rest")
        XCTAssertTrue(snap.state.nodes > torusSmall, "\(snap.state.nodes)")
    }

    func testUnavailableBackendIsRefusedWithItsReason() throws {
        let s = SimulationSession(selection: .standard, backends: backends, methods: .none)
        for o in backends where !o.isAvailable {
            var wanted = Selection.standard
            wanted.backend = o.backend
            let snap = s.select(wanted)
            XCTAssertEqual(snap.state.selection.backend, .threads)
            let notice = try XCTUnwrap(snap.state.notice)
            XCTAssertTrue(notice.contains(o.unavailableReason!), notice)
            XCTAssertEqual(snap.state.phase, .idle)
        }
        // A session asked to start on an unavailable backend falls back to threads, saying why.
        var onGpu = Selection.standard
        onGpu.backend = .gpu
        if let why = backends.first(where: { $0.backend == .gpu })?.unavailableReason {
            let g = SimulationSession(selection: onGpu, backends: backends, methods: .none)
            XCTAssertEqual(g.snapshot.state.selection.backend, .threads)
            XCTAssertTrue(g.snapshot.state.notice!.contains(why))
        }
        // A forced refusal: a backend marked unavailable by the caller is not tried.
        let marked = backends.map { $0.backend == .serial ? BackendOption(backend: .serial, unavailableReason: "test says no") : $0 }
        let m = SimulationSession(selection: .standard, backends: marked, methods: .none)
        var serial = Selection.standard
        serial.backend = .serial
        let snap = m.select(serial)
        XCTAssertEqual(snap.state.selection.backend, .threads)
        XCTAssertEqual(snap.state.notice, "serial is unavailable: test says no")
    }

    func testBackgroundPausesAndForegroundResumes() {
        let s = SimulationSession(selection: .standard, backends: backends, methods: .none)
        s.start()
        var snap = s.enterBackground()
        XCTAssertEqual(snap.state.phase, .paused)
        XCTAssertTrue(snap.state.pausedByBackground)
        XCTAssertEqual(tick(s).statistics.steps, 0)
        snap = s.enterForeground()
        XCTAssertEqual(snap.state.phase, .running)
        XCTAssertFalse(snap.state.pausedByBackground)
        // Paused by the user: coming back does not resume.
        s.pause()
        s.enterBackground()
        XCTAssertEqual(s.enterForeground().state.phase, .paused)
        // Idle stays idle.
        s.reset()
        s.enterBackground()
        XCTAssertEqual(s.enterForeground().state.phase, .idle)
    }

    func testBlowUpOffersTheSuggestedDtAndApplyingItRunsAgain() throws {
        let cloth = Selection(model: .cloth, resolution: "30x30", integrator: .euler, backend: .serial)
        let s = SimulationSession(selection: cloth, backends: backends, methods: .none)
        var snap = s.setDt(0.01)
        XCTAssertEqual(snap.state.dt!, 0.01, accuracy: 1e-9) // the library keeps dt in f32
        XCTAssertFalse(snap.state.dtIsAuto)
        s.start()
        for _ in 0..<100 where s.snapshot.state.isRunning { snap = tick(s) }
        guard case let .failed(.unstable(step, _, suggested)) = snap.state.phase else {
            return XCTFail("expected a blow-up, got \(snap.state.phase)")
        }
        XCTAssertTrue(step > 0)
        XCTAssertTrue(suggested > 0 && suggested < 0.01, "\(suggested)")
        XCTAssertEqual(snap.state.suggestedDt, suggested)
        XCTAssertFalse(snap.state.canStart, "a failed screen needs reset or the suggested dt")
        XCTAssertEqual(s.start().state.phase, snap.state.phase)
        XCTAssertTrue(snap.state.error!.description.contains("Suggested dt"))

        snap = s.applySuggestedDt()
        XCTAssertEqual(snap.state.phase, .running)
        XCTAssertEqual(snap.state.dt!, suggested, accuracy: suggested * 1e-6)
        XCTAssertFalse(snap.state.dtIsAuto)
        XCTAssertEqual(s.withSimulation { $0.dt() }, snap.state.dt)
        snap = tick(s, 30)
        XCTAssertEqual(snap.state.phase, .running, "stable at the suggested dt")
        XCTAssertEqual(snap.lastReport!.dt, suggested, accuracy: suggested * 1e-6)
        XCTAssertEqual(snap.lastReport!.simTime, 0.5, accuracy: suggested / 2 + 1e-9)
        // Applying again outside a failure does nothing.
        XCTAssertEqual(s.applySuggestedDt().state.phase, .running)
        // Back to the automatic step.
        snap = s.setDt(nil)
        XCTAssertTrue(snap.state.dtIsAuto)
        XCTAssertNotEqual(snap.state.dt, suggested)
        XCTAssertEqual(s.setDt(-1).state.notice?.hasPrefix("Invalid configuration"), true)
    }

    func testInvalidSelectionFailsTypedAndResetRecovers() {
        let bad = Selection(model: .cloth, resolution: "1x50", integrator: .euler, backend: .serial)
        let s = SimulationSession(selection: bad, backends: backends, methods: .none)
        guard case let .failed(.invalidConfig(reason)) = s.snapshot.state.phase else {
            return XCTFail("\(s.snapshot.state.phase)")
        }
        XCTAssertFalse(reason.isEmpty)
        XCTAssertNil(s.withSimulation { $0.nodeCount() })
        XCTAssertEqual(s.start().state.phase, s.snapshot.state.phase, "nothing to start")
        var good = bad
        good.resolution = "20x20"
        let snap = s.select(good)
        XCTAssertEqual(snap.state.phase, .idle)
        XCTAssertEqual(snap.state.nodes, 400)
        XCTAssertEqual(ScreenError(HookeError.GpuUnavailable(reason: "r")), .gpuUnavailable(reason: "r"))
        XCTAssertEqual(ScreenError(SelectionError.missingValue("-k")), .internal(reason: "-k: missing value"))
    }

    func testTouchPokesThroughTheSession() throws {
        var c = Selection(model: .cloth, resolution: "20x20", integrator: .euler, backend: .serial)
        c.backend = .serial
        let s = SimulationSession(selection: c, backends: backends, methods: .none)
        let planner = try XCTUnwrap(s.pokePlanner())
        let h = 1.0 / 19
        let hit = Vector3(x: 10 * h, y: 0, z: 10 * h) // node (10, 10)
        let within = planner.nodesWithin(hit)
        // Nodes (i, j) with (i-10)^2 + (j-10)^2 < (r/h)^2, r = 0.1 * sqrt(2): 21 of them.
        XCTAssertEqual(within, 21)
        let moved = s.poke(at: hit, impulse: planner.tapImpulse(at: hit), radius: planner.radius)
        XCTAssertEqual(Int(moved), within)
        XCTAssertEqual(s.poke(at: Vector3(x: 9, y: 9, z: 9), impulse: planner.tapImpulse(at: hit), radius: planner.radius), 0)
    }

    func testTicksOnOneThreadWhileActionsArriveOnAnother() {
        // As in the app: the step loop ticks on its thread while the main actor sends actions.
        let s = SimulationSession(selection: Selection(model: .cloth, resolution: "20x20", integrator: .euler,
                                                       backend: .serial), backends: backends, methods: .none)
        s.start()
        let integrators: [Integrator] = [.euler, .verlet, .rk4, .midpoint]
        DispatchQueue.concurrentPerform(iterations: 2) { t in
            for k in 0..<60 {
                if t == 0 {
                    s.tick(at: Double(k) / 64)
                } else {
                    var sel = s.snapshot.state.selection
                    sel.integrator = integrators[k % integrators.count]
                    sel.backend = k % 3 == 0 ? .threads : .serial
                    s.select(sel)
                    if k % 10 == 0 { s.pause(); s.start() }
                    if k % 25 == 0 { s.reset(); s.start() }
                }
            }
        }
        let snap = s.snapshot
        XCTAssertEqual(snap.state.phase, .running)
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, snap.state.selection.integrator)
        XCTAssertEqual(s.withSimulation { $0.config().backend }, snap.state.selection.backend)
        XCTAssertTrue(s.tick(at: 10).lastReport!.steps > 0)
    }

    func testProjectiveRunsSwapsItsSettingsAndRefusesGpuHybrid() throws {
        let picked = Selection(model: .cloth, resolution: "20x20", integrator: .projective, backend: .serial)
        let s = SimulationSession(selection: picked, backends: backends, methods: .none)
        XCTAssertEqual(try XCTUnwrap(s.snapshot.state.dt), 1.0 / 60, accuracy: 1e-8, "auto dt: one display frame")
        s.start()
        var snap = tick(s)
        let r = try XCTUnwrap(snap.lastReport)
        XCTAssertEqual(r.steps, 1)
        XCTAssertEqual(r.iterations, 20) // the default TR-BDF2: 10 in each of its two stages
        XCTAssertTrue(r.realtimeFactor > 0, "\(r)")
        let factor = try XCTUnwrap(snap.statistics.realtimeFactor)
        XCTAssertEqual(factor, r.realtimeFactor, accuracy: 1e-9 * factor, "one frame: the report's own factor")
        // New settings swap in place, keeping the state.
        let before = s.withSimulation { $0.positionsBytes() }
        var wanted = snap.state.selection
        wanted.scheme = .midpoint
        wanted.iterations = 5
        snap = s.select(wanted)
        XCTAssertNil(snap.state.notice)
        XCTAssertEqual(snap.state.selection, wanted)
        XCTAssertEqual(s.withSimulation { $0.positionsBytes() }, before)
        XCTAssertEqual(s.withSimulation { $0.config().scheme }, .midpoint)
        XCTAssertEqual(tick(s).lastReport?.iterations, 5)
        // Multigrid on a box, and projective on gpu-hybrid, are refused with the library's reason.
        var box = Selection(model: .box, resolution: "small", integrator: .projective, backend: .serial)
        box.globalSolve = .multigrid
        let refused = SimulationSession(selection: box, backends: backends, methods: .none)
        guard case let .failed(.invalidConfig(reason)) = refused.snapshot.state.phase else {
            return XCTFail("\(refused.snapshot.state.phase)")
        }
        XCTAssertTrue(reason.contains("global_solve"), reason)
        var hybrid = wanted
        hybrid.backend = .gpuHybrid
        snap = s.select(hybrid)
        XCTAssertNotNil(snap.state.notice)
        XCTAssertEqual(snap.state.selection.backend, .serial)
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, .projective)
        if backends.first(where: { $0.backend == .gpuHybrid })!.isAvailable {
            XCTAssertTrue(snap.state.notice!.contains("gpu-hybrid"), snap.state.notice!)
        }
    }

    func testANewModelOrSizeOpensWithTheTablesMethodForTheGoal() throws {
        let table = try MethodTable.fromJson(json: SessionTests.methods)
        let realtime = try table.recommended(model: .cloth, resolution: "50x50", goal: .realTime)
        var picked = Selection.standard
        picked.backend = .serial
        let s = SimulationSession(selection: picked, backends: backends, methods: .of(table))
        // The first scene opens with the table's real-time method for cloth 50x50, at its dt.
        var snap = s.snapshot
        XCTAssertEqual(snap.state.selection.integrator, .projective)
        XCTAssertEqual(snap.state.selection.globalSolve, .multigrid)
        XCTAssertEqual(snap.state.selection.iterations, 8)
        XCTAssertEqual(snap.state.method, realtime)
        XCTAssertFalse(snap.state.dtIsAuto)
        XCTAssertEqual(s.withSimulation { $0.config().dt }, 0.016667)
        s.start()
        let r = try XCTUnwrap(tick(s).lastReport)
        XCTAssertTrue(r.iterations == 8 && r.linearIterations > 0 && r.realtimeFactor > 0, "\(r)")
        // Another goal swaps its method in, keeping the state and the phase.
        let before = s.withSimulation { $0.positionsBytes() }
        var wanted = s.snapshot.state.selection
        wanted.goal = .accurate
        snap = s.select(wanted)
        XCTAssertEqual(snap.state.phase, .running)
        XCTAssertEqual(s.withSimulation { $0.positionsBytes() }, before)
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, .verlet)
        XCTAssertEqual(snap.state.selection.goal, .accurate)
        XCTAssertEqual(snap.state.method?.integrator, .verlet)
        XCTAssertEqual(try XCTUnwrap(snap.state.dt), 0.0004, accuracy: 1e-9)
        // Picked by hand: the published errors no longer describe the run, and the method's dt
        // (its integrator's) goes back to auto.
        wanted = snap.state.selection
        wanted.integrator = .rk4
        snap = s.select(wanted)
        XCTAssertNil(snap.state.method)
        XCTAssertTrue(snap.state.dtIsAuto)
        XCTAssertNil(s.withSimulation { $0.config().dt } ?? nil)
        // A new model opens with its method (the small box, exact) ...
        snap = s.select(snap.state.selection.with(model: .box))
        XCTAssertEqual(snap.state.selection.integrator, .implicit)
        XCTAssertEqual(snap.state.method?.exactSize, true)
        // ... and a size the table lacks with the nearest one's.
        wanted = snap.state.selection
        wanted.resolution = "large"
        snap = s.select(wanted)
        XCTAssertTrue(snap.state.nodes > 2000)
        XCTAssertEqual(snap.state.method?.resolution, "small")
        XCTAssertEqual(snap.state.method?.exactSize, false)
        // No box method runs in real time: the faster one, marked as not meeting the goal.
        wanted = snap.state.selection
        wanted.goal = .realTime
        snap = s.select(wanted)
        XCTAssertEqual(snap.state.method?.goalMet, false)
        // A model the table lacks keeps the picked integrator, with no method shown.
        snap = s.select(snap.state.selection.with(model: .torus))
        XCTAssertNil(snap.state.method)
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, .implicit)
        XCTAssertTrue(snap.state.dtIsAuto)
    }

    func testAMethodTheLibraryRefusesOpensTheSceneAsPicked() throws {
        // A step so small that a frame would take millions: the library refuses it.
        let table = try MethodTable.fromJson(json: SessionTests.methods.replacingOccurrences(of: "\"dt\": 0.016667", with: "\"dt\": 1e-9"))
        var picked = Selection.standard
        picked.backend = .serial
        let s = SimulationSession(selection: picked, backends: backends, methods: .of(table))
        let snap = s.snapshot
        XCTAssertEqual(snap.state.phase, .idle)
        XCTAssertNil(snap.state.method)
        XCTAssertEqual(snap.state.selection, picked)
        XCTAssertTrue(snap.state.dtIsAuto)
        XCTAssertEqual(s.withSimulation { $0.config().integrator }, .euler)
    }
}
