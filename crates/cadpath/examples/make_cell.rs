//! Writes the shipped example cell `examples/cell/cell.gltf`: a table, four cups on the left, a tray
//! with four place targets on the right, one fixture. Run from the repository root:
//! `cargo run -p cadpath --example make_cell`.
//!
//! Positions are written in the robot base frame here (Z up) and converted to glTF's Y-up on output:
//! robot (x, y, z) → glTF (x, z, −y).

use base64::Engine;
use serde_json::json;

fn gl(p: [f64; 3]) -> [f64; 3] {
    [p[0], p[2], -p[1]]
}

#[allow(
    clippy::too_many_lines,
    reason = "an example that writes one glTF document top to bottom"
)]
fn main() {
    // Meshes: a unit cube centred on the origin, and a unit cylinder (radius 1, y from 0 to 1).
    let mut pos: Vec<[f32; 3]> = Vec::new();
    let mut idx: Vec<u16> = Vec::new();
    for &x in &[-0.5f32, 0.5] {
        for &y in &[-0.5f32, 0.5] {
            for &z in &[-0.5f32, 0.5] {
                pos.push([x, y, z]);
            }
        }
    }
    let quads = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    for q in quads {
        idx.extend_from_slice(&[q[0], q[1], q[2], q[0], q[2], q[3]]);
    }
    let cube = (0usize, 8usize, 0usize, idx.len());
    let seg = 24;
    let base = pos.len() as u16;
    for k in 0..seg {
        let a = k as f32 / seg as f32 * std::f32::consts::TAU;
        pos.push([a.cos(), 0.0, a.sin()]);
        pos.push([a.cos(), 1.0, a.sin()]);
    }
    let i0 = idx.len();
    for k in 0..seg as u16 {
        let (a, b) = (base + 2 * k, base + 2 * ((k + 1) % seg as u16));
        idx.extend_from_slice(&[a, b, a + 1, b, b + 1, a + 1]);
    }
    let cyl = (8usize, 2 * seg, i0, idx.len() - i0);
    let mut bin: Vec<u8> = Vec::new();
    for p in &pos {
        for v in p {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let idx_offset = bin.len();
    for i in &idx {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let minmax = |first: usize, count: usize| {
        let mut lo = [f32::MAX; 3];
        let mut hi = [f32::MIN; 3];
        for p in &pos[first..first + count] {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        (lo, hi)
    };
    let (clo, chi) = minmax(cube.0, cube.1);
    let (ylo, yhi) = minmax(cyl.0, cyl.1);
    let accessors = json!([
        { "bufferView": 0, "byteOffset": cube.0 * 12, "componentType": 5126, "count": cube.1, "type": "VEC3", "min": clo, "max": chi },
        { "bufferView": 1, "byteOffset": cube.2 * 2, "componentType": 5123, "count": cube.3, "type": "SCALAR" },
        { "bufferView": 0, "byteOffset": cyl.0 * 12, "componentType": 5126, "count": cyl.1, "type": "VEC3", "min": ylo, "max": yhi },
        { "bufferView": 1, "byteOffset": cyl.2 * 2, "componentType": 5123, "count": cyl.3, "type": "SCALAR" },
    ]);
    let mut nodes: Vec<serde_json::Value> = Vec::new();
    let mut roots: Vec<usize> = Vec::new();
    let mut add = |node: serde_json::Value, root: bool, nodes: &mut Vec<serde_json::Value>| {
        nodes.push(node);
        if root {
            roots.push(nodes.len() - 1);
        }
        nodes.len() - 1
    };
    // box: bottom centre + size (robot frame)
    let boxn = |name: &str, bottom: [f64; 3], size: [f64; 3]| {
        json!({ "name": name, "mesh": 0,
                "translation": gl([bottom[0], bottom[1], bottom[2] + 0.5 * size[2]]),
                "scale": [size[0], size[2], size[1]] })
    };
    add(
        boxn("table", [0.65, 0.0, 0.16], [0.8, 1.0, 0.04]),
        true,
        &mut nodes,
    );
    add(
        boxn("fixture1", [0.85, 0.0, 0.2], [0.1, 0.1, 0.15]),
        true,
        &mut nodes,
    );
    for (i, (x, y)) in [(0.55, 0.25), (0.65, 0.25), (0.55, 0.35), (0.65, 0.35)]
        .iter()
        .enumerate()
    {
        let n = json!({ "name": format!("cup{}", i + 1), "mesh": 1,
                        "translation": gl([*x, *y, 0.2]), "scale": [0.035, 0.09, 0.035] });
        add(n, true, &mut nodes);
    }
    // The tray is a group: its mesh and the four targets are children, so their poses compose.
    let tray_mesh = add(
        boxn("fixture_tray", [0.0, 0.0, 0.0], [0.3, 0.3, 0.02]),
        false,
        &mut nodes,
    );
    let mut children = vec![tray_mesh];
    for (i, (dx, dy)) in [(-0.07, 0.07), (0.07, 0.07), (-0.07, -0.07), (0.07, -0.07)]
        .iter()
        .enumerate()
    {
        let n = json!({ "name": format!("target{}", i + 1), "translation": gl([*dx, *dy, 0.02]) });
        children.push(add(n, false, &mut nodes));
    }
    add(
        json!({ "translation": gl([0.6, -0.3, 0.2]), "children": children }),
        true,
        &mut nodes,
    );
    let doc = json!({
        "asset": { "version": "2.0", "generator": "cellctl make_cell" },
        "scene": 0,
        "scenes": [{ "nodes": roots }],
        "nodes": nodes,
        "meshes": [
            { "name": "unit_box", "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] },
            { "name": "unit_cylinder", "primitives": [{ "attributes": { "POSITION": 2 }, "indices": 3 }] }
        ],
        "accessors": accessors,
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": idx_offset, "target": 34962 },
            { "buffer": 0, "byteOffset": idx_offset, "byteLength": idx.len() * 2, "target": 34963 }
        ],
        "buffers": [{ "byteLength": bin.len(),
                      "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin)) }]
    });
    let out = std::path::Path::new("examples/cell/cell.gltf");
    std::fs::write(out, serde_json::to_string_pretty(&doc).expect("json"))
        .expect("write examples/cell/cell.gltf");
    println!("wrote {}", out.display());
}
