//! STL (binary or ASCII) and OBJ part files: vertex positions, for bounding boxes.

use std::path::Path;

use crate::CadError;

fn err(path: &Path, message: impl Into<String>) -> CadError {
    CadError::Io {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// All vertex positions of a mesh file, in the file's units.
pub fn vertices(path: &Path) -> Result<Vec<[f64; 3]>, CadError> {
    let bytes = std::fs::read(path).map_err(|e| err(path, e.to_string()))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let v = match ext.as_deref() {
        Some("stl") => stl(path, &bytes)?,
        Some("obj") => obj(path, &bytes)?,
        _ => return Err(err(path, "unknown mesh format; expected .stl or .obj")),
    };
    if v.is_empty() {
        return Err(err(path, "the mesh has no vertices"));
    }
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err(err(path, "a vertex is not finite"));
    }
    Ok(v)
}

fn stl(path: &Path, b: &[u8]) -> Result<Vec<[f64; 3]>, CadError> {
    // Binary STL: 80-byte header, u32 count, 50 bytes per triangle. Some binary files start with
    // "solid" too, so the size decides.
    if b.len() >= 84 {
        let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
        if n.checked_mul(50).and_then(|x| x.checked_add(84)) == Some(b.len()) {
            let mut out = Vec::with_capacity(3 * n);
            for t in 0..n {
                let base = 84 + 50 * t + 12;
                for k in 0..3 {
                    let o = base + 12 * k;
                    let f = |i: usize| {
                        f32::from_le_bytes([b[o + i], b[o + i + 1], b[o + i + 2], b[o + i + 3]])
                            as f64
                    };
                    out.push([f(0), f(4), f(8)]);
                }
            }
            return Ok(out);
        }
    }
    let text = std::str::from_utf8(b)
        .map_err(|_| err(path, "neither a binary STL (size mismatch) nor ASCII text"))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        if w.next() == Some("vertex") {
            let xs: Vec<f64> = w.filter_map(|x| x.parse().ok()).collect();
            if xs.len() != 3 {
                return Err(err(
                    path,
                    format!("line {}: `vertex` needs three numbers", i + 1),
                ));
            }
            out.push([xs[0], xs[1], xs[2]]);
        }
    }
    Ok(out)
}

fn obj(path: &Path, b: &[u8]) -> Result<Vec<[f64; 3]>, CadError> {
    let text = std::str::from_utf8(b).map_err(|_| err(path, "OBJ is not UTF-8 text"))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        if w.next() == Some("v") {
            let xs: Vec<f64> = w.take(3).filter_map(|x| x.parse().ok()).collect();
            if xs.len() != 3 {
                return Err(err(
                    path,
                    format!("line {}: `v` needs three numbers", i + 1),
                ));
            }
            out.push([xs[0], xs[1], xs[2]]);
        }
    }
    Ok(out)
}
