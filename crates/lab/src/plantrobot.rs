//! The rapier plant behind the emulated HSES controller: `cellctl emulate --plant hammer` makes the
//! emulator a full virtual cell. Moves drive the plant's commanded TCP toward the target at the
//! commanded speed (the plant's own servo delay and lag follow); position reads report the measured
//! TCP; the vacuum valve is the network input byte and bit `with_io` gives (by default byte 2701
//! bit 0); every physics step's F/T reading is
//! handed to a publisher (`cellctl emulate` gives the live stream's, on an iceoryx2 service for the
//! sensor driver `cellctl sensor --source sim`).

use cellsim::Plant;
use nalgebra::{Translation3, UnitQuaternion};
use nx100::emulator::{MotionError, MoveSpec, MoveTarget, RobotModel};
use nx100::hses::units::Speed;
use nx100::pose::{cartesian_pulses, mm_deg_from_pose, pose_from_mm_deg};

use cellctl_runtime::cell::Pose;
use cellctl_runtime::config::Io;

/// Where the plant's raw F/T readings go, one call per physics step: the time (ns) and the
/// wrench. The emulate command hands in the live stream's publisher; the lab itself has no I/O.
pub type RawPublisher = Box<dyn FnMut(u64, &[f64; 6]) -> Result<(), String> + Send>;

/// Longest simulated time one `step` call integrates (s): a stalled host catches up in bounded
/// bursts rather than all at once.
const MAX_CATCH_UP_S: f64 = 0.05;

/// The plant of `scenario` (built in, or from the cell file `cell`) at stiffness `k` (default: the
/// scenario's) with sensor seed `seed`, its servo behaving as `link`, its raw F/T readings handed
/// to `publisher`.
pub fn for_scenario(
    scenario: crate::scenarios::Scenario,
    cell: Option<&std::path::Path>,
    k: Option<f64>,
    seed: u64,
    publisher: Option<RawPublisher>,
    link: crate::link::LinkProfile,
    cad_error_mm: f64,
) -> crate::Result<PlantRobot> {
    let k = k.unwrap_or(scenario.default_stiffness_n_per_m());
    let cfg = cellctl_runtime::config::LoopConfig::default();
    // The plant carries the tool the in-process plant and the loop's defaults assume: the
    // scenario's (the bellows for every vertical placement). The emulator's robot model
    // interpolates each move itself and streams it into the plant: a move-and-wait link is the
    // controller's refusal of a move while one runs (`--moves wait`), over a streaming servo.
    let servo_link = match link {
        crate::link::LinkProfile::HsesStep => crate::link::LinkProfile::Stream1Khz,
        other => other,
    };
    let variant = crate::scenarios::Variant {
        link: servo_link,
        cad_error_mm,
        ..Default::default()
    };
    let built = match cell {
        Some(cell) => crate::scenarios::build_from_cell_with(
            scenario, cell, k, 0.0, [0.0; 3], seed, &cfg, &variant,
        )?,
        None => crate::scenarios::build_with(scenario, k, 0.0, [0.0; 3], seed, &cfg, &variant)?,
    };
    let plant = Plant::new(built.plant)?;
    Ok(PlantRobot::new(plant, publisher))
}

/// Acceleration of a job's move steps (m/s²): an arm of the HP6's class reaches 1 m/s in about
/// half a second. HSES move commands are not ramped: a streaming client replaces them every cycle
/// and its own path is the profile.
pub const JOB_ACCEL_M_S2: f64 = 2.0;

/// A rapier plant as the emulator's robot.
pub struct PlantRobot {
    plant: Plant,
    goal: Pose,
    cmd: Pose,
    speed_m_s: f64,
    rot_speed_rad_s: f64,
    carry_s: f64,
    /// The move is a job's step, ramped at [`JOB_ACCEL_M_S2`]; its speed now (m/s).
    ramped: bool,
    vel_m_s: f64,
    publisher: Option<RawPublisher>,
    publish_error: Option<String>,
    /// Where the vacuum valve is wired.
    io: Io,
}

impl PlantRobot {
    /// Wraps `plant`; hands its raw sensor readings to `publisher` if given.
    pub fn new(plant: Plant, publisher: Option<RawPublisher>) -> PlantRobot {
        let start = plant.tcp();
        PlantRobot {
            plant,
            goal: start,
            cmd: start,
            speed_m_s: 0.1,
            rot_speed_rad_s: 1.0,
            carry_s: 0.0,
            ramped: false,
            vel_m_s: 0.0,
            publisher,
            publish_error: None,
            io: Io::default(),
        }
    }

    /// The vacuum valve wired as `io` says (by default network input byte 2701 bit 0).
    pub fn with_io(mut self, io: Io) -> PlantRobot {
        self.io = io;
        self
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
}

impl RobotModel for PlantRobot {
    fn describe(&self) -> String {
        "rapier plant (TCP = tool 0)".into()
    }

    fn cartesian(&self) -> [f64; 6] {
        mm_deg_from_pose(&self.plant.tcp())
    }

    fn pulses(&self) -> [i32; 8] {
        // No arm model behind the plant: pulses are the TCP in µm / 0.0001° (as the point robot).
        cartesian_pulses(&self.cartesian())
    }

    fn start(&mut self, m: &MoveSpec) -> Result<(), MotionError> {
        let MoveTarget::Cartesian(c) = m.target else {
            return Err(MotionError::Unreachable(
                "pulse targets need an arm model; the plant takes cartesian moves".into(),
            ));
        };
        let (v, vr) = match m.speed {
            Speed::LinearTenthMmS(v) => (v as f64 * 1e-4, 1.0),
            Speed::RotationTenthDegS(v) => (0.25, (v as f64 / 10.0).to_radians()),
            Speed::JointHundredthPct(p) => (p as f64 / 10_000.0 * 0.5, 2.0),
        };
        if !(v > 0.0 && vr > 0.0) {
            return Err(MotionError::Speed("speed 0".into()));
        }
        if m.ramped && !self.moving() {
            self.vel_m_s = 0.0;
        }
        self.ramped = m.ramped;
        self.speed_m_s = v;
        self.rot_speed_rad_s = vr;
        self.goal = pose_from_mm_deg(&c);
        Ok(())
    }

    fn step(&mut self, dt_s: f64) {
        let h = self.plant.config().physics_dt_s;
        self.carry_s = (self.carry_s + dt_s).min(MAX_CATCH_UP_S);
        while self.carry_s >= h {
            self.carry_s -= h;
            let d = self.goal.translation.vector - self.cmd.translation.vector;
            let step = if self.ramped {
                // Up at the controller's rate, down so as to stop at the goal.
                let v = (self.vel_m_s + JOB_ACCEL_M_S2 * h)
                    .min(self.speed_m_s)
                    .min((2.0 * JOB_ACCEL_M_S2 * d.norm()).sqrt());
                self.vel_m_s = v;
                // At least a µm a step, so that the last of the way is covered.
                (v * h).max(1e-6)
            } else {
                self.speed_m_s * h
            };
            let t = if d.norm() <= step {
                self.goal.translation.vector
            } else {
                self.cmd.translation.vector + d * (step / d.norm())
            };
            let angle = self.cmd.rotation.angle_to(&self.goal.rotation);
            let r = if angle <= self.rot_speed_rad_s * h {
                self.goal.rotation
            } else {
                self.cmd
                    .rotation
                    .slerp(&self.goal.rotation, self.rot_speed_rad_s * h / angle)
            };
            self.cmd = Pose::from_parts(Translation3::from(t), UnitQuaternion::from(r));
            self.plant.command_tcp(self.cmd);
            if let Err(e) = self.plant.step() {
                self.publish_error = Some(format!("plant step failed: {e}"));
                return;
            }
            let r = self.plant.read_sensor();
            if let Some(p) = &mut self.publisher {
                if let Err(e) = p((r.t_s * 1e9).round() as u64, &r.wrench) {
                    self.publish_error = Some(e);
                }
            }
        }
    }

    fn moving(&self) -> bool {
        (self.goal.translation.vector - self.cmd.translation.vector).norm() > 1e-9
            || self.cmd.rotation.angle_to(&self.goal.rotation) > 1e-9
    }

    fn stop(&mut self) {
        self.goal = self.cmd;
    }

    fn io_changed(&mut self, byte: u16, value: u8) {
        if byte == self.io.vacuum_byte {
            self.plant.set_vacuum(self.io.vacuum_on(value));
        }
    }

    fn take_fault(&mut self) -> Option<String> {
        self.publish_error.take()
    }
}

impl std::fmt::Debug for PlantRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlantRobot").finish_non_exhaustive()
    }
}
