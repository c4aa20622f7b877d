// Stepping and drawing off the main actor: one dedicated thread that waits for a
// CADisplayLink tick (about 60 Hz), steps the session one display frame, draws it with the
// Rust renderer into the attached CAMetalLayer, and hands the snapshot to the main actor.
// Every renderer call that changes it (attach, resize, detach, camera) runs on this thread
// too, between frames, so the renderer is never used from two threads at once except pick.
import Hooke
import HookeCore
import QuartzCore
import UIKit

final class StepLoop: @unchecked Sendable {
    private let session: SimulationSession
    private let renderer: RendererDriver?
    private let condition = NSCondition()
    // Guarded by `condition`:
    private var framesDue = 0
    private var jobs: [(RendererDriver) -> Void] = []
    private var stopped = false
    private var attached = false
    // Only on the loop thread:
    private var lastRenderMs: Double?
    private var framesSincePublish = 0
    private var lastPhase: Phase?

    private var thread: Thread?
    private var displayLink: CADisplayLink?

    /// Called on the loop thread with each published snapshot (about 15 a second, and at once
    /// when the phase changes).
    var onSnapshot: (@Sendable (SessionSnapshot) -> Void)?
    var onRenderError: (@Sendable (String?) -> Void)?

    init(session: SimulationSession, renderer: RendererDriver?) {
        self.session = session
        self.renderer = renderer
    }

    @MainActor
    func start() {
        let t = Thread { [weak self] in self?.run() }
        t.name = "hooke.step"
        t.qualityOfService = .userInteractive
        t.start()
        thread = t
        let link = CADisplayLink(target: DisplayLinkTarget(self), selector: #selector(DisplayLinkTarget.tick))
        link.preferredFrameRateRange = CAFrameRateRange(minimum: 30, maximum: 60, preferred: 60)
        link.add(to: .main, forMode: .common)
        displayLink = link
    }

    /// Ends the thread and the display link (the model's deinit; on the main thread).
    func stop() {
        displayLink?.invalidate()
        displayLink = nil
        condition.lock()
        stopped = true
        condition.signal()
        condition.unlock()
    }

    /// Not visible: no frames (no GPU work in the background); visible: frames again.
    @MainActor
    func setVisible(_ visible: Bool) { displayLink?.isPaused = !visible }

    /// A display frame is due (from the display link, on the main thread). Frames the loop
    /// could not keep up with are dropped, not queued: stepping slower than the display
    /// shows as fewer steps per second, never as a growing backlog.
    fileprivate func frameDue() {
        condition.lock()
        framesDue = 1
        condition.signal()
        condition.unlock()
    }

    /// Runs `job` with the renderer on the loop thread before the next frame.
    func perform(_ job: @escaping (RendererDriver) -> Void) {
        guard renderer != nil else { return }
        condition.lock()
        jobs.append(job)
        condition.signal()
        condition.unlock()
    }

    func attach(layerPointer: UInt64, width: UInt32, height: UInt32) {
        perform { [weak self] r in
            let problem = r.attach(layer: layerPointer, width: width, height: height)
            self?.setAttached(problem == nil)
            self?.onRenderError?(problem)
        }
    }

    func resize(width: UInt32, height: UInt32) {
        perform { r in r.resize(width: width, height: height) }
    }

    /// Detaches at once (the layer may be going away), waiting for a frame in flight.
    func detach() {
        guard let renderer else { return }
        condition.lock()
        attached = false
        // The loop thread takes `condition` before drawing, so no draw can be in flight here.
        renderer.detach()
        condition.unlock()
    }

    private func setAttached(_ on: Bool) {
        condition.lock()
        attached = on
        condition.unlock()
    }

    private func run() {
        while true {
            condition.lock()
            while framesDue == 0 && jobs.isEmpty && !stopped { condition.wait() }
            if stopped {
                condition.unlock()
                return
            }
            let pending = jobs
            jobs.removeAll()
            let frame = framesDue > 0
            framesDue = 0
            condition.unlock()

            if let renderer { for job in pending { job(renderer) } }
            guard frame else { continue }
            let snap = session.tick(at: CACurrentMediaTime(), renderMs: lastRenderMs)
            draw()
            framesSincePublish += 1
            if framesSincePublish >= 4 || snap.state.phase != lastPhase {
                framesSincePublish = 0
                lastPhase = snap.state.phase
                onSnapshot?(snap)
            }
        }
    }

    /// Draws the current state when a layer is attached (also while paused, so the camera
    /// still turns). The lock keeps `detach` from dropping the surface mid-frame.
    private func draw() {
        guard let renderer else { return }
        condition.lock()
        defer { condition.unlock() }
        guard attached else { return }
        lastRenderMs = session.withSimulation { sim in renderer.render(sim) } ?? nil
    }
}

/// CADisplayLink retains its target; this proxy holds the loop weakly.
private final class DisplayLinkTarget: NSObject {
    weak var loop: StepLoop?
    init(_ loop: StepLoop) { self.loop = loop }
    @objc func tick() { loop?.frameDue() }
}
