// Number formats and the text table, character for character.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class FormatTests: XCTestCase {
    static let allTests = [
        ("testNumbers", testNumbers),
        ("testMethodLines", testMethodLines),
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
        XCTAssertEqual(Format.realtime(0.9712), "0.97x real time")
        XCTAssertEqual(Format.realtime(14.4), "14x real time")
        XCTAssertEqual(Format.realtime(nil), "– real time")
        XCTAssertEqual(Format.length(0.0372), "3.7 cm")
        XCTAssertEqual(Format.length(4.2e-4), "0.42 mm")
        XCTAssertEqual(Format.length(2e-6), "2.0e-06 m")
    }

    func testMethodLines() {
        let projective = MethodChoice(integrator: .projective, scheme: .bdf2, globalSolve: nil, iterations: 8, anderson: true,
                                      dt: 1.0 / 60, rmsErrorM: 0.0372, maxErrorM: 0.11, comErrorM: 0.0087,
                                      realtimeFactor: 1.6, machine: "pixel 8", tEnd: 1.0, resolution: "50x50",
                                      nodes: 2500, exactSize: true, goalMet: true)
        XCTAssertEqual(Format.method(projective), "projective bdf2 x8")
        XCTAssertEqual(Format.published(projective, goal: .realTime),
                       "real time: projective bdf2 x8 · RMS error 3.7 cm at 1 s (1.60x real time on pixel 8)")
        var euler = projective
        euler.integrator = .euler
        euler.scheme = nil
        euler.iterations = nil
        euler.machine = nil
        euler.tEnd = 0.5
        euler.realtimeFactor = 0.4
        euler.exactSize = false
        euler.resolution = "20x20"
        euler.goalMet = false
        XCTAssertEqual(Format.method(euler), "euler")
        XCTAssertEqual(Format.published(euler, goal: .accurate),
                       "accurate: euler · RMS error 3.7 cm at 0.50 s (0.40x real time) · measured at 20x20 · none met the goal")
        var multigrid = projective
        multigrid.scheme = nil
        multigrid.iterations = nil
        multigrid.globalSolve = .multigrid
        XCTAssertEqual(Format.method(multigrid), "projective multigrid")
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
