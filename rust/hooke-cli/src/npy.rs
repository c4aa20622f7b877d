//! NumPy `.npy` output of positions (`--dump`).

use std::path::Path;

use hooke::Real;

use crate::error::CliError;

/// Writes positions as a float32 NumPy array of shape (nodes, 3), row-major.
pub fn write_npy(path: &Path, pos: &hooke::Vec3s<impl Real>) -> Result<(), CliError> {
    let n = pos.len();
    let mut header = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({n}, 3), }}");
    // Magic (6) + version (2) + length (2) + header, padded with spaces to a multiple of 64, ending in a newline.
    let total = (10 + header.len() + 1).div_ceil(64) * 64;
    header.extend(std::iter::repeat_n(' ', total - 10 - header.len() - 1));
    header.push('\n');
    let mut out = Vec::with_capacity(total + 12 * n);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&pos.to_le_f32_bytes());
    std::fs::write(path, out).map_err(|source| CliError::Io { path: path.display().to_string(), source })
}
