//! Move requests (§4.9): cartesian (0x8A) and pulse (0x8B) targets.

use super::*;

/// Cartesian move (0x8A, §4.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MoveCartesian {
    /// 1 joint absolute, 2 linear absolute, 3 linear incremental.
    pub kind: u16,
    /// Robot control group (1-8).
    pub robot_group: u32,
    /// Speed.
    pub speed: Speed,
    /// 16 base, 17 robot, 18 user, 19 tool (note: differs from the position-record codes).
    pub frame: u32,
    /// X Y Z.
    pub xyz: [Micrometres; 3],
    /// Rx Ry Rz.
    pub rxyz: [TenThousandthDeg; 3],
    /// Figure.
    pub figure: u32,
    /// Extended figure.
    pub extended_figure: u32,
    /// Tool number.
    pub tool: u32,
    /// User frame (frame 18).
    pub user_frame: u32,
}

impl MoveCartesian {
    /// A base-frame move of robot 1 to (or, `incremental`, by) X Y Z in mm and Rx Ry Rz in degrees,
    /// tool 0, figure 0: joint interpolation at `speed` % (`joint`), else linear at `speed` mm/s.
    /// `None` for a non-finite or out-of-range value, a non-positive speed, or joint + incremental
    /// (HSES has no incremental joint move).
    pub fn base_mm_deg(
        pose: &[f64; 6],
        speed: f64,
        joint: bool,
        incremental: bool,
    ) -> Option<MoveCartesian> {
        if !(speed.is_finite() && speed > 0.0) || (joint && incremental) {
            return None;
        }
        let um = |v: f64| Micrometres::from_mm(v);
        let deg = |v: f64| TenThousandthDeg::from_deg(v);
        Some(MoveCartesian {
            kind: match (joint, incremental) {
                (true, _) => 1,
                (false, false) => 2,
                (false, true) => 3,
            },
            robot_group: 1,
            speed: if joint {
                Speed::joint_pct(speed.min(100.0))
            } else {
                Speed::linear_mm_s(speed)
            },
            frame: 16,
            xyz: [um(pose[0])?, um(pose[1])?, um(pose[2])?],
            rxyz: [deg(pose[3])?, deg(pose[4])?, deg(pose[5])?],
            figure: 0,
            extended_figure: 0,
            tool: 0,
            user_frame: 0,
        })
    }
}

/// Pulse move (0x8B, §4.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MovePulse {
    /// 1 joint absolute, 2 linear absolute.
    pub kind: u16,
    /// Robot control group.
    pub robot_group: u32,
    /// Speed.
    pub speed: Speed,
    /// Robot axes 1-8 (pulses).
    pub axes: [i32; 8],
    /// Tool number.
    pub tool: u32,
}
