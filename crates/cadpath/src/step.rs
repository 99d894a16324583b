//! STEP assemblies (AP203, AP214, AP242) as CAD systems export them, read into the same assembly
//! nodes as a glTF file ([`crate::assembly::AssemblyNode`]): sub-assemblies compose and are not
//! parts, each instance's placement is composed from its parents', each solid's exact bounds are
//! its part's box, and a product without a solid is a frame (a place target).
//!
//! Names: STEP places one product many times (eight instances of one cup), so each instance is
//! its own part. It is named by its instance name when that name is unique in the file, else by
//! its path of instance names (`cell/rack_a/cup_1`; siblings of one name numbered in the file's
//! order, `as1/LB_ASSEM[2]/L_BRACKET`); roles match the name, the product name or the path
//! ([`crate::spec::PartSpec::answers`]), and the part's origin says which name it has.
//!
//! Units: OpenCASCADE converts each representation's length unit (inch, mm, m; a file may mix
//! them) into one; the cell's `unit` does not apply to a STEP file. Up axis: Z unless the cell
//! says `up_axis = "y"` (some CAD systems model Y up).
//!
//! Reading needs the `step` feature (OpenCASCADE through `cellctl-step-sys`); without it a STEP
//! file is refused with how to enable it.

use std::path::Path;

use crate::assembly::{AssemblyNode, UpAxis};
use crate::CadError;

/// File extensions read as STEP (compared without case).
pub const EXTENSIONS: [&str; 2] = ["step", "stp"];

/// Whether `path` names a STEP file.
pub fn is_step(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| EXTENSIONS.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

/// Reads a STEP assembly: every node, sub-assemblies flagged `group`, in the robot base frame
/// (metres; Z up unless `up` is [`UpAxis::Y`]).
#[cfg(feature = "step")]
pub fn load(path: &Path, up: UpAxis) -> Result<Vec<AssemblyNode>, CadError> {
    use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
    let io = |message: String| CadError::Io {
        path: path.display().to_string(),
        message,
    };
    let a = cellctl_step_sys::read(path).map_err(&io)?;
    let c: Matrix3<f64> = match up {
        UpAxis::Y => Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
        UpAxis::Z => Matrix3::identity(),
    };
    let to_robot = |p: [f64; 3]| c * Vector3::from(p) * a.unit_m;
    let has_children: Vec<bool> = {
        let mut v = vec![false; a.nodes.len()];
        for n in &a.nodes {
            if let Some(p) = n.parent {
                v[p] = true;
            }
        }
        v
    };
    let paths = paths(&a.nodes);
    // A name used by more than one instance (groups included) is not a part name: the path is.
    let mut count = std::collections::HashMap::<&str, usize>::new();
    for n in &a.nodes {
        *count.entry(n.name.as_str()).or_default() += 1;
    }
    let mut out = Vec::with_capacity(a.nodes.len());
    for (i, n) in a.nodes.iter().enumerate() {
        let m = n.placement;
        if m.iter().flatten().any(|v| !v.is_finite()) {
            return Err(io(format!(
                "instance `{}` (product `{}`): its placement is not finite",
                paths[i], n.product
            )));
        }
        let r = Matrix3::from_fn(|r, k| m[r][k]);
        let rot = Rotation3::from_matrix(&(c * r * c.transpose()));
        let pose = crate::robot::Pose::from_parts(
            Translation3::from(to_robot([m[0][3], m[1][3], m[2][3]])),
            UnitQuaternion::from_rotation_matrix(&rot),
        );
        let aabb = n.bounds.map(|(lo, hi)| {
            let (p, q) = (to_robot(lo), to_robot(hi));
            (
                [p.x.min(q.x), p.y.min(q.y), p.z.min(q.z)],
                [p.x.max(q.x), p.y.max(q.y), p.z.max(q.z)],
            )
        });
        let unique = count.get(n.name.as_str()) == Some(&1);
        out.push(AssemblyNode {
            name: if unique {
                n.name.clone()
            } else {
                paths[i].clone()
            },
            path: paths[i].clone(),
            // An assembly without components is a frame, as an empty glTF node is.
            group: n.group && has_children[i],
            pose,
            aabb,
            step: Some(crate::assembly::StepInstance {
                instance: n.name.clone(),
                product: n.product.clone(),
                named_by_path: !unique,
                triangles: n.triangles.len(),
            }),
        });
    }
    Ok(out)
}

/// Each node's path of instance names from the top; siblings that share a name (an exporter
/// that names every instance of a product after it) are numbered in the file's order:
/// `as1/LB_ASSEM[1]/L_BRACKET`, `as1/LB_ASSEM[2]/L_BRACKET`.
#[cfg(feature = "step")]
fn paths(nodes: &[cellctl_step_sys::StepNode]) -> Vec<String> {
    use std::collections::HashMap;
    let mut siblings: HashMap<(Option<usize>, &str), usize> = HashMap::new();
    for n in nodes {
        *siblings.entry((n.parent, n.name.as_str())).or_default() += 1;
    }
    let mut seen: HashMap<(Option<usize>, &str), usize> = HashMap::new();
    let mut out: Vec<String> = Vec::with_capacity(nodes.len());
    for n in nodes {
        let key = (n.parent, n.name.as_str());
        let segment = if siblings[&key] > 1 {
            let k = seen.entry(key).or_default();
            *k += 1;
            format!("{}[{k}]", n.name)
        } else {
            n.name.clone()
        };
        // The shim lists a parent before its components.
        out.push(match n.parent.and_then(|p| out.get(p)) {
            Some(parent) => format!("{parent}/{segment}"),
            None => segment,
        });
    }
    out
}

/// Without the `step` feature: the file is refused, saying how to read it.
#[cfg(not(feature = "step"))]
pub fn load(path: &Path, up: UpAxis) -> Result<Vec<AssemblyNode>, CadError> {
    let _ = up;
    Err(CadError::Io {
        path: path.display().to_string(),
        message: "a STEP file: this build reads STEP only with the `step` feature (OpenCASCADE): \
                  install OpenCASCADE's development files (Debian/Ubuntu: `apt-get install \
                  libocct-data-exchange-dev`) and build with `--features step`; or export the \
                  assembly as glTF"
            .into(),
    })
}
