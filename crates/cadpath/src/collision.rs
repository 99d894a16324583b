//! Collision check of a swept path: the tool (a capsule from the flange to the TCP) and the held
//! part against the cell's obstacles and the parts standing in it, with parry.

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose as PPose, Rotation, Vector};
use parry3d::query::intersection_test;
use parry3d::shape::{Capsule, Cuboid, Cylinder, Shape as PShape};

use crate::robot::Pose;
use crate::spec::Shape;
use crate::trajectory::TrajPoint;
use crate::CadError;

/// A solid placed in the cell.
#[derive(Debug, Clone)]
pub struct Solid {
    /// Part name.
    pub name: String,
    /// Shape.
    pub shape: Shape,
    /// Pose of its bottom centre.
    pub pose: Pose,
}

fn to_parry(p: &Pose) -> PPose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    PPose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize(),
    )
}

/// The parry shape and its pose for a part standing at `bottom` (shrunk by `shrink_m` on every
/// side so that resting contact does not count as a collision).
fn solid(shape: &Shape, bottom: &Pose, shrink_m: f64) -> Option<(Box<dyn PShape>, PPose)> {
    let lift = |h: f64| {
        bottom
            * Pose::from_parts(
                Translation3::new(0.0, 0.0, 0.5 * h),
                UnitQuaternion::identity(),
            )
    };
    match *shape {
        Shape::Box { size_m } => {
            let he = Vector::new(
                (0.5 * size_m[0] - shrink_m).max(1e-4),
                (0.5 * size_m[1] - shrink_m).max(1e-4),
                (0.5 * size_m[2] - shrink_m).max(1e-4),
            );
            Some((Box::new(Cuboid::new(he)), to_parry(&lift(size_m[2]))))
        }
        Shape::Cylinder { radius_m, height_m } => {
            // parry cylinders stand along Y
            let p = lift(height_m)
                * Pose::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    ),
                );
            Some((
                Box::new(Cylinder::new(
                    (0.5 * height_m - shrink_m).max(1e-4),
                    (radius_m - shrink_m).max(1e-4),
                )),
                to_parry(&p),
            ))
        }
        Shape::Frame => None,
    }
}

/// What moves with the flange.
#[derive(Debug, Clone, Copy)]
pub struct Tool {
    /// Flange to TCP distance (m).
    pub length_m: f64,
    /// Tool radius (m).
    pub radius_m: f64,
}

/// Checks `samples` (segments labelled by `labels`). `held` gives, per sample, the part carried
/// (index into `parts`) and `located` where each part stands at that sample. Returns the first
/// collision.
pub fn check(
    samples: &[TrajPoint],
    labels: &[String],
    tool: &Tool,
    obstacles: &[Solid],
    parts: &[Solid],
    held: &[Option<usize>],
    located: &[Vec<Pose>],
) -> Result<(), CadError> {
    let margin = 0.002;
    for (k, s) in samples.iter().enumerate() {
        // Tool capsule from the flange down to 5 mm short of the TCP (the suction lip touches parts).
        let tcp = to_parry(&s.tcp);
        let a = Vector::new(0.0, 0.0, -tool.length_m);
        let b = Vector::new(0.0, 0.0, -0.005 - tool.radius_m);
        let cap = Capsule::new(a, b, tool.radius_m);
        let mut movers: Vec<(String, Box<dyn PShape>, PPose)> =
            vec![("tool".into(), Box::new(cap), tcp)];
        if let Some(h) = held[k] {
            let p = &parts[h];
            // held part hangs under the TCP, its top at the TCP, axis along −TCP Z
            let flip = s.tcp
                * Pose::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
                );
            let bottom = flip * Pose::translation(0.0, 0.0, -height(&p.shape));
            if let Some((sh, pose)) = solid(&p.shape, &bottom, margin) {
                movers.push((format!("held {}", p.name), sh, pose));
            }
        }
        let mut fixed: Vec<(&str, Box<dyn PShape>, PPose)> = Vec::new();
        for o in obstacles {
            if let Some((sh, pose)) = solid(&o.shape, &o.pose, margin) {
                fixed.push((&o.name, sh, pose));
            }
        }
        for (i, p) in parts.iter().enumerate() {
            if held[k] == Some(i) {
                continue;
            }
            if let Some((sh, pose)) = solid(&p.shape, &located[k][i], margin) {
                fixed.push((&p.name, sh, pose));
            }
        }
        for (mname, msh, mpose) in &movers {
            for (fname, fsh, fpose) in &fixed {
                let hit = intersection_test(mpose, msh.as_ref(), fpose, fsh.as_ref())
                    .map(|r| r.intersecting)
                    .unwrap_or(false);
                if hit {
                    return Err(CadError::Collision {
                        segment: s.segment,
                        label: labels.get(s.segment).cloned().unwrap_or_default(),
                        time_s: s.t_s,
                        moving: mname.clone(),
                        obstacle: fname.to_string(),
                    });
                }
            }
        }
    }
    Ok(())
}

fn height(shape: &Shape) -> f64 {
    match shape {
        Shape::Cylinder { height_m, .. } => *height_m,
        Shape::Box { size_m } => size_m[2],
        Shape::Frame => 0.0,
    }
}
