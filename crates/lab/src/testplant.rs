//! A simple deterministic plant for testing the loop before (and beside) the rapier plant: a
//! position-controlled robot (transport delay, then a first-order servo lag) carrying a rigid tool
//! straight down onto a horizontal spring-damper surface of stiffness k.
//!
//! The sensor reads the tool's weight plus the surface reaction in the external-load convention
//! (see [`cellctl_runtime::cell`]), plus seeded Gaussian noise and a constant bias, every tick. Fault
//! injection knobs let tests trip each safety cause.

use std::collections::VecDeque;

use nalgebra::{Translation3, Vector3};

use cellctl_runtime::cell::{Cell, Pose, WrenchSample};
use cellctl_runtime::conditioning::ToolLoad;
use cellctl_runtime::path::tool_down;

/// Plant parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringPlant {
    /// Surface stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// Surface damping (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Surface height in the base frame (m); the TCP presses into it below this height.
    pub surface_z_m: f64,
    /// Servo time constant (s).
    pub lag_s: f64,
    /// Transport delay of the command link (s).
    pub delay_s: f64,
    /// Tool carried by the sensor.
    pub tool: ToolLoad,
    /// Sensor noise standard deviation per force axis (N); torques get a tenth of it (N·m).
    pub noise_n: f64,
    /// Constant sensor bias.
    pub bias: [f64; 6],
    /// Noise seed.
    pub seed: u64,
    /// Initial TCP pose.
    pub start: Pose,
    /// Injected faults.
    pub faults: InjectedFaults,
}

/// Faults a test can inject.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InjectedFaults {
    /// From this tick on, no sensor samples.
    pub sensor_silent_from: Option<u64>,
    /// At this tick, the sample is NaN on Fy.
    pub nan_at: Option<u64>,
    /// From this tick on, commands are no longer acknowledged.
    pub acks_stop_from: Option<u64>,
    /// From this tick on, an extra external load (sensor frame) is added to every sample.
    pub extra_load_from: Option<(u64, [f64; 6])>,
    /// The surface moves down by this much (m) at this tick (the robot falls into a hole).
    pub surface_drop: Option<(u64, f64)>,
}

impl Default for SpringPlant {
    fn default() -> Self {
        SpringPlant {
            stiffness_n_per_m: 10_000.0,
            damping_n_s_per_m: 20.0,
            surface_z_m: 0.0,
            lag_s: 0.008,
            delay_s: 0.004,
            tool: ToolLoad {
                mass_kg: 0.4,
                com_m: [0.0, 0.0, 0.05],
            },
            noise_n: 0.05,
            bias: [0.2, -0.1, 0.5, 0.01, -0.02, 0.005],
            seed: 1,
            start: Pose::from_parts(Translation3::new(0.4, 0.0, 0.02), tool_down()),
            faults: InjectedFaults::default(),
        }
    }
}

pub use cellsim::SplitMix64;

/// The plant as a [`Cell`].
#[derive(Debug, Clone)]
pub struct SpringCell {
    p: SpringPlant,
    rng: SplitMix64,
    link: VecDeque<(u64, u64, Pose)>,
    target: Pose,
    tcp: Pose,
    vz_m_s: f64,
    acked: Option<u64>,
    tick: u64,
    sample: Option<WrenchSample>,
    seq: u64,
    dt_s: f64,
    vacuum: bool,
    /// Every command received: (tick, seq, pose), for tests of the stop behaviour.
    pub commands: Vec<(u64, u64, Pose)>,
}

impl SpringCell {
    /// A plant at rest at `p.start`.
    pub fn new(p: SpringPlant) -> Self {
        let start = p.start;
        SpringCell {
            rng: SplitMix64::new(p.seed),
            p,
            link: VecDeque::new(),
            target: start,
            tcp: start,
            vz_m_s: 0.0,
            acked: None,
            tick: 0,
            sample: None,
            seq: 0,
            dt_s: 125e-6,
            vacuum: false,
            commands: Vec::new(),
        }
    }

    /// The surface reaction force on the tool (N, ≥ 0, base +Z).
    pub fn contact_force_n(&self) -> f64 {
        let surface = self.surface_z();
        let pen = surface - self.tcp.translation.z;
        if pen <= 0.0 {
            return 0.0;
        }
        (self.p.stiffness_n_per_m * pen - self.p.damping_n_s_per_m * self.vz_m_s).max(0.0)
    }

    fn surface_z(&self) -> f64 {
        match self.p.faults.surface_drop {
            Some((t, d)) if self.tick >= t => self.p.surface_z_m - d,
            _ => self.p.surface_z_m,
        }
    }

    /// The vacuum output state.
    pub fn vacuum(&self) -> bool {
        self.vacuum
    }
}

impl Cell for SpringCell {
    fn link(&self) -> cellctl_runtime::cell::LinkInfo {
        cellctl_runtime::cell::LinkInfo {
            command_period_s: 0.0,
            latency_s: self.p.delay_s + self.p.lag_s,
            semantics: cellctl_runtime::cell::MoveSemantics::Replace,
        }
    }

    fn robot_running(&self) -> bool {
        false
    }

    fn tick(&mut self, tick: u64, dt_s: f64) -> cellctl_runtime::Result<()> {
        self.tick = tick;
        self.dt_s = dt_s;
        let acks_stopped = self.p.faults.acks_stop_from.is_some_and(|t| tick >= t);
        while let Some(&(ready, seq, pose)) = self.link.front() {
            if ready > tick {
                break;
            }
            self.link.pop_front();
            self.target = pose;
            if !acks_stopped {
                self.acked = Some(seq);
            }
        }
        let a = 1.0 - (-dt_s / self.p.lag_s.max(1e-9)).exp();
        let z_before = self.tcp.translation.z;
        let v = self.tcp.translation.vector
            + (self.target.translation.vector - self.tcp.translation.vector) * a;
        let r = self
            .tcp
            .rotation
            .try_slerp(&self.target.rotation, a, 1e-12)
            .unwrap_or(self.target.rotation);
        self.tcp = Pose::from_parts(Translation3::from(v), r);
        self.vz_m_s = (self.tcp.translation.z - z_before) / dt_s;

        let silent = self.p.faults.sensor_silent_from.is_some_and(|t| tick >= t);
        if silent {
            return Ok(());
        }
        // Surface reaction (base +Z) and any injected side force, as external loads in the sensor frame.
        let q = self.tcp.rotation;
        let ext = q.inverse_transform_vector(&Vector3::new(0.0, 0.0, self.contact_force_n()));
        let extra = match self.p.faults.extra_load_from {
            Some((t, w)) if tick >= t => w,
            _ => [0.0; 6],
        };
        let g = self
            .p
            .tool
            .gravity_wrench(&cellctl_runtime::conditioning::orientation(&q));
        let mut w = [0.0; 6];
        for i in 0..6 {
            let sigma = if i < 3 {
                self.p.noise_n
            } else {
                0.1 * self.p.noise_n
            };
            let ext_i = if i < 3 { ext[i] } else { 0.0 };
            w[i] = g[i] + ext_i + extra[i] + self.p.bias[i] + sigma * self.rng.gaussian();
        }
        if self.p.faults.nan_at == Some(tick) {
            w[1] = f64::NAN;
        }
        self.seq += 1;
        self.sample = Some(WrenchSample {
            seq: self.seq,
            t_ns: (tick as f64 * dt_s * 1e9) as u64,
            wrench: w,
        });
        Ok(())
    }

    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.sample.take()
    }

    fn measured_tcp(&self) -> Pose {
        self.tcp
    }

    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> cellctl_runtime::Result<()> {
        let delay_ticks = (self.p.delay_s / self.dt_s).round() as u64;
        self.link.push_back((self.tick + delay_ticks, seq, *pose));
        self.commands.push((self.tick, seq, *pose));
        Ok(())
    }

    fn acked_seq(&self) -> Option<u64> {
        self.acked
    }

    fn set_output(&mut self, _output: u16, on: bool) -> cellctl_runtime::Result<()> {
        self.vacuum = on;
        Ok(())
    }
}
