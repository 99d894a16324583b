//! What a robot's links look like: the URDF's `<visual>` elements, placed in the frames the
//! kinematic chain uses, and their mesh files found on disk.
//!
//! A mesh is named by a URI. ROS packages use `package://PKG/path`: the package is a directory
//! named `PKG`, looked for at the URDF's directory, at each directory above it and in the
//! directories of `ROS_PACKAGE_PATH`; `file://` URIs and plain paths (relative to the URDF's
//! directory) are read as they are. A mesh that is not found is kept with `file: None`, so a view
//! can say so and draw something else.

use std::path::{Path, PathBuf};

use crate::Pose;

/// The shape of one visual element.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A mesh file.
    Mesh {
        /// The URI as the URDF writes it.
        uri: String,
        /// The file it resolved to, if found.
        file: Option<PathBuf>,
        /// Scale per axis.
        scale: [f64; 3],
    },
    /// A box of these edge lengths (m), centred.
    Box {
        /// x, y, z.
        size_m: [f64; 3],
    },
    /// A cylinder along Z, centred.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Length (m).
        length_m: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
}

/// One `<visual>` of a link, placed in its chain frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// Pose in the chain frame ([`LinkVisuals::joint`]): the fixed joints between the frame and
    /// the link, then the visual's own origin.
    pub origin: Pose,
    /// What it is.
    pub geometry: Geometry,
}

/// The visuals of one link on the chain from the root to the flange.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkVisuals {
    /// The URDF link.
    pub link: String,
    /// The frame the link rides in: the index of the revolute joint before it (the joint's frame
    /// after its rotation), `None` for the root link's frame.
    pub joint: Option<usize>,
    /// Its visuals.
    pub visuals: Vec<Visual>,
}

/// The directory a URDF's relative names start from.
pub fn base_dir(urdf_path: &Path) -> PathBuf {
    urdf_path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Where the mesh `uri` is, from a URDF in `dir`, if it exists.
pub fn resolve(uri: &str, dir: &Path) -> Option<PathBuf> {
    let found = |p: PathBuf| p.is_file().then_some(p);
    if let Some(rest) = uri.strip_prefix("package://") {
        let (pkg, path) = rest.split_once('/')?;
        if pkg.is_empty() || path.is_empty() {
            return None;
        }
        let ros_path = std::env::var_os("ROS_PACKAGE_PATH").unwrap_or_default();
        let roots = dir
            .ancestors()
            .map(Path::to_path_buf)
            .chain(std::env::split_paths(&ros_path));
        for root in roots {
            // The directory itself may be the package, or hold it.
            let pkg_dir = if root.file_name().is_some_and(|n| n == pkg) {
                root.clone()
            } else {
                root.join(pkg)
            };
            if let Some(p) = found(pkg_dir.join(path)) {
                return Some(p);
            }
        }
        return None;
    }
    if let Some(abs) = uri.strip_prefix("file://") {
        return found(PathBuf::from(abs));
    }
    if uri.contains("://") {
        return None; // another scheme (http://…): not fetched
    }
    found(dir.join(uri))
}

pub(crate) fn geometry(g: &urdf_rs::Geometry, dir: Option<&Path>) -> Geometry {
    match g {
        urdf_rs::Geometry::Mesh { filename, scale } => Geometry::Mesh {
            uri: filename.clone(),
            file: dir.and_then(|d| resolve(filename, d)),
            scale: scale.map_or([1.0; 3], |s| s.0),
        },
        urdf_rs::Geometry::Box { size } => Geometry::Box { size_m: size.0 },
        urdf_rs::Geometry::Cylinder { radius, length }
        | urdf_rs::Geometry::Capsule { radius, length } => Geometry::Cylinder {
            radius_m: *radius,
            length_m: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius_m: *radius },
    }
}

/// The media type a view gives a mesh file, from its extension (the formats Foxglove's 3D panel
/// draws), or `None`.
pub fn media_type(file: &Path) -> Option<&'static str> {
    let ext = file.extension()?.to_str()?.to_ascii_lowercase();
    Some(match ext.as_str() {
        "stl" => "model/stl",
        "dae" => "model/vnd.collada+xml",
        "glb" => "model/gltf-binary",
        "gltf" => "model/gltf+json",
        _ => return None,
    })
}
