// Number formats and the text table, character for character.
import Foundation
@testable import HookeCore
import XCTest

final class FormatTests: XCTestCase {
    static let allTests = [
        ("testNumbers", testNumbers),
        ("testMarkdownTable", testMarkdownTable),
        ("testPlainTextTable", testPlainTextTable),
    ]

    func testNumbers() {
        XCTAssertEqual(Format.ms(2733.484), "2733")
        XCTAssertEqual(Format.ms(100), "100")
        XCTAssertEqual(Format.ms(6.6), "6.60")
        XCTAssertEqual(Format.ms(1), "1.00")
        XCTAssertEqual(Format.ms(0.5), "0.5000")
        XCTAssertEqual(Format.ms(nil), "–")
        XCTAssertEqual(Format.ms(.nan), "–")
        XCTAssertEqual(Format.seconds(1.5e-4), "1.50e-04 s")
        XCTAssertEqual(Format.seconds(0.25), "0.250 s")
        XCTAssertEqual(Format.seconds(0), "0.000 s")
        XCTAssertEqual(Format.speedup(12.4), "12×")
        XCTAssertEqual(Format.speedup(1.54), "1.5×")
        XCTAssertEqual(Format.speedup(nil), "–")
        XCTAssertEqual(Format.speedup(0), "–")
        XCTAssertEqual(Format.rate(12345.6), "12 346")
        XCTAssertEqual(Format.rate(nil), "–")
        XCTAssertEqual(Format.fps(59.94), "59.9")
        XCTAssertEqual(Format.grouped(2_094_002), "2 094 002")
        XCTAssertEqual(Format.grouped(999), "999")
        XCTAssertEqual(Format.grouped(-1000), "-1 000")
        XCTAssertEqual(Format.grouped(0), "0")
    }

    let table = TextTable(header: ["size", "serial ms", "note"], alignments: [.left, .right, .left],
                          rows: [["50x50", "0.0310", "a|b"], ["700x500", "12.50", ""]])

    func testMarkdownTable() {
        XCTAssertEqual(table.markdown, """
            | size | serial ms | note |
            |---|---:|---|
            | 50x50 | 0.0310 | a\\|b |
            | 700x500 | 12.50 |  |

            """)
    }

    func testPlainTextTable() {
        XCTAssertEqual(table.plainText, """
            size     serial ms  note
            -------  ---------  ----
            50x50       0.0310  a|b
            700x500      12.50

            """)
    }
}
