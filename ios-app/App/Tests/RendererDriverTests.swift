// The app's renderer calls (RendererDriver) against the real library. On Linux,
// test-linux.sh compiles this with RendererDriver.swift (no GPU: the unavailable path; with
// a Vulkan driver such as lavapipe in the chroot: offscreen frames, pick and poke); on the
// simulator it runs in HookeAppTests on Metal.
import Foundation
import Hooke
import HookeCore
import XCTest
#if canImport(HookeApp)
@testable import HookeApp
#endif

final class RendererDriverTests: XCTestCase {
    // For Linux's XCTMain only, read once before any test runs.
    nonisolated(unsafe) static let allTests = [
        ("testRendererOrTheReasonThereIsNone", testRendererOrTheReasonThereIsNone),
        ("testOffscreenFramePickAndPoke", testOffscreenFramePickAndPoke),
    ]

    func testRendererOrTheReasonThereIsNone() throws {
        let (driver, problem) = RendererDriver.make()
        XCTAssertTrue((driver == nil) != (problem == nil), "a renderer or a reason, not both")
        if let problem {
            XCTAssertTrue(problem.hasPrefix("Renderer unavailable: GPU unavailable: "), problem)
            XCTAssertFalse(availableBackends().contains(.gpu), "no renderer, yet the gpu backend runs")
        }
        // The attach of a null layer is refused with a reason, never a crash.
        if let driver {
            XCTAssertNotNil(driver.attach(layer: 0, width: 64, height: 64))
            driver.detach()
            driver.resize(width: 64, height: 64) // nothing attached: nothing happens
        }
    }

    func testOffscreenFramePickAndPoke() throws {
        guard let driver = RendererDriver.make().driver else {
            throw XCTSkip("no GPU adapter here: \(RendererDriver.make().problem ?? "")")
        }
        let backends = BackendOption.probe()
        let session = SimulationSession(selection: Selection(model: .cloth, resolution: "20x20", integrator: .euler,
                                                             backend: .serial), backends: backends)
        let ms = try XCTUnwrap(session.withSimulation { try driver.renderer.renderOffscreen(simulation: $0, width: 256, height: 256) })
        XCTAssertTrue(ms >= 0)
        XCTAssertEqual(session.withSimulation { driver.render($0) } ?? nil, 0, "no layer attached: nothing drawn")
        // A 16 x 16 grid of touches over the frame: some land on the cloth, at points of it,
        // and poke it; the corners (outside the fitted scene) miss.
        let planner = try XCTUnwrap(session.pokePlanner())
        var hits: [Vector3] = []
        var misses = 0
        for i in 0..<16 {
            for j in 0..<16 {
                let x = 8 + 16 * Double(i), y = 8 + 16 * Double(j)
                if let hit = session.withSimulation({ driver.pick($0, x: x, y: y) }) ?? nil {
                    hits.append(hit)
                } else {
                    misses += 1
                }
            }
        }
        guard !hits.isEmpty else { return XCTFail("no touch landed on the cloth") }
        XCTAssertTrue(misses > 0, "every touch landed: the view does not frame the scene")
        for hit in hits {
            XCTAssertTrue(hit.x >= planner.lower.x - 1e-6 && hit.x <= planner.upper.x + 1e-6, "\(hit)")
            XCTAssertTrue(hit.z >= planner.lower.z - 1e-6 && hit.z <= planner.upper.z + 1e-6, "\(hit)")
        }
        let hit = hits[hits.count / 2]
        XCTAssertTrue(session.poke(at: hit, impulse: planner.tapImpulse(at: hit), radius: planner.radius) > 0)
        XCTAssertNil(session.withSimulation { driver.pick($0, x: 0, y: 0) } ?? nil)
        // The camera turns, zooms and comes back without a fault.
        driver.orbit(dYaw: 0.3, dPitch: 0.1)
        driver.zoom(factor: 0.5)
        driver.resetCamera()
        XCTAssertNotNil(try session.withSimulation { try driver.renderer.renderOffscreen(simulation: $0, width: 256, height: 256) })
    }
}
