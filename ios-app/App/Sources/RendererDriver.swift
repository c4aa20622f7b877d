// Every call the app makes to the Rust renderer, in one file without UIKit or SwiftUI, so
// that test-linux.sh type-checks it against the generated bindings on Linux (once the
// renderer is in them). The rest of the app talks to RendererDriver only.
import Foundation
import Hooke
import HookeCore

/// The Rust renderer (wgpu on Metal) as the app uses it: errors become messages or nil.
final class RendererDriver: @unchecked Sendable {
    let renderer: Renderer

    /// A renderer, or why there is none (e.g. `GpuUnavailable` without a Metal device).
    static func make() -> (driver: RendererDriver?, problem: String?) {
        do {
            return (RendererDriver(try Renderer()), nil)
        } catch {
            return (nil, "Renderer unavailable: \(describe(error))")
        }
    }

    init(_ renderer: Renderer) { self.renderer = renderer }

    /// Attaches the CAMetalLayer at address `layer` (`Unmanaged.passUnretained(layer).toOpaque()`),
    /// `width` x `height` drawable pixels; the reason when it fails.
    func attach(layer: UInt64, width: UInt32, height: UInt32) -> String? {
        do {
            try renderer.attachMetalLayer(layer: layer, width: width, height: height)
            return nil
        } catch {
            return "Could not attach the Metal layer: \(describe(error))"
        }
    }

    func resize(width: UInt32, height: UInt32) { _ = try? renderer.resize(width: width, height: height) }

    func detach() { renderer.detach() }

    /// Draws `simulation` into the attached layer; the submit time, ms.
    func render(_ simulation: Simulation) -> Double? { try? renderer.render(simulation: simulation) }

    /// Radians (HookeCore's CameraGestures.orbit).
    func orbit(dYaw: Double, dPitch: Double) { renderer.orbit(dYaw: dYaw, dPitch: dPitch) }

    /// Multiplies the camera distance (< 1 closer; CameraGestures.zoom).
    func zoom(factor: Double) { renderer.zoom(factor: factor) }

    func resetCamera() { renderer.resetCamera() }

    /// The world point on the body under drawable pixel (x, y), if any.
    func pick(_ simulation: Simulation, x: Double, y: Double) -> Vector3? {
        renderer.pick(simulation: simulation, x: x, y: y)
    }
}
