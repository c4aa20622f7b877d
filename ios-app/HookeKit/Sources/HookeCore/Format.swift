// Numbers as the overlay and the tables print them, and a text table rendered as markdown
// (to share) or as aligned plain text (monospaced).
import Foundation
import Hooke

public enum Format {
    /// ms with the CLI's precision (`hooke paper`): 0 decimals from 100 ms, 2 from 1 ms,
    /// 4 below; "–" for none.
    public static func ms(_ value: Double?) -> String {
        guard let m = value, m.isFinite else { return "–" }
        if m >= 100 { return String(format: "%.0f", m) }
        if m >= 1 { return String(format: "%.2f", m) }
        return String(format: "%.4f", m)
    }

    /// Seconds: 3 decimals from 0.1 s, else 3 significant digits in exponent form ("1.50e-04 s").
    public static func seconds(_ value: Double) -> String {
        guard value.isFinite else { return "\(value) s" }
        if abs(value) >= 0.1 || value == 0 { return String(format: "%.3f s", value) }
        return String(format: "%.2e s", value)
    }

    /// A count per second, no decimals, thin groups of three ("12 345"); "–" for none.
    public static func rate(_ value: Double?) -> String {
        guard let v = value, v.isFinite else { return "–" }
        return grouped(Int(v.rounded()))
    }

    /// Frames per second, one decimal; "–" for none.
    public static func fps(_ value: Double?) -> String {
        guard let v = value, v.isFinite else { return "–" }
        return String(format: "%.1f", v)
    }

    /// How many times faster ours is than the paper's: "12×" from 10, "1.5×" below; "–" for none.
    public static func speedup(_ value: Double?) -> String {
        guard let v = value, v.isFinite, v > 0 else { return "–" }
        return v >= 10 ? String(format: "%.0f×", v) : String(format: "%.1f×", v)
    }

    /// Simulated seconds per second of stepping: "0.97x real time", "14x real time"; "–" for none.
    public static func realtime(_ factor: Double?) -> String {
        guard let f = factor, f.isFinite else { return "– real time" }
        return f < 10 ? String(format: "%.2fx real time", f) : String(format: "%.0fx real time", f)
    }

    /// A length in metres as cm, mm or m, whichever reads best: "3.7 cm", "0.42 mm", "2.0e-06 m".
    public static func length(_ m: Double) -> String {
        guard m.isFinite else { return "–" }
        if m >= 0.01 { return String(format: "%.1f cm", m * 100) }
        if m >= 1e-4 { return String(format: "%.2f mm", m * 1000) }
        return String(format: "%.1e m", m)
    }

    /// A method as the pickers name it: "euler", "projective bdf2 multigrid x8" (defaults left out).
    public static func method(_ c: MethodChoice) -> String {
        guard c.integrator == .projective else { return c.integrator.name }
        return (["projective", c.scheme?.name, c.globalSolve?.name, c.iterations.map { "x\($0)" }] as [String?])
            .compactMap { $0 }.joined(separator: " ")
    }

    /// The applied method and its published error, e.g. "real time: projective bdf2 x8 · RMS
    /// error 5.0 cm at 1 s (1.60x real time on pixel 8)", with the size it was measured at when
    /// that is not the scene's, and a note when the table had no method meeting the goal.
    public static func published(_ c: MethodChoice, goal: MethodGoal) -> String {
        let at = c.tEnd.map { $0 == $0.rounded() ? String(format: " at %.0f s", $0) : String(format: " at %.2f s", $0) } ?? ""
        let machine = c.machine.map { " on \($0)" } ?? ""
        let size = c.exactSize ? "" : " · measured at \(c.resolution)"
        let unmet = c.goalMet ? "" : " · none met the goal"
        return "\(goal.label.lowercased()): \(method(c)) · RMS error \(length(c.rmsErrorM))\(at) "
            + "(\(realtime(c.realtimeFactor))\(machine))\(size)\(unmet)"
    }

    /// The work line of a step report: springs, nodes and floor tests per step, and the
    /// bodies asleep (what the scene skips shows here).
    public static func work(_ r: StepReport) -> String {
        "per step: \(grouped(Int(r.springsEvaluated))) springs · \(grouped(Int(r.nodesIntegrated))) nodes · "
            + "\(grouped(Int(r.collisionTests))) floor tests · \(r.sleepingBodies)/\(r.bodies) asleep"
    }

    /// An integer with groups of three digits separated by spaces ("2 094 002").
    public static func grouped(_ n: Int) -> String {
        let digits = String(n.magnitude)
        var out = ""
        for (i, c) in digits.enumerated() {
            if i > 0 && (digits.count - i) % 3 == 0 { out.append(" ") }
            out.append(c)
        }
        return n < 0 ? "-" + out : out
    }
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
