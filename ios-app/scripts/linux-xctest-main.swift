// XCTest entry point for Linux without SwiftPM (test-linux.sh compiles the cases with this;
// on a Mac, SwiftPM/xcodebuild discover them and this file is not part of the package).
import XCTest

XCTMain([
    testCase(StatisticsTests.allTests),
    testCase(FormatTests.allTests),
    testCase(ChoicesTests.allTests),
    testCase(PaperTablesTests.allTests),
    testCase(TouchTests.allTests),
    testCase(SessionTests.allTests),
    testCase(BenchmarkTests.allTests),
])
