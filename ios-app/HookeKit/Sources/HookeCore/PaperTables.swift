// The paper's timing tables (Hong, Jeon, Yum and Lee 2016; Nexus 7 (2013), ms per step), as
// the Rust core parses them: the same data `hooke paper` prints.
import Foundation
import Hooke

/// The paper's Tables 1 (cloth) and 3 (multi-body drops).
public struct PaperTables: Sendable {
    public let source: String
    public let table1: PaperTable
    public let table3: PaperTable

    /// The tables built into the library.
    public static let builtIn: PaperTables = {
        do {
            return PaperTables(source: try paperSource(), table1: PaperTable(try paperTable(number: 1)),
                               table3: PaperTable(try paperTable(number: 3)))
        } catch {
            // The data is compiled into the library and checked by its tests: this is a broken build.
            fatalError("the built-in paper tables do not load: \(error)")
        }
    }()

    public func table(_ number: Int) -> PaperTable? {
        switch number {
        case 1: table1
        case 3: table3
        default: nil
        }
    }
}

/// One of the paper's timing tables.
public struct PaperTable: Sendable {
    private let table: Hooke.PaperTable

    init(_ table: Hooke.PaperTable) { self.table = table }

    /// 1 (cloth) or 3 (drops).
    public var number: Int { Int(table.number) }
    public var title: String { table.title }
    /// Cloth "WxH" or drop node counts, as the FFI's resolution strings.
    public var sizes: [String] { table.sizes }
    public var nodes: [Int] { table.nodes.map(Int.init) }
    /// The paper's spring counts (each spring counted at both ends).
    public var springsPaper: [Int] { table.springsPaper.map(Int.init) }
    /// The paper's integrators, in the table's order.
    public var integrators: [Integrator] { table.integrators }
    /// Our backends that match the paper's columns, in their order.
    public var backends: [Backend] { table.backends }
    /// The paper's columns: Table 1 cpu, threads, gpu; Table 3 cpu, threads, gpu_threads.
    public var columns: [String] { table.columns }

    /// The model the table's scenes use.
    public var model: String { table.model.name }

    /// The paper's ms per step for size index `size`, an integrator (the paper's name) and a column.
    public func ms(size: Int, integrator: String, column: String) -> Double? {
        guard let values = table.ms[integrator]?[column], values.indices.contains(size) else { return nil }
        return values[size]
    }

    /// Our backend's counterpart among the paper's columns (serial ~ cpu, threads and
    /// paper-mutex ~ threads, the GPU backends ~ gpu in Table 1 and gpu_threads in Table 3).
    public func column(for backend: Backend) -> String { paperColumn(table: table.number, backend: backend) }
}
