// The paper's timing tables (Hong, Jeon, Yum and Lee 2016; Nexus 7 (2013), ms per step):
// the JSON of rust/hooke-cli/src/hong2016-tables.json, embedded so the app needs no resource
// bundle. PaperTablesTests fails when this copy differs from that file.
import Foundation

/// The paper's Tables 1 (cloth) and 3 (multi-body drops).
public struct PaperTables: Sendable {
    public let source: String
    public let table1: PaperTable
    public let table3: PaperTable

    /// The tables embedded below (decoding them is checked by the tests).
    public static let builtIn: PaperTables = {
        do {
            return try PaperTables(json: Data(embeddedJSON.utf8))
        } catch {
            fatalError("the embedded paper tables do not decode: \(error)")
        }
    }()

    public init(json: Data) throws {
        let raw = try JSONDecoder().decode(Raw.self, from: json)
        source = raw.source
        table1 = PaperTable(number: 1, sizes: raw.table1_cloth.grid ?? [], raw: raw.table1_cloth)
        table3 = PaperTable(number: 3, sizes: raw.table3_mass_spring.nodes.map(String.init), raw: raw.table3_mass_spring)
    }

    public func table(_ number: Int) -> PaperTable? {
        switch number {
        case 1: table1
        case 3: table3
        default: nil
        }
    }

    private struct Raw: Decodable {
        let source: String
        let table1_cloth: RawTable
        let table3_mass_spring: RawTable
    }

    fileprivate struct RawTable: Decodable {
        let grid: [String]?
        let nodes: [Int]
        let springs_paper: [Int]
        let ms: [String: [String: [Double]]]
    }

    /// rust/hooke-cli/src/hong2016-tables.json, verbatim.
    static let embeddedJSON = #"""
{
  "source": "Hong, Jeon, Yum, Lee (2016), Plausible mass-spring system using parallel computing on mobile devices; measured on a Nexus 7 (2013), ms per integration step",
  "note": "The paper's spring counts count each spring at both ends; the cloth sizes W x H are derived from them (unique springs = springs / 2).",
  "table1_cloth": {
    "grid": ["50x50", "70x70", "100x100", "200x200", "500x400", "700x500"],
    "nodes": [2500, 4900, 10000, 40000, 200000, 350000],
    "springs_paper": [29004, 57404, 118004, 476004, 2391004, 4188004],
    "ms": {
      "semi_euler": {"cpu": [19.475, 41.890, 80.480, 331.933, 1642.693, 2733.484],
                     "threads": [6.60, 13.12, 21.98, 76.10, 349.11, 586.35],
                     "gpu": [1.827, 1.963, 2.791, 20.264, 67.130, 115.015]},
      "midpoint":   {"cpu": [20.377, 44.047, 84.103, 345.238, 1719.711, 2852.775],
                     "threads": [7.03, 13.50, 23.59, 79.02, 368.26, 629.23],
                     "gpu": [1.735, 1.899, 2.765, 21.986, 68.454, 117.237]},
      "rk4":        {"cpu": [23.954, 50.95, 97.763, 399.049, 1922.532, 3335.518],
                     "threads": [7.94, 15.39, 26.70, 92.71, 453.14, 778.48],
                     "gpu": [1.688, 1.793, 2.800, 22.393, 68.117, 115.649]}
    }
  },
  "table2_objects": {
    "box":    {"nodes": [700, 1579, 2941], "springs_paper": [12921, 30015, 58410]},
    "sphere": {"nodes": [726, 1599, 3002], "springs_paper": [14145, 32511, 60651]},
    "torus":  {"nodes": [620, 962, 1977],  "springs_paper": [11070, 17541, 39033]},
    "sizes": ["small", "medium", "large"]
  },
  "table3_mass_spring": {
    "nodes": [3858, 4737, 7282, 10223, 20587, 38233],
    "springs_paper": [72951, 90045, 142662, 201072, 408870, 759330],
    "ms": {
      "semi_euler": {"cpu": [33.43, 52.68, 83.49, 112.92, 254.83, 469.93],
                     "threads": [24.94, 29.74, 41.28, 95.82, 184.28, 331.97],
                     "gpu_threads": [10.93, 15.29, 23.22, 31.89, 68.38, 127.45]},
      "midpoint":   {"cpu": [41.39, 58.15, 86.82, 130.52, 245.70, 472.29],
                     "threads": [28.84, 33.92, 53.82, 98.53, 152.94, 282.93],
                     "gpu_threads": [11.21, 16.84, 24.53, 34.18, 71.82, 130.84]},
      "rk4":        {"cpu": [49.24, 66.25, 94.04, 145.29, 259.39, 513.86],
                     "threads": [30.84, 38.13, 59.83, 103.21, 167.32, 325.41],
                     "gpu_threads": [13.34, 19.42, 27.92, 35.33, 73.41, 138.98]}
    }
  }
}
"""#
}

/// One of the paper's timing tables.
public struct PaperTable: Sendable {
    /// 1 (cloth) or 3 (drops).
    public let number: Int
    /// Cloth "WxH" or drop node counts, as the FFI's resolution strings.
    public let sizes: [String]
    public let nodes: [Int]
    /// The paper's spring counts (each spring counted at both ends).
    public let springsPaper: [Int]
    /// The paper's integrator names, in the table's order.
    public static let integrators = ["semi_euler", "midpoint", "rk4"]
    /// The paper's columns: Table 1 cpu, threads, gpu; Table 3 cpu, threads, gpu_threads.
    public let columns: [String]
    /// ms per step: integrator -> column -> one value per size.
    private let ms: [String: [String: [Double]]]

    fileprivate init(number: Int, sizes: [String], raw: PaperTables.RawTable) {
        self.number = number
        self.sizes = sizes
        nodes = raw.nodes
        springsPaper = raw.springs_paper
        ms = raw.ms
        let order = ["cpu", "threads", "gpu", "gpu_threads"]
        let present = Set(raw.ms.values.flatMap(\.keys))
        columns = order.filter(present.contains) + present.subtracting(order).sorted()
    }

    /// The model the table's scenes use.
    public var model: String { number == 1 ? "cloth" : "drop" }

    /// The paper's ms per step for size index `size`, an integrator and a column.
    public func ms(size: Int, integrator: String, column: String) -> Double? {
        guard let values = ms[integrator]?[column], values.indices.contains(size) else { return nil }
        return values[size]
    }

    /// Our backend's counterpart among the paper's columns (serial ~ cpu, threads and
    /// paper-mutex ~ threads, the GPU backends ~ gpu in Table 1 and gpu_threads in Table 3).
    public func column(for backend: String) -> String {
        switch backend {
        case "serial": "cpu"
        case "threads", "paper-mutex": "threads"
        default: number == 1 ? "gpu" : "gpu_threads"
        }
    }
}
