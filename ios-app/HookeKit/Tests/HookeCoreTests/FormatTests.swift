// Number formats and the text table, character for character.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class FormatTests: XCTestCase {
    static let allTests = [
        ("testNumbers", testNumbers),
        ("testGoldenVectors", testGoldenVectors),
        ("testMethodLines", testMethodLines),
        ("testMarkdownTable", testMarkdownTable),
        ("testPlainTextTable", testPlainTextTable),
    ]

    func testNumbers() {
        // The overlay's ms (three significant figures) and the tables' (`hooke paper`'s precision).
        XCTAssertEqual(Format.ms(0.0312), "0.0312")
        XCTAssertEqual(Format.ms(6.6), "6.60")
        XCTAssertEqual(Format.ms(nil), "–")
        XCTAssertEqual(Format.tableMs(2733.484), "2733")
        XCTAssertEqual(Format.tableMs(0.5), "0.5000")
        XCTAssertEqual(Format.seconds(.nan), "– s")
        XCTAssertEqual(Format.fps(59.94), "60")
        XCTAssertEqual(Format.fps(nil), "–")
        XCTAssertEqual(Format.grouped(-1000), "-1 000")
    }

    /// The golden vectors (rust/hooke-ffi/golden/app-core.tsv; the Rust tests and the Android
    /// core's assert them too), through this module's `Format` and `TimingStatistics`.
    func testGoldenVectors() throws {
        func number(_ s: String) -> Double? { s == "none" ? nil : s == "nan" ? .nan : Double(s)! }
        func totals(_ samples: String) throws -> WindowSummary {
            var stats = TimingStatistics(window: 120)
            for (i, v) in samples.split(separator: " ").enumerated() {
                stats.record(TimingSample(steps: 1, forceMs: 0, integrateMs: 0, totalMs: Double(v)!), at: Double(i) / 60)
            }
            return try XCTUnwrap(stats.totalMs)
        }
        var checked = 0
        for line in appCoreGoldenVectors().split(separator: "\n") where !line.hasPrefix("#") && !line.isEmpty {
            let cols = line.split(separator: "\t", omittingEmptySubsequences: false).map(String.init)
            XCTAssertEqual(cols.count, 3, String(line))
            let (kind, input, want) = (cols[0], cols[1], cols[2])
            let got: String
            switch kind {
            case "ms": got = Format.ms(number(input))
            case "table_ms": got = Format.tableMs(number(input))
            case "rate": got = Format.rate(number(input))
            case "count": got = Format.grouped(Int(input)!)
            case "speedup": got = Format.speedup(number(input))
            case "realtime": got = Format.realtime(number(input))
            case "length": got = Format.length(Double(input)!)
            case "seconds": got = Format.seconds(Double(input)!)
            case "summary":
                let s = try totals(input)
                let w = want.split(separator: " ").map { Double($0)! }
                XCTAssertEqual(Double(s.count), w[0], String(line))
                for (g, e) in zip([s.mean, s.min, s.max, s.p50, s.p95], w.dropFirst()) {
                    XCTAssertEqual(g, e, accuracy: 1e-12 * e, String(line))
                }
                got = want
            case "summary_ms":
                let s = try totals(input)
                got = "mean \(Format.ms(s.mean)) p95 \(Format.ms(s.p95))"
            default:
                XCTFail("unknown kind in \(line)")
                continue
            }
            XCTAssertEqual(got, want, String(line))
            checked += 1
        }
        XCTAssertGreaterThanOrEqual(checked, 40)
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
