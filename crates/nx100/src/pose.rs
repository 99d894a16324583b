//! Base-frame poses as HSES carries them: millimetres and degrees (fixed axes X, Y, Z), and the
//! integer steps of a Cartesian position record. Shared by the client side (the live cell) and the
//! emulator.

use nalgebra::{Translation3, UnitQuaternion};

/// A rigid pose in metres and radians (the workspace's one pose type).
pub use cellctl_geom::Pose;

/// "Pulses" of a model without joints: the pose in 1 µm / 0.0001° steps (X Y Z Rx Ry Rz, then 0).
pub fn cartesian_pulses(c: &[f64; 6]) -> [i32; 8] {
    std::array::from_fn(|i| match i {
        0..3 => (c[i] * 1000.0).round() as i32,
        3..6 => (c[i] * 10_000.0).round() as i32,
        _ => 0,
    })
}

/// Flange pose from mm / degrees (fixed axes X, Y, Z).
pub fn pose_from_mm_deg(v: &[f64; 6]) -> Pose {
    Pose::from_parts(
        Translation3::new(v[0] / 1000.0, v[1] / 1000.0, v[2] / 1000.0),
        UnitQuaternion::from_euler_angles(v[3].to_radians(), v[4].to_radians(), v[5].to_radians()),
    )
}

/// mm / degrees from a flange pose.
pub fn mm_deg_from_pose(p: &Pose) -> [f64; 6] {
    let t = p.translation.vector * 1000.0;
    let (r, pi, y) = p.rotation.euler_angles();
    [
        t.x,
        t.y,
        t.z,
        r.to_degrees(),
        pi.to_degrees(),
        y.to_degrees(),
    ]
}
