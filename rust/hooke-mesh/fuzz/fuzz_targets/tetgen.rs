//! One input is a `.node` file and an `.ele` file separated by a NUL byte (neither may
//! contain one). Whatever the bytes, the reader returns: a typed error, or a mesh that
//! passes every check of `TetMesh::validate`.

#![no_main]

use hooke_mesh::parse_tetgen;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let node = String::from_utf8_lossy(&data[..split]);
    let ele = String::from_utf8_lossy(data.get(split + 1..).unwrap_or_default());
    if let Ok(mesh) = parse_tetgen("fuzz.node", &node, "fuzz.ele", &ele) {
        if let Err(e) = mesh.validate() {
            panic!("the reader returned a mesh that fails validation: {e}");
        }
    }
});
