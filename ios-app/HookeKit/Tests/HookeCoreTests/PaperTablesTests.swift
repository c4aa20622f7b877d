// The paper tables as the Rust core reads them: the same as the CLI's JSON file.
import Foundation
import Hooke
@testable import HookeCore
import XCTest

final class PaperTablesTests: XCTestCase {
    static let allTests = [
        ("testTheLibrarysTablesAreTheCliJson", testTheLibrarysTablesAreTheCliJson),
        ("testTablesReadAsThePaperPrintsThem", testTablesReadAsThePaperPrintsThem),
    ]

    /// rust/hooke-paper/hong2016-tables.json: HOOKE_PAPER_JSON (test-linux.sh sets it) or
    /// found from this file's path (a checkout on a Mac).
    func cliJson() throws -> Data {
        let env = ProcessInfo.processInfo.environment["HOOKE_PAPER_JSON"]
        let fromSource = URL(fileURLWithPath: #filePath).deletingLastPathComponent()
            .appendingPathComponent("../../../../rust/hooke-paper/hong2016-tables.json").standardized.path
        for path in [env, fromSource].compactMap({ $0 }) where FileManager.default.fileExists(atPath: path) {
            return try Data(contentsOf: URL(fileURLWithPath: path))
        }
        throw XCTSkip("hong2016-tables.json not reachable from here (set HOOKE_PAPER_JSON)")
    }

    func testTheLibrarysTablesAreTheCliJson() throws {
        let file = try XCTUnwrap(try JSONSerialization.jsonObject(with: cliJson()) as? [String: Any])
        XCTAssertEqual(file["source"] as? String, PaperTables.builtIn.source)
        for (key, table) in [("table1_cloth", PaperTables.builtIn.table1), ("table3_mass_spring", PaperTables.builtIn.table3)] {
            let raw = try XCTUnwrap(file[key] as? [String: Any], key)
            XCTAssertEqual(raw["nodes"] as? [Int], table.nodes, key)
            XCTAssertEqual(raw["springs_paper"] as? [Int], table.springsPaper, key)
            let ms = try XCTUnwrap(raw["ms"] as? [String: [String: [Double]]], key)
            for (integrator, columns) in ms {
                for (column, values) in columns {
                    XCTAssertEqual(values.indices.map { table.ms(size: $0, integrator: integrator, column: column) }, values,
                                   "\(key) \(integrator) \(column)")
                }
            }
        }
    }

    func testTablesReadAsThePaperPrintsThem() throws {
        let t = PaperTables.builtIn
        XCTAssertTrue(t.source.contains("Nexus 7"))
        XCTAssertEqual(t.table1.sizes, ["50x50", "70x70", "100x100", "200x200", "500x400", "700x500"])
        XCTAssertEqual(t.table1.nodes, [2500, 4900, 10000, 40000, 200000, 350000])
        XCTAssertEqual(t.table1.springsPaper.last, 4_188_004)
        XCTAssertEqual(t.table1.columns, ["cpu", "threads", "gpu"])
        XCTAssertEqual(t.table3.columns, ["cpu", "threads", "gpu_threads"])
        XCTAssertEqual(t.table1.ms(size: 0, integrator: "semi_euler", column: "cpu"), 19.475)
        XCTAssertEqual(t.table1.ms(size: 5, integrator: "rk4", column: "gpu"), 115.649)
        XCTAssertEqual(t.table3.ms(size: 0, integrator: "midpoint", column: "gpu_threads"), 11.21)
        XCTAssertNil(t.table1.ms(size: 6, integrator: "rk4", column: "gpu"))
        XCTAssertNil(t.table1.ms(size: 0, integrator: "verlet", column: "cpu"))
        XCTAssertEqual([Backend.serial, .threads, .paperMutex, .gpu, .gpuHybrid].map(t.table1.column(for:)),
                       ["cpu", "threads", "threads", "gpu", "gpu"])
        XCTAssertEqual(t.table3.column(for: .gpuHybrid), "gpu_threads")
        XCTAssertEqual(t.table1.title, "Table 1: cloth")
        XCTAssertEqual(t.table3.backends, [.serial, .threads, .gpuHybrid])
        XCTAssertEqual(t.table1.integrators, [.euler, .midpoint, .rk4])
        XCTAssertEqual(t.table3.model, "drop")
        XCTAssertNil(t.table(2))
    }
}
