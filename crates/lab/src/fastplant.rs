//! The fast plant: the contact scenario's chain along the tool axis as a reduced-order model, for
//! studies of thousands of trials. `--plant fast` in `cellctl experiment` and `cellctl bench
//! contact`, `plant = "fast"` in a study.
//!
//! Three bodies on one vertical line — the gripper on the sensor's spring-damper below the flange,
//! the part on the grasp (the bellows with its stroke as a stiff end stop, or the rigid suction
//! grasp), the block on its mount — plus a unilateral contact between part and block. The flange
//! follows the plant's own servo ([`cellsim::Servo`], the link), the sensor's measurement is
//! [`cellsim::SensorConfig::measure`]. Each physics step is one backward-Euler step of the linear
//! system of the springs that are engaged (a 3×3 solve): stable at any stiffness, so the contact
//! and the stop are 10⁹ N/m springs without substeps, and the step costs a few hundred
//! nanoseconds instead of rapier's solver for two stiff 6-axis joints. Sideways the gripper and the
//! part follow the flange rigidly: no lateral loads and no moments. Validated against the rapier
//! plant on every contact-benchmark cell (`crates/lab/tests/fast_plant.rs`; docs/plant.md).

use nalgebra::{Matrix3, Vector3};

use cellctl_runtime::cell::{Cell, LinkInfo, Pose, WrenchSample};
use cellctl_runtime::force_loop::VACUUM_OUTPUT;
use cellctl_runtime::{Error, Result};
use cellsim::{Mount, ObstacleShape, PlantConfig, Servo, SplitMix64};

const G: f64 = 9.80665;
/// Stiffness of the bellows' end stop and of the part–block contact (N/m).
const K_HARD: f64 = 1e9;

/// Which plant a contact run is judged by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub enum PlantKind {
    /// The rapier plant: every body in 3-D.
    #[default]
    #[serde(rename = "full")]
    Full,
    /// The reduced-order chain along the tool axis ([`FastCell`]); the `contact` scenario only.
    #[serde(rename = "fast")]
    Fast,
}

cellctl_runtime::named_enum!(PlantKind, "plant", {
    Full => "full",
    Fast => "fast",
});

impl PlantKind {
    /// CLI/JSON name.
    pub fn name(self) -> &'static str {
        cellctl_runtime::named::Named::name(self)
    }

    /// A study's `plant = "auto"`: the fast plant where it is validated for studies (the streaming
    /// links), the full one on hses-step.
    pub fn for_study(link: crate::link::LinkProfile) -> PlantKind {
        match link {
            crate::link::LinkProfile::HsesStep => PlantKind::Full,
            _ => PlantKind::Fast,
        }
    }

    /// A plant name as studies write it: `full`, `fast` or `auto` ([`PlantKind::for_study`]).
    pub fn parse_for_study(
        name: &str,
        link: crate::link::LinkProfile,
    ) -> std::result::Result<PlantKind, cellctl_runtime::named::UnknownName> {
        match name {
            "auto" => Ok(PlantKind::for_study(link)),
            other => other.parse(),
        }
    }
}

/// The chain's parameters, from the plant's configuration.
#[derive(Debug, Clone, Copy)]
struct Chain {
    m: [f64; 3],
    k_sensor: f64,
    c_sensor: f64,
    k_grasp: f64,
    c_grasp: f64,
    stroke_m: Option<f64>,
    c_stop: f64,
    k_block: f64,
    c_block: f64,
    c_contact: f64,
    tool_length_m: f64,
    part_height_m: f64,
    block_top_m: f64,
}

/// The contact chain along the tool axis as the plant's configuration describes it (SI units,
/// world z up): what the fast plant integrates, and what an independent model of the same chain
/// is built from (`cellctl.sim.contact_chain` in Python).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ChainSpec {
    /// The gripper body below the sensor.
    pub tool_mass_kg: f64,
    /// The held part.
    pub part_mass_kg: f64,
    /// The block under it, on its spring mount.
    pub block_mass_kg: f64,
    /// The sensor's spring between flange and gripper.
    pub sensor_stiffness_n_per_m: f64,
    /// The sensor's damper (its damping ratio with the gripper's mass).
    pub sensor_damping_n_s_per_m: f64,
    /// The grasp's spring: the bellows', or the rigid suction grasp's stiffness.
    pub grasp_stiffness_n_per_m: f64,
    /// The grasp's damper: the bellows', or critical damping of the rigid grasp with the part.
    pub grasp_damping_n_s_per_m: f64,
    /// The bellows' stroke; `None` for a rigid grasp.
    pub stroke_m: Option<f64>,
    /// The block mount's spring (it yields straight down; the mount carries the block's weight).
    pub block_stiffness_n_per_m: f64,
    /// The block mount's damper.
    pub block_damping_n_s_per_m: f64,
    /// Sensor origin (flange) to suction point.
    pub tool_length_m: f64,
    /// The part's height: suction point to its bottom.
    pub part_height_m: f64,
    /// The block's top face at rest (world z).
    pub block_top_m: f64,
    /// The robot base's height: TCP z in the robot frame + this = world z.
    pub robot_base_z_m: f64,
    /// The TCP at the start (world z), the bellows relaxed, the part hanging on it.
    pub start_tcp_z_m: f64,
    /// The plant's physics step.
    pub physics_dt_s: f64,
    /// Gravity (m/s², down).
    pub gravity_m_s2: f64,
}

impl ChainSpec {
    /// The chain of a `contact` scenario's configuration: the first cup held at the start, the
    /// obstacle named `tray` on a spring mount under it.
    pub fn of(cfg: &PlantConfig) -> crate::Result<ChainSpec> {
        let unsupported = |what: &str| {
            crate::Error::Value {
            field: "plant",
            value: format!("fast, for a scene without {what}"),
            expected: "the contact scenario's scene (a held part over a box named tray on a spring mount yielding straight down), or the full plant",
        }
        };
        let part = cfg.cups.first().ok_or_else(|| unsupported("a held part"))?;
        let block = cfg
            .obstacles
            .iter()
            .find(|o| o.name == "tray")
            .ok_or_else(|| unsupported("a block named tray"))?;
        let ObstacleShape::Box { half_extents_m } = block.shape else {
            return Err(unsupported("a box-shaped block"));
        };
        let Mount::Spring {
            axis,
            stiffness_n_per_m: k_block,
            damping_n_s_per_m: c_block,
        } = block.mount
        else {
            return Err(unsupported("a block on a spring mount"));
        };
        if axis != [0.0, 0.0, -1.0] {
            return Err(unsupported("a block yielding straight down"));
        }
        let k_sensor = cfg.sensor.stiffness_n_per_m;
        let (k_grasp, c_grasp, stroke_m) = match cfg.bellows {
            Some(b) => (b.stiffness_n_per_m, b.damping_n_s_per_m, Some(b.stroke_m)),
            None => {
                let k = cfg.suction.stiffness_n_per_m;
                (k, 2.0 * (k * part.mass_kg).sqrt(), None)
            }
        };
        let base_z = cfg.robot_base.translation.z;
        Ok(ChainSpec {
            tool_mass_kg: cfg.tool.mass_kg,
            part_mass_kg: part.mass_kg,
            block_mass_kg: block.mass_kg,
            sensor_stiffness_n_per_m: k_sensor,
            sensor_damping_n_s_per_m: 2.0
                * cfg.sensor.damping_ratio
                * (k_sensor * cfg.tool.mass_kg).sqrt(),
            grasp_stiffness_n_per_m: k_grasp,
            grasp_damping_n_s_per_m: c_grasp,
            stroke_m,
            block_stiffness_n_per_m: k_block,
            block_damping_n_s_per_m: c_block,
            tool_length_m: cfg.tool.length_m,
            part_height_m: part.height_m,
            block_top_m: block.pose.translation.z + half_extents_m[2],
            robot_base_z_m: base_z,
            start_tcp_z_m: cfg.start_tcp.translation.z + base_z,
            physics_dt_s: cfg.physics_dt_s,
            gravity_m_s2: G,
        })
    }
}

/// The contact scenario's cell on the fast plant.
#[derive(Debug)]
pub struct FastCell {
    chain: Chain,
    servo: Servo,
    link: LinkInfo,
    base_z_m: f64,
    dt_s: f64,
    t_s: f64,
    /// Gripper origin z, part top z (world, m), block deflection (down, m).
    x: Vector3<f64>,
    v: Vector3<f64>,
    flange_z_m: f64,
    sensor_load_n: f64,
    sensor: cellsim::SensorConfig,
    rng: SplitMix64,
    delay_s: f64,
    in_flight: std::collections::VecDeque<(f64, u64)>,
    acked: Option<u64>,
    seq: u64,
    sample: Option<WrenchSample>,
    max_compression_m: f64,
}

impl FastCell {
    /// The fast plant of a `contact` scenario's configuration: the first cup held at the start, the
    /// obstacle named `tray` on a spring mount under it.
    pub fn new(cfg: &PlantConfig) -> crate::Result<FastCell> {
        let spec = ChainSpec::of(cfg)?;
        let m_contact =
            spec.part_mass_kg * spec.block_mass_kg / (spec.part_mass_kg + spec.block_mass_kg);
        let chain = Chain {
            m: [spec.tool_mass_kg, spec.part_mass_kg, spec.block_mass_kg],
            k_sensor: spec.sensor_stiffness_n_per_m,
            c_sensor: spec.sensor_damping_n_s_per_m,
            k_grasp: spec.grasp_stiffness_n_per_m,
            c_grasp: spec.grasp_damping_n_s_per_m,
            stroke_m: spec.stroke_m,
            c_stop: 2.0 * (K_HARD * spec.part_mass_kg).sqrt(),
            k_block: spec.block_stiffness_n_per_m,
            c_block: spec.block_damping_n_s_per_m,
            c_contact: 2.0 * (K_HARD * m_contact).sqrt(),
            tool_length_m: spec.tool_length_m,
            part_height_m: spec.part_height_m,
            block_top_m: spec.block_top_m,
        };
        let base_z_m = cfg.robot_base.translation.z;
        let tcp_z = cfg.start_tcp.translation.z + base_z_m;
        let flange_z_m = tcp_z + cfg.tool.length_m;
        Ok(FastCell {
            chain,
            servo: Servo::new(cfg.servo, cfg.start_tcp, cfg.physics_dt_s),
            link: crate::simcell::link_of(&cfg.servo),
            base_z_m,
            dt_s: cfg.physics_dt_s,
            t_s: 0.0,
            x: Vector3::new(flange_z_m, tcp_z, 0.0),
            v: Vector3::zeros(),
            flange_z_m,
            sensor_load_n: 0.0,
            sensor: cfg.sensor,
            rng: SplitMix64::new(cfg.sensor.seed),
            delay_s: cfg.servo.delay_s,
            in_flight: Default::default(),
            acked: None,
            seq: 0,
            sample: None,
            max_compression_m: 0.0,
        })
    }

    /// The bellows' (or the grasp's) compression now (m).
    fn compression_m(x: &Vector3<f64>, c: &Chain) -> f64 {
        x[1] - x[0] + c.tool_length_m
    }

    fn penetration_m(x: &Vector3<f64>, c: &Chain) -> f64 {
        c.block_top_m - x[2] - (x[1] - c.part_height_m)
    }

    /// The largest compression of the bellows in the run (m).
    pub fn max_bellows_compression_m(&self) -> f64 {
        self.max_compression_m
    }

    /// K, C and the constant forces of the engaged springs, for the state x = (gripper z, part z,
    /// block deflection down).
    fn system(
        &self,
        stop: bool,
        contact: bool,
        zf: f64,
        vf: f64,
    ) -> (Matrix3<f64>, Matrix3<f64>, Vector3<f64>) {
        let c = &self.chain;
        let mut k = Matrix3::zeros();
        let mut d = Matrix3::zeros();
        let mut f = Vector3::new(-c.m[0] * G, -c.m[1] * G, 0.0);
        // Sensor: flange to gripper.
        k[(0, 0)] += c.k_sensor;
        d[(0, 0)] += c.c_sensor;
        f[0] += c.k_sensor * zf + c.c_sensor * vf;
        // Grasp (and the stop past the stroke): compression zc − zt + L.
        let mut couple = |kk: f64, cc: f64, rest: f64| {
            k[(0, 0)] += kk;
            k[(0, 1)] -= kk;
            k[(1, 1)] += kk;
            k[(1, 0)] -= kk;
            d[(0, 0)] += cc;
            d[(0, 1)] -= cc;
            d[(1, 1)] += cc;
            d[(1, 0)] -= cc;
            f[0] += kk * (c.tool_length_m - rest);
            f[1] -= kk * (c.tool_length_m - rest);
        };
        couple(c.k_grasp, c.c_grasp, 0.0);
        if let (true, Some(s)) = (stop, c.stroke_m) {
            couple(K_HARD, c.c_stop, s);
        }
        // Contact: penetration top − y − (zc − H), pushing the part up and the block down.
        if contact {
            for row in [1, 2] {
                k[(row, 1)] += K_HARD;
                k[(row, 2)] += K_HARD;
                d[(row, 1)] += c.c_contact;
                d[(row, 2)] += c.c_contact;
                f[row] += K_HARD * (c.block_top_m + c.part_height_m);
            }
        }
        k[(2, 2)] += c.k_block;
        d[(2, 2)] += c.c_block;
        (k, d, f)
    }

    /// One backward-Euler step with the flange moving to `zf`; the engaged springs are those of
    /// the state reached (re-solved once if the step engages or releases one).
    fn step_chain(&mut self, zf: f64) {
        let dt = self.dt_s;
        let vf = (zf - self.flange_z_m) / dt;
        let mass = Matrix3::from_diagonal(&Vector3::from(self.chain.m));
        // A stop or a contact is engaged where it is closed and pushing (its spring-damper force
        // positive): one that would pull lets go.
        let engaged = |x: &Vector3<f64>, v: &Vector3<f64>, c: &Chain| {
            let stop = c.stroke_m.is_some_and(|s| {
                let over = Self::compression_m(x, c) - s;
                over > 0.0 && K_HARD * over + c.c_stop * (v[1] - v[0]) > 0.0
            });
            let pen = Self::penetration_m(x, c);
            let contact = pen > 0.0 && K_HARD * pen + c.c_contact * (-v[2] - v[1]) > 0.0;
            (stop, contact)
        };
        let mut modes = engaged(&self.x, &self.v, &self.chain);
        let mut next = (self.x, self.v);
        for _ in 0..3 {
            let (k, d, f) = self.system(modes.0, modes.1, zf, vf);
            let a = mass + d * dt + k * (dt * dt);
            let rhs = mass * self.v + (f - k * self.x) * dt;
            let v = a.lu().solve(&rhs).unwrap_or(self.v);
            let x = self.x + v * dt;
            next = (x, v);
            let reached = engaged(&x, &v, &self.chain);
            if reached == modes {
                break;
            }
            modes = reached;
        }
        (self.x, self.v) = next;
        self.flange_z_m = zf;
        let c = &self.chain;
        self.sensor_load_n = c.k_sensor * (zf - self.x[0]) + c.c_sensor * (vf - self.v[0]);
        if c.stroke_m.is_some() {
            self.max_compression_m = self.max_compression_m.max(Self::compression_m(&self.x, c));
        }
    }
}

impl Cell for FastCell {
    fn tick(&mut self, _tick: u64, _dt_s: f64) -> Result<()> {
        let t = self.t_s + self.dt_s;
        let tcp = self.servo.step(t);
        self.step_chain(tcp.translation.z + self.base_z_m + self.chain.tool_length_m);
        self.t_s = t;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(Error::cell(format!(
                "fast plant diverged at t = {t} s: the gripper position is not finite"
            )));
        }
        if let Some(s) = self.chain.stroke_m {
            if self.max_compression_m > s + cellsim::STROKE_TOLERANCE_M {
                return Err(Error::cell(format!(
                    "fast plant invariant broken at t = {t} s: bellows compressed {:.3} mm, its stroke is {:.3} mm",
                    self.max_compression_m * 1e3,
                    s * 1e3
                )));
            }
        }
        while self
            .in_flight
            .front()
            .is_some_and(|(due, _)| *due <= t + 1e-9)
        {
            self.acked = self.in_flight.pop_front().map(|(_, s)| s);
        }
        // The tool points down: the sensor's z is the world's −z, so the spring's load holding the
        // gripper up reads +Fz.
        let load = [0.0, 0.0, self.sensor_load_n, 0.0, 0.0, 0.0];
        self.seq += 1;
        self.sample = Some(WrenchSample {
            seq: self.seq,
            t_ns: (t * 1e9).round() as u64,
            wrench: self.sensor.measure(&load, &mut self.rng),
        });
        Ok(())
    }

    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.sample.take()
    }

    fn measured_tcp(&self) -> Pose {
        self.servo.pose()
    }

    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> Result<()> {
        if self.servo.command(self.t_s, *pose) {
            self.in_flight.push_back((self.t_s + self.delay_s, seq));
        }
        Ok(())
    }

    fn acked_seq(&self) -> Option<u64> {
        self.acked
    }

    fn set_output(&mut self, output: u16, _on: bool) -> Result<()> {
        if output != VACUUM_OUTPUT {
            return Err(Error::cell(format!(
                "digital output {output} is not wired in the fast plant (vacuum is {VACUUM_OUTPUT})"
            )));
        }
        // The part is held from the first step to the end of the contact scenario.
        Ok(())
    }

    fn link(&self) -> LinkInfo {
        self.link
    }

    fn robot_running(&self) -> bool {
        self.servo.running(self.t_s)
    }
}
