// Numbers as the overlay and the tables print them (the Rust core formats them), and a text
// table rendered as markdown (to share) or as aligned plain text (monospaced).
import Foundation
import Hooke

public enum Format {
    /// The overlay's ms: three significant figures where they fit (0.0123, 1.23, 12.3, 123);
    /// "–" for none.
    public static func ms(_ value: Double?) -> String { formatMs(value: value) }

    /// ms as the benchmark tables print them (`hooke paper`'s precision): 2733, 19.48, 0.0137.
    public static func tableMs(_ value: Double?) -> String { formatTableMs(value: value) }

    /// Seconds: 3 decimals from 0.1 s, else 3 significant digits in exponent form ("1.50e-04 s").
    public static func seconds(_ value: Double) -> String { formatSeconds(value: value) }

    /// A rate: one decimal below 10, else an integer in groups of three ("12 345"); "–" for none.
    public static func rate(_ value: Double?) -> String { formatRate(value: value) }

    /// Frames per second, as any rate.
    public static func fps(_ value: Double?) -> String { formatRate(value: value) }

    /// How many times faster ours is than the paper's: "12×" from 10, "1.5×" below; "–" for none.
    public static func speedup(_ value: Double?) -> String { formatSpeedup(value: value) }

    /// Simulated seconds per second of stepping: "0.97x real time", "14x real time"; "–" for none.
    public static func realtime(_ factor: Double?) -> String { formatRealtime(factor: factor) }

    /// A length in metres as cm, mm or m, whichever reads best: "3.7 cm", "0.42 mm", "2.0e-06 m".
    public static func length(_ m: Double) -> String { formatLength(metres: m) }

    /// A method as the pickers name it: "euler", "projective bdf2 multigrid x8" (defaults left out).
    public static func method(_ c: MethodChoice) -> String { formatMethod(choice: c) }

    /// The applied method and its published error (the Rust core's line).
    public static func published(_ c: MethodChoice, goal: MethodGoal) -> String {
        formatPublished(choice: c, goal: goal)
    }

    /// The work line of a step report: springs, nodes and floor tests per step, and the
    /// bodies asleep (what the scene skips shows here).
    public static func work(_ r: StepReport) -> String {
        "per step: \(grouped(Int(r.springsEvaluated))) springs · \(grouped(Int(r.nodesIntegrated))) nodes · "
            + "\(grouped(Int(r.collisionTests))) floor tests · \(r.sleepingBodies)/\(r.bodies) asleep"
    }

    /// An integer with groups of three digits separated by spaces ("2 094 002").
    public static func grouped(_ n: Int) -> String { formatCount(value: Int64(n)) }
}

/// A table of strings with a header row; numbers right-aligned.
public struct TextTable: Equatable, Sendable {
    public enum Alignment: Equatable, Sendable { case left, right }

    public var header: [String]
    public var alignments: [Alignment]
    public var rows: [[String]]

    public init(header: [String], alignments: [Alignment], rows: [[String]]) {
        precondition(header.count == alignments.count && rows.allSatisfy { $0.count == header.count },
                     "every row has one cell per column")
        self.header = header
        self.alignments = alignments
        self.rows = rows
    }

    /// GitHub markdown: `|---|` rules, `---:` for right-aligned columns; pipes in cells escaped.
    public var markdown: String {
        func line(_ cells: [String]) -> String {
            "| " + cells.map { $0.replacingOccurrences(of: "|", with: "\\|") }.joined(separator: " | ") + " |"
        }
        let rule = "|" + alignments.map { $0 == .right ? "---:|" : "---|" }.joined()
        return ([line(header), rule] + rows.map(line)).joined(separator: "\n") + "\n"
    }

    /// Columns padded to their widest cell and separated by two spaces, a dashed rule under
    /// the header; no trailing spaces.
    public var plainText: String {
        let widths = header.indices.map { c in ([header] + rows).map { $0[c].count }.max() ?? 0 }
        func line(_ cells: [String]) -> String {
            let padded = cells.enumerated().map { c, s -> String in
                let pad = String(repeating: " ", count: widths[c] - s.count)
                return alignments[c] == .right ? pad + s : s + pad
            }
            return padded.joined(separator: "  ").replacingOccurrences(of: "\\s+$", with: "", options: .regularExpression)
        }
        let rule = widths.map { String(repeating: "-", count: $0) }.joined(separator: "  ")
        return ([line(header), rule] + rows.map(line)).joined(separator: "\n") + "\n"
    }
}
