//! nalgebra ↔ glam (rapier) conversions, in one place.

use nalgebra::{Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose as RPose, Rotation, Vector};

use crate::Pose;

pub fn to_rapier(p: &Pose) -> RPose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    RPose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize(),
    )
}

pub fn from_rapier(p: &RPose) -> Pose {
    let t = p.translation;
    let q = p.rotation;
    Pose::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

pub fn nvec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}
