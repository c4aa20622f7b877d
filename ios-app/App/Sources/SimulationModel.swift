// The simulation screen's main-actor model: sends actions to the StepLoop's thread, which owns
// HookeCore's SimulationSession and the renderer, and publishes the snapshots it streams back
// for SwiftUI. Nothing here calls into the library or waits for that thread.
import Hooke
import HookeCore
import QuartzCore
import SwiftUI

@MainActor
final class SimulationModel: ObservableObject {
    @Published private(set) var snapshot: SessionSnapshot
    /// Why nothing is drawn (no Metal device, the renderer refused the layer); nil while drawing.
    @Published private(set) var rendererProblem: String? = nil
    /// False until the loop thread has probed the backends and built the first scene.
    @Published private(set) var isReady = false

    private let loop: StepLoop

    /// The selection from launch arguments (`-hooke.model cloth -hooke.resolution 50x50
    /// -hooke.backend threads`, as the UI test passes them), else the standard one.
    static func launchSelection() -> Selection {
        (try? Selection(arguments: ProcessInfo.processInfo.arguments)) ?? .standard
    }

    init(selection: Selection) {
        initLogging(level: .info)
        // What the pickers show until the first scene is built (no backends probed yet).
        snapshot = SessionSnapshot(state: ScreenState(selection: selection, backends: []))
        let (stream, continuation) = AsyncStream.makeStream(of: LoopUpdate.self)
        loop = StepLoop(selection: selection, updates: continuation)
        // In order, on the main actor: a snapshot never replaces a newer one. The stream ends
        // when the loop's thread does (deinit stops it).
        Task { [weak self] in
            for await update in stream {
                guard let self else { return }
                self.apply(update)
            }
        }
        loop.start()
    }

    deinit {
        loop.stop()
    }

    private func apply(_ update: LoopUpdate) {
        switch update {
        case let .snapshot(snap):
            snapshot = snap
            isReady = true
        case let .rendererProblem(problem):
            rendererProblem = problem
        case let .settled(done):
            done.resume()
        }
    }

    var state: ScreenState { snapshot.state }

    /// Returns once everything sent before it has run on the loop thread and its snapshot is
    /// published here (the tests wait on it; the screen just follows the snapshots).
    func settled() async {
        await withCheckedContinuation { (done: CheckedContinuation<Void, Never>) in
            loop.perform { $0.settle(done) }
        }
    }

    // MARK: actions from the pickers and buttons (each runs on the loop thread, in order)

    func select(_ selection: Selection) { loop.perform { _ = $0.session.select(selection) } }
    func start() { loop.perform { _ = $0.session.start() } }
    func pause() { loop.perform { _ = $0.session.pause() } }
    func reset() {
        loop.perform { worker in
            _ = worker.session.reset()
            worker.resetCamera()
        }
    }
    func applySuggestedDt() { loop.perform { _ = $0.session.applySuggestedDt() } }
    func useAutoDt() { loop.perform { _ = $0.session.setDt(nil) } }

    func visibilityChanged(visible: Bool) {
        if visible {
            loop.setVisible(true)
            loop.perform { _ = $0.session.enterForeground() }
        } else {
            loop.perform { _ = $0.session.enterBackground() }
            loop.setVisible(false)
        }
    }

    // MARK: the Metal layer (re-attached whenever UIKit gives a new one or a new size)

    func layerAttached(_ layer: CAMetalLayer, width: UInt32, height: UInt32) {
        let handle = LayerHandle(layer)
        loop.perform { $0.attach(handle, width: width, height: height) }
    }

    func layerResized(width: UInt32, height: UInt32) { loop.perform { $0.resize(width: width, height: height) } }

    /// The loop keeps the layer alive until the renderer has let go of it, so this need not wait.
    func layerDetached() { loop.perform { $0.detach() } }

    // MARK: touch (pixel coordinates of the drawable; picking runs on the loop thread)

    func tap(x: Double, y: Double) { loop.perform { $0.tap(x: x, y: y) } }

    /// A one-finger drag began at pixel (x, y): the loop thread decides whether it grabbed the
    /// body (poke) or orbits.
    func dragBegan(x: Double, y: Double) {
        let time = CACurrentMediaTime()
        loop.perform { $0.dragBegan(x: x, y: y, time: time) }
    }

    /// The drag is at pixel (x, y), having moved (dx, dy) points since the last update.
    func dragMoved(x: Double, y: Double, dx: Double, dy: Double) {
        loop.dragMoved(DragMove(x: x, y: y, dx: dx, dy: dy, time: CACurrentMediaTime()))
    }

    func dragEnded() { loop.perform { $0.dragEnded() } }

    /// A two-finger drag moved by (dx, dy) points.
    func orbit(dx: Double, dy: Double) { loop.perform { $0.orbit(dx: dx, dy: dy) } }

    func pinch(previous: Double, current: Double) {
        loop.perform { $0.pinch(previous: previous, current: current) }
    }

    func resetCamera() { loop.perform { $0.resetCamera() } }
}
