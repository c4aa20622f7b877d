// Gesture numbers and poke sizes (the session's poke itself is in SessionTests).
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class TouchTests: XCTestCase {
    static let allTests = [
        ("testGesturesPokeOrOrbit", testGesturesPokeOrOrbit),
        ("testPositionsDecodeToTheClothGrid", testPositionsDecodeToTheClothGrid),
        ("testPokeSizesFollowTheBody", testPokeSizesFollowTheBody),
    ]

    func testGesturesPokeOrOrbit() {
        XCTAssertEqual(CameraGestures.intent(fingers: 1, startsOnBody: true), .poke)
        XCTAssertEqual(CameraGestures.intent(fingers: 1, startsOnBody: false), .orbit)
        XCTAssertEqual(CameraGestures.intent(fingers: 2, startsOnBody: true), .orbit)
        let g = CameraGestures(radiansPerPoint: 0.01)
        let o = g.orbit(dx: 50, dy: -25)
        XCTAssertEqual(o.dYaw, -0.5)
        XCTAssertEqual(o.dPitch, -0.25)
        XCTAssertEqual(g.zoom(previous: 1, current: 1.25), 0.8) // fingers apart: 0.8 x the distance
        XCTAssertEqual(g.zoom(previous: 1, current: 4), 0.5) // clamped
        XCTAssertEqual(g.zoom(previous: 2, current: 0.5), 2) // clamped
        XCTAssertEqual(g.zoom(previous: 1.5, current: 1.5), 1)
        XCTAssertEqual(g.zoom(previous: 0, current: 1), 1)
    }

    func testPositionsDecodeToTheClothGrid() throws {
        let sim = try Simulation(config: SceneConfig(model: .cloth, resolution: "5x4", integrator: .euler, backend: .serial))
        let p = decodePositions(sim.positionsBytes())
        XCTAssertEqual(p.count, 20)
        let h = 0.25
        XCTAssertEqual(p[2 * 5 + 3].x, 3 * h)
        XCTAssertEqual(p[2 * 5 + 3].y, 0)
        XCTAssertEqual(p[2 * 5 + 3].z, 2 * h)
    }

    func testPokeSizesFollowTheBody() throws {
        let sim = try Simulation(config: SceneConfig(model: .cloth, resolution: "21x11", integrator: .euler, backend: .serial))
        let planner = PokePlanner(model: .cloth, resolution: "21x11", positions: decodePositions(sim.positionsBytes()))
        XCTAssertEqual(planner.nodeCount, 231)
        XCTAssertEqual(planner.upper.x, 1)
        XCTAssertEqual(planner.upper.z, 0.5)
        XCTAssertEqual(planner.radius, 0.1 * (1.25).squareRoot(), accuracy: 1e-7)
        XCTAssertEqual(planner.totalMass, 0.05, accuracy: 1e-15) // 0.1 kg/m² over 1 m x 0.5 m
        let hit = Vector3(x: 0.5, y: 0, z: 0.25)
        let n = planner.nodesWithin(hit)
        XCTAssertTrue(n > 4 && n < 231, "\(n)")
        XCTAssertEqual(planner.tapImpulse(at: hit).y, 0.5 * 0.05 * Double(n) / 231, accuracy: 1e-15)
        XCTAssertEqual(planner.tapImpulse(at: hit).x, 0)
        // A drag of 0.1 m in 0.1 s: 1 m/s along the drag; a fast one is capped at 3 m/s.
        let to = Vector3(x: 0.6, y: 0, z: 0.25)
        let slow = planner.dragImpulse(from: hit, to: to, seconds: 0.1)
        XCTAssertEqual(slow.x, 1 * planner.massNear(to), accuracy: 1e-12)
        XCTAssertEqual(slow.y, 0)
        let fast = planner.dragImpulse(from: hit, to: to, seconds: 0.001)
        XCTAssertEqual(fast.x, 3 * planner.massNear(to), accuracy: 1e-12)
        XCTAssertEqual(planner.dragImpulse(from: hit, to: hit, seconds: 0.1).x, 0)
        let body = try Simulation(config: SceneConfig(model: .box, resolution: "small", integrator: .euler, backend: .serial))
        let box = PokePlanner(model: .box, resolution: "small", positions: decodePositions(body.positionsBytes()))
        let size = (box.upper.x - box.lower.x) * (box.upper.y - box.lower.y) * (box.upper.z - box.lower.z)
        XCTAssertEqual(box.totalMass, 100 * size, accuracy: 1e-9)
        XCTAssertTrue(box.radius > 0)
    }
}
