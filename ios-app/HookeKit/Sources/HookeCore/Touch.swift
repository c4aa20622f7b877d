// Touch on the simulation view, as numbers: which gesture pokes and which orbits, how far a
// drag turns the camera, and how hard a tap or a drag pushes the body.
import Foundation
import Hooke

/// What a gesture does.
public enum TouchIntent: Equatable, Sendable {
    /// Push the body where it was touched (a tap, or a one-finger drag that began on it).
    case poke
    /// Turn the camera (a drag that began off the body, or any two-finger drag).
    case orbit
}

/// The camera's response to gestures.
public struct CameraGestures: Equatable, Sendable {
    /// Radians of yaw/pitch per point of drag.
    public var radiansPerPoint: Double
    /// Smallest and largest zoom factor accepted from one pinch update.
    public var zoomLimits: ClosedRange<Double>

    public init(radiansPerPoint: Double = 0.008, zoomLimits: ClosedRange<Double> = 0.5...2) {
        self.radiansPerPoint = radiansPerPoint
        self.zoomLimits = zoomLimits
    }

    /// One-finger gestures that start on the body poke; everything else orbits.
    public static func intent(fingers: Int, startsOnBody: Bool) -> TouchIntent {
        fingers == 1 && startsOnBody ? .poke : .orbit
    }

    /// The renderer's `orbit(dYaw:dPitch:)` (radians) for a drag of (dx, dy) points since the
    /// last update, y down as UIKit has it: the body turns with the finger, so a drag to the
    /// right moves the camera left about it (yaw down) and a drag down raises it (pitch up).
    public func orbit(dx: Double, dy: Double) -> (dYaw: Double, dPitch: Double) {
        (-dx * radiansPerPoint, dy * radiansPerPoint)
    }

    /// The renderer's `zoom(factor:)`, which multiplies the camera distance (< 1 moves
    /// closer), for a pinch whose scale went from `previous` to `current`: fingers apart
    /// (scale up) come closer. Clamped to `zoomLimits`; 1 for a degenerate scale.
    public func zoom(previous: Double, current: Double) -> Double {
        guard previous > 0, current > 0, previous.isFinite, current.isFinite else { return 1 }
        return min(max(previous / current, zoomLimits.lowerBound), zoomLimits.upperBound)
    }
}

/// Little-endian f32 `x, y, z` triples (`Simulation.positionsBytes()`) as points.
public func decodePositions(_ data: Data) -> [Vector3] {
    data.withUnsafeBytes { raw in
        (0..<raw.count / 12).map { n in
            let f = { (k: Int) in
                Double(Float(bitPattern: UInt32(littleEndian: raw.loadUnaligned(fromByteOffset: 12 * n + 4 * k, as: UInt32.self))))
            }
            return Vector3(x: f(0), y: f(1), z: f(2))
        }
    }
}

/// How hard a touch pushes: the poke radius from the body's size, and impulses that give the
/// nodes within it a chosen change of velocity, from an estimate of their mass.
public struct PokePlanner: Equatable, Sendable {
    public let lower: Vector3
    public let upper: Vector3
    /// Nodes moved by a poke are those within this distance of the touch, m.
    public let radius: Double
    /// The scene's mass estimate, kg: cloth 0.1 kg/m² over its W x H sheet; tet bodies
    /// 200 kg/m³ over half their bounding box (the scenes' default densities).
    public let totalMass: Double
    public let nodeCount: Int
    /// Speed a tap gives the touched region, m/s (upwards, +y).
    public var tapSpeed: Double = 0.5
    /// Most speed a drag gives, m/s.
    public var maxDragSpeed: Double = 3
    private let positions: [Vector3]

    /// A planner for `model` at `resolution` with the node positions now.
    public init(model: ModelKind, resolution: String, positions: [Vector3]) {
        self.positions = positions
        nodeCount = positions.count
        var lo = Vector3(x: .infinity, y: .infinity, z: .infinity)
        var hi = Vector3(x: -.infinity, y: -.infinity, z: -.infinity)
        for p in positions {
            lo = Vector3(x: min(lo.x, p.x), y: min(lo.y, p.y), z: min(lo.z, p.z))
            hi = Vector3(x: max(hi.x, p.x), y: max(hi.y, p.y), z: max(hi.z, p.z))
        }
        if positions.isEmpty { (lo, hi) = (Vector3(x: 0, y: 0, z: 0), Vector3(x: 0, y: 0, z: 0)) }
        lower = lo
        upper = hi
        let size = Vector3(x: hi.x - lo.x, y: hi.y - lo.y, z: hi.z - lo.z)
        radius = max(0.1 * (size.x * size.x + size.y * size.y + size.z * size.z).squareRoot(), 1e-3)
        switch model {
        case .cloth:
            let wh = resolution.lowercased().split(separator: "x").compactMap { Double($0) }
            let aspect = wh.count == 2 && wh[0] > 1 ? (wh[1] - 1) / (wh[0] - 1) : 1
            totalMass = 0.1 * aspect // h = 1/(W-1): the sheet is 1 m by (H-1)/(W-1) m
        case .box, .sphere, .torus, .drop:
            totalMass = 200 * 0.5 * max(size.x, 1e-3) * max(size.y, 1e-3) * max(size.z, 1e-3)
        }
    }

    /// Nodes within `radius` of `point` (those a poke there moves, pinned ones included).
    public func nodesWithin(_ point: Vector3) -> Int {
        positions.reduce(0) { n, p in n + (distance(p, point) < radius ? 1 : 0) }
    }

    /// The mass near `point`, kg: the total shared evenly over the nodes.
    public func massNear(_ point: Vector3) -> Double {
        nodeCount > 0 ? totalMass * Double(nodesWithin(point)) / Double(nodeCount) : 0
    }

    /// A tap's impulse, N·s: `tapSpeed` upwards for the mass near the touch.
    public func tapImpulse(at point: Vector3) -> Vector3 {
        Vector3(x: 0, y: tapSpeed * massNear(point), z: 0)
    }

    /// A drag's impulse, N·s, for a touch that moved from `from` to `to` (picked points) in
    /// `seconds`: the drag's velocity, at most `maxDragSpeed`, for the mass near `to`.
    public func dragImpulse(from: Vector3, to: Vector3, seconds: Double) -> Vector3 {
        guard seconds > 0 else { return Vector3(x: 0, y: 0, z: 0) }
        let d = Vector3(x: to.x - from.x, y: to.y - from.y, z: to.z - from.z)
        let speed = distance(from, to) / seconds
        guard speed > 0 else { return Vector3(x: 0, y: 0, z: 0) }
        let scale = min(speed, maxDragSpeed) / speed / seconds * massNear(to)
        return Vector3(x: d.x * scale, y: d.y * scale, z: d.z * scale)
    }

    private func distance(_ a: Vector3, _ b: Vector3) -> Double {
        let (x, y, z) = (a.x - b.x, a.y - b.y, a.z - b.z)
        return (x * x + y * y + z * z).squareRoot()
    }
}

extension SimulationSession {
    /// Pokes the simulation at `point` with `impulse` (N·s) over `planner.radius`; the nodes moved.
    @discardableResult
    public func poke(at point: Vector3, impulse: Vector3, radius: Double) -> UInt32 {
        (try? withSimulation { sim in
            try sim.poke(x: point.x, y: point.y, z: point.z, radius: radius,
                         impulseX: impulse.x, impulseY: impulse.y, impulseZ: impulse.z)
        }) ?? 0
    }

    /// A planner for the current scene and state (call when a touch begins).
    public func pokePlanner() -> PokePlanner? {
        let selection = snapshot.state.selection
        return withSimulation { sim in
            PokePlanner(model: selection.model, resolution: selection.resolution, positions: decodePositions(sim.positionsBytes()))
        }
    }
}
