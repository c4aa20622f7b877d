// XCTest entry point for Linux without SwiftPM (test discovery needs `swift test`).
import XCTest

XCTMain([testCase(SimulationTests.allTests), testCase(AppCoreTests.allTests)])
