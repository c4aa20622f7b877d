// The simulation screen's main-actor model: forwards actions to HookeCore's
// SimulationSession, runs the StepLoop (stepping and drawing off the main actor, paced by
// CADisplayLink) and publishes snapshots for SwiftUI.
import Hooke
import HookeCore
import QuartzCore
import SwiftUI

@MainActor
final class SimulationModel: ObservableObject {
    @Published private(set) var snapshot: SessionSnapshot
    /// Why nothing is drawn (no Metal device, the renderer refused the layer); nil while drawing.
    @Published private(set) var rendererProblem: String?

    let session: SimulationSession
    private let renderer: RendererDriver?
    private let loop: StepLoop
    private let gestures = CameraGestures()
    /// The poke sizes for the touch in progress.
    private var planner: PokePlanner?
    private var lastDrag: (point: Vector3, time: CFTimeInterval)?

    /// The selection from launch arguments (`-hooke.model cloth -hooke.resolution 50x50
    /// -hooke.backend threads`, as the UI test passes them), else the standard one.
    static func launchSelection() -> Selection {
        (try? Selection(arguments: ProcessInfo.processInfo.arguments)) ?? .standard
    }

    init(selection: Selection) {
        initLogging(level: .info)
        let session = SimulationSession(selection: selection)
        self.session = session
        snapshot = session.snapshot
        let (made, problem) = RendererDriver.make()
        renderer = made
        rendererProblem = problem
        loop = StepLoop(session: session, renderer: made)
        // The newest snapshot when the main actor gets to it (never an older one over a
        // newer state from a button press in between).
        loop.onSnapshot = { [weak self] _ in
            Task { @MainActor in
                if let self { self.snapshot = self.session.snapshot }
            }
        }
        loop.onRenderError = { [weak self] message in
            Task { @MainActor in self?.rendererProblem = message }
        }
        loop.start()
    }

    deinit {
        loop.stop()
    }

    var state: ScreenState { snapshot.state }

    // MARK: actions from the pickers and buttons

    func select(_ selection: Selection) { publish(session.select(selection)) }
    func start() { publish(session.start()) }
    func pause() { publish(session.pause()) }
    func reset() {
        publish(session.reset())
        resetCamera()
    }
    func applySuggestedDt() { publish(session.applySuggestedDt()) }
    func useAutoDt() { publish(session.setDt(nil)) }

    func visibilityChanged(visible: Bool) {
        if visible {
            loop.setVisible(true)
            publish(session.enterForeground())
        } else {
            publish(session.enterBackground())
            loop.setVisible(false)
        }
    }

    private func publish(_ snap: SessionSnapshot) { snapshot = snap }

    // MARK: the Metal layer (re-attached whenever UIKit gives a new one or a new size)

    func layerAttached(_ layer: CAMetalLayer, width: UInt32, height: UInt32) {
        guard renderer != nil else { return }
        let pointer = UInt64(UInt(bitPattern: Unmanaged.passUnretained(layer).toOpaque()))
        loop.attach(layerPointer: pointer, width: width, height: height)
    }

    func layerResized(width: UInt32, height: UInt32) { loop.resize(width: width, height: height) }

    func layerDetached() { loop.detach() }

    // MARK: touch (pixel coordinates of the drawable)

    /// The world point under pixel (x, y), if the body is there.
    func pick(x: Double, y: Double) -> Vector3? {
        guard let renderer else { return nil }
        return session.withSimulation { sim in renderer.pick(sim, x: x, y: y) } ?? nil
    }

    func tap(x: Double, y: Double) {
        guard let hit = pick(x: x, y: y), let planner = session.pokePlanner() else { return }
        session.poke(at: hit, impulse: planner.tapImpulse(at: hit), radius: planner.radius)
    }

    /// A one-finger drag began at pixel (x, y): true when it grabbed the body (poke), false
    /// when it should orbit.
    func dragBegan(x: Double, y: Double) -> Bool {
        guard let hit = pick(x: x, y: y) else { return false }
        planner = session.pokePlanner()
        lastDrag = (hit, CACurrentMediaTime())
        return CameraGestures.intent(fingers: 1, startsOnBody: true) == .poke
    }

    func dragMoved(x: Double, y: Double) {
        guard let planner, let last = lastDrag, let hit = pick(x: x, y: y) else { return }
        let now = CACurrentMediaTime()
        let impulse = planner.dragImpulse(from: last.point, to: hit, seconds: now - last.time)
        session.poke(at: hit, impulse: impulse, radius: planner.radius)
        lastDrag = (hit, now)
    }

    func dragEnded() {
        planner = nil
        lastDrag = nil
    }

    /// An orbiting drag moved by (dx, dy) points.
    func orbit(dx: Double, dy: Double) {
        let o = gestures.orbit(dx: dx, dy: dy)
        loop.perform { renderer in renderer.orbit(dYaw: o.dYaw, dPitch: o.dPitch) }
    }

    func pinch(previous: Double, current: Double) {
        let factor = gestures.zoom(previous: previous, current: current)
        loop.perform { renderer in renderer.zoom(factor: factor) }
    }

    func resetCamera() { loop.perform { renderer in renderer.resetCamera() } }
}
