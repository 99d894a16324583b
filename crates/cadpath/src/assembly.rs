//! CAD assemblies in glTF 2.0 (`.gltf` with embedded or external buffers, `.glb`): the node
//! hierarchy with names and composed transforms, and each mesh node's bounding box, converted to
//! the robot base frame (Z up, metres).
//!
//! glTF is metres and Y-up by specification; exports that use millimetres or Z-up are handled by
//! `unit` and `up_axis`. Y-up is converted with glTF (x, y, z) → robot (x, −z, y).

use std::path::Path;

use base64::Engine;
use nalgebra::{Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::robot::Pose;
use crate::CadError;

/// Which axis of the file points up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// glTF's own convention.
    #[default]
    Y,
    /// CAD exports that keep Z up.
    Z,
}

/// One node of the assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct AssemblyNode {
    /// Node name (`node<index>` for a node the exporter left unnamed).
    pub name: String,
    /// The names from the scene root down to this node, `/`-separated (`cell/rack/cup1`).
    pub path: String,
    /// A node with children and no mesh: a sub-assembly. Its transform composes into its
    /// children; it is neither a part nor a target.
    pub group: bool,
    /// Pose in the robot base frame (before the cell's base offset).
    pub pose: Pose,
    /// Bounding box of the node's own mesh in the robot base frame (min, max), if it has one.
    pub aabb: Option<([f64; 3], [f64; 3])>,
    /// What a STEP file says of the instance (none for glTF).
    pub step: Option<StepInstance>,
}

/// A STEP node's instance and product, and which name it goes by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StepInstance {
    /// The instance's own name (the component's; a top-level shape's is its product's).
    pub instance: String,
    /// The product (part or sub-assembly definition) it is an instance of.
    pub product: String,
    /// Named by its path: its instance name is used by another instance too.
    pub named_by_path: bool,
    /// Triangles of its tessellation (0 without a solid).
    pub triangles: usize,
}

fn io(path: &Path, message: impl Into<String>) -> CadError {
    CadError::Io {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// Reads every node of the default (or first) scene: sub-assemblies (children, no mesh) with
/// `group` set, leaves as parts or targets, transforms composed from the root.
#[allow(
    clippy::too_many_lines,
    reason = "buffers, accessors and the node walk of one glTF file, in the order the format defines them"
)]
pub fn load(path: &Path, up: UpAxis, metres_per_unit: f64) -> Result<Vec<AssemblyNode>, CadError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e.to_string()))?;
    let gltf = gltf::Gltf::from_slice(&bytes)
        .map_err(|e| io(path, format!("not a valid glTF 2.0 file: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in gltf.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                io(
                    path,
                    format!(
                        "buffer {} refers to a BIN chunk the file does not have",
                        b.index()
                    ),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, payload) = rest.split_once(";base64,").ok_or_else(|| {
                        io(
                            path,
                            format!("buffer {}: data URI is not base64", b.index()),
                        )
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(payload)
                        .map_err(|e| io(path, format!("buffer {}: bad base64: {e}", b.index())))?
                } else {
                    let p = dir.join(uri);
                    std::fs::read(&p).map_err(|e| {
                        io(
                            &p,
                            format!("buffer {} of {}: {e}", b.index(), path.display()),
                        )
                    })?
                }
            }
        };
        if data.len() < b.length() {
            return Err(io(
                path,
                format!(
                    "buffer {} has {} bytes; the file declares {}",
                    b.index(),
                    data.len(),
                    b.length()
                ),
            ));
        }
        buffers.push(data);
    }
    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| io(path, "the file has no scene"))?;
    // File frame → robot frame.
    let c: Matrix3<f64> = match up {
        UpAxis::Y => Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
        UpAxis::Z => Matrix3::identity(),
    };
    let mut out = Vec::new();
    let mut stack: Vec<(gltf::Node, Matrix4<f64>, String)> = scene
        .nodes()
        .map(|n| (n, Matrix4::identity(), String::new()))
        .collect();
    while let Some((node, parent, parent_path)) = stack.pop() {
        let m = node.transform().matrix();
        let local = Matrix4::from_fn(|r, k| m[k][r] as f64); // glTF matrices are column-major
        let world = parent * local;
        let name = match node.name() {
            Some(n) if !n.is_empty() => n.to_string(),
            _ => format!("node{}", node.index()),
        };
        let node_path = if parent_path.is_empty() {
            name.clone()
        } else {
            format!("{parent_path}/{name}")
        };
        if world.iter().any(|v| !v.is_finite()) {
            return Err(io(
                path,
                format!(
                    "glTF node {} (`{node_path}`): transform is not finite",
                    node.index()
                ),
            ));
        }
        for child in node.children() {
            stack.push((child, world, node_path.clone()));
        }
        let group = node.children().next().is_some() && node.mesh().is_none();
        let to_robot = |p: Vector3<f64>| c * p * metres_per_unit;
        let r_file = world.fixed_view::<3, 3>(0, 0).into_owned();
        // Remove scale from the rotation part; the frame's orientation in the robot frame is C·R·Cᵀ.
        let rot = Rotation3::from_matrix(&(c * r_file * c.transpose()));
        let origin = to_robot(world.fixed_view::<3, 1>(0, 3).into_owned());
        let pose = Pose::from_parts(
            Translation3::from(origin),
            UnitQuaternion::from_rotation_matrix(&rot),
        );
        let mut aabb: Option<([f64; 3], [f64; 3])> = None;
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
                let Some(positions) = reader.read_positions() else {
                    return Err(io(
                        path,
                        format!("glTF node `{node_path}`: mesh without positions"),
                    ));
                };
                for p in positions {
                    let v =
                        world * nalgebra::Vector4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0);
                    let q = to_robot(Vector3::new(v.x, v.y, v.z));
                    let (lo, hi) = aabb.get_or_insert(([f64::MAX; 3], [f64::MIN; 3]));
                    for i in 0..3 {
                        lo[i] = lo[i].min(q[i]);
                        hi[i] = hi[i].max(q[i]);
                    }
                }
            }
        }
        out.push(AssemblyNode {
            name,
            path: node_path,
            group,
            pose,
            aabb,
            step: None,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name).then(a.path.cmp(&b.path)));
    if let Some(w) = out
        .windows(2)
        .find(|w| w[0].name == w[1].name && !(w[0].group && w[1].group))
    {
        return Err(io(
            path,
            format!(
                "glTF nodes `{}` and `{}` have the same name; part names must be unique",
                w[0].path, w[1].path
            ),
        ));
    }
    Ok(out)
}
