//! TetGen `.node` / `.ele` reading and writing.

use std::path::PathBuf;

use hooke_mesh::{MeshError, Resolution, Shape, TetMesh, parse_tetgen, read_tetgen, stuffed, write_tetgen};

/// A fresh, empty directory for one test.
fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hooke-mesh-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Two tets sharing a face, 1-based, with comments, blank lines, attributes and markers.
const NODE: &str = "\
# two tets
5  3  1  1   # points, dim, attributes, markers

1  0.0 0.0 0.0   7.5  1
2  1.0 0.0 0.0   7.5  1   # a comment after the fields
3\t0.0 1.0 0.0   7.5  0
4  0.0 0.0 1.0   7.5  0
5  1.0 1.0 1.0   7.5  -1
";
const ELE: &str = "\
2 4 1
# first tet is written with negative orientation
1  1 3 2 4   0.5
2  5 4 3 2   0.5
";

fn parse(node: &str, ele: &str) -> Result<TetMesh, MeshError> {
    parse_tetgen("x.node", node, "x.ele", ele)
}

/// The error message of a parse that must fail.
fn error(node: &str, ele: &str) -> String {
    match parse(node, ele) {
        Ok(m) => panic!("parsed unexpectedly: {m:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn parses_tetgen_output() {
    let mesh = parse(NODE, ELE).expect("valid files");
    assert_eq!(mesh.node_count(), 5);
    assert_eq!(mesh.positions[4], [1.0, 1.0, 1.0]);
    assert_eq!(mesh.tets.len(), 2);
    // The first tet was negative and got two nodes swapped; both are positive now.
    assert_eq!(mesh.tets[0], [0, 2, 3, 1]);
    assert!((mesh.tet_volume(0) - 1.0 / 6.0).abs() < 1e-15);
    assert!((mesh.tet_volume(1) - 1.0 / 3.0).abs() < 1e-15);
    assert!(mesh.validate().is_ok());
}

#[test]
fn zero_based_files_and_short_headers() {
    let node = "4 3\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
    let ele = "1 4\n0 0 1 2 3\n";
    let mesh = parse(node, ele).expect("valid files");
    assert_eq!(mesh.tets, vec![[0, 1, 2, 3]]);
    // Exponents, signs and CRLF line ends are fine too.
    let node = "4 3 0 0\r\n0 0e0 -0 +0.0\r\n1 1E0 0 0\r\n2 0 1.0e+0 0\r\n3 0 0 10e-1\r\n";
    assert_eq!(parse(node, ele).expect("valid files").positions[3], [0.0, 0.0, 1.0]);
}

#[test]
fn ten_node_tets_use_their_corners() {
    // A quadratic tet: four corners and six mid-edge nodes (numbered 4..9).
    let mut node = String::from("10 3 0 0\n");
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.5, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.0, 0.5, 0.0],
        [0.0, 0.0, 0.5],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    for (i, q) in p.iter().enumerate() {
        node += &format!("{i} {} {} {}\n", q[0], q[1], q[2]);
    }
    let ele = "1 10 0\n0 0 1 2 3 4 5 6 7 8 9\n";
    let mesh = parse(&node, ele).expect("valid files");
    assert_eq!(mesh.node_count(), 4);
    assert_eq!(mesh.tets, vec![[0, 1, 2, 3]]);
    assert!(mesh.validate().is_ok());
}

#[test]
fn round_trip_is_exact() {
    let dir = scratch_dir("roundtrip");
    for (shape, res) in
        [(Shape::Sphere, Resolution::Small), (Shape::Box, Resolution::Small), (Shape::Torus, Resolution::Small)]
    {
        let mesh = stuffed(shape, res);
        let path = dir.join(format!("{shape:?}.node"));
        write_tetgen(&mesh, &path).expect("writable");
        assert!(path.with_extension("ele").exists());
        let back = read_tetgen(&path).expect("readable");
        assert_eq!(back.tets, mesh.tets);
        assert_eq!(back.positions.len(), mesh.positions.len());
        let worst = back
            .positions
            .iter()
            .zip(&mesh.positions)
            .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
            .fold(0.0, f64::max);
        assert!(worst <= 1e-12, "{shape:?}: {worst}");
        // Shortest round-trip formatting makes it exact.
        assert_eq!(back, mesh);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_files_are_io_errors() {
    let dir = scratch_dir("missing");
    let node = dir.join("only.node");
    std::fs::write(&node, NODE).expect("writable");
    match read_tetgen(&node) {
        Err(MeshError::Io { path, .. }) => assert!(path.ends_with("only.ele"), "{path}"),
        other => panic!("{other:?}"),
    }
    let err = read_tetgen(&dir.join("nothing.node")).unwrap_err().to_string();
    assert!(err.contains("nothing.node"), "{err}");
    // Writing into a missing directory fails with the path named.
    let mesh = parse(NODE, ELE).expect("valid files");
    let err = write_tetgen(&mesh, &dir.join("no/such/dir.node")).unwrap_err().to_string();
    assert!(err.contains("dir.node"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn node_file_errors_name_the_line() {
    let ele = "1 4 0\n1 1 2 3 4\n";
    let cases: &[(&str, &str, &str)] = &[
        ("", "x.node:1:", "missing header"),
        ("# only a comment\n\n", "x.node:3:", "missing header"),
        ("4\n", "x.node:1:", "header"),
        ("4 3 0 0 9\n", "x.node:1:", "header"),
        ("four 3 0 0\n", "x.node:1:", "number of points"),
        ("# c\n4 2 0 0\n", "x.node:2:", "dimension must be 3"),
        ("4 3 0 2\n", "x.node:1:", "boundary markers"),
        ("4 3 0 0\n1 0 0 0\n2 1 0 0\n", "x.node:4:", "file ends after 2 of 4 points"),
        ("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n\n5 1 1 1\n", "x.node:7:", "extra line"),
        ("4 3 0 0\n1 0 0 0\n2 1 0 zero\n3 0 1 0\n4 0 0 1\n", "x.node:3:", "'zero' is not a number"),
        ("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 inf 0\n4 0 0 1\n", "x.node:4:", "not finite"),
        ("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 NaN\n", "x.node:5:", "not finite"),
        ("4 3 0 0\n1 0 0 0\n2 1 0\n3 0 1 0\n4 0 0 1\n", "x.node:3:", "expected 4 fields"),
        ("4 3 1 0\n1 0 0 0 1\n2 1 0 0\n3 0 1 0 1\n4 0 0 1 1\n", "x.node:3:", "expected 5 fields"),
        ("4 3 0 0\n1 0 0 0\n3 1 0 0\n4 0 1 0\n5 0 0 1\n", "x.node:3:", "numbered consecutively"),
        ("4 3 0 0\n2 0 0 0\n3 1 0 0\n4 0 1 0\n5 0 0 1\n", "x.node:2:", "0 or 1"),
        ("4 3 0 1\n1 0 0 0 a\n2 1 0 0 0\n3 0 1 0 0\n4 0 0 1 0\n", "x.node:2:", "boundary marker"),
        // Counts that would overflow the field count (found by the fuzzer).
        ("4 3 18446744073709551615 1\n", "x.node:1:", "number of attributes 18446744073709551615 is too large"),
        ("4 3 18446744073709551612 0\n1 0 0 0\n", "x.node:1:", "too large"),
    ];
    for (node, at, what) in cases {
        let msg = error(node, ele);
        assert!(msg.starts_with(at), "{node:?}: {msg}");
        assert!(msg.contains(what), "{node:?}: {msg}");
    }
}

#[test]
fn ele_file_errors_name_the_line() {
    let node = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
    let cases: &[(&str, &str, &str)] = &[
        ("", "x.ele:1:", "missing header"),
        ("1\n", "x.ele:1:", "header"),
        ("1 5 0\n", "x.ele:1:", "4 or 10"),
        ("1 4 0\n1 1 2 3 5\n", "x.ele:2:", "node index 5 is out of range"),
        ("1 4 0\n1 0 2 3 4\n", "x.ele:2:", "node index 0 is out of range"),
        ("1 4 0\n1 1 2 -3 4\n", "x.ele:2:", "node index"),
        ("1 4 0\n1 1 2 2 4\n", "x.ele:2:", "uses node 2 twice"),
        ("1 4 0\n1 1 2 3\n", "x.ele:2:", "expected 5 fields"),
        ("2 4 0\n1 1 2 3 4\n", "x.ele:3:", "file ends after 1 of 2 tets"),
        ("1 4 0\n1 1 2 3 4\n# trailing comment\n2 1 2 3 4\n", "x.ele:4:", "extra line"),
        ("2 4 0\n1 1 2 3 4\n3 4 3 2 1\n", "x.ele:3:", "numbered consecutively"),
        ("1 4 1\n1 1 2 3 4 heavy\n", "x.ele:2:", "'heavy' is not a number"),
        ("1 10 18446744073709551610\n", "x.ele:1:", "number of attributes 18446744073709551610 is too large"),
        ("2 4 0\n18446744073709551615 1 2 3 4\n0 1 2 3 4\n", "x.ele:3:", "expected 18446744073709551615 + 1, found 0"),
    ];
    for (ele, at, what) in cases {
        let msg = error(node, ele);
        assert!(msg.starts_with(at), "{ele:?}: {msg}");
        assert!(msg.contains(what), "{ele:?}: {msg}");
    }
}

#[test]
fn degenerate_tets_and_unused_nodes() {
    // Node 4 lies in the plane of 1, 2, 3: zero volume.
    let flat = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 1 1 0\n";
    let msg = error(flat, "1 4 0\n\n1 1 2 3 4\n");
    assert!(msg.starts_with("x.ele:3:"), "{msg}");
    assert!(msg.contains("degenerate: flat"), "{msg}");

    // A needle: its volume (1.7e29) is large, its shape is what is wrong.
    let needle = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1e30\n";
    let msg = error(needle, "1 4 0\n1 1 2 3 4\n");
    assert_eq!(
        msg,
        "x.ele:2: tet 1 is degenerate: badly shaped for its edge lengths: volume 1.667e29 is 1.7e-61 times its \
         longest edge (1.000e30) cubed, and a usable tet needs more than 1e-12"
    );
    let huge = "4 3 0 0\n1 0 0 -1e300\n2 1 0 0\n3 0 1 0\n4 0 0 1e300\n";
    let msg = error(huge, "1 4 0\n1 1 2 3 4\n");
    assert!(msg.contains("too large to compute its volume"), "{msg}");

    // Node 5 is listed but no tet uses it; the error points at its line.
    let extra = "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n# spare\n5 2 2 2\n";
    let msg = error(extra, "1 4 0\n1 1 2 3 4\n");
    assert_eq!(msg, "x.node:7: node 5 is not used by any tet");

    // Names are used as given.
    let err = parse_tetgen("dir/mesh.node", flat, "dir/mesh.ele", "1 4 0\n1 1 2 3 4\n").unwrap_err();
    assert!(matches!(&err, MeshError::Parse { file, line: 2, .. } if file == "dir/mesh.ele"));
}

/// The TetGen files in `tests/fixtures/tetgen` (the fuzzer's seeds too).
fn fixture(name: &str) -> TetMesh {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/tetgen").join(name);
    read_tetgen(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn reads_files_tetgen_wrote() {
    // The unit cube of `cube.poly`, meshed by TetGen 1.5 with -pqAa0.05 (1-based, boundary
    // markers, region attributes), -pzq (0-based), -pqo2 (10-node tets) and, from
    // `cube-attributes.poly`, -pqa0.2 (one attribute per point).
    for (name, nodes, tets) in [
        ("cube-region.node", 50, 68),
        ("cube-zero-based.node", 8, 6),
        ("cube-10-node.node", 8, 6),
        ("cube-attributes.node", 20, 22),
    ] {
        let mesh = fixture(name);
        assert_eq!((mesh.node_count(), mesh.tets.len()), (nodes, tets), "{name}");
        assert!(mesh.validate().is_ok(), "{name}");
        let volume: f64 = (0..mesh.tets.len()).map(|t| mesh.tet_volume(t)).sum();
        assert!((volume - 1.0).abs() < 1e-12, "{name}: volume {volume}");
    }
    let mesh = fixture("two-tets-comments.node");
    assert_eq!((mesh.node_count(), mesh.tets.len()), (5, 2));
    assert!((mesh.tet_volume(1) - 1.0 / 3.0).abs() < 1e-15);
}
