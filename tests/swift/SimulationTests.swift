// Long: every exported capability has its case here, one to one with tests/kotlin/SimulationTest.kt.
// The generated Swift bindings (module Hooke) against the release library, with XCTest on Linux.
// The same cases as tests/kotlin/SimulationTest.kt. Run by tests/swift/run.sh (make test-swift).
import Foundation
import Hooke
import XCTest

func config(_ model: ModelKind, _ resolution: String, _ integrator: Integrator = .euler,
            _ backend: Backend = .serial) -> SceneConfig {
    SceneConfig(model: model, resolution: resolution, integrator: integrator, backend: backend)
}

/// Little-endian f32 bytes as floats.
func floats(_ data: Data) -> [Float] {
    data.withUnsafeBytes { raw in
        (0..<raw.count / 4).map { Float(bitPattern: UInt32(littleEndian: raw.loadUnaligned(fromByteOffset: 4 * $0, as: UInt32.self))) }
    }
}

/// Little-endian u32 bytes as integers.
func u32s(_ data: Data) -> [UInt32] {
    data.withUnsafeBytes { raw in
        (0..<raw.count / 4).map { UInt32(littleEndian: raw.loadUnaligned(fromByteOffset: 4 * $0, as: UInt32.self)) }
    }
}

let models: [(ModelKind, String)] = [(.cloth, "12x10"), (.box, "small"), (.sphere, "small"), (.torus, "small"), (.drop, "400")]
let integrators: [Integrator] = [.euler, .midpoint, .rk4, .verlet, .implicit, .projective]

/// A method table in the study's format (a fixture: the tests do not depend on the built-in one).
let methodsFixture = """
{ "generated_by": "fixture", "machine": "fixture machine", "threads": 2, "t_end": 1.0,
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

/// The error `body` throws, failing the test when it throws none or another type.
func hookeError(_ what: String, _ body: () throws -> Void) -> HookeError? {
    do {
        try body()
        XCTFail("\(what): no error")
    } catch let e as HookeError {
        return e
    } catch {
        XCTFail("\(what): \(error) is not a HookeError")
    }
    return nil
}

extension Backend {
    var isGpuBackend: Bool { self == .gpu || self == .gpuHybrid }
}

/// Whether the GPU backends run here; under CI=true (lavapipe installed) they must.
func gpuAvailable() -> Bool {
    let have = availableBackends().contains(.gpu)
    if !have && ProcessInfo.processInfo.environment["CI"] == "true" {
        XCTFail("CI=true and no GPU adapter (install lavapipe)")
    }
    return have
}

/// A big-endian u32 at `offset` of `data`.
func bigEndianU32(_ data: Data, _ offset: Int) -> UInt32 {
    data.subdata(in: offset..<offset + 4).reduce(0) { $0 << 8 | UInt32($1) }
}

func assertInvalidConfig(_ what: String, _ body: () throws -> Void) {
    guard let e = hookeError(what, body) else { return }
    guard case let .InvalidConfig(reason) = e else { return XCTFail("\(what): \(e) is not InvalidConfig") }
    XCTAssertFalse(reason.isEmpty, what)
}

final class SimulationTests: XCTestCase {
    static let allTests = [
        ("testEveryModelIntegratorAndBackendSteps", testEveryModelIntegratorAndBackendSteps),
        ("testBytesDecodeToNodesAndValidTriangles", testBytesDecodeToNodesAndValidTriangles),
        ("testHotSwapsKeepTheState", testHotSwapsKeepTheState),
        ("testProjectiveReportsItsIterationsHotSwapsAndRefusesBadSettings", testProjectiveReportsItsIterationsHotSwapsAndRefusesBadSettings),
        ("testTheMethodTableNamesAMethodPerGoalAndTheNearestSize", testTheMethodTableNamesAMethodPerGoalAndTheNearestSize),
        ("testFramesAdvanceTheFrameTime", testFramesAdvanceTheFrameTime),
        ("testParameterChangesAndPokesKeepTheState", testParameterChangesAndPokesKeepTheState),
        ("testHostileConfigsAreTypedErrors", testHostileConfigsAreTypedErrors),
        ("testGpuBackendsMatchSerialAndHotSwapBothWays", testGpuBackendsMatchSerialAndHotSwapBothWays),
        ("testRendererDrawsPngsPicksAndRefusesOtherPlatformsSurfaces", testRendererDrawsPngsPicksAndRefusesOtherPlatformsSurfaces),
        ("testTooLargeAStepIsUnstableWithASuggestion", testTooLargeAStepIsUnstableWithASuggestion),
        ("testReleasingTheLastReferenceFreesIt", testReleasingTheLastReferenceFreesIt),
        ("testTwoThreadsShareOneSimulation", testTwoThreadsShareOneSimulation),
        ("testARestingBodySleepsCostsNothingAndAPokeWakesIt", testARestingBodySleepsCostsNothingAndAPokeWakesIt),
    ]

    override class func setUp() {
        initLogging(level: .warn)
        initLogging(level: .warn) // a second call only sets the level
    }

    func testEveryModelIntegratorAndBackendSteps() throws {
        let backends = availableBackends()
        XCTAssertTrue([.serial, .threads, .paperMutex].allSatisfy(backends.contains))
        XCTAssertEqual(gpuAvailable(), [.gpu, .gpuHybrid].allSatisfy(backends.contains))
        for (model, res) in models {
            for integrator in integrators {
                for backend in backends {
                    if backend == .gpu && integrator == .implicit {
                        // No device program for implicit Euler: a typed refusal naming the pair.
                        let e = hookeError("implicit on gpu") { _ = try Simulation(config: config(model, res, integrator, backend)) }
                        guard case let .InvalidConfig(reason)? = e else { return XCTFail("\(String(describing: e))") }
                        XCTAssertTrue(reason.contains("implicit") && reason.contains("gpu"), reason)
                        continue
                    }
                    if integrator == .projective && backend.isGpuBackend {
                        // gpu-hybrid's device work is a force evaluation projective never makes; the
                        // device has no direct solve (the default). Typed refusals naming the pair.
                        let e = hookeError("projective on \(backend)") { _ = try Simulation(config: config(model, res, integrator, backend)) }
                        guard case let .InvalidConfig(reason)? = e else { return XCTFail("\(String(describing: e))") }
                        XCTAssertTrue(reason.contains("projective") && reason.contains(backend == .gpu ? "direct" : "gpu-hybrid"), reason)
                        continue
                    }
                    let sim = try Simulation(config: config(model, res, integrator, backend))
                    let r = try sim.step(frames: 1)
                    let what = "\(model) \(res) \(integrator) \(backend): \(r)"
                    XCTAssertTrue(r.steps > 0 && r.simTime > 0 && r.energy.isFinite, what)
                    // On gpu the passes run back to back on the device: no force/integrate split (NaN).
                    let split = backend == .gpu ? r.forceMs.isNaN && r.integrateMs.isNaN : r.forceMs >= 0 && r.integrateMs >= 0
                    XCTAssertTrue(r.totalMs > 0 && split && r.stepsPerSecond > 0 && r.realtimeFactor > 0, what)
                    // Projective reports its iterations (by default TR-BDF2's 10 in each of two stages); the explicit integrators have none.
                    if integrator == .projective { XCTAssertEqual(r.iterations, 20, what) }
                    if integrator != .projective && integrator != .implicit { XCTAssertEqual(r.iterations, 0, what) }
                    XCTAssertTrue(floats(sim.positionsBytes()).allSatisfy { $0.isFinite }, what)
                    XCTAssertEqual(sim.config().integrator, integrator)
                }
            }
        }
    }

    func testBytesDecodeToNodesAndValidTriangles() throws {
        for (model, res) in models {
            let sim = try Simulation(config: config(model, res))
            let n = Int(sim.nodeCount())
            XCTAssertEqual(floats(sim.positionsBytes()).count, 3 * n, "\(model)")
            let tri = u32s(sim.triangleIndicesBytes())
            XCTAssertEqual(tri.count, 3 * Int(sim.triangleCount()), "\(model)")
            XCTAssertTrue(!tri.isEmpty && tri.allSatisfy { Int($0) < n }, "\(model)")
            XCTAssertTrue(sim.springCount() > 0)
        }
        // The cloth starts flat: node (i, j) at (i h, 0, j h), h = 1/(W-1).
        let sim = try Simulation(config: config(.cloth, "12x10"))
        let pos = floats(sim.positionsBytes())
        let h: Float = 1.0 / 11
        XCTAssertEqual(sim.nodeCount(), 120)
        XCTAssertEqual(pos[3 * (2 * 12 + 5)], 5 * h, accuracy: 1e-6)
        XCTAssertEqual(pos[3 * (2 * 12 + 5) + 1], 0)
        XCTAssertEqual(pos[3 * (2 * 12 + 5) + 2], 2 * h, accuracy: 1e-6)
    }

    func testHotSwapsKeepTheState() throws {
        let sim = try Simulation(config: config(.cloth, "16x16"))
        _ = try sim.step(frames: 3)
        for backend in availableBackends() {
            let before = sim.positionsBytes()
            try sim.setBackend(backend: backend)
            XCTAssertEqual(before, sim.positionsBytes(), "\(backend)")
            XCTAssertEqual(sim.config().backend, backend)
            _ = try sim.step(frames: 1)
        }
        try sim.setBackend(backend: .serial) // projective does not run on gpu-hybrid, listed last
        for integrator in integrators {
            let before = sim.positionsBytes()
            let time = try sim.step(frames: 0).simTime
            try sim.setIntegrator(integrator: integrator)
            XCTAssertEqual(before, sim.positionsBytes(), "\(integrator)")
            XCTAssertEqual(time, try sim.step(frames: 0).simTime)
            _ = try sim.step(frames: 1)
        }
        try sim.reset()
        XCTAssertEqual(try Simulation(config: config(.cloth, "16x16")).positionsBytes(), sim.positionsBytes())
        XCTAssertEqual(try sim.step(frames: 0).simTime, 0)
    }

    func testProjectiveReportsItsIterationsHotSwapsAndRefusesBadSettings() throws {
        let sim = try Simulation(config: config(.cloth, "20x20", .projective))
        XCTAssertEqual(sim.dt(), 1.0 / 60, accuracy: 1e-8) // auto dt: one display frame
        let r = try sim.step(frames: 2)
        XCTAssertEqual(r.steps, 2)
        XCTAssertEqual(r.iterations, 20) // TR-BDF2: 10 in each of its two stages
        XCTAssertEqual(r.linearIterations, 0) // the direct solve has no inner iterations
        // Simulated seconds per wall second of the stepping.
        XCTAssertEqual(r.realtimeFactor, r.dt / (r.totalMs * 1e-3), accuracy: 1e-9 * r.realtimeFactor)
        XCTAssertEqual(try sim.step(frames: 0).realtimeFactor, 0)
        try sim.setProjective(scheme: .midpoint, globalSolve: .chebyshev, iterations: 6, anderson: nil)
        let c = try sim.step(frames: 1)
        XCTAssertTrue(c.iterations == 6 && c.linearIterations > 0 && c.realtimeFactor > 0, "\(c)")
        XCTAssertEqual(sim.config().globalSolve, .chebyshev)
        // Refused settings name the field and change nothing.
        let kept = sim.config()
        let e = hookeError("0 iterations") { try sim.setProjective(scheme: nil, globalSolve: nil, iterations: 0, anderson: nil) }
        guard case let .InvalidConfig(reason)? = e else { return XCTFail("\(String(describing: e))") }
        XCTAssertTrue(reason.contains("iterations"), reason)
        assertInvalidConfig("100001 iterations") { try sim.setProjective(scheme: nil, globalSolve: nil, iterations: 100_001, anderson: nil) }
        XCTAssertEqual(sim.config(), kept)

        // Hot swaps to and from projective keep positions and time.
        let body = try Simulation(config: config(.box, "small"))
        _ = try body.step(frames: 3)
        for integrator in [Integrator.projective, .rk4, .projective, .euler] {
            let before = body.positionsBytes()
            let time = try body.step(frames: 0).simTime
            try body.setIntegrator(integrator: integrator)
            XCTAssertEqual(before, body.positionsBytes(), "\(integrator)")
            XCTAssertEqual(time, try body.step(frames: 0).simTime)
            let r = try body.step(frames: 1)
            XCTAssertTrue(r.simTime > time, "\(integrator): \(r)")
            XCTAssertEqual(integrator == .projective, r.iterations > 0, "\(integrator): \(r)")
        }
        let multigrid = hookeError("multigrid on a box") { try body.setProjective(scheme: nil, globalSolve: .multigrid, iterations: nil, anderson: nil) }
        guard case let .InvalidConfig(why)? = multigrid else { return XCTFail("\(String(describing: multigrid))") }
        XCTAssertTrue(why.contains("global_solve") && why.contains("multigrid"), why)
        var bad = config(.box, "small", .projective)
        bad.globalSolve = .multigrid
        assertInvalidConfig("multigrid box") { _ = try Simulation(config: bad) }
        bad.globalSolve = nil
        bad.iterations = 0
        assertInvalidConfig("0 iterations") { _ = try Simulation(config: bad) }

        // A bad pair: projective on gpu-hybrid is refused by name (GPU unavailable without an adapter).
        let hybrid = config(.cloth, "10x10", .projective, .gpuHybrid)
        let refused = hookeError("projective on gpu-hybrid") { _ = try Simulation(config: hybrid) }
        if gpuAvailable() {
            guard case let .InvalidConfig(reason)? = refused else { return XCTFail("\(String(describing: refused))") }
            XCTAssertTrue(reason.contains("projective") && reason.contains("gpu-hybrid"), reason)
        } else {
            guard case .GpuUnavailable? = refused else { return XCTFail("\(String(describing: refused))") }
        }
    }

    func testTheMethodTableNamesAMethodPerGoalAndTheNearestSize() throws {
        let table = try MethodTable.fromJson(json: methodsFixture)
        XCTAssertEqual(table.machine(), "fixture machine")
        XCTAssertEqual(try table.recommended(model: .cloth, resolution: "20x20", goal: .accurate).tEnd, 1.0)
        XCTAssertEqual(table.resolutions(model: .cloth), ["20x20", "50x50"])
        let accurate = try table.recommended(model: .cloth, resolution: "50x50", goal: .accurate)
        XCTAssertEqual(accurate.integrator, .verlet)
        XCTAssertTrue(accurate.exactSize && accurate.goalMet)
        XCTAssertEqual(accurate.rmsErrorM, 0.012)
        let realtime = try table.recommended(model: .cloth, resolution: "50x50", goal: .realTime)
        XCTAssertEqual(realtime.integrator, .projective)
        XCTAssertEqual(realtime.scheme, .bdf2)
        XCTAssertEqual(realtime.globalSolve, .multigrid)
        XCTAssertEqual(realtime.iterations, 8)
        XCTAssertEqual(realtime.realtimeFactor, 1.6)
        // 30x30 (900 nodes) is not listed: 20x20 (400) is nearer than 50x50 (2500).
        let near = try table.recommended(model: .cloth, resolution: "30x30", goal: .realTime)
        XCTAssertEqual(near.resolution, "20x20")
        XCTAssertTrue(!near.exactSize && near.goalMet)
        XCTAssertEqual(near.integrator, .rk4)
        // Nothing runs in real time for the box: the faster of the others, said so.
        let box = try table.recommended(model: .box, resolution: "large", goal: .realTime)
        XCTAssertTrue(!box.exactSize && !box.goalMet)
        XCTAssertEqual(box.integrator, .implicit)
        // Typed errors: a resolution the model cannot have, a model the table lacks, bad JSON.
        assertInvalidConfig("box huge") { _ = try table.recommended(model: .box, resolution: "huge", goal: .accurate) }
        let none = hookeError("torus") { _ = try table.recommended(model: .torus, resolution: "small", goal: .accurate) }
        guard case .NoMethod? = none else { return XCTFail("\(String(describing: none))") }
        let bad = hookeError("rk5") { _ = try MethodTable.fromJson(json: methodsFixture.replacingOccurrences(of: "\"rk4\"", with: "\"rk5\"")) }
        guard case let .InvalidConfig(reason)? = bad else { return XCTFail("\(String(describing: bad))") }
        XCTAssertTrue(reason.contains("integrator"), reason)
        // The built-in table (the published studies) answers for every model, at its exact sizes.
        let builtIn = try recommendedMethod(model: .cloth, resolution: "50x50", goal: .accurate)
        XCTAssertTrue(builtIn.exactSize && builtIn.goalMet && builtIn.rmsErrorM > 0, "\(builtIn)")
        for model in [ModelKind.cloth, .box, .sphere, .torus, .drop] {
            let r = try recommendedMethod(model: model, resolution: "", goal: .realTime)
            XCTAssertTrue(r.dt > 0 && r.realtimeFactor > 0, "\(model): \(r)")
        }
        // A choice applied to a config runs it, at the choice's dt.
        let applied = applyMethod(config: config(.cloth, "30x30"), choice: realtime)
        XCTAssertEqual(applied.integrator, .projective)
        XCTAssertEqual(applied.globalSolve, .multigrid)
        let sim = try Simulation(config: applied)
        XCTAssertEqual(sim.dt(), realtime.dt, accuracy: 1e-8) // dt is kept in f32
        let r = try sim.step(frames: 1)
        XCTAssertTrue(r.iterations == 8 && r.linearIterations > 0, "\(r)")
    }

    func testFramesAdvanceTheFrameTime() throws {
        var c = config(.cloth, "10x10")
        c.dt = 1e-3
        let sim = try Simulation(config: c)
        var steps: UInt32 = 0
        for _ in 0..<6 { steps += try sim.step(frames: 1).steps }
        XCTAssertEqual(steps, 100) // 0.1 s in steps of 1 ms
        XCTAssertEqual(sim.dt(), 1e-3, accuracy: 1e-9)
        XCTAssertTrue(try sim.step(frames: 0).energy.isFinite)
        sim.setReportEnergy(on: false)
        XCTAssertTrue(try sim.step(frames: 1).energy.isNaN)
        try sim.setDt(dt: nil)
        XCTAssertTrue(sim.dt() > 0 && sim.dt() <= 1.0 / 60)

        var b = config(.box, "small")
        b.frameTime = 0.01
        let body = try Simulation(config: b)
        // Simulated time is kept within half a step of frames x frame time.
        XCTAssertEqual(try body.step(frames: 5).simTime, 0.05, accuracy: body.dt() / 2 + 1e-9)
        XCTAssertEqual(try body.step(frames: 45).simTime, 0.5, accuracy: body.dt() / 2 + 1e-9)
    }

    func testParameterChangesAndPokesKeepTheState() throws {
        let sim = try Simulation(config: config(.torus, "small"))
        _ = try sim.step(frames: 2)
        let before = sim.positionsBytes()
        try sim.setStiffnessScale(scale: 3)
        try sim.setDamping(damping: 2e-3)
        try sim.setDrag(drag: 0.2)
        try sim.setGravity(x: 0, y: -1.62, z: 0)
        XCTAssertEqual(before, sim.positionsBytes())
        XCTAssertEqual(sim.config().stiffness ?? 0, 6.0e4, accuracy: 1e-6)
        XCTAssertEqual(sim.config().gravity, Vector3(x: 0, y: -1.62, z: 0))
        _ = try sim.step(frames: 2)
        assertInvalidConfig("stiffness scale NaN") { try sim.setStiffnessScale(scale: .nan) }
        assertInvalidConfig("damping -1") { try sim.setDamping(damping: -1) }
        assertInvalidConfig("drag inf") { try sim.setDrag(drag: .infinity) }
        assertInvalidConfig("gravity NaN") { try sim.setGravity(x: 0, y: .nan, z: 0) }

        var c = config(.cloth, "20x20")
        c.gravity = Vector3(x: 0, y: 0, z: 0)
        let cloth = try Simulation(config: c)
        let e0 = try cloth.step(frames: 0).energy
        let moved = try cloth.poke(x: 0.5, y: 0, z: 0.5, radius: 0.2, impulseX: 0, impulseY: 1e-3, impulseZ: 0)
        XCTAssertTrue(moved > 10, "\(moved)")
        XCTAssertTrue(try cloth.step(frames: 1).energy > e0)
        XCTAssertEqual(try cloth.poke(x: 5, y: 5, z: 5, radius: 0.1, impulseX: 0, impulseY: 1, impulseZ: 0), 0)
        assertInvalidConfig("radius -1") { _ = try cloth.poke(x: 0, y: 0, z: 0, radius: -1, impulseX: 0, impulseY: 1, impulseZ: 0) }
        assertInvalidConfig("x NaN") { _ = try cloth.poke(x: .nan, y: 0, z: 0, radius: 0.1, impulseX: 0, impulseY: 1, impulseZ: 0) }
    }

    func testARestingBodySleepsCostsNothingAndAPokeWakesIt() throws {
        var c = config(.box, "small")
        c.reportEnergy = false
        let sim = try Simulation(config: c)
        let n = UInt64(sim.nodeCount())
        let moving = try sim.step(frames: 1)
        XCTAssertEqual(moving.nodesIntegrated, n)
        XCTAssertEqual(moving.collisionTests, n)
        XCTAssertEqual(moving.springsEvaluated, sim.springCount())
        XCTAssertEqual(moving.bodies, 1)
        var frames = 0
        while try sim.step(frames: 1).sleepingBodies == 0 {
            frames += 1
            XCTAssertLessThan(frames, 900, "no rest")
            if frames >= 900 { return }
        }
        let asleep = try sim.step(frames: 10)
        XCTAssertEqual(asleep.springsEvaluated, 0)
        XCTAssertEqual(asleep.nodesIntegrated, 0)
        let pos = floats(sim.positionsBytes())
        let top = (0..<Int(sim.nodeCount())).max { pos[3 * $0 + 1] < pos[3 * $1 + 1] }!
        let moved = try sim.poke(x: Double(pos[3 * top]), y: Double(pos[3 * top + 1]), z: Double(pos[3 * top + 2]),
                                 radius: 0.05, impulseX: 0, impulseY: -1e-2, impulseZ: 0)
        XCTAssertGreaterThan(moved, 0)
        let woken = try sim.step(frames: 1)
        XCTAssertEqual(woken.sleepingBodies, 0)
        XCTAssertEqual(woken.nodesIntegrated, n)
    }

    func testHostileConfigsAreTypedErrors() throws {
        let cloth = config(.cloth, "10x10")
        func with(_ base: SceneConfig, _ change: (inout SceneConfig) -> Void) -> SceneConfig {
            var c = base
            change(&c)
            return c
        }
        let bad: [SceneConfig] = [
            config(.cloth, "0x0"), config(.cloth, "1x50"), config(.cloth, "-5x5"), config(.cloth, "NaNxNaN"),
            config(.cloth, "50"), config(.cloth, "99999999x99999999"), config(.cloth, "100000x100000"),
            config(.cloth, "18446744073709551616x2"), config(.box, "huge"), config(.sphere, "0"), config(.torus, "-1"),
            config(.drop, "0"), config(.drop, "-3858"), config(.drop, "999999999999"), config(.drop, "3858.5"),
            with(cloth) { $0.stiffness = .nan }, with(cloth) { $0.stiffness = -50 }, with(cloth) { $0.stiffness = 0 },
            with(cloth) { $0.stiffness = 1e30 }, with(config(.box, "small")) { $0.stiffness = .nan },
            with(cloth) { $0.damping = -1 }, with(cloth) { $0.damping = .nan }, with(cloth) { $0.density = 0 },
            with(config(.sphere, "small")) { $0.density = -200 }, with(cloth) { $0.drag = .infinity },
            with(config(.box, "small")) { $0.gravity = Vector3(x: 0, y: .nan, z: 0) },
            with(cloth) { $0.dt = -1e-3 }, with(cloth) { $0.dt = 0 }, with(cloth) { $0.dt = .nan },
            with(cloth) { $0.dt = 1e-300 }, with(cloth) { $0.dt = 1e-12 }, with(cloth) { $0.frameTime = 0 },
            with(cloth) { $0.frameTime = -1 }, with(cloth) { $0.frameTime = .infinity },
            with(cloth) { $0.backend = .threads; $0.threads = 0 },
            with(cloth) { $0.backend = .paperMutex; $0.threads = 100_000 },
        ]
        for c in bad {
            assertInvalidConfig("\(c)") { _ = try Simulation(config: c) }
        }
        let sim = try Simulation(config: cloth)
        for dt in [-1.0, 0, .nan, .infinity, 1e-12] {
            assertInvalidConfig("dt \(dt)") { try sim.setDt(dt: dt) }
        }
        assertInvalidConfig("step(UInt32.max)") { _ = try sim.step(frames: .max) }
        _ = try sim.step(frames: 1) // still usable
    }

    func testGpuBackendsMatchSerialAndHotSwapBothWays() throws {
        guard gpuAvailable() else {
            // No adapter: typed refusals, and the running backend is kept.
            for backend in [Backend.gpu, .gpuHybrid] {
                let e = hookeError("\(backend)") { _ = try Simulation(config: config(.cloth, "10x10", .euler, backend)) }
                guard case let .GpuUnavailable(reason)? = e else { return XCTFail("\(String(describing: e))") }
                XCTAssertFalse(reason.isEmpty)
                let sim = try Simulation(config: config(.cloth, "10x10"))
                let swap = hookeError("swap to \(backend)") { try sim.setBackend(backend: backend) }
                guard case .GpuUnavailable? = swap else { return XCTFail("\(String(describing: swap))") }
                XCTAssertEqual(sim.config().backend, .serial)
                _ = try sim.step(frames: 1)
            }
            let e = hookeError("Renderer()") { _ = try Renderer() }
            guard case .GpuUnavailable? = e else { return XCTFail("\(String(describing: e))") }
            return
        }
        // The same steps on the GPU land within f32 round-off of serial.
        for integrator in [Integrator.euler, .rk4, .verlet] {
            let serial = try Simulation(config: config(.cloth, "16x16", integrator))
            _ = try serial.step(frames: 5)
            let want = floats(serial.positionsBytes())
            for backend in [Backend.gpu, .gpuHybrid] {
                let sim = try Simulation(config: config(.cloth, "16x16", integrator, backend))
                _ = try sim.step(frames: 5)
                let got = floats(sim.positionsBytes())
                let worst = zip(got, want).map { abs($0 - $1) }.max() ?? .infinity
                XCTAssertTrue(worst < 1e-4, "\(integrator) \(backend): off by \(worst) m")
            }
        }
        // CPU -> gpu -> CPU -> gpu-hybrid -> gpu -> CPU: every swap keeps positions and time, every leg steps.
        let sim = try Simulation(config: config(.box, "small", .verlet))
        _ = try sim.step(frames: 2)
        for backend in [Backend.gpu, .threads, .gpuHybrid, .gpu, .serial] {
            let before = sim.positionsBytes()
            let time = try sim.step(frames: 0).simTime
            try sim.setBackend(backend: backend)
            XCTAssertEqual(before, sim.positionsBytes(), "\(backend)")
            XCTAssertEqual(time, try sim.step(frames: 0).simTime)
            XCTAssertTrue(try sim.step(frames: 2).simTime > time, "\(backend)")
        }
        try sim.setBackend(backend: .gpu)
        assertInvalidConfig("implicit on gpu") { try sim.setIntegrator(integrator: .implicit) }
        XCTAssertEqual(sim.config().integrator, .verlet)
        try sim.setIntegrator(integrator: .midpoint)
        try sim.setDrag(drag: 0.2)
        XCTAssertTrue(try sim.poke(x: 0, y: 0.5, z: 0, radius: 10, impulseX: 0, impulseY: 1e-3, impulseZ: 0) > 0)
        _ = try sim.step(frames: 1)
        try sim.reset()
        XCTAssertEqual(try sim.step(frames: 0).simTime, 0)
        try sim.setBackend(backend: .serial)
        try sim.setIntegrator(integrator: .implicit)
        assertInvalidConfig("gpu with implicit") { try sim.setBackend(backend: .gpu) }
        XCTAssertEqual(sim.config().backend, .serial)
    }

    func testRendererDrawsPngsPicksAndRefusesOtherPlatformsSurfaces() throws {
        guard gpuAvailable() else { return } // the test above checks the refusal
        let renderer = try Renderer()
        assertInvalidConfig("android window on Linux") { try renderer.attachAndroidWindow(window: 0x1000, width: 64, height: 64) }
        assertInvalidConfig("metal layer on Linux") { try renderer.attachMetalLayer(layer: 0x1000, width: 64, height: 64) }
        assertInvalidConfig("zero width") { try renderer.resize(width: 0, height: 10) }
        renderer.detach()
        for backend in [Backend.serial, .gpu] {
            let sim = try Simulation(config: config(.sphere, "small", .verlet, backend))
            _ = try sim.step(frames: 10)
            XCTAssertEqual(try renderer.render(simulation: sim), 0, "no surface attached: nothing drawn")
            let png = try renderer.renderPng(simulation: sim, width: 160, height: 120)
            XCTAssertEqual(Array(png.prefix(8)), [0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A], "PNG signature")
            XCTAssertEqual(String(decoding: png.subdata(in: 12..<16), as: UTF8.self), "IHDR")
            XCTAssertEqual(bigEndianU32(png, 16), 160, "IHDR width")
            XCTAssertEqual(bigEndianU32(png, 20), 120, "IHDR height")
            XCTAssertEqual(png[24], 8, "bit depth")
            XCTAssertEqual(png[25], 6, "colour type RGBA")
            XCTAssertEqual(String(decoding: png.suffix(8).prefix(4), as: UTF8.self), "IEND")
            // The sphere is the camera's target: a touch mid-frame lands on it, a corner misses.
            guard let hit = renderer.pick(simulation: sim, x: 80, y: 60) else { return XCTFail("\(backend): missed the sphere") }
            XCTAssertTrue(try sim.poke(x: hit.x, y: hit.y, z: hit.z, radius: 0.05, impulseX: 0, impulseY: 1e-3, impulseZ: 0) > 0)
            XCTAssertNil(renderer.pick(simulation: sim, x: 1, y: 1))
            XCTAssertTrue(try renderer.renderOffscreen(simulation: sim, width: 160, height: 120) > 0)
        }
        let pose = renderer.camera()
        renderer.orbit(dYaw: 0.4, dPitch: -0.2)
        renderer.zoom(factor: 0.5)
        XCTAssertEqual(renderer.camera().distance, pose.distance / 2, accuracy: 1e-9)
        renderer.resetCamera()
        _ = try renderer.renderPng(simulation: try Simulation(config: config(.sphere, "small")), width: 8, height: 8)
        XCTAssertEqual(renderer.camera(), pose)
    }

    func testTooLargeAStepIsUnstableWithASuggestion() throws {
        var c = config(.cloth, "30x30")
        c.dt = 0.01
        let sim = try Simulation(config: c)
        let e = hookeError("dt 0.01") { for _ in 0..<100 { _ = try sim.step(frames: 1) } }
        guard case let .Unstable(step, _, suggestedDt)? = e else { return XCTFail("\(String(describing: e))") }
        XCTAssertTrue(step > 0 && suggestedDt > 0 && suggestedDt < 0.01)
        try sim.reset()
        try sim.setDt(dt: nil)
        _ = try sim.step(frames: 5)
    }

    func testReleasingTheLastReferenceFreesIt() throws {
        weak var weakSim: Simulation?
        func use() throws {
            let sim = try Simulation(config: config(.cloth, "10x10"))
            weakSim = sim
            _ = try sim.step(frames: 1)
        }
        try use()
        XCTAssertNil(weakSim, "the Rust object is freed with the last Swift reference")
    }

    func testTwoThreadsShareOneSimulation() throws {
        let gpu = gpuAvailable()
        let sim = try Simulation(config: config(.cloth, "20x20"))
        let lock = NSLock()
        var failures: [String] = []
        DispatchQueue.concurrentPerform(iterations: 2) { t in
            do {
                for _ in 0..<25 {
                    _ = try sim.step(frames: 1)
                    if sim.positionsBytes().count != 12 * 400 { throw NSError(domain: "bytes", code: 1) }
                    if t == 1 {
                        try sim.setBackend(backend: .threads)
                        try sim.setIntegrator(integrator: .verlet)
                        if gpu { try sim.setBackend(backend: .gpu) }
                        try sim.setBackend(backend: .serial)
                    }
                }
            } catch {
                lock.lock()
                failures.append("\(error)")
                lock.unlock()
            }
        }
        XCTAssertEqual(failures, [])
        XCTAssertEqual(try sim.step(frames: 0).simTime, 50.0 / 60, accuracy: 1e-3)
    }
}
