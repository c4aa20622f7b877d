// XCTest entry point for Linux without SwiftPM (test-linux.sh compiles the cases with this;
// on a Mac, SwiftPM/xcodebuild discover them and this file is not part of the package).
import XCTest

// The app's renderer calls, once the bindings export the renderer (test-linux.sh defines
// HOOKE_RENDERER then and compiles App/Sources/RendererDriver.swift in).
#if HOOKE_RENDERER
let rendererTests = [testCase(RendererDriverTests.allTests)]
#else
let rendererTests: [XCTestCaseEntry] = []
#endif

XCTMain([
    testCase(StatisticsTests.allTests),
    testCase(FormatTests.allTests),
    testCase(ChoicesTests.allTests),
    testCase(PaperTablesTests.allTests),
    testCase(TouchTests.allTests),
    testCase(SessionTests.allTests),
    testCase(BenchmarkTests.allTests),
] + rendererTests)
