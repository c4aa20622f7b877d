// The app's main-actor models in the app host (simulator): actions run on the step loop's
// thread, the display link drives its frames, and snapshots and timings arrive on the main
// actor. (HookeCore's own cases run in HookeCoreTests.)
import Hooke
import HookeCore
@testable import HookeApp
import XCTest

@MainActor
final class SimulationModelTests: XCTestCase {
    func testStartingStepsOffTheMainActorAndPublishesTimings() async throws {
        let model = SimulationModel(selection: .standard)
        // The scene is built on the loop thread: nothing is there when init returns.
        XCTAssertFalse(model.isReady)
        XCTAssertEqual(model.state.nodes, 0)
        await model.settled()
        XCTAssertTrue(model.isReady)
        XCTAssertEqual(model.state.phase, .idle)
        XCTAssertEqual(model.state.nodes, 2500)
        model.start()
        await model.settled()
        XCTAssertEqual(model.state.phase, .running)
        let deadline = Date().addingTimeInterval(10)
        while model.snapshot.statistics.totalMs == nil && Date() < deadline {
            try await Task.sleep(nanoseconds: 50_000_000)
        }
        let total = try XCTUnwrap(model.snapshot.statistics.totalMs, "no timings within 10 s")
        XCTAssertTrue(total.mean > 0)
        XCTAssertNotNil(model.snapshot.lastReport)
        model.pause()
        await model.settled()
        XCTAssertEqual(model.state.phase, .paused)
    }

    func testBackgroundPausesAndForegroundResumes() async {
        let model = SimulationModel(selection: .standard)
        model.start()
        model.visibilityChanged(visible: false)
        await model.settled()
        XCTAssertEqual(model.state.phase, .paused)
        model.visibilityChanged(visible: true)
        await model.settled()
        XCTAssertEqual(model.state.phase, .running)
        model.pause()
        await model.settled()
    }

    func testUnavailableBackendsShowTheirReason() async {
        let model = SimulationModel(selection: .standard)
        await model.settled()
        XCTAssertFalse(model.state.backends.isEmpty, "the backends are probed on the loop thread")
        for o in model.state.backends where !o.isAvailable {
            var s = model.state.selection
            s.backend = o.backend
            model.select(s)
            await model.settled()
            XCTAssertEqual(model.state.selection.backend, .threads)
            XCTAssertEqual(model.state.notice?.contains(o.unavailableReason!), true)
        }
    }

    func testLaunchArgumentsSelect() async throws {
        let s = try Selection(arguments: ["-hooke.model", "sphere", "-hooke.backend", "serial"])
        let model = SimulationModel(selection: s)
        await model.settled()
        XCTAssertEqual(model.state.selection.model, .sphere)
        XCTAssertEqual(model.state.selection.backend, .serial)
    }

    func testMainActorIsFreeWhileTheLoopBuildsAScene() async {
        let model = SimulationModel(selection: .standard)
        await model.settled()
        var big = model.state.selection
        big.resolution = "100x100"
        model.select(big)
        // The rebuild runs on the loop thread; the main actor goes on at once and sees the old
        // scene until the new one is reported.
        XCTAssertEqual(model.state.nodes, 2500)
        await model.settled()
        XCTAssertEqual(model.state.nodes, 10_000)
    }
}
