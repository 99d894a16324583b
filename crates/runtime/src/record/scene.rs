//! The 3D scene in the log: frames, the scene's bodies as Foxglove entities, the contact-force
//! arrow.

use super::*;

/// Length of the contact-force arrow per newton (m/N): 10 mm per N, so the paper's 5 N setpoint
/// is a 5 cm arrow.
pub const ARROW_M_PER_N: f64 = 0.01;

/// The arrow's longest (m): a hard impact still fits the view.
pub const ARROW_MAX_M: f64 = 0.3;

/// Below this contact force (N) no arrow is drawn (the tare's noise).
pub const ARROW_MIN_N: f64 = 0.2;

/// A pose as Foxglove's message.
pub fn fg_pose(p: &Pose) -> foxglove::messages::Pose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    foxglove::messages::Pose {
        position: Some(foxglove::messages::Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        }),
        orientation: Some(foxglove::messages::Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }),
    }
}

/// The run log's root frame when the cell has a scene: the scene's world.
pub const WORLD_FRAME: &str = "world";
/// The robot base frame, the frame of every TCP pose.
pub const BASE_FRAME: &str = "base";
/// The measured TCP's frame.
pub const TCP_FRAME: &str = "tcp";

/// The frame of the scene's body `name`.
pub fn body_frame(name: &str) -> String {
    format!("body/{name}")
}

pub(super) fn role_color(role: BodyRole) -> Option<foxglove::messages::Color> {
    let (r, g, b, a) = match role {
        BodyRole::Fixed => (0.6, 0.6, 0.62, 1.0),
        BodyRole::Tool => (0.3, 0.3, 0.32, 1.0),
        BodyRole::Part => (0.95, 0.55, 0.15, 0.9),
        BodyRole::Obstacle => (0.7, 0.2, 0.15, 1.0),
    };
    Some(foxglove::messages::Color { r, g, b, a })
}

/// Adds `solid`, centred on `at` (in `e`'s frame), to `e` as a cube or a cylinder primitive.
pub fn push_solid(
    e: &mut foxglove::messages::SceneEntity,
    solid: &Solid,
    at: &Pose,
    color: Option<foxglove::messages::Color>,
) {
    use foxglove::messages::{CubePrimitive, CylinderPrimitive, Vector3};
    let pose = Some(fg_pose(at));
    match *solid {
        Solid::Box { size_m: [x, y, z] } => e.cubes.push(CubePrimitive {
            pose,
            size: Some(Vector3 { x, y, z }),
            color,
        }),
        Solid::Cylinder { radius_m, height_m } => e.cylinders.push(CylinderPrimitive {
            pose,
            size: Some(Vector3 {
                x: 2.0 * radius_m,
                y: 2.0 * radius_m,
                z: height_m,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color,
        }),
    }
}

/// The scene's first message: one entity per body, in the body's frame, its solids as cubes and
/// cylinders.
pub(super) fn scene_update(scene: &Scene) -> foxglove::messages::SceneUpdate {
    use foxglove::messages::SceneEntity;
    let mut update = foxglove::messages::SceneUpdate::default();
    for b in &scene.bodies {
        let mut e = SceneEntity {
            timestamp: Some(fg_time(0)),
            frame_id: body_frame(&b.name),
            id: body_frame(&b.name),
            frame_locked: true,
            ..Default::default()
        };
        let color = role_color(b.role);
        for (solid, at) in &b.solids {
            push_solid(&mut e, solid, at, color);
        }
        update.entities.push(e);
    }
    update
}

/// The contact force `f` (N, sensor frame = the tool's axes) as an arrow from the TCP, or no
/// arrow below [`ARROW_MIN_N`].
pub(super) fn fill_arrow(e: &mut foxglove::messages::SceneEntity, f: [f64; 3]) {
    use nalgebra::{UnitQuaternion, Vector3};
    e.arrows.clear();
    let v = Vector3::from(f);
    let n = v.norm();
    if !(n >= ARROW_MIN_N && n.is_finite()) {
        return;
    }
    let len = (n * ARROW_M_PER_N).min(ARROW_MAX_M);
    // Foxglove's arrow points along its pose's +X.
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), &v).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    e.arrows.push(foxglove::messages::ArrowPrimitive {
        pose: Some(fg_pose(&Pose::from_parts(
            nalgebra::Translation3::identity(),
            rot,
        ))),
        shaft_length: 0.75 * len,
        shaft_diameter: 0.006,
        head_length: 0.25 * len,
        head_diameter: 0.016,
        color: Some(foxglove::messages::Color {
            r: 0.9,
            g: 0.1,
            b: 0.6,
            a: 1.0,
        }),
    });
}
