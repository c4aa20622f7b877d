// The app's main-actor models in the app host (simulator): the display link drives the step
// loop, and timings arrive on the main actor. (HookeCore's own cases run in HookeCoreTests.)
import Hooke
import HookeCore
@testable import HookeApp
import XCTest

@MainActor
final class SimulationModelTests: XCTestCase {
    func testStartingStepsOffTheMainActorAndPublishesTimings() async throws {
        let model = SimulationModel(selection: .standard)
        XCTAssertEqual(model.state.phase, .idle)
        XCTAssertEqual(model.state.nodes, 2500)
        model.start()
        XCTAssertEqual(model.state.phase, .running)
        let deadline = Date().addingTimeInterval(10)
        while model.snapshot.statistics.totalMs == nil && Date() < deadline {
            try await Task.sleep(nanoseconds: 50_000_000)
        }
        let total = try XCTUnwrap(model.snapshot.statistics.totalMs, "no timings within 10 s")
        XCTAssertTrue(total.mean > 0)
        XCTAssertNotNil(model.snapshot.lastReport)
        model.pause()
        XCTAssertEqual(model.state.phase, .paused)
    }

    func testBackgroundPausesAndForegroundResumes() {
        let model = SimulationModel(selection: .standard)
        model.start()
        model.visibilityChanged(visible: false)
        XCTAssertEqual(model.state.phase, .paused)
        model.visibilityChanged(visible: true)
        XCTAssertEqual(model.state.phase, .running)
        model.pause()
    }

    func testUnavailableBackendsShowTheirReason() {
        let model = SimulationModel(selection: .standard)
        for o in model.state.backends where !o.isAvailable {
            var s = model.state.selection
            s.backend = o.backend
            model.select(s)
            XCTAssertEqual(model.state.selection.backend, .threads)
            XCTAssertEqual(model.state.notice?.contains(o.unavailableReason!), true)
        }
    }

    func testLaunchArgumentsSelect() throws {
        let s = try Selection(arguments: ["-hooke.model", "sphere", "-hooke.backend", "serial"])
        let model = SimulationModel(selection: s)
        XCTAssertEqual(model.state.selection.model, .sphere)
        XCTAssertEqual(model.state.selection.backend, .serial)
    }
}
