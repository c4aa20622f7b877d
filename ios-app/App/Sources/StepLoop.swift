// Every call into the library, off the main actor: one dedicated thread owns the
// SimulationSession and the Rust renderer. It builds them (probing the backends builds GPU
// simulations), runs the main actor's actions (picker changes that rebuild scenes or swap
// backends, start and pause, touches that pick and poke, camera moves, the layer's attach and
// detach) in the order they were sent, steps a display frame when the CADisplayLink says one
// is due, draws it, and streams snapshots back to the main actor. The main actor only queues
// work; nothing on it waits for this thread.
import Hooke
import HookeCore
import QuartzCore
import UIKit

/// What the loop thread tells the main actor, in order.
enum LoopUpdate: Sendable {
    case snapshot(SessionSnapshot)
    /// Why nothing is drawn (no Metal device, a refused layer); nil while drawing.
    case rendererProblem(String?)
    /// Everything queued before it has run and been reported.
    case settled(CheckedContinuation<Void, Never>)
}

/// A CAMetalLayer handed to the loop thread. The renderer keeps only an unretained pointer
/// to the layer, so the loop retains it from attach until the renderer has let go of it; then
/// the last release goes back to the main thread, where UIKit's objects belong.
final class LayerHandle: @unchecked Sendable {
    // Only its address is used off the main thread (the renderer configures the layer itself,
    // which CAMetalLayer allows from a render thread).
    let layer: CAMetalLayer
    init(_ layer: CAMetalLayer) { self.layer = layer }
    var address: UInt64 { UInt64(UInt(bitPattern: Unmanaged.passUnretained(layer).toOpaque())) }
}

/// One-finger drag updates, merged while the loop is busy: the latest point and time, the
/// translation summed.
struct DragMove: Sendable {
    var x: Double, y: Double
    var dx: Double, dy: Double
    var time: CFTimeInterval
}

final class StepLoop: @unchecked Sendable {
    typealias Job = @Sendable (StepWorker) -> Void

    private let selection: Selection
    private let updates: AsyncStream<LoopUpdate>.Continuation

    // Guarded by `lock`, which is held only to add or take work, never while stepping, drawing
    // or calling the library, so the display link and the main actor never wait behind a frame.
    private let lock = NSLock()
    private var frameDue = false
    private var jobs: [Job] = []
    private var drag: DragMove?
    private var stopped = false
    /// Signalled after work is added; only the loop thread waits on it.
    private let wake = DispatchSemaphore(value: 0)

    // Main actor only:
    @MainActor private var displayLink: CADisplayLink?

    init(selection: Selection, updates: AsyncStream<LoopUpdate>.Continuation) {
        self.selection = selection
        self.updates = updates
    }

    @MainActor
    func start() {
        let t = Thread { [self] in run() }
        t.name = "hooke.step"
        t.qualityOfService = .userInteractive
        // Scene builds and GPU device creation run here; a secondary thread's default stack
        // (512 KiB) is smaller than the main thread's they used to run on.
        t.stackSize = 8 << 20
        t.start()
        let link = CADisplayLink(target: DisplayLinkTarget(self), selector: #selector(DisplayLinkTarget.tick(_:)))
        link.preferredFrameRateRange = CAFrameRateRange(minimum: 30, maximum: 60, preferred: 60)
        link.add(to: .main, forMode: .common)
        displayLink = link
    }

    /// Ends the thread (the model's deinit); it finishes the job or frame in hand first,
    /// without anyone waiting for it. The display link ends itself once the loop is gone.
    func stop() {
        lock.lock()
        stopped = true
        lock.unlock()
        wake.signal()
    }

    /// Not visible: no frames (no GPU work in the background); visible: frames again.
    @MainActor
    func setVisible(_ visible: Bool) { displayLink?.isPaused = !visible }

    /// A display frame is due (the display link, on the main thread). Never waits: if the lock
    /// is taken this instant (work being queued), the frame is skipped, and frames the loop
    /// could not keep up with are dropped, not queued, so stepping slower than the display
    /// shows as fewer steps per second, never as a growing backlog.
    fileprivate func tick() {
        guard lock.try() else { return }
        guard !stopped else { return lock.unlock() }
        frameDue = true
        lock.unlock()
        wake.signal()
    }

    /// Runs `job` on the loop thread, after the work queued before it (none after `stop`).
    func perform(_ job: @escaping Job) {
        lock.lock()
        flushDragLocked()
        jobs.append(job)
        lock.unlock()
        wake.signal()
    }

    /// A one-finger drag moved: merged with the moves not yet handled, kept in order with the
    /// other work (a later job first takes the moves before it).
    func dragMoved(_ move: DragMove) {
        lock.lock()
        if var d = drag {
            d.x = move.x
            d.y = move.y
            d.dx += move.dx
            d.dy += move.dy
            d.time = move.time
            drag = d
        } else {
            drag = move
        }
        lock.unlock()
        wake.signal()
    }

    private func flushDragLocked() {
        guard let d = drag else { return }
        drag = nil
        jobs.append { $0.dragMoved(d) }
    }

    private func run() {
        let worker = StepWorker(selection: selection, updates: updates)
        while true {
            wake.wait()
            lock.lock()
            if stopped {
                lock.unlock()
                break
            }
            flushDragLocked()
            let pending = jobs
            jobs.removeAll()
            let frame = frameDue
            frameDue = false
            lock.unlock()

            for job in pending { job(worker) }
            if frame {
                worker.frame(forcePublish: !pending.isEmpty)
            } else if !pending.isEmpty {
                worker.publish()
            }
        }
        worker.close()
        updates.finish()
    }
}

/// The loop thread's side: the session, the renderer and the touch in progress. Used only on
/// the loop thread (each job gets it there).
final class StepWorker {
    let session: SimulationSession
    let renderer: RendererDriver?
    private let updates: AsyncStream<LoopUpdate>.Continuation
    private let gestures = CameraGestures()
    private var layer: LayerHandle?
    private var lastRenderMs: Double?
    private var framesSincePublish = 0
    private var published: SessionSnapshot?

    private enum Drag {
        case none
        case orbit
        /// Poking: the planner for this touch, and the last picked point and its time.
        case poke(PokePlanner, Vector3, CFTimeInterval)
    }
    private var drag = Drag.none

    fileprivate init(selection: Selection, updates: AsyncStream<LoopUpdate>.Continuation) {
        self.updates = updates
        session = SimulationSession(selection: selection)
        let (made, problem) = RendererDriver.make()
        renderer = made
        updates.yield(.rendererProblem(problem))
        publish()
    }

    /// The session's snapshot to the main actor (when it changed since the last one sent).
    func publish() { send(session.refreshedSnapshot()) }

    /// After `settled`'s caller's earlier work: reports, then resumes it on the main actor.
    func settle(_ done: CheckedContinuation<Void, Never>) {
        publish()
        updates.yield(.settled(done))
    }

    private func send(_ snap: SessionSnapshot) {
        framesSincePublish = 0
        guard snap != published else { return }
        published = snap
        updates.yield(.snapshot(snap))
    }

    /// One display frame: a step when running, a draw (also while paused, so the camera still
    /// turns), and a snapshot about 15 times a second or at once when the phase changed.
    /// The statistics and report are read only for the snapshots sent (see `tick`'s `refresh`).
    fileprivate func frame(forcePublish: Bool) {
        let due = forcePublish || framesSincePublish + 1 >= 4
        let snap = session.tick(at: CACurrentMediaTime(), renderMs: lastRenderMs, refresh: due)
        draw()
        framesSincePublish += 1
        if due {
            send(snap)
        } else if snap.state.phase != published?.state.phase {
            send(session.refreshedSnapshot())
        }
    }

    private func draw() {
        guard let renderer, layer != nil else { return }
        lastRenderMs = session.withSimulation { sim in renderer.render(sim) } ?? nil
    }

    // MARK: the layer

    func attach(_ handle: LayerHandle, width: UInt32, height: UInt32) {
        guard let renderer else { return }
        detach()
        let problem = renderer.attach(layer: handle.address, width: width, height: height)
        if problem == nil { layer = handle } else { release(handle) }
        updates.yield(.rendererProblem(problem))
    }

    func resize(width: UInt32, height: UInt32) {
        guard layer != nil else { return }
        renderer?.resize(width: width, height: height)
    }

    func detach() {
        guard let handle = layer else { return }
        renderer?.detach()
        layer = nil
        release(handle)
    }

    private func release(_ handle: LayerHandle) {
        DispatchQueue.main.async { withExtendedLifetime(handle) {} }
    }

    // MARK: touch, in drawable pixels

    private func pick(x: Double, y: Double) -> Vector3? {
        guard let renderer else { return nil }
        return session.withSimulation { sim in renderer.pick(sim, x: x, y: y) } ?? nil
    }

    func tap(x: Double, y: Double) {
        guard let hit = pick(x: x, y: y), let planner = session.pokePlanner() else { return }
        session.poke(at: hit, impulse: planner.tapImpulse(at: hit), radius: planner.radius)
    }

    /// A one-finger drag began: it pokes when it starts on the body, else it orbits.
    func dragBegan(x: Double, y: Double, time: CFTimeInterval) {
        if let hit = pick(x: x, y: y), CameraGestures.intent(fingers: 1, startsOnBody: true) == .poke,
           let planner = session.pokePlanner() {
            drag = .poke(planner, hit, time)
        } else {
            drag = .orbit
        }
    }

    fileprivate func dragMoved(_ move: DragMove) {
        switch drag {
        case .none:
            break
        case .orbit:
            orbit(dx: move.dx, dy: move.dy)
        case let .poke(planner, last, lastTime):
            guard let hit = pick(x: move.x, y: move.y) else { return }
            let impulse = planner.dragImpulse(from: last, to: hit, seconds: move.time - lastTime)
            session.poke(at: hit, impulse: impulse, radius: planner.radius)
            drag = .poke(planner, hit, move.time)
        }
    }

    func dragEnded() { drag = .none }

    /// An orbiting drag of (dx, dy) points.
    func orbit(dx: Double, dy: Double) {
        let o = gestures.orbit(dx: dx, dy: dy)
        renderer?.orbit(dYaw: o.dYaw, dPitch: o.dPitch)
    }

    func pinch(previous: Double, current: Double) {
        renderer?.zoom(factor: gestures.zoom(previous: previous, current: current))
    }

    func resetCamera() { renderer?.resetCamera() }

    /// The thread is ending: the renderer lets go of the layer before it goes.
    fileprivate func close() { detach() }
}

/// CADisplayLink retains its target; this proxy holds the loop weakly, and invalidates the
/// link at the first frame after the loop is gone (its thread has ended).
@MainActor
private final class DisplayLinkTarget: NSObject {
    weak var loop: StepLoop?
    init(_ loop: StepLoop) { self.loop = loop }
    @objc func tick(_ link: CADisplayLink) {
        guard let loop else { return link.invalidate() }
        loop.tick()
    }
}
