//! Generated cells for the planning benchmark and the collision-check tests: `n` upright
//! cylinders on a grid on one half of a table, `n` place targets on a grid on the other half, the
//! shipped HP6 at the origin. The grid's pitch shrinks with `n` so any count fits the same reach,
//! and the parts shrink with the pitch (radius 0.3 × pitch), so the tool never touches a
//! neighbour; a wall between the halves (`wall: true`) gives a cell with a real collision.

use crate::spec::{CellSpec, Motion, PartSpec, RobotSpec, Roles, Shape, Unit, Unmatched};

/// Where the grids lie (m, robot base frame): x from the near edge to the far one, y from the
/// table's centre line out; picks at +y, targets at −y.
const GRID_X_M: [f64; 2] = [0.40, 0.80];
const GRID_Y_M: [f64; 2] = [0.12, 0.52];
/// Top of the table (m).
const TABLE_TOP_M: f64 = 0.20;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridCell {
    /// Parts to pick (and as many targets).
    pub parts: usize,
    /// A wall across the table between the two grids, taller than the transfer height: every
    /// transfer from a pick to its target runs into it.
    pub wall: bool,
}

/// The cell of `parts` parts and targets, without a wall.
pub fn grid_cell(parts: usize) -> CellSpec {
    GridCell { parts, wall: false }.spec()
}

impl GridCell {
    /// Grid columns and the pitch (m) for `parts` on one grid.
    fn grid(&self) -> (usize, f64) {
        let n = self.parts.max(1);
        let cols = (n as f64).sqrt().ceil() as usize;
        let side = (GRID_X_M[1] - GRID_X_M[0]).min(GRID_Y_M[1] - GRID_Y_M[0]);
        let pitch = (side / cols.max(2).saturating_sub(1) as f64).min(0.08);
        (cols, pitch)
    }

    /// The cell file this describes (inline parts; names zero-padded so name order is grid order).
    pub fn spec(&self) -> CellSpec {
        let (cols, pitch) = self.grid();
        let radius_m = 0.3 * pitch;
        let height_m = (2.0 * radius_m).max(0.02);
        let digits = self.parts.max(1).to_string().len();
        let at = |i: usize, sign: f64| {
            let (row, col) = (i / cols, i % cols);
            [
                GRID_X_M[0] + row as f64 * pitch,
                sign * (GRID_Y_M[0] + col as f64 * pitch),
                TABLE_TOP_M,
            ]
        };
        let mut part = vec![PartSpec {
            name: "table".into(),
            shape: Shape::Box {
                size_m: [0.8, 1.4, 0.04],
            },
            mesh: None,
            xyz_m: [0.6, 0.0, TABLE_TOP_M - 0.04],
            rpy_deg: [0.0; 3],
            quat_xyzw: None,
            origin: None,
            aliases: Vec::new(),
        }];
        for i in 0..self.parts {
            part.push(inline(
                format!("cup{i:0digits$}"),
                Shape::Cylinder { radius_m, height_m },
                at(i, 1.0),
            ));
        }
        for i in 0..self.parts {
            part.push(inline(
                format!("target{i:0digits$}"),
                Shape::Frame,
                at(i, -1.0),
            ));
        }
        if self.wall {
            // Across the table at y = 0, up to 0.5 m above it: higher than any transfer.
            part.push(inline(
                "obstacle_wall".into(),
                Shape::Box {
                    size_m: [0.5, 0.02, 0.5],
                },
                [0.6, 0.0, TABLE_TOP_M],
            ));
        }
        CellSpec {
            job: "GRIDCELL".into(),
            assembly: None,
            up_axis: Default::default(),
            unit: Unit::M,
            robot: RobotSpec {
                tool_radius_m: (0.5 * pitch).min(0.02),
                ..RobotSpec::default()
            },
            roles: Roles {
                pick: "cup*".into(),
                place: "target*".into(),
                obstacles: vec!["table".into(), "obstacle*".into()],
                unmatched: Unmatched::Error,
            },
            motion: Motion::default(),
            part,
            pairs: Default::default(),
        }
    }
}

fn inline(name: String, shape: Shape, xyz_m: [f64; 3]) -> PartSpec {
    PartSpec {
        name,
        shape,
        mesh: None,
        xyz_m,
        rpy_deg: [0.0; 3],
        quat_xyzw: None,
        origin: None,
        aliases: Vec::new(),
    }
}
