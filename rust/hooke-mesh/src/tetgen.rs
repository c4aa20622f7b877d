//! Reading and writing TetGen `.node` / `.ele` files.
//!
//! The reader accepts what TetGen writes (comments, blank lines, any whitespace, 0- or
//! 1-based numbering, attributes, boundary markers, 10-node tets) and is strict about
//! consistency: counts, field counts, numbering, index ranges and tet shapes are all
//! checked, and every error names the file and the 1-based line.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::mesh::{degeneracy, is_degenerate, repeated_node, signed_volume};
use crate::{MeshError, TetMesh};

/// Reads `FILE.node` and the `FILE.ele` beside it (same stem, extension `ele`).
///
/// # Errors
///
/// [`MeshError::Io`] naming the file that could not be read (a missing `.ele` included);
/// otherwise as [`parse_tetgen`].
pub fn read_tetgen(node_path: &Path) -> Result<TetMesh, MeshError> {
    let ele_path = node_path.with_extension("ele");
    let node_text = read(node_path)?;
    let ele_text = read(&ele_path)?;
    parse_tetgen(&node_path.display().to_string(), &node_text, &ele_path.display().to_string(), &ele_text)
}

/// Parses the contents of a `.node` and an `.ele` file; the names are used in errors.
///
/// Node indices may start at 0 or 1, as the first point in the `.node` file says; the
/// `.ele` file uses the same base. Tets come out positively oriented (two nodes swapped
/// where the file's order gives a negative volume). Of 10-node tets only the four corner
/// nodes are used, and nodes that only serve as mid-edge nodes are dropped (the rest are
/// renumbered in file order).
///
/// # Errors
///
/// [`MeshError::Parse`] with the file and 1-based line for: a missing or malformed
/// header, a dimension other than 3, fewer or more entries than the header announces
/// (reported at the line where the file ended, or at the first extra line), a wrong
/// number of fields, a non-numeric or non-finite coordinate, points or tets not numbered
/// consecutively, a node index out of range, a node repeated within a tet, a tet of zero
/// volume, and a node that no tet uses (reported at its line in the `.node` file).
pub fn parse_tetgen(node_name: &str, node_text: &str, ele_name: &str, ele_text: &str) -> Result<TetMesh, MeshError> {
    let nodes = parse_node(node_name, node_text)?;
    let ele = parse_ele(ele_name, ele_text, &nodes)?;

    // Nodes referenced nowhere are an inconsistency; mid-edge-only nodes are just unused.
    let n = nodes.positions.len();
    let mut corner_use = vec![false; n];
    let mut any_use = vec![false; n];
    for t in &ele.tets {
        for &v in t {
            corner_use[v as usize] = true;
        }
    }
    for &v in ele.tets.iter().flatten().chain(&ele.extra_nodes) {
        any_use[v as usize] = true;
    }
    if let Some(i) = any_use.iter().position(|&u| !u) {
        return Err(MeshError::Parse {
            file: node_name.to_string(),
            line: nodes.lines[i],
            message: format!("node {} is not used by any tet", i as u64 + nodes.base as u64),
        });
    }
    let mut positions = nodes.positions;
    let mut tets = ele.tets;
    if corner_use.iter().any(|&u| !u) {
        let mut new_id = vec![u32::MAX; n];
        let mut kept = Vec::new();
        for (i, &used) in corner_use.iter().enumerate() {
            if used {
                new_id[i] = kept.len() as u32;
                kept.push(positions[i]);
            }
        }
        positions = kept;
        for t in &mut tets {
            *t = t.map(|v| new_id[v as usize]);
        }
    }
    Ok(TetMesh { positions, tets })
}

/// Writes `FILE.node` and `FILE.ele` (the `.ele` beside the given `.node` path).
///
/// Indices are 0-based; coordinates use Rust's shortest representation that reads back
/// to the same `f64`, so a write-read round trip is exact.
///
/// # Errors
///
/// [`MeshError::Io`] naming the file that could not be written.
pub fn write_tetgen(mesh: &TetMesh, node_path: &Path) -> Result<(), MeshError> {
    let ele_path = node_path.with_extension("ele");
    write_file(node_path, |w| {
        writeln!(w, "# {} nodes written by hooke-mesh", mesh.positions.len())?;
        writeln!(w, "{} 3 0 0", mesh.positions.len())?;
        for (i, p) in mesh.positions.iter().enumerate() {
            writeln!(w, "{i} {:e} {:e} {:e}", p[0], p[1], p[2])?;
        }
        Ok(())
    })?;
    write_file(&ele_path, |w| {
        writeln!(w, "# {} tets written by hooke-mesh", mesh.tets.len())?;
        writeln!(w, "{} 4 0", mesh.tets.len())?;
        for (i, t) in mesh.tets.iter().enumerate() {
            writeln!(w, "{i} {} {} {} {}", t[0], t[1], t[2], t[3])?;
        }
        Ok(())
    })
}

fn read(path: &Path) -> Result<String, MeshError> {
    fs::read_to_string(path).map_err(|source| MeshError::Io { path: path.display().to_string(), source })
}

fn write_file(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<fs::File>) -> std::io::Result<()>,
) -> Result<(), MeshError> {
    let io = |source| MeshError::Io { path: path.display().to_string(), source };
    let file = fs::File::create(path).map_err(io)?;
    let mut w = BufWriter::new(file);
    body(&mut w).map_err(io)?;
    w.flush().map_err(io)
}

/// The meaningful lines of a file: comments stripped, blank lines skipped.
struct Lines<'a> {
    file: &'a str,
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
    /// Number of lines read so far, to report where the file ended.
    seen: usize,
}

impl<'a> Lines<'a> {
    fn new(file: &'a str, text: &'a str) -> Lines<'a> {
        Lines { file, inner: text.lines().enumerate(), seen: 0 }
    }

    /// The next line with content, as (1-based line number, fields).
    fn next_fields(&mut self) -> Option<(usize, Vec<&'a str>)> {
        for (i, line) in self.inner.by_ref() {
            self.seen = i + 1;
            let content = line.split('#').next().unwrap_or("");
            let fields: Vec<&str> = content.split_whitespace().collect();
            if !fields.is_empty() {
                return Some((i + 1, fields));
            }
        }
        None
    }

    /// The line just past the end of the file.
    fn end_line(&self) -> usize {
        self.seen + 1
    }

    fn error(&self, line: usize, message: impl Into<String>) -> MeshError {
        MeshError::Parse { file: self.file.to_string(), line, message: message.into() }
    }

    /// Fails at the first line with content after the expected entries.
    fn expect_end(&mut self, what: &str, count: usize) -> Result<(), MeshError> {
        match self.next_fields() {
            Some((line, _)) => {
                Err(self.error(line, format!("extra line after the {count} {what} announced in the header")))
            }
            None => Ok(()),
        }
    }
}

/// Parses a non-negative integer field.
fn parse_count(lines: &Lines, line: usize, what: &str, field: &str) -> Result<usize, MeshError> {
    field
        .parse::<usize>()
        .map_err(|_| lines.error(line, format!("{what} must be a non-negative integer, found '{field}'")))
}

/// Parses an index field, which must be a non-negative integer.
fn parse_index(lines: &Lines, line: usize, what: &str, field: &str) -> Result<u64, MeshError> {
    field
        .parse::<u64>()
        .map_err(|_| lines.error(line, format!("{what} must be a non-negative integer, found '{field}'")))
}

/// Parses a number field that must be finite.
fn parse_number(lines: &Lines, line: usize, what: &str, field: &str) -> Result<f64, MeshError> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(lines.error(line, format!("{what} '{field}' is not finite"))),
        Err(_) => Err(lines.error(line, format!("{what} '{field}' is not a number"))),
    }
}

/// Room for the entries a header announces, but no more than `text` can hold at `min_line`
/// bytes per entry: a header's count is not trusted with an allocation before the entries
/// are read.
fn capacity(count: usize, text: &str, min_line: usize) -> usize {
    count.min(text.len() / min_line + 1)
}

/// The contents of a `.node` file.
struct Nodes {
    positions: Vec<[f64; 3]>,
    /// 1-based line of each point, for errors about it.
    lines: Vec<usize>,
    /// Index of the first point (0 or 1).
    base: u32,
}

fn parse_node(name: &str, text: &str) -> Result<Nodes, MeshError> {
    let mut lines = Lines::new(name, text);
    let Some((hline, header)) = lines.next_fields() else {
        return Err(
            lines.error(lines.end_line(), "missing header '<#points> <dimension> <#attributes> <#boundary markers>'")
        );
    };
    if header.len() < 2 || header.len() > 4 {
        return Err(lines.error(
            hline,
            format!(
                "header must be '<#points> <dimension> [<#attributes> [<#boundary markers>]]', found {} fields",
                header.len()
            ),
        ));
    }
    let count = parse_count(&lines, hline, "number of points", header[0])?;
    let dim = parse_count(&lines, hline, "dimension", header[1])?;
    if dim != 3 {
        return Err(lines.error(hline, format!("dimension must be 3, found {dim}")));
    }
    let attributes = match header.get(2) {
        Some(f) => parse_count(&lines, hline, "number of attributes", f)?,
        None => 0,
    };
    let markers = match header.get(3) {
        Some(f) => parse_count(&lines, hline, "number of boundary markers", f)?,
        None => 0,
    };
    if markers > 1 {
        return Err(lines.error(hline, format!("number of boundary markers must be 0 or 1, found {markers}")));
    }
    if count > u32::MAX as usize {
        return Err(lines.error(hline, format!("too many points ({count})")));
    }
    // A count no line could hold is refused here, before it can overflow the field count.
    let Some(fields) = attributes.checked_add(4 + markers) else {
        return Err(lines.error(hline, format!("number of attributes {attributes} is too large")));
    };

    // "1 0 0 0" and a line end: no point takes fewer bytes.
    let room = capacity(count, text, 8);
    let mut nodes = Nodes { positions: Vec::with_capacity(room), lines: Vec::with_capacity(room), base: 0 };
    for k in 0..count {
        let Some((line, f)) = lines.next_fields() else {
            return Err(lines.error(lines.end_line(), format!("file ends after {k} of {count} points")));
        };
        if f.len() != fields {
            return Err(lines.error(line, format!("expected {fields} fields for a point, found {}", f.len())));
        }
        let index = parse_index(&lines, line, "point index", f[0])?;
        if k == 0 {
            if index > 1 {
                return Err(lines.error(line, format!("the first point must be numbered 0 or 1, found {index}")));
            }
            nodes.base = index as u32;
        } else if index != u64::from(nodes.base) + k as u64 {
            return Err(lines.error(
                line,
                format!(
                    "points must be numbered consecutively: expected {}, found {index}",
                    u64::from(nodes.base) + k as u64
                ),
            ));
        }
        let mut p = [0.0; 3];
        for (a, c) in p.iter_mut().enumerate() {
            *c = parse_number(&lines, line, "coordinate", f[1 + a])?;
        }
        for attr in &f[4..4 + attributes] {
            parse_number(&lines, line, "attribute", attr)?;
        }
        if markers == 1 && f[fields - 1].parse::<i64>().is_err() {
            return Err(lines.error(line, format!("boundary marker must be an integer, found '{}'", f[fields - 1])));
        }
        nodes.positions.push(p);
        nodes.lines.push(line);
    }
    lines.expect_end("points", count)?;
    Ok(nodes)
}

/// The contents of an `.ele` file, in 0-based node ids.
struct Elements {
    tets: Vec<[u32; 4]>,
    /// Mid-edge nodes of 10-node tets (not part of the linear mesh).
    extra_nodes: Vec<u32>,
}

fn parse_ele(name: &str, text: &str, nodes: &Nodes) -> Result<Elements, MeshError> {
    let mut lines = Lines::new(name, text);
    let Some((hline, header)) = lines.next_fields() else {
        return Err(lines.error(lines.end_line(), "missing header '<#tets> <nodes per tet> <#attributes>'"));
    };
    if header.len() < 2 || header.len() > 3 {
        return Err(lines.error(
            hline,
            format!("header must be '<#tets> <nodes per tet> [<#attributes>]', found {} fields", header.len()),
        ));
    }
    let count = parse_count(&lines, hline, "number of tets", header[0])?;
    let per_tet = parse_count(&lines, hline, "nodes per tet", header[1])?;
    if per_tet != 4 && per_tet != 10 {
        return Err(lines.error(hline, format!("nodes per tet must be 4 or 10, found {per_tet}")));
    }
    let attributes = match header.get(2) {
        Some(f) => parse_count(&lines, hline, "number of attributes", f)?,
        None => 0,
    };
    let Some(fields) = attributes.checked_add(1 + per_tet) else {
        return Err(lines.error(hline, format!("number of attributes {attributes} is too large")));
    };
    let n = nodes.positions.len() as u64;
    let base = u64::from(nodes.base);

    // "0 0 1 2 3" and a line end: no tet takes fewer bytes.
    let mut out = Elements { tets: Vec::with_capacity(capacity(count, text, 10)), extra_nodes: Vec::new() };
    let mut first_index = 0;
    for k in 0..count {
        let Some((line, f)) = lines.next_fields() else {
            return Err(lines.error(lines.end_line(), format!("file ends after {k} of {count} tets")));
        };
        if f.len() != fields {
            return Err(lines.error(line, format!("expected {fields} fields for a tet, found {}", f.len())));
        }
        let index = parse_index(&lines, line, "tet index", f[0])?;
        if k == 0 {
            first_index = index;
        } else if first_index.checked_add(k as u64) != Some(index) {
            let expected =
                first_index.checked_add(k as u64).map_or_else(|| format!("{first_index} + {k}"), |e| e.to_string());
            return Err(
                lines.error(line, format!("tets must be numbered consecutively: expected {expected}, found {index}"))
            );
        }
        let mut ids = [0u32; 10];
        for (slot, field) in ids.iter_mut().zip(&f[1..1 + per_tet]) {
            let v = parse_index(&lines, line, "node index", field)?;
            if v < base || v - base >= n {
                return Err(lines.error(
                    line,
                    format!(
                        "node index {v} is out of range (the points are numbered {base}..={})",
                        (base + n).saturating_sub(1)
                    ),
                ));
            }
            *slot = (v - base) as u32;
        }
        for attr in &f[1 + per_tet..] {
            parse_number(&lines, line, "attribute", attr)?;
        }
        let mut tet = [ids[0], ids[1], ids[2], ids[3]];
        if let Some(v) = repeated_node(tet) {
            return Err(lines.error(line, format!("tet {index} uses node {} twice", u64::from(v) + base)));
        }
        let p = tet.map(|v| nodes.positions[v as usize]);
        let vol = signed_volume(p[0], p[1], p[2], p[3]);
        if is_degenerate(p, vol) {
            return Err(lines.error(line, format!("tet {index} is degenerate: {}", degeneracy(p, vol))));
        }
        if vol < 0.0 {
            tet.swap(2, 3);
        }
        out.tets.push(tet);
        out.extra_nodes.extend_from_slice(&ids[4..per_tet]);
    }
    lines.expect_end("tets", count)?;
    Ok(out)
}
