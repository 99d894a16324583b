//! The force loop's configuration: TOML, every field defaulted, unknown fields rejected by name.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::conditioning::{Conditioner, ToolLoad};
use crate::safety::SafetyLimits;

use crate::{Error, Result};
use fuzzy_pi::{Defuzz, RuleBase, MACVICAR_WHELAN, TABLE_1};

/// Which controller runs on each force-controlled axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's fuzzy-PI.
    #[default]
    FuzzyPi,
    /// The PI baseline.
    Pi,
}

impl ControllerKind {
    /// CLI/JSON name.
    pub fn name(self) -> &'static str {
        crate::named::Named::name(self)
    }
}

crate::named_enum!(ControllerKind, "controller", { FuzzyPi => "fuzzy-pi", Pi => "pi" });
crate::named_enum!(ContactAxes, "contact axes", { All => "all", Selected => "selected" });
crate::named_enum!(AfterContact, "after contact", {
    HoldThenEnd => "hold-then-end",
    HoldThenRelease => "hold-then-release",
});
crate::named_enum!(CollisionReaction, "collision reaction", {
    Comply => "comply",
    Stop => "stop",
});
crate::named_enum!(RulesName, "rule base", { Table1 => "table1", MacvicarWhelan => "macvicar-whelan" });
crate::named_enum!(DefuzzName, "defuzzifier", { Singleton => "singleton", Centroid => "centroid" });

/// The whole loop configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct LoopConfig {
    /// Rates.
    pub schedule: Schedule,
    /// Sensor conditioning.
    pub conditioning: Conditioning,
    /// The controller.
    pub controller: ControllerConfig,
    /// Contact detection and what happens after.
    pub contact: Contact,
    /// Hard limits.
    pub safety: Safety,
    /// The guarded approach: where contact can happen and how hard it may be.
    pub approach: Approach,
    /// Adapting the gains to the contact found.
    pub adapt: Adapt,
    /// Unexpected contact on the transfers, where none is planned.
    pub collision: Collision,
    /// Recording.
    pub record: Record,
    /// The cell's I/O wiring.
    pub io: Io,
}

/// The CAD-aware guarded approach (see [`crate::approach`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Approach {
    /// Half-width of the band around the CAD contact where contact can happen (mm): the path is
    /// fast down to its top edge, guarded through it.
    pub uncertainty_mm: f64,
    /// Largest force the impact may add before the loop reacts (N).
    pub max_excess_n: f64,
    /// Stiffest environment expected (N/m).
    pub k_max_n_per_m: f64,
    /// The tool's own axial stiffness in series with the environment (N/m; 0 = a rigid tool).
    pub tool_stiffness_n_per_m: f64,
    /// Speed of the transfer down to the band (mm/s).
    pub fast_speed_mm_s: f64,
    /// Cap on the guarded speed (mm/s).
    pub max_guarded_speed_mm_s: f64,
}

impl Default for Approach {
    fn default() -> Self {
        Approach {
            uncertainty_mm: 10.0,
            max_excess_n: 1.0,
            k_max_n_per_m: 1e6,
            tool_stiffness_n_per_m: 2000.0,
            fast_speed_mm_s: 100.0,
            max_guarded_speed_mm_s: 20.0,
        }
    }
}

/// What the loop does when a transfer meets an unexpected contact ([`crate::collision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CollisionReaction {
    /// The paper's behaviour: the force controller takes over from the measured pose and brings
    /// the contact force to its setpoint, holds it for `contact.hold_s` and ends `collision-held`
    /// with the part kept (never released on a surface the plan did not expect). Only where the
    /// contact is along a force-controlled axis; otherwise the loop stops.
    #[default]
    Comply,
    /// A `collision` fault: the robot stops at the measured pose and backs off along the path it
    /// came (`safety.back_off_mm`), the part kept.
    Stop,
}

/// Contact detection on the transfers ([`crate::collision`]) and the transfer speed near the band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Collision {
    /// Force beyond what the motion explains that counts as contact (N).
    pub margin_n: f64,
    /// Consecutive controller samples beyond the margin to declare it.
    pub samples: u32,
    /// The reaction on a transfer.
    pub transfer: CollisionReaction,
    /// Largest force an unexpected contact may add before the loop reacts (N): the transfer slows,
    /// near the band, to ΔF / (k_eff,max·τ) with this ΔF ([`crate::approach::transfer_speed_m_s`]).
    /// With the margin it must stay within what the tool's compliance carries before it bottoms
    /// out (the default bellows: 2 N/mm × 8 mm = 16 N).
    pub max_excess_n: f64,
    /// Height above the band's top edge from which the transfer runs at that speed (mm): a surface
    /// up to this much higher than the band is met safely.
    pub above_band_mm: f64,
}

impl Default for Collision {
    fn default() -> Self {
        Collision {
            margin_n: 4.0,
            samples: 3,
            transfer: CollisionReaction::Comply,
            max_excess_n: 8.0,
            above_band_mm: 30.0,
        }
    }
}

/// Gain scheduling from the measured stiffness (see [`fuzzy_pi::adapt`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Adapt {
    /// Schedule the force gains from k̂ and the link's latency; off = the configured gains.
    pub enabled: bool,
    /// Phase margin kept (degrees).
    pub phase_margin_deg: f64,
    /// Largest g·k̂ per controller step.
    pub max_step_gain: f64,
    /// Forgetting factor of the stiffness estimator, per controller step.
    pub forgetting: f64,
    /// Force change after first touch before k̂ replaces the prior (N).
    pub min_force_span_n: f64,
    /// Softest contact the schedule assumes (N/m): bounds the gain.
    pub k_min_n_per_m: f64,
    /// Oscillation guard: error sign changes (beyond the settling band) that count as ringing…
    pub guard_flips: u32,
    /// … within this time (s).
    pub guard_window_s: f64,
}

impl Default for Adapt {
    fn default() -> Self {
        Adapt {
            enabled: true,
            phase_margin_deg: 60.0,
            max_step_gain: 0.5,
            forgetting: 0.995,
            min_force_span_n: 1.0,
            k_min_n_per_m: 200.0,
            guard_flips: 4,
            guard_window_s: 0.5,
        }
    }
}

/// Rates of the cyclic executive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Schedule {
    /// Base tick (µs); the sensor is read every tick. Default 125 µs = 8 kHz.
    pub tick_us: u32,
    /// Controller period in ticks. Default 8 (1 kHz).
    pub controller_every: u32,
    /// Robot command period in ticks. Default 8 (1 kHz).
    pub command_every: u32,
    /// Longest run (s) before the loop stops by itself.
    pub max_time_s: f64,
}

impl Default for Schedule {
    fn default() -> Self {
        Schedule {
            tick_us: 125,
            controller_every: 8,
            command_every: 8,
            max_time_s: 30.0,
        }
    }
}

/// Sensor conditioning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Conditioning {
    /// Low-pass cut-off (Hz).
    pub lowpass_hz: f64,
    /// Tool (gripper) mass (kg).
    pub tool_mass_kg: f64,
    /// Tool centre of mass in the sensor frame (m).
    pub tool_com_m: [f64; 3],
    /// Samples averaged by the tare at the start of a run.
    pub tare_samples: u32,
}

impl Default for Conditioning {
    fn default() -> Self {
        Conditioning {
            lowpass_hz: 150.0,
            tool_mass_kg: 0.4,
            tool_com_m: [0.0, 0.0, 0.05],
            tare_samples: 400,
        }
    }
}

/// Gains of one axis group. Fuzzy-PI: ē = K_I·e and dē = K_P·de (1/N or 1/(N·m)), Δu = K_X·FLC
/// (mm or degrees). PI: Δu = K_P·de + K_I·e (mm/N or deg/(N·m)); `kx` unused.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSet {
    /// K_P.
    pub kp: f64,
    /// K_I.
    pub ki: f64,
    /// K_X (fuzzy-PI only).
    #[serde(default)]
    pub kx: f64,
}

/// Gains for forces and torques.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisGains {
    /// Fx Fy Fz.
    pub force: GainSet,
    /// Mx My Mz.
    pub torque: GainSet,
}

/// The controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// `fuzzy-pi` or `pi`.
    pub kind: ControllerKind,
    /// Rule base for fuzzy-PI.
    pub rules: RulesName,
    /// Defuzzifier for fuzzy-PI.
    pub defuzz: DefuzzName,
    /// Fuzzy-PI gains.
    pub fuzzy_pi: AxisGains,
    /// PI gains.
    pub pi: AxisGains,
    /// Which axes are force-controlled (Fx Fy Fz Mx My Mz).
    pub selection: [bool; 6],
    /// Desired contact wrench (N, N·m), contact-wrench convention (pressing down with the tool
    /// pointing down is +Fz).
    pub setpoint: [f64; 6],
    /// Deadband per axis (N, N·m).
    pub deadband: [f64; 6],
    /// Largest correction step per control period: translation (mm).
    pub du_max_mm: f64,
    /// Largest total correction: translation (mm).
    pub u_max_mm: f64,
    /// Largest correction step per control period: rotation (degrees).
    pub du_max_deg: f64,
    /// Largest total correction: rotation (degrees).
    pub u_max_deg: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            kind: ControllerKind::FuzzyPi,
            rules: RulesName::Table1,
            defuzz: DefuzzName::Singleton,
            fuzzy_pi: AxisGains {
                force: GainSet {
                    kp: 0.05,
                    ki: 0.1,
                    kx: 0.02,
                },
                torque: GainSet {
                    kp: 0.5,
                    ki: 1.0,
                    kx: 0.02,
                },
            },
            pi: AxisGains {
                force: GainSet {
                    kp: 0.01,
                    ki: 0.002,
                    kx: 0.0,
                },
                torque: GainSet {
                    kp: 0.1,
                    ki: 0.02,
                    kx: 0.0,
                },
            },
            selection: [false, false, true, false, false, false],
            setpoint: [0.0, 0.0, 5.0, 0.0, 0.0, 0.0],
            deadband: [0.1, 0.1, 0.1, 0.01, 0.01, 0.01],
            du_max_mm: 0.05,
            u_max_mm: 20.0,
            du_max_deg: 0.05,
            u_max_deg: 5.0,
        }
    }
}

/// What the loop does after contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AfterContact {
    /// Freeze the nominal path where contact happened, hold the force for `hold_s`, end the run.
    #[default]
    HoldThenEnd,
    /// Freeze the path, hold the force for `hold_s`, then open the vacuum (place) and end.
    HoldThenRelease,
}

/// Contact detection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Contact-force magnitude threshold (N).
    pub threshold_n: f64,
    /// Consecutive controller samples above the threshold to declare contact.
    pub samples: u32,
    /// Time to hold the force after contact (s).
    pub hold_s: f64,
    /// What to do after the hold.
    pub after: AfterContact,
    /// Which force components the threshold applies to.
    pub axes: ContactAxes,
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            threshold_n: 1.5,
            samples: 3,
            hold_s: 2.0,
            after: AfterContact::HoldThenEnd,
            axes: ContactAxes::All,
        }
    }
}

/// Which force components contact detection looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactAxes {
    /// |F| over Fx, Fy, Fz.
    #[default]
    All,
    /// |F| over the force-controlled axes only (all three if none is selected): inertial forces
    /// of free-space motion on the other axes cannot fake a contact. The live cell uses it, because
    /// scheduling stalls of a shared host make the free-space motion jerky. The collision detector
    /// on the transfers watches the same axes.
    Selected,
}

/// Hard limits of the safety monitor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Safety {
    /// Largest |F| component (N).
    pub max_force_n: f64,
    /// Largest |M| component (N·m).
    pub max_torque_nm: f64,
    /// Longest gap between sensor samples (ms).
    pub sensor_timeout_ms: f64,
    /// Largest commanded deviation from the nominal path (mm).
    pub max_deviation_mm: f64,
    /// Largest commanded rotation away from the nominal orientation (degrees).
    pub max_rotation_deg: f64,
    /// Longest wait for a command acknowledgement (ms).
    pub ack_timeout_ms: f64,
    /// Back-off distance along the tool's −Z after a fault (mm; 0 = hold only).
    pub back_off_mm: f64,
    /// Back-off speed (mm/s).
    pub back_off_speed_mm_s: f64,
}

impl Default for Safety {
    fn default() -> Self {
        Safety {
            max_force_n: 60.0,
            max_torque_nm: 6.0,
            sensor_timeout_ms: 2.0,
            max_deviation_mm: 25.0,
            max_rotation_deg: 10.0,
            ack_timeout_ms: 40.0,
            back_off_mm: 5.0,
            back_off_speed_mm_s: 20.0,
        }
    }
}

/// A value the file at `path` gave that is out of range, as an error naming the file.
fn in_file(path: Option<&Path>, e: Error) -> Error {
    match (path, e) {
        (Some(p), e @ Error::ConfigValue { .. }) => Error::Config {
            path: p.display().to_string(),
            message: e.to_string(),
        },
        (_, e) => e,
    }
}

/// The first and last network input byte: the one I/O area a remote client may write (HSES and the
/// Ethernet Server alike); the controller's ladder maps it to the cell's signals.
pub const NETWORK_INPUT_BYTES: std::ops::RangeInclusive<u16> = 2701..=2956;

/// The cell's I/O wiring: where the loop's vacuum output reaches the controller. The byte is the
/// cell's own: setting the valve writes the whole byte (its other bits 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Io {
    /// The network input byte the ladder maps to the vacuum valve ([`NETWORK_INPUT_BYTES`]).
    pub vacuum_byte: u16,
    /// Its bit (0–7).
    pub vacuum_bit: u8,
}

impl Default for Io {
    fn default() -> Self {
        Io {
            vacuum_byte: *NETWORK_INPUT_BYTES.start(),
            vacuum_bit: 0,
        }
    }
}

impl Io {
    /// The byte's value that sets the valve `on`.
    pub fn vacuum_value(&self, on: bool) -> u8 {
        u8::from(on) << self.vacuum_bit.min(7)
    }

    /// Whether `value` written to the vacuum byte has the valve on.
    pub fn vacuum_on(&self, value: u8) -> bool {
        value >> self.vacuum_bit.min(7) & 1 != 0
    }

    fn validate(&self) -> Result<()> {
        if !NETWORK_INPUT_BYTES.contains(&self.vacuum_byte) {
            return Err(Error::ConfigValue {
                field: "io.vacuum_byte",
                value: self.vacuum_byte.to_string(),
                expected: "a network input byte, 2701-2956 (the area a remote client may write)",
            });
        }
        if self.vacuum_bit > 7 {
            return Err(Error::ConfigValue {
                field: "io.vacuum_bit",
                value: self.vacuum_bit.to_string(),
                expected: "a bit of the byte, 0-7",
            });
        }
        Ok(())
    }
}

/// Recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Record {
    /// Raw wrench recorded every N sensor samples (1 = every sample).
    pub raw_every: u32,
}

impl Default for Record {
    fn default() -> Self {
        Record { raw_every: 1 }
    }
}

impl LoopConfig {
    /// Parses TOML; `origin` names the file or string in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<LoopConfig> {
        let cfg = LoopConfig::parse_toml(text, origin)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Parses TOML without checking ranges: for a caller that changes the configuration further
    /// and checks it once when it is final.
    fn parse_toml(text: &str, origin: &str) -> Result<LoopConfig> {
        toml::from_str(text).map_err(|e| Error::Config {
            path: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// Checks ranges the types cannot express.
    pub fn validate(&self) -> Result<()> {
        let pos = |field: &'static str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::ConfigValue {
                    field,
                    value: v.to_string(),
                    expected: "a finite number > 0",
                })
            }
        };
        let s = &self.schedule;
        if s.tick_us == 0 || s.controller_every == 0 || s.command_every == 0 {
            return Err(Error::ConfigValue {
                field: "schedule",
                value: format!("{s:?}"),
                expected: "tick_us, controller_every and command_every >= 1",
            });
        }
        pos("schedule.max_time_s", s.max_time_s)?;
        pos("conditioning.lowpass_hz", self.conditioning.lowpass_hz)?;
        pos("safety.max_force_n", self.safety.max_force_n)?;
        pos("safety.max_torque_nm", self.safety.max_torque_nm)?;
        pos("safety.sensor_timeout_ms", self.safety.sensor_timeout_ms)?;
        pos("safety.max_deviation_mm", self.safety.max_deviation_mm)?;
        pos("safety.max_rotation_deg", self.safety.max_rotation_deg)?;
        pos("safety.ack_timeout_ms", self.safety.ack_timeout_ms)?;
        pos(
            "safety.back_off_speed_mm_s",
            self.safety.back_off_speed_mm_s,
        )?;
        pos("contact.threshold_n", self.contact.threshold_n)?;
        pos("collision.margin_n", self.collision.margin_n)?;
        pos("collision.max_excess_n", self.collision.max_excess_n)?;
        if !(self.collision.above_band_mm.is_finite() && self.collision.above_band_mm >= 0.0) {
            return Err(Error::ConfigValue {
                field: "collision.above_band_mm",
                value: self.collision.above_band_mm.to_string(),
                expected: "a finite height >= 0 (mm)",
            });
        }
        let a = &self.approach;
        pos("approach.uncertainty_mm", a.uncertainty_mm)?;
        pos("approach.max_excess_n", a.max_excess_n)?;
        pos("approach.k_max_n_per_m", a.k_max_n_per_m)?;
        pos("approach.fast_speed_mm_s", a.fast_speed_mm_s)?;
        pos("approach.max_guarded_speed_mm_s", a.max_guarded_speed_mm_s)?;
        if !(a.tool_stiffness_n_per_m.is_finite() && a.tool_stiffness_n_per_m >= 0.0) {
            return Err(Error::ConfigValue {
                field: "approach.tool_stiffness_n_per_m",
                value: a.tool_stiffness_n_per_m.to_string(),
                expected: "a finite stiffness >= 0 (0 = rigid tool)",
            });
        }
        let d = &self.adapt;
        if !(d.phase_margin_deg.is_finite() && (0.0..90.0).contains(&d.phase_margin_deg)) {
            return Err(Error::ConfigValue {
                field: "adapt.phase_margin_deg",
                value: d.phase_margin_deg.to_string(),
                expected: "degrees in [0, 90)",
            });
        }
        if !(d.forgetting.is_finite() && d.forgetting > 0.0 && d.forgetting <= 1.0) {
            return Err(Error::ConfigValue {
                field: "adapt.forgetting",
                value: d.forgetting.to_string(),
                expected: "a factor in (0, 1]",
            });
        }
        pos("adapt.max_step_gain", d.max_step_gain)?;
        pos("adapt.min_force_span_n", d.min_force_span_n)?;
        pos("adapt.k_min_n_per_m", d.k_min_n_per_m)?;
        pos("adapt.guard_window_s", d.guard_window_s)?;
        if !(self.conditioning.tool_mass_kg.is_finite() && self.conditioning.tool_mass_kg >= 0.0) {
            return Err(Error::ConfigValue {
                field: "conditioning.tool_mass_kg",
                value: self.conditioning.tool_mass_kg.to_string(),
                expected: "a finite mass >= 0",
            });
        }
        self.io.validate()
    }

    /// Tick period (s).
    pub fn dt_s(&self) -> f64 {
        self.schedule.tick_us as f64 * 1e-6
    }

    /// Milliseconds to whole ticks (rounded up, at least 1).
    pub fn ms_to_ticks(&self, ms: f64) -> u64 {
        ((ms * 1e3 / self.schedule.tick_us as f64).ceil() as u64).max(1)
    }

    /// The safety monitor's limits for a loop that checks every `period_us` (the force loop's
    /// base tick, or a supervisor's own period).
    pub fn safety_limits(&self, period_us: f64) -> SafetyLimits {
        let s = &self.safety;
        let ticks = |ms: f64| ((ms * 1e3 / period_us).ceil() as u64).max(1);
        SafetyLimits {
            max_force_n: s.max_force_n,
            max_torque_nm: s.max_torque_nm,
            sensor_timeout_ticks: ticks(s.sensor_timeout_ms),
            max_deviation_m: s.max_deviation_mm * 1e-3,
            max_rotation_rad: s.max_rotation_deg.to_radians(),
            ack_timeout_ticks: ticks(s.ack_timeout_ms),
        }
    }

    /// The sensor conditioner (tool load, low-pass, tare) for samples arriving at `sample_hz`.
    pub fn conditioner(&self, sample_hz: f64) -> Conditioner {
        let c = &self.conditioning;
        let mut conditioner = Conditioner::new(
            ToolLoad {
                mass_kg: c.tool_mass_kg,
                com_m: c.tool_com_m,
            },
            c.lowpass_hz,
            sample_hz,
        );
        conditioner.tare(c.tare_samples);
        conditioner
    }

    /// The configuration as TOML (every field written).
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Config {
            path: "(serialising)".into(),
            message: e.to_string(),
        })
    }

    /// Loads a configuration: the file at `path` if one is given, else the shipped `fallback`.
    pub fn load(path: Option<&Path>, fallback: Shipped) -> Result<LoopConfig> {
        let cfg = LoopConfig::read(path, fallback)?;
        cfg.validate().map_err(|e| in_file(path, e))?;
        Ok(cfg)
    }

    /// [`LoopConfig::load`] with a run's own `settings` over the file's values, checked once with
    /// them in it.
    pub fn load_with(
        path: Option<&Path>,
        fallback: Shipped,
        settings: &RunSettings,
    ) -> Result<LoopConfig> {
        let cfg = settings.applied_to(LoopConfig::read(path, fallback)?);
        cfg.validate().map_err(|e| in_file(path, e))?;
        Ok(cfg)
    }

    /// `path`, or `fallback` without one, parsed and not checked.
    fn read(path: Option<&Path>, fallback: Shipped) -> Result<LoopConfig> {
        match path {
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
                LoopConfig::parse_toml(&text, &p.display().to_string())
            }
            None => match fallback {
                Shipped::Default => Ok(LoopConfig::default()),
                Shipped::Tuned => LoopConfig::parse_toml(TUNED_TOML, "examples/tuned.toml"),
            },
        }
    }
}

/// The configurations the project ships.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shipped {
    /// Every field at its default ([`LoopConfig::default`]).
    Default,
    /// `examples/tuned.toml`: the gains `cellctl tune --scenario hammer --grid 5` chose.
    Tuned,
}

/// The text of `examples/tuned.toml`, built in.
pub const TUNED_TOML: &str = include_str!("../../../examples/tuned.toml");

impl Shipped {
    /// The configuration.
    pub fn config(self) -> Result<LoopConfig> {
        match self {
            Shipped::Default => Ok(LoopConfig::default()),
            Shipped::Tuned => LoopConfig::from_toml(TUNED_TOML, "examples/tuned.toml"),
        }
    }
}

/// Which rule base to use, by its CLI/config name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RulesName {
    /// The paper's Table I as printed.
    #[default]
    Table1,
    /// The MacVicar-Whelan diagonal table.
    MacvicarWhelan,
}

impl RulesName {
    /// The rule base.
    pub fn rules(self) -> RuleBase {
        match self {
            RulesName::Table1 => TABLE_1,
            RulesName::MacvicarWhelan => MACVICAR_WHELAN,
        }
    }
}

/// Which defuzzifier to use, by its CLI/config name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DefuzzName {
    /// Equation (5).
    #[default]
    Singleton,
    /// Exact centre of area.
    Centroid,
}

impl DefuzzName {
    /// The defuzzifier.
    pub fn defuzz(self) -> Defuzz {
        match self {
            DefuzzName::Singleton => Defuzz::Singleton,
            DefuzzName::Centroid => Defuzz::Centroid,
        }
    }
}

/// The run's own choices over a loaded configuration (what `cellctl run` takes as flags); `None`
/// leaves the configuration's value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunSettings {
    /// The controller on the force-controlled axes (`controller.kind`).
    pub controller: Option<ControllerKind>,
    /// The sensor deadline (ms; `safety.sensor_timeout_ms`).
    pub sensor_timeout_ms: Option<f64>,
    /// The force components contact detection looks at (`contact.axes`).
    pub contact_axes: Option<ContactAxes>,
}

impl RunSettings {
    /// `cfg` with these settings in it (unchecked: [`LoopConfig::load_with`] checks the result).
    pub fn applied_to(&self, mut cfg: LoopConfig) -> LoopConfig {
        if let Some(k) = self.controller {
            cfg.controller.kind = k;
        }
        if let Some(t) = self.sensor_timeout_ms {
            cfg.safety.sensor_timeout_ms = t;
        }
        if let Some(a) = self.contact_axes {
            cfg.contact.axes = a;
        }
        cfg
    }
}

#[cfg(test)]
mod io_tests {
    use super::*;

    #[test]
    fn the_vacuum_is_wired_where_the_file_says() {
        let cfg = LoopConfig::from_toml("[io]\nvacuum_byte = 2710\nvacuum_bit = 3\n", "io.toml")
            .expect("valid");
        assert_eq!((cfg.io.vacuum_byte, cfg.io.vacuum_bit), (2710, 3));
        assert_eq!(cfg.io.vacuum_value(true), 0b1000);
        assert_eq!(cfg.io.vacuum_value(false), 0);
        assert!(cfg.io.vacuum_on(0b1000));
        assert!(!cfg.io.vacuum_on(0b0001));
        // Unset: network input byte 2701, bit 0.
        let d = LoopConfig::default().io;
        assert_eq!(
            (d.vacuum_byte, d.vacuum_bit, d.vacuum_value(true)),
            (2701, 0, 1)
        );
    }

    #[test]
    fn a_byte_a_client_cannot_write_or_a_ninth_bit_is_refused() {
        for (toml, field) in [
            ("[io]\nvacuum_byte = 3001\n", "io.vacuum_byte"),
            ("[io]\nvacuum_byte = 2700\n", "io.vacuum_byte"),
            ("[io]\nvacuum_bit = 8\n", "io.vacuum_bit"),
        ] {
            let e = LoopConfig::from_toml(toml, "io.toml").expect_err(toml);
            assert!(e.to_string().contains(field), "{toml}: {e}");
        }
    }
}
