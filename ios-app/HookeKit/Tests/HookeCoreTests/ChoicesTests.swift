// Names, pickers' choices and launch arguments.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class ChoicesTests: XCTestCase {
    static let allTests = [
        ("testNamesRoundTrip", testNamesRoundTrip),
        ("testLaunchArgumentsChooseTheSelection", testLaunchArgumentsChooseTheSelection),
        ("testModelChangeKeepsOnlyOfferedResolutions", testModelChangeKeepsOnlyOfferedResolutions),
        ("testEveryOfferedResolutionBuilds", testEveryOfferedResolutionBuilds),
    ]

    func testNamesRoundTrip() {
        XCTAssertEqual(Backend.all.map(\.name), ["serial", "threads", "paper-mutex", "gpu", "gpu-hybrid"])
        XCTAssertEqual(Integrator.all.map(\.name), ["euler", "midpoint", "rk4", "verlet", "implicit", "projective"])
        XCTAssertEqual(Scheme.all.map(\.name), ["backward-euler", "bdf2", "midpoint", "tr-bdf2"])
        XCTAssertEqual(GlobalSolve.all(for: .cloth).map(\.name), ["direct", "chebyshev", "multigrid"])
        XCTAssertEqual(GlobalSolve.all(for: .sphere).map(\.name), ["direct", "chebyshev"])
        XCTAssertEqual(MethodGoal.all.map(\.label), ["Accurate", "Real time"])
        XCTAssertEqual(Integrator.all.map(\.label), ["semi-implicit Euler", "midpoint", "RK4", "velocity Verlet", "implicit Euler", "projective dynamics"])
        XCTAssertEqual(ModelKind.all.map(\.name), ["cloth", "box", "sphere", "torus", "drop"])
        for b in Backend.all { XCTAssertEqual(Backend(name: b.name), b) }
        for i in Integrator.all { XCTAssertEqual(Integrator(name: i.name), i) }
        for m in ModelKind.all { XCTAssertEqual(ModelKind(name: m.name), m) }
        XCTAssertNil(Backend(name: "cuda"))
        XCTAssertEqual(Integrator.all.map(\.paperName), ["semi_euler", "midpoint", "rk4", nil, nil, nil])
        XCTAssertEqual(ModelKind.drop.resolutions, ["3858", "4737", "7282", "10223", "20587", "38233"])
    }

    func testLaunchArgumentsChooseTheSelection() throws {
        let s = try Selection(arguments: ["/path/Hooke", "-hooke.model", "cloth", "-hooke.resolution", "70x70",
                                          "-hooke.backend", "threads", "-hooke.benchmarkSizes", "50x50",
                                          "-hooke.integrator", "rk4", "-Other", "x"])
        XCTAssertEqual(s, Selection(model: .cloth, resolution: "70x70", integrator: .rk4, backend: .threads))
        XCTAssertEqual(try Selection(arguments: []), .standard)
        XCTAssertEqual(Selection.standard.description, "cloth 50x50, euler, threads")
        // A new model without a resolution takes the model's default.
        XCTAssertEqual(try Selection(arguments: ["-hooke.model", "torus"]).resolution, "small")
        XCTAssertThrowsError(try Selection(arguments: ["-hooke.backend", "cuda"])) {
            XCTAssertEqual($0 as? SelectionError, .unknown("-hooke.backend", "cuda"))
        }
        XCTAssertThrowsError(try Selection(arguments: ["-hooke.model"])) {
            XCTAssertEqual($0 as? SelectionError, .missingValue("-hooke.model"))
        }
        let c = s.config()
        XCTAssertEqual([c.resolution], ["70x70"])
        XCTAssertEqual(c.backend, .threads)
        XCTAssertNil(c.dt)
        XCTAssertEqual(s.config(dt: 1e-4).dt, 1e-4)
    }

    func testModelChangeKeepsOnlyOfferedResolutions() {
        let box = Selection.standard.with(model: .box)
        XCTAssertEqual(box.resolution, "small")
        XCTAssertEqual(box.with(model: .sphere).resolution, "small")
        var medium = box
        medium.resolution = "medium"
        XCTAssertEqual(medium.with(model: .torus).resolution, "medium")
        XCTAssertEqual(medium.with(model: .cloth).resolution, "50x50")
        // Multigrid is for the cloth only; the other settings stay.
        var multigrid = Selection.standard
        multigrid.globalSolve = .multigrid
        multigrid.iterations = 5
        XCTAssertNil(multigrid.with(model: .box).globalSolve)
        XCTAssertEqual(multigrid.with(model: .box).iterations, 5)
        XCTAssertEqual(multigrid.with(model: .cloth).globalSolve, .multigrid)
        XCTAssertEqual(multigrid.config().globalSolve, .multigrid)
        XCTAssertEqual(multigrid.config().iterations, 5)
    }

    func testEveryOfferedResolutionBuilds() throws {
        // The small ones of each model (the large ones are exercised by the benchmark).
        for m in ModelKind.all {
            let r = m.resolutions[0]
            let sim = try Simulation(config: Selection(model: m, resolution: r, integrator: .euler, backend: .serial).config())
            XCTAssertTrue(sim.nodeCount() > 0, "\(m.name) \(r)")
        }
    }
}
