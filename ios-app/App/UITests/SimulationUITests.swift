// XCUITest on the simulator: start cloth 50x50 on the threads backend and see timings; run
// the smallest row of Table 1 and see the table.
import XCTest

// XCUIApplication and its elements belong to the main actor (Swift 6 language mode).
final class SimulationUITests: XCTestCase {
    @MainActor
    func testCloth50x50OnThreadsShowsTimings() throws {
        continueAfterFailure = false
        let app = XCUIApplication()
        app.launchArguments = ["-hooke.model", "cloth", "-hooke.resolution", "50x50",
                               "-hooke.integrator", "euler", "-hooke.backend", "threads"]
        app.launch()

        let start = app.buttons["button.start"]
        XCTAssertTrue(start.waitForExistence(timeout: 60))
        XCTAssertTrue(app.buttons["picker.backend"].label.contains("threads"), app.buttons["picker.backend"].label)
        let overlay = app.staticTexts["overlay.total"]
        XCTAssertTrue(overlay.waitForExistence(timeout: 10))
        // The scene is built off the main actor: the controls are enabled once it is there.
        let built = app.staticTexts.matching(NSPredicate(format: "label CONTAINS %@", "2500 nodes")).firstMatch
        XCTAssertTrue(built.waitForExistence(timeout: 60))
        XCTAssertTrue(start.isEnabled)

        start.tap()
        // The overlay's total ms per step turns from "none" into a number once frames are stepped.
        let timed = NSPredicate(format: "label MATCHES %@", "total [0-9][0-9.]* ms/step.*")
        expectation(for: timed, evaluatedWith: overlay)
        waitForExpectations(timeout: 30)
        let rate = app.staticTexts["overlay.stepsPerSecond"]
        XCTAssertTrue(rate.exists)
        XCTAssertFalse(rate.label.hasSuffix("–"), rate.label)
        XCTAssertTrue(app.buttons["button.pause"].isEnabled)
        app.buttons["button.pause"].tap()
        XCTAssertTrue(app.buttons["button.start"].isEnabled)
    }

    @MainActor
    func testBenchmarkTable1SmallestCloth() throws {
        continueAfterFailure = false
        let app = XCUIApplication()
        app.launchArguments = ["-hooke.benchmarkSizes", "50x50"]
        app.launch()
        app.tabBars.buttons["Benchmark"].tap()
        let run = app.buttons["button.runBenchmark"]
        XCTAssertTrue(run.waitForExistence(timeout: 30))
        run.tap()
        XCTAssertTrue(app.buttons["button.share"].waitForExistence(timeout: 120))
        XCTAssertTrue(app.staticTexts["paper cpu ms"].exists)
        XCTAssertTrue(app.staticTexts["19.48"].exists, "the paper's 50x50 semi-implicit Euler CPU time")
    }
}
