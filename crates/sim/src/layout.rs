//! The plant's bodies as its configuration lays them out, computed without building the physics:
//! what a real cell's log shows as planned, where no plant runs.

use crate::plant::{BodyKind, BodyView};
use crate::scene::{Mount, ObstacleShape, PlantConfig};
use crate::{Pose, Solid};

impl PlantConfig {
    /// Each body [`crate::Plant::bodies`] lists — the same order, names, kinds and solids — with
    /// its world pose before the first step, from this configuration alone (no physics world is
    /// built, nothing is validated: [`crate::Plant::new`] checks the values).
    ///
    /// The gripper's solid is its rigid body: with a bellows, the tool's length less the stroke.
    pub fn layout(&self) -> Vec<(BodyView, Pose)> {
        let t = &self.table;
        let table = (
            body(
                "table",
                BodyKind::Fixed,
                vec![(
                    Solid::Box {
                        size_m: [
                            2.0 * t.half_size_m[0],
                            2.0 * t.half_size_m[1],
                            t.thickness_m,
                        ],
                    },
                    Pose::identity(),
                )],
            ),
            Pose::translation(
                t.top_centre_m[0],
                t.top_centre_m[1],
                t.top_centre_m[2] - 0.5 * t.thickness_m,
            ),
        );
        let tool_len = self.tool.length_m;
        let body_len = self.bellows.map_or(tool_len, |b| tool_len - b.stroke_m);
        let flange = self.robot_base * self.start_tcp * Pose::translation(0.0, 0.0, -tool_len);
        let gripper = (
            body(
                "gripper",
                BodyKind::Tool,
                vec![cylinder(self.tool.radius_m, body_len)],
            ),
            flange,
        );
        let cups = self.cups.iter().map(|c| {
            (
                body(
                    &c.name,
                    BodyKind::Part,
                    vec![cylinder(c.radius_m, c.height_m)],
                ),
                c.pose,
            )
        });
        let obstacles = self.obstacles.iter().map(|o| {
            let kind = match o.mount {
                Mount::Fixed => BodyKind::Fixed,
                Mount::Spring { .. } => BodyKind::Obstacle,
            };
            let solids = match o.shape {
                ObstacleShape::Box { half_extents_m: h } => vec![(
                    Solid::Box {
                        size_m: [2.0 * h[0], 2.0 * h[1], 2.0 * h[2]],
                    },
                    Pose::identity(),
                )],
                ObstacleShape::Hammer {
                    handle_length_m: l,
                    handle_section_m: s,
                    head_size_m: hd,
                } => vec![
                    (
                        Solid::Box { size_m: [l, s, s] },
                        Pose::translation(0.5 * l, 0.0, 0.5 * s),
                    ),
                    (
                        Solid::Box { size_m: hd },
                        Pose::translation(l - 0.5 * hd[0], 0.0, 0.5 * hd[2]),
                    ),
                ],
            };
            (body(&o.name, kind, solids), o.pose)
        });
        [table, gripper]
            .into_iter()
            .chain(cups)
            .chain(obstacles)
            .collect()
    }
}

fn body(name: &str, kind: BodyKind, solids: Vec<(Solid, Pose)>) -> BodyView {
    BodyView {
        name: name.to_string(),
        kind,
        solids,
    }
}

/// A cylinder of `height_m` standing on its body's origin (its axis the body's Z).
fn cylinder(radius_m: f64, height_m: f64) -> (Solid, Pose) {
    (
        Solid::Cylinder { radius_m, height_m },
        Pose::translation(0.0, 0.0, 0.5 * height_m),
    )
}
