//! An independent reference for driven impacts: the contact scenario's chain as a lumped model
//! integrated here, from the physics, and run through the same loop, path and configuration as the
//! rapier plant. The two must agree on the peak force, the first touch and the fault verdict over
//! a grid of stiffnesses, touch speeds, links and tools, and on the study case that once showed
//! the plant four times too low (the bellows' stroke missing).
//!
//! The chain, along the world vertical (the contact scenario moves the tool straight down at the
//! end; sideways the tool follows the flange rigidly, which leaves out inertial loads under 0.5 N):
//!
//! flange (driven by the link: delay, command hold, lag or move-and-wait) — sensor spring and
//! damper — gripper body (mass) — bellows spring and damper with an end stop at its stroke (or, for
//! a rigid tool, the suction grasp's stiffness) — cup (mass) — unilateral contact — block (mass) on
//! its spring-damper mount.
//!
//! Nothing here calls the plant: the servo, the springs, the contact and the sensor model are
//! written from their descriptions (`cellsim::ServoConfig`, `Bellows`, `SensorConfig`,
//! `Mount::Spring`) and integrated with small semi-implicit Euler substeps. The stop and the
//! contact are penalty springs of 10⁸ N/m, stiff enough that they change the chain's series
//! stiffness by under 1 % at the stiffest block.

use std::collections::VecDeque;

use cellctl_lab::experiment::{run_cell, summarise, ExperimentSpec, Scenario};
use cellctl_lab::link::LinkProfile;
use cellctl_lab::scenarios::Variant;
use cellctl_runtime::cell::{Cell, LinkInfo, Pose, WrenchSample};
use cellctl_runtime::config::ControllerKind;
use cellsim::{Mount, ObstacleShape, PlantConfig, ServoMotion, SplitMix64};
use nalgebra::{Translation3, Vector3};

const G: f64 = 9.80665;
const K_STIFF: f64 = 1e8;
const SUBSTEPS: usize = 64;
/// The block has been touched once it has moved this far (m): both models' first touch.
const TOUCH_DEFLECTION_M: f64 = 1e-6;

/// The link as the controller executes it, written from `ServoConfig`'s documentation.
struct Link {
    cfg: cellsim::ServoConfig,
    /// Streaming: setpoints in flight (arrival time, position).
    queue: VecDeque<(f64, Vector3<f64>)>,
    /// Streaming: the interpolator's segment (from, to, start time) and its next cycle.
    seg: (Vector3<f64>, Vector3<f64>, f64),
    next_cycle_s: f64,
    /// Move-and-wait: the accepted move (start time, target) and its start pose once begun.
    mv: Option<(f64, Vector3<f64>, Option<Vector3<f64>>)>,
    busy_until_s: f64,
    pos: Vector3<f64>,
}

impl Link {
    fn new(cfg: cellsim::ServoConfig, start: Vector3<f64>) -> Link {
        Link {
            cfg,
            queue: VecDeque::new(),
            seg: (start, start, 0.0),
            next_cycle_s: 0.0,
            mv: None,
            busy_until_s: f64::NEG_INFINITY,
            pos: start,
        }
    }

    fn running(&self, t: f64) -> bool {
        matches!(self.cfg.motion, ServoMotion::MoveAndWait(_)) && t + 1e-9 < self.busy_until_s
    }

    /// Accepts a command sent at `t`; false when a move-and-wait controller is busy.
    fn command(&mut self, t: f64, p: Vector3<f64>) -> bool {
        match self.cfg.motion {
            ServoMotion::Replace => {
                self.queue.push_back((t + self.cfg.delay_s, p));
                true
            }
            ServoMotion::MoveAndWait(_) => {
                if self.running(t) {
                    return false;
                }
                self.mv = Some((t + self.cfg.delay_s, p, None));
                self.busy_until_s = f64::INFINITY;
                true
            }
        }
    }

    fn interpolated(&self, t: f64) -> Vector3<f64> {
        let (a, b, t0) = self.seg;
        let period = self.cfg.command_period_s;
        let s = if period > 0.0 {
            ((t - t0) / period).clamp(0.0, 1.0)
        } else {
            1.0
        };
        a + (b - a) * s
    }

    /// The position at `t` after a step of `dt`.
    fn advance(&mut self, t: f64, dt: f64) -> Vector3<f64> {
        match self.cfg.motion {
            ServoMotion::Replace => {
                let period = self.cfg.command_period_s;
                if period <= 0.0 || t + 1e-9 >= self.next_cycle_s {
                    let mut newest = None;
                    while self.queue.front().is_some_and(|(due, _)| *due <= t + 1e-9) {
                        newest = self.queue.pop_front().map(|(_, p)| p);
                    }
                    if let Some(p) = newest {
                        self.seg = (self.interpolated(t), p, t);
                    }
                    while period > 0.0 && self.next_cycle_s <= t + 1e-9 {
                        self.next_cycle_s += period;
                    }
                }
                let sp = self.interpolated(t);
                let a = if self.cfg.lag_s > 0.0 {
                    1.0 - (-dt / self.cfg.lag_s).exp()
                } else {
                    1.0
                };
                self.pos += (sp - self.pos) * a;
            }
            ServoMotion::MoveAndWait(prof) => {
                if let Some((start, target, from)) = self.mv {
                    if t + 1e-9 >= start {
                        let from = from.unwrap_or(self.pos);
                        let len = (target - from).norm();
                        // Trapezoidal speed: accelerate at a to v, cruise, decelerate.
                        let (a, v) = (prof.accel_m_s2, prof.speed_m_s);
                        let (t_acc, total) = if len <= v * v / a {
                            let ta = (len / a).sqrt();
                            (ta, 2.0 * ta)
                        } else {
                            (v / a, len / v + v / a)
                        };
                        let tau = t - start;
                        if tau >= total {
                            self.pos = target;
                            self.mv = None;
                            self.busy_until_s = start + total + prof.settle_s;
                        } else {
                            let vp = a * t_acc;
                            let d = if tau < t_acc {
                                0.5 * a * tau * tau
                            } else if tau <= total - t_acc {
                                0.5 * a * t_acc * t_acc + vp * (tau - t_acc)
                            } else {
                                len - 0.5 * a * (total - tau) * (total - tau)
                            };
                            let s = if len > 0.0 { d / len } else { 1.0 };
                            self.pos = from + (target - from) * s;
                            self.mv = Some((start, target, Some(from)));
                        }
                    }
                }
            }
        }
        self.pos
    }
}

/// The chain's parameters, read from the plant's configuration (the description both models
/// share), and its state.
struct Lumped {
    // parameters
    m_tool: f64,
    m_cup: f64,
    m_block: f64,
    k_sensor: f64,
    c_sensor: f64,
    k_grasp: f64,
    c_grasp: f64,
    stroke: Option<f64>,
    k_block: f64,
    c_block: f64,
    tool_len: f64,
    cup_h: f64,
    block_top0: f64,
    base_z: f64,
    // state (world z, up): flange, gripper body origin, cup top, block deflection (down)
    zf: f64,
    vf: f64,
    zt: f64,
    vt: f64,
    zc: f64,
    vc: f64,
    yb: f64,
    vb: f64,
    /// When the cup first pressed the block (s).
    touch_s: Option<f64>,
    t_s: f64,
    max_compression: f64,
}

impl Lumped {
    fn new(cfg: &PlantConfig) -> Lumped {
        let tray = cfg
            .obstacles
            .iter()
            .find(|o| o.name == "tray")
            .expect("the contact scenario has a tray");
        let ObstacleShape::Box { half_extents_m } = tray.shape else {
            panic!("the tray is a box")
        };
        let Mount::Spring {
            stiffness_n_per_m: k_block,
            damping_n_s_per_m: c_block,
            ..
        } = tray.mount
        else {
            panic!("the tray is on a spring")
        };
        let cup = &cfg.cups[0];
        let m_tool = cfg.tool.mass_kg;
        let k_sensor = cfg.sensor.stiffness_n_per_m;
        let c_sensor = 2.0 * cfg.sensor.damping_ratio * (k_sensor * m_tool).sqrt();
        let (k_grasp, c_grasp, stroke) = match cfg.bellows {
            Some(b) => (b.stiffness_n_per_m, b.damping_n_s_per_m, Some(b.stroke_m)),
            None => {
                let k = cfg.suction.stiffness_n_per_m;
                (k, 2.0 * (k * cup.mass_kg).sqrt(), None)
            }
        };
        let base_z = cfg.robot_base.translation.z;
        let tcp_z = cfg.start_tcp.translation.z + base_z;
        let zf = tcp_z + cfg.tool.length_m;
        Lumped {
            m_tool,
            m_cup: cup.mass_kg,
            m_block: tray.mass_kg,
            k_sensor,
            c_sensor,
            k_grasp,
            c_grasp,
            stroke,
            k_block,
            c_block,
            tool_len: cfg.tool.length_m,
            cup_h: cup.height_m,
            block_top0: tray.pose.translation.z + half_extents_m[2],
            base_z,
            zf,
            vf: 0.0,
            zt: zf,
            vt: 0.0,
            zc: tcp_z,
            vc: 0.0,
            yb: 0.0,
            vb: 0.0,
            touch_s: None,
            t_s: 0.0,
            max_compression: 0.0,
        }
    }

    /// Forces (up) on gripper, cup and block (down along its mount for the block), and the
    /// sensor's spring-damper load.
    fn forces(&self) -> (f64, f64, f64, f64) {
        let sensor = self.k_sensor * (self.zf - self.zt) + self.c_sensor * (self.vf - self.vt);
        // Compression: the cup top pushed up towards the gripper body from the suction point.
        let x = self.zc - (self.zt - self.tool_len);
        let xd = self.vc - self.vt;
        let mut grasp = self.k_grasp * x + self.c_grasp * xd;
        if let Some(s) = self.stroke {
            if x > s {
                let c = 2.0 * (K_STIFF * self.m_cup).sqrt();
                grasp += (K_STIFF * (x - s) + c * xd).max(0.0);
            }
        }
        let pen = (self.block_top0 - self.yb) - (self.zc - self.cup_h);
        let pen_rate = -self.vb - self.vc;
        let contact = if pen > 0.0 {
            let m = self.m_cup * self.m_block / (self.m_cup + self.m_block);
            (K_STIFF * pen + 2.0 * (K_STIFF * m).sqrt() * pen_rate).max(0.0)
        } else {
            0.0
        };
        let f_tool = sensor + grasp - self.m_tool * G;
        let f_cup = -grasp + contact - self.m_cup * G;
        let f_block = contact - self.k_block * self.yb - self.c_block * self.vb;
        (f_tool, f_cup, f_block, sensor)
    }

    /// Integrates `dt` with the flange moving linearly to `zf_next`; returns the sensor's load
    /// averaged over the last substep.
    fn step(&mut self, zf_next: f64, dt: f64) -> f64 {
        let h = dt / SUBSTEPS as f64;
        let z0 = self.zf;
        self.vf = (zf_next - z0) / dt;
        let mut sensor = 0.0;
        self.t_s += dt;
        let t0 = self.t_s - dt;
        for i in 1..=SUBSTEPS {
            self.zf = z0 + (zf_next - z0) * (i as f64 / SUBSTEPS as f64);
            let (ft, fc, fb, s) = self.forces();
            self.vt += ft / self.m_tool * h;
            self.vc += fc / self.m_cup * h;
            self.vb += fb / self.m_block * h;
            self.zt += self.vt * h;
            self.zc += self.vc * h;
            self.yb += self.vb * h;
            sensor = s;
            if self.touch_s.is_none() && self.yb > TOUCH_DEFLECTION_M {
                self.touch_s = Some(t0 + h * i as f64);
            }
            self.max_compression = self
                .max_compression
                .max(self.zc - (self.zt - self.tool_len));
        }
        sensor
    }
}

/// The lumped chain as a cell: one integration step and one sensor sample per base tick, a
/// command acknowledged when it reaches the controller.
struct LumpedCell {
    chain: Lumped,
    link: Link,
    link_info: LinkInfo,
    tool_length: f64,
    rotation: nalgebra::UnitQuaternion<f64>,
    sensor: cellsim::SensorConfig,
    rng: SplitMix64,
    t_s: f64,
    dt_s: f64,
    in_flight: VecDeque<(f64, u64)>,
    acked: Option<u64>,
    seq: u64,
    sample: Option<WrenchSample>,
}

impl LumpedCell {
    fn new(cfg: &PlantConfig) -> LumpedCell {
        // What the runtime knows of the link: the project's own derivation from the servo.
        let link_info = cellctl_lab::simcell::link_of(&cfg.servo);
        LumpedCell {
            chain: Lumped::new(cfg),
            link: Link::new(cfg.servo, cfg.start_tcp.translation.vector),
            link_info,
            tool_length: cfg.tool.length_m,
            rotation: cfg.start_tcp.rotation,
            sensor: cfg.sensor,
            rng: SplitMix64::new(cfg.sensor.seed),
            t_s: 0.0,
            dt_s: cfg.physics_dt_s,
            in_flight: VecDeque::new(),
            acked: None,
            seq: 0,
            sample: None,
        }
    }
}

impl Cell for LumpedCell {
    fn tick(&mut self, _tick: u64, _dt_s: f64) -> cellctl_runtime::Result<()> {
        let t = self.t_s + self.dt_s;
        let tcp = self.link.advance(t, self.dt_s);
        let zf = tcp.z + self.chain.base_z + self.tool_length;
        let load = self.chain.step(zf, self.dt_s);
        self.t_s = t;
        while self
            .in_flight
            .front()
            .is_some_and(|(due, _)| *due <= t + 1e-9)
        {
            self.acked = self.in_flight.pop_front().map(|(_, s)| s);
        }
        // The tool points down: sensor z is world −z, and the sensor's spring load on the gripper
        // (up) reads as +Fz, the gripper's weight at rest.
        // The measurement (bias, noise, resolution) is the sensor's description, shared with the
        // plant; the load is this model's.
        let out = self
            .sensor
            .measure(&[0.0, 0.0, load, 0.0, 0.0, 0.0], &mut self.rng);
        self.seq += 1;
        self.sample = Some(WrenchSample {
            seq: self.seq,
            t_ns: (t * 1e9).round() as u64,
            wrench: out,
        });
        Ok(())
    }
    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.sample.take()
    }
    fn measured_tcp(&self) -> Pose {
        Pose::from_parts(Translation3::from(self.link.pos), self.rotation)
    }
    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> cellctl_runtime::Result<()> {
        if self.link.command(self.t_s, pose.translation.vector) {
            self.in_flight
                .push_back((self.t_s + self.link.cfg.delay_s, seq));
        }
        Ok(())
    }
    fn acked_seq(&self) -> Option<u64> {
        self.acked
    }
    fn set_output(&mut self, _output: u16, _on: bool) -> cellctl_runtime::Result<()> {
        // The cup is held from the first step to the end in the contact scenario.
        Ok(())
    }
    fn link(&self) -> LinkInfo {
        self.link_info
    }
    fn robot_running(&self) -> bool {
        self.link.running(self.t_s)
    }
}

/// One case's answers from both models.
#[derive(Debug)]
struct Outcome {
    /// The largest filtered contact force Fz from the first touch on (N).
    peak_n: f64,
    /// When the cup first moved the block (s).
    first_touch_s: Option<f64>,
    faults: Vec<&'static str>,
    max_compression_mm: Option<f64>,
}

fn outcome(r: &cellctl_lab::experiment::ExperimentResult, touch_s: Option<f64>) -> Outcome {
    let peak_n = touch_s.map_or(0.0, |t0| {
        r.series
            .t
            .iter()
            .zip(&r.series.wrench)
            .filter(|(t, _)| **t >= t0)
            .fold(0.0f64, |m, (_, w)| m.max(w[2]))
    });
    Outcome {
        peak_n,
        first_touch_s: touch_s,
        faults: r.faults.clone(),
        max_compression_mm: r.max_bellows_compression_mm,
    }
}

fn built(spec: &ExperimentSpec) -> cellctl_lab::scenarios::Built {
    spec.build().unwrap()
}

fn reference(spec: &ExperimentSpec) -> Outcome {
    let built = built(spec);
    let mut cell = LumpedCell::new(&built.plant);
    let (o, log, wall) = run_cell(spec, &built.config, &mut cell, &built.path, None).unwrap();
    let mut r = summarise(spec, o, &log, wall, false);
    r.max_bellows_compression_mm = built
        .plant
        .bellows
        .map(|_| cell.chain.max_compression * 1e3);
    outcome(&r, cell.chain.touch_s)
}

/// The rapier plant's cell, watched for the first step the block moved.
struct Watched {
    cell: cellctl_lab::simcell::SimCell,
    touch_s: Option<f64>,
}

impl Cell for Watched {
    fn tick(&mut self, tick: u64, dt_s: f64) -> cellctl_runtime::Result<()> {
        self.cell.tick(tick, dt_s)?;
        let p = self.cell.plant();
        if self.touch_s.is_none()
            && p.obstacle_deflection_m(0)
                .is_some_and(|d| d > TOUCH_DEFLECTION_M)
        {
            self.touch_s = Some(p.time_s());
        }
        Ok(())
    }
    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.cell.latest_wrench()
    }
    fn measured_tcp(&self) -> Pose {
        self.cell.measured_tcp()
    }
    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> cellctl_runtime::Result<()> {
        self.cell.command_tcp(seq, pose)
    }
    fn acked_seq(&self) -> Option<u64> {
        self.cell.acked_seq()
    }
    fn set_output(&mut self, output: u16, on: bool) -> cellctl_runtime::Result<()> {
        self.cell.set_output(output, on)
    }
    fn link(&self) -> LinkInfo {
        self.cell.link()
    }
    fn robot_running(&self) -> bool {
        self.cell.robot_running()
    }
}

fn plant(spec: &ExperimentSpec) -> Outcome {
    plant_with(spec, |_| {})
}

/// The rapier plant on `spec`, its configuration changed by `settings` (the solver's options).
fn plant_with(spec: &ExperimentSpec, settings: impl Fn(&mut PlantConfig)) -> Outcome {
    let mut built = built(spec);
    settings(&mut built.plant);
    let plant = cellsim::Plant::new(built.plant).unwrap();
    let mut cell = Watched {
        cell: cellctl_lab::simcell::SimCell::new(plant),
        touch_s: None,
    };
    let (o, log, wall) = run_cell(spec, &built.config, &mut cell, &built.path, None).unwrap();
    let mut r = summarise(spec, o, &log, wall, false);
    let p = cell.cell.plant();
    r.max_bellows_compression_mm = p
        .config()
        .bellows
        .map(|_| p.max_bellows_compression_m() * 1e3);
    outcome(&r, cell.touch_s)
}

fn contact_spec(k: f64, link: LinkProfile, cad_error_mm: f64, bellows: bool) -> ExperimentSpec {
    let mut spec = ExperimentSpec::new(Scenario::Contact, ControllerKind::FuzzyPi);
    spec.stiffness_n_per_m = Some(k);
    spec.variant = Variant {
        link,
        cad_error_mm,
        bellows: Some(bellows),
        ..Variant::default()
    };
    spec
}

/// Compares one case; returns the line describing it and, if they disagree, why.
///
/// Tolerances: the peak within 10 % or 0.25 N (15 % where the bellows bottoms out or a fault
/// latches), the first touch within 10 ms or the time the flange takes for 10 µm at the guarded
/// speed (a rigid tool crawls at a few µm/s, where 10 ms is a fraction of a micrometre and rapier's
/// contact tolerance decides), the same fault verdict unless a peak is within 15 % of the force
/// limit.
fn compare(name: &str, spec: &ExperimentSpec) -> (String, Option<String>) {
    let limit = spec.config.safety.max_force_n;
    let a = plant(spec);
    let b = reference(spec);
    let stroke_mm = cellsim::Bellows::default().stroke_m * 1e3;
    let bottomed = b.max_compression_mm.is_some_and(|c| c > stroke_mm - 0.05);
    let faulted = !a.faults.is_empty() || !b.faults.is_empty();
    let tol = if bottomed || faulted { 0.15 } else { 0.10 };
    let line = format!(
        "{name}: plant peak {:.2} N touch {:.4} s faults {:?} bellows {:.2} mm | reference peak {:.2} N touch {:.4} s faults {:?} bellows {:.2} mm",
        a.peak_n,
        a.first_touch_s.unwrap_or(f64::NAN),
        a.faults,
        a.max_compression_mm.unwrap_or(f64::NAN),
        b.peak_n,
        b.first_touch_s.unwrap_or(f64::NAN),
        b.faults,
        b.max_compression_mm.unwrap_or(f64::NAN)
    );
    let mut why = Vec::new();
    if (a.peak_n - b.peak_n).abs() > (tol * b.peak_n).max(0.25) {
        why.push(format!("peak off by more than {:.0} %", tol * 100.0));
    }
    let built = built(spec);
    let link = cellctl_lab::simcell::link_of(&built.plant.servo);
    let v_guard = cellctl_runtime::approach::guarded_speed_m_s(&built.config, &link);
    let touch_tol = 0.010f64.max(10e-6 / v_guard);
    match (a.first_touch_s, b.first_touch_s) {
        (Some(x), Some(y)) if (x - y).abs() > touch_tol => {
            why.push(format!(
                "first touch more than {:.0} ms apart",
                touch_tol * 1e3
            ));
        }
        (Some(_), None) | (None, Some(_)) => why.push("only one touched".into()),
        _ => {}
    }
    let near_limit =
        (b.peak_n - limit).abs() <= 0.15 * limit || (a.peak_n - limit).abs() <= 0.15 * limit;
    if a.faults.is_empty() != b.faults.is_empty() && !near_limit {
        why.push("fault verdicts differ".into());
    }
    let why = (!why.is_empty()).then(|| format!("{line}: {}", why.join(", ")));
    (line, why)
}

/// The study case that once peaked at 20 N (the stroke missing) and then, with the stroke, bottomed
/// out and latched the force limit in both models: its surface lies 8 mm above the band and is met
/// on the transfer, where the detector now declares it. Both models stop there, well inside the
/// stroke, with no fault and the same compression.
#[test]
fn trial_38_is_caught_on_the_transfer_in_both_models() {
    let mut spec = contact_spec(1.46e5, LinkProfile::Rt4Ms, 13.15, true);
    spec.base_error_mm = [0.0, 0.0, -1.24];
    spec.config.approach.uncertainty_mm = 4.98;
    spec.config.approach.max_excess_n = 2.49;
    spec.variant.delay_scale = Some(1.41);
    spec.variant.payload_mass_kg = Some(0.025);
    let a = plant(&spec);
    let b = reference(&spec);
    let line = format!("trial 38: plant {a:?} | reference {b:?}");
    eprintln!("{line}");
    assert!(a.faults.is_empty() && b.faults.is_empty(), "{line}");
    let (ca, cb) = (a.max_compression_mm.unwrap(), b.max_compression_mm.unwrap());
    assert!(ca < 5.0 && cb < 5.0, "{line}");
    assert!((ca - cb).abs() < 0.3, "{line}");
    assert!(a.peak_n <= 30.0 && b.peak_n <= 30.0, "{line}");
    // The plant's reading peaks higher than the reference's in the stop from transfer speed
    // (KNOWN_DISAGREEMENTS); the reference's is what the contact carries.
    assert!(
        a.peak_n >= b.peak_n * 0.9 && a.peak_n <= b.peak_n * 1.3,
        "{line}"
    );
}

/// Cells where the plant and the reference disagree today, each with what was measured (see
/// docs/plant.md, "Checked against a lumped reference"). The test fails when one of them starts
/// to agree, so the list stays true: a fix removes its entries.
const KNOWN_DISAGREEMENTS: &[&str] = &[
    // On the 10³ N/m block the plant's sensor reading swings at about 90 Hz under the loop
    // (±0.75 N raw, filtered peaks 6.4–7.1 N against the reference's 4.9–6.1 N) while its bellows
    // compression and the block move smoothly; not explained yet.
    "stream-1khz k=1e3 cad+0 mm bellows",
    "stream-1khz k=1e3 cad+15 mm bellows",
    // With 8 solver iterations (the default since MuJoCo found 4 reading held contacts 5 % high):
    // plant 5.45 N, reference 4.92 N (+10.8 %), while MuJoCo driven by the plant's own flange
    // motion carries what the plant reads (4.86 N against 4.93 N): the loop's response to the
    // plant's reading differs, as in the cells above.
    "rt-4ms k=1e3 cad+15 mm bellows",
    // A surface 5 mm above the band, met on the transfer at up to 100 mm/s, detected there and
    // stopped on (comply: force control from the measured pose), on the streaming links (on
    // hses-step and slow-150ms the transfer slows near the band and they agree): the bellows' compression agrees
    // within 0.25 mm (plant 2.3–2.6, reference 2.5–2.6 mm), the plant's filtered reading peaks
    // 10–24 % higher (6.0–7.0 N against 5.5–5.9 N). MuJoCo driven by the plant's own flange motion
    // carries the same compression to the micrometre and peaks at 4.9–5.2 N: the excess is in the
    // plant's sensor reading during the stop (the flange reverses to the measured pose), not in
    // the contact. The judge errs high there.
    "stream-1khz k=1e4 cad+15 mm bellows",
    "stream-1khz k=1e5 cad+15 mm bellows",
    "stream-1khz k=1e6 cad+15 mm bellows",
    "rt-4ms k=1e4 cad+15 mm bellows",
    "rt-4ms k=1e5 cad+15 mm bellows",
    "rt-4ms k=1e6 cad+15 mm bellows",
    // A rigid tool hitting the surface at the transfer's full 100 mm/s (collision.above_band_mm =
    // 0 in this grid), detected there: on rt-4ms the plant's peak is 11 % (10⁴ N/m: 12.5 against
    // 11.2 N) and 27 % (10⁵ N/m: 49.6 against 38.9 N) above the reference's; the same impact on
    // the other links agrees within 5 %.
    "rt-4ms k=1e4 cad+15 mm rigid",
    "rt-4ms k=1e5 cad+15 mm rigid",
];

fn grid(links: &[LinkProfile]) {
    let mut failures = Vec::new();
    let mut fixed = Vec::new();
    for &link in links {
        for k in [1e3, 1e4, 1e5, 1e6] {
            // Guarded: the surface inside the band; transfer: 5 mm above the band's top, touched
            // during the fast descent.
            for cad_error_mm in [0.0, 15.0] {
                for bellows in [true, false] {
                    let name = format!(
                        "{} k={k:e} cad+{cad_error_mm} mm {}",
                        link.name(),
                        if bellows { "bellows" } else { "rigid" }
                    );
                    let mut spec = contact_spec(k, link, cad_error_mm, bellows);
                    if !bellows && cad_error_mm == 0.0 {
                        // A rigid tool's guarded speed is a crawl (the stiffest block sets it):
                        // the surface just inside the band is touched within the run.
                        spec.variant.cad_error_mm = spec.config.approach.uncertainty_mm - 0.05;
                    }
                    if !bellows && cad_error_mm > spec.config.approach.uncertainty_mm {
                        // The transfer near the band would crawl for a rigid tool (its speed is
                        // set by the stiffest block, 10⁶ N/m, with no compliance in series): the
                        // surface is met at the transfer's full speed instead, the hardest impact
                        // for the two models to agree on.
                        spec.config.collision.above_band_mm = 0.0;
                    }
                    let (line, why) = compare(&name, &spec);
                    eprintln!("{line}");
                    let known = KNOWN_DISAGREEMENTS.contains(&name.as_str());
                    match (why, known) {
                        (Some(w), false) => failures.push(w),
                        (None, true) => fixed.push(name),
                        _ => {}
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(
        fixed.is_empty(),
        "these cells agree now; take them off KNOWN_DISAGREEMENTS: {fixed:?}"
    );
}

#[test]
fn the_plant_agrees_with_the_lumped_chain_on_streaming_links() {
    grid(&[LinkProfile::Stream1Khz, LinkProfile::Rt4Ms]);
}

#[test]
fn the_plant_agrees_with_the_lumped_chain_on_slow_and_move_and_wait_links() {
    grid(&[LinkProfile::HsesStep, LinkProfile::Slow150Ms]);
}

/// The solver's options measured against the reference: for each setting, how many grid cells
/// agree and the worst peak error. Run by hand (it takes minutes in release):
/// `cargo test --release -p cellctl-lab --test plant_reference -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement, run by hand; its output is in docs/plant.md"]
fn solver_settings_against_the_reference() {
    type Setting = (&'static str, fn(&mut PlantConfig));
    let settings: &[Setting] = &[
        ("as shipped", |_| {}),
        ("friction in the relax pass only", |p| {
            p.friction_in_bias_pass = false;
        }),
        ("prediction 2 cm", |p| p.contact_prediction_m = 0.02),
        ("2 solver iterations", |p| p.solver_iterations = 2),
        ("4 solver iterations", |p| p.solver_iterations = 4),
        ("contacts at 1000 Hz", |p| {
            p.contact_natural_frequency_hz = 1000.0
        }),
        ("contacts at 4000 Hz", |p| {
            p.contact_natural_frequency_hz = 4000.0
        }),
    ];
    let mut cases = Vec::new();
    for link in [
        LinkProfile::Stream1Khz,
        LinkProfile::Rt4Ms,
        LinkProfile::HsesStep,
        LinkProfile::Slow150Ms,
    ] {
        for k in [1e3, 1e4, 1e5, 1e6] {
            for cad_error_mm in [0.0, 15.0] {
                for bellows in [true, false] {
                    let mut spec = contact_spec(k, link, cad_error_mm, bellows);
                    if !bellows && cad_error_mm == 0.0 {
                        spec.variant.cad_error_mm = spec.config.approach.uncertainty_mm - 0.05;
                    }
                    cases.push(spec);
                }
            }
        }
    }
    let references: Vec<Outcome> = cases.iter().map(reference).collect();
    for (name, setting) in settings {
        let mut agree = 0;
        let mut worst = 0.0f64;
        let mut verdicts = 0;
        for (spec, b) in cases.iter().zip(&references) {
            let a = plant_with(spec, setting);
            let err = (a.peak_n - b.peak_n).abs() / b.peak_n.max(0.25);
            worst = worst.max(err);
            verdicts += usize::from(a.faults.is_empty() == b.faults.is_empty());
            agree += usize::from(err <= 0.10);
        }
        println!(
            "{name}: {agree}/{} peaks within 10 %, worst {:.0} %, {verdicts}/{} fault verdicts the same",
            cases.len(),
            worst * 100.0,
            cases.len()
        );
    }
}
