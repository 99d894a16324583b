//! What the plant is built from: the cell (table, cups, obstacles), the robot's servo, the sensor,
//! the tool and the suction gripper. Every parameter has a documented, plausible default.

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::Pose;

/// The robot's position servo and command link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoConfig {
    /// First-order lag time constant of a streaming servo (s). Default 8 ms (≈ 20 Hz bandwidth, a
    /// stiff industrial axis under an external-position interface). A move-and-wait servo follows
    /// its [`MoveProfile`] instead.
    pub lag_s: f64,
    /// Transport delay of the command link (s): command sent → the controller acts on it. Default
    /// 6 ms.
    pub delay_s: f64,
    /// The controller's interpolation cycle for streamed setpoints (s): the newest arrived setpoint
    /// is taken only at multiples of it. 0 = every physics step. Default 1 ms.
    pub command_period_s: f64,
    /// Whether a new setpoint replaces the one in progress, or the controller runs one move at a
    /// time.
    pub motion: ServoMotion,
}

impl Default for ServoConfig {
    fn default() -> Self {
        ServoConfig {
            lag_s: 0.008,
            delay_s: 0.006,
            command_period_s: 0.001,
            motion: ServoMotion::Replace,
        }
    }
}

/// What the controller does with a new setpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ServoMotion {
    /// Streaming: a new setpoint replaces the one in progress.
    Replace,
    /// Move-and-wait: one move at a time; while a move runs (until it has settled) a new one is
    /// refused.
    MoveAndWait(MoveProfile),
}

/// How a move-and-wait controller executes one move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveProfile {
    /// Acceleration and deceleration (m/s²).
    pub accel_m_s2: f64,
    /// Largest speed (m/s).
    pub speed_m_s: f64,
    /// Time after the motion ends until "running" clears (the in-position check, s).
    pub settle_s: f64,
}

/// The gripper's compliance: a suction cup's bellows as a spring-damper along the tool Z, in series
/// between the gripper body and the grasped part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bellows {
    /// Axial stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// Axial damping (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Free stroke (m): the gripper's rigid body ends this far above the suction point, so a part
    /// pressed further bottoms out on it.
    pub stroke_m: f64,
}

impl Default for Bellows {
    /// 2 N/mm, 8 N·s/m, 8 mm stroke: see docs/results.md, "Tool compliance", for where the figures come
    /// from.
    fn default() -> Self {
        Bellows {
            stiffness_n_per_m: 2000.0,
            damping_n_s_per_m: 8.0,
            stroke_m: 0.008,
        }
    }
}

/// The F/T sensor: a 6-axis spring-damper between flange and gripper, plus measurement errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Translational stiffness (N/m). Default 10⁷, the order of a real 6-axis load cell, well above
    /// the stiffest environment.
    pub stiffness_n_per_m: f64,
    /// Rotational stiffness (N·m/rad). Default 10⁴.
    pub stiffness_nm_per_rad: f64,
    /// Damping ratio of the sensor spring with the gripper's mass. Default 0.7.
    pub damping_ratio: f64,
    /// Noise standard deviation on each force axis (N). Default 0.02.
    pub noise_force_n: f64,
    /// Noise standard deviation on each torque axis (N·m). Default 0.002.
    pub noise_torque_nm: f64,
    /// Constant bias added to every reading (N, N·m).
    pub bias: [f64; 6],
    /// Force resolution (N); readings are rounded to it. Default 1/160 N (a 12-bit-class gauge).
    pub resolution_n: f64,
    /// Torque resolution (N·m). Default 1/2000 N·m.
    pub resolution_nm: f64,
    /// Noise seed.
    pub seed: u64,
}

impl SensorConfig {
    /// What the sensor reports for the true load `w` (external-load convention, sensor frame):
    /// plus the bias and Gaussian noise drawn from `rng` (one draw per axis, Fx to Mz), rounded to
    /// the resolution.
    pub fn measure(&self, w: &[f64; 6], rng: &mut crate::SplitMix64) -> [f64; 6] {
        std::array::from_fn(|i| {
            let (sigma, res) = if i < 3 {
                (self.noise_force_n, self.resolution_n)
            } else {
                (self.noise_torque_nm, self.resolution_nm)
            };
            let v = w[i] + self.bias[i] + sigma * rng.gaussian();
            if res > 0.0 {
                (v / res).round() * res
            } else {
                v
            }
        })
    }
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            stiffness_n_per_m: 1e7,
            stiffness_nm_per_rad: 1e4,
            damping_ratio: 0.7,
            noise_force_n: 0.02,
            noise_torque_nm: 0.002,
            bias: [0.15, -0.08, 0.3, 0.004, -0.006, 0.002],
            resolution_n: 1.0 / 160.0,
            resolution_nm: 1.0 / 2000.0,
            seed: 1,
        }
    }
}

/// The suction gripper body below the sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolSpec {
    /// Mass (kg). Default 0.35.
    pub mass_kg: f64,
    /// Distance from the sensor origin to the suction point along the tool Z (m). Default 0.10.
    pub length_m: f64,
    /// Radius of the gripper body (m). Default 0.02.
    pub radius_m: f64,
}

impl Default for ToolSpec {
    fn default() -> Self {
        ToolSpec {
            mass_kg: 0.35,
            length_m: 0.10,
            radius_m: 0.02,
        }
    }
}

impl ToolSpec {
    /// The gripper's centre of mass in the sensor frame (m): the middle of its body.
    pub fn com_m(&self) -> [f64; 3] {
        [0.0, 0.0, 0.5 * self.length_m]
    }
}

/// The suction cup's grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuctionConfig {
    /// Largest distance from the suction point to a cup's top centre for a grasp (m). Default 4 mm.
    pub reach_m: f64,
    /// Largest tilt between the tool Z and the cup's downward axis for a grasp (degrees). Default 10.
    pub max_tilt_deg: f64,
    /// Stiffness of the grasp (N/m). Default 10⁶.
    pub stiffness_n_per_m: f64,
    /// Rotational stiffness of the grasp (N·m/rad). Default 500.
    pub stiffness_nm_per_rad: f64,
    /// The grasp breaks when the cup is pulled off the suction cup harder than this (N). Default 30.
    pub pull_limit_n: f64,
    /// … or sheared sideways harder than this (N). Default 15.
    pub shear_limit_n: f64,
    /// … or peeled by a moment larger than this (N·m). Default 0.8.
    pub peel_limit_nm: f64,
}

impl Default for SuctionConfig {
    fn default() -> Self {
        SuctionConfig {
            reach_m: 0.004,
            max_tilt_deg: 10.0,
            stiffness_n_per_m: 1e6,
            stiffness_nm_per_rad: 500.0,
            pull_limit_n: 30.0,
            shear_limit_n: 15.0,
            peel_limit_nm: 0.8,
        }
    }
}

/// The table: a fixed box whose top face is at `top_z_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSpec {
    /// Centre of the top face (m).
    pub top_centre_m: [f64; 3],
    /// Half extents in x and y (m).
    pub half_size_m: [f64; 2],
    /// Thickness (m).
    pub thickness_m: f64,
}

impl Default for TableSpec {
    fn default() -> Self {
        TableSpec {
            top_centre_m: [0.45, 0.0, 0.0],
            half_size_m: [0.4, 0.5],
            thickness_m: 0.04,
        }
    }
}

/// A plastic cup (a cylinder) standing on its bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct CupSpec {
    /// Name (for logs).
    pub name: String,
    /// Pose of the bottom centre; the cup's axis is its local Z.
    pub pose: Pose,
    /// Radius (m). Default 0.035.
    pub radius_m: f64,
    /// Height (m). Default 0.09.
    pub height_m: f64,
    /// Mass (kg). Default 0.03.
    pub mass_kg: f64,
}

impl CupSpec {
    /// A default cup standing upright at `bottom_centre_m`.
    pub fn at(name: &str, bottom_centre_m: [f64; 3]) -> CupSpec {
        CupSpec {
            name: name.to_string(),
            pose: Pose::from_parts(
                Translation3::new(bottom_centre_m[0], bottom_centre_m[1], bottom_centre_m[2]),
                UnitQuaternion::identity(),
            ),
            radius_m: 0.035,
            height_m: 0.09,
            mass_kg: 0.03,
        }
    }
}

/// Shape of an obstacle, in its local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleShape {
    /// A box with these half extents (m).
    Box {
        /// Half extents.
        half_extents_m: [f64; 3],
    },
    /// A hammer lying flat: a handle along local X and a head at its +X end, both boxes, resting with
    /// their bottoms on local z = 0.
    Hammer {
        /// Handle length (m).
        handle_length_m: f64,
        /// Handle width and height (m).
        handle_section_m: f64,
        /// Head size x, y, z (m).
        head_size_m: [f64; 3],
    },
}

impl ObstacleShape {
    /// The claw hammer of the paper's Fig. 7, roughly: 300 mm handle of 25 mm section, 30 × 110 × 30
    /// mm head.
    pub const HAMMER: ObstacleShape = ObstacleShape::Hammer {
        handle_length_m: 0.30,
        handle_section_m: 0.025,
        head_size_m: [0.03, 0.11, 0.03],
    };
}

/// How an obstacle is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// Welded to the world.
    Fixed,
    /// On a prismatic joint along `axis` (world frame, unit) with a spring-damper to its rest pose:
    /// the environment stiffness.
    Spring {
        /// Direction the obstacle yields in (world frame).
        axis: [f64; 3],
        /// Stiffness (N/m).
        stiffness_n_per_m: f64,
        /// Damping (N·s/m).
        damping_n_s_per_m: f64,
    },
}

/// An obstacle the CAD may not know about.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSpec {
    /// Name (for logs).
    pub name: String,
    /// Shape.
    pub shape: ObstacleShape,
    /// Pose in the world.
    pub pose: Pose,
    /// Mass (kg).
    pub mass_kg: f64,
    /// How it is held.
    pub mount: Mount,
}

/// Everything the plant is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    /// Physics step (s). Default 1/8000, one step per sensor sample.
    pub physics_dt_s: f64,
    /// Solver iterations (substeps) per physics step. Default 8. The count is set by the force a
    /// loaded chain carries: with fewer, rapier's iterations leave the soft springs (the bellows,
    /// the block's mount) short of equilibrium with the stiff sensor spring, so the sensor reads
    /// more than the springs hold. Against MuJoCo driven by the same flange motion
    /// (`python/tests/test_mujoco_reference.py`) a held 5 N contact read 5.3 % high with 4
    /// iterations, 1.3 % with 8 (2.3 % with 6, 0.6 % with 12, 0.3 % with 16; the contact trial costs
    /// 0.78, 1.12, 0.93, 1.54 and 1.97 s of wall time for those counts, release). Fewer than 4
    /// also spoil impacts: with two, the impact oracle in `tests/physics.rs` (a cup dropped on a
    /// sprung block against momentum and energy) fails, and an `hses-step` impact on a stiff
    /// block peaked at 7.98 N against 5.85 N with four. (Dropping rapier's stabilisation pass
    /// saves a quarter of the step but lets a released cup sink into the table.)
    pub solver_iterations: usize,
    /// Natural frequency of rapier's contact constraints (Hz). Default 2000: contacts stiffer than
    /// 10⁸ N/m for a kilogram, so the obstacle's mount alone sets the environment stiffness.
    pub contact_natural_frequency_hz: f64,
    /// How far apart two colliders start getting (speculative) contact constraints (m). Default
    /// 0.5 mm, where rapier's default is 2 cm: at 2 cm the hammer and the tray 1 mm under it
    /// carried eight idle contact constraints all run, and every approach its constraints from 2 cm
    /// out; the `hammer` run was 1.5× cheaper at 0.5 mm (measured with two solver iterations), its
    /// peak force 1 mN different, the oracles' margins the same. A body closing faster than this per physics step (4 m/s at
    /// 8 kHz) could pass through the margin in one step.
    pub contact_prediction_m: f64,
    /// Whether rapier solves friction in its position-correcting (bias) pass too, not only in the
    /// relaxation pass. Default true: with friction only in the relaxation pass (rapier's
    /// default), a held cup pressed straight down onto a block builds up sideways forces and
    /// moments that grow with the load — a rigid tool pressed 0.45 mm into a 10⁶ N/m block read
    /// 105 N sideways, 15 N·m and −231 N axially, against 0.003 N, 0.0005 N·m and −111.8 N (the
    /// same as with friction off) with it; in the loop, the bellows on a 10³ N/m block oscillated
    /// at about 90 Hz and peaked at 6.4 N against the lumped reference's 4.9 N.
    /// (`crates/lab/tests/plant_reference.rs`; docs/plant.md.)
    pub friction_in_bias_pass: bool,
    /// Where the robot base really is in the world (a calibration error moves it).
    pub robot_base: Pose,
    /// Initial TCP pose in the robot base frame.
    pub start_tcp: Pose,
    /// Servo model.
    pub servo: ServoConfig,
    /// Sensor model.
    pub sensor: SensorConfig,
    /// Gripper.
    pub tool: ToolSpec,
    /// Suction grasp.
    pub suction: SuctionConfig,
    /// The suction cup's bellows between the gripper and a grasped part; `None` = a rigid grasp
    /// (the suction stiffness on every axis).
    pub bellows: Option<Bellows>,
    /// Table.
    pub table: TableSpec,
    /// Cups.
    pub cups: Vec<CupSpec>,
    /// Obstacles.
    pub obstacles: Vec<ObstacleSpec>,
}

/// Tool Z pointing straight down (180° about X).
pub(crate) fn tool_down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

impl Default for PlantConfig {
    /// An empty cell: the table, no cups, no obstacles, the TCP 200 mm above the table.
    fn default() -> Self {
        PlantConfig {
            physics_dt_s: 1.0 / 8000.0,
            contact_natural_frequency_hz: 2000.0,
            contact_prediction_m: 0.0005,
            solver_iterations: 8,
            friction_in_bias_pass: true,
            robot_base: Pose::identity(),
            start_tcp: Pose::from_parts(Translation3::new(0.45, 0.0, 0.2), tool_down()),
            servo: ServoConfig::default(),
            sensor: SensorConfig::default(),
            tool: ToolSpec::default(),
            suction: SuctionConfig::default(),
            bellows: None,
            table: TableSpec::default(),
            cups: Vec::new(),
            obstacles: Vec::new(),
        }
    }
}
