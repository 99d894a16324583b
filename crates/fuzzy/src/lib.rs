//! Fuzzy-PI force control for robot cells, after Neto, Mendes, Pires and Moreira,
//! *CAD-Based Robot Programming: the role of Fuzzy-PI Force Control in Unstructured Environments*
//! (section IV).
//!
//! `#![no_std]`, no allocation, no `unsafe`, no dependencies: drop it into an 8 kHz loop on a
//! microcontroller or link it from a PC controller. Every size is fixed at compile time.
//!
//! # The controller
//! - Inputs (eqs. 1–2): e_k = f_d − f_a, de_k = e_k − e_{k−1}.
//! - Normalisation by the scaling factors (section IV-D): ē = clamp(K_I·e_k), dē = clamp(K_P·de_k) to
//!   [-1, 1].
//! - Fuzzification ([`membership`]): seven triangular labels NL..PL, centres −1, −2/3, …, 1, half-width
//!   1/3 (Fig. 6); neighbours cross at 0.5 and memberships sum to 1; inputs are clamped, so NL and PL are
//!   shoulders.
//! - Rule base ([`rules`]): [`rules::TABLE_1`], the paper's Table I as printed, or
//!   [`rules::MACVICAR_WHELAN`], the classic diagonal table.
//! - Inference ([`inference`]): rule strength min(μ_e, μ_de), aggregation by max per output label.
//! - Defuzzification: [`Defuzz::Singleton`] is equation (5); [`Defuzz::Centroid`] is the exact centre of
//!   area of the clipped output triangles.
//! - Incremental output (eq. 4): Δu_k = K_X·FLC(ē, dē), u_k = u_{k−1} + Δu_k, with limits on Δu and
//!   u and no wind-up ([`FuzzyPi`]); the PI baseline [`Pi`] has the same interface.
//! - [`WrenchController`]: six axes with a selection vector, setpoints and deadbands.
//!
//! # An observation about Table I
//! As printed, Table I has `zr` in the whole e = ZR column: whenever the normalised error is zero the
//! increment is zero whatever the change of error is, so the controller cannot brake on de alone and
//! behaves mostly like a nonlinear integrator of e. Its diagonal neighbours are also not monotone in de
//! (e.g. e = PS gives pm, pm, ps, ps, ps, pm, ps for de = PL..NL). The table is, however, odd-symmetric:
//! rule(−e, −de) = −rule(e, de). MacVicar-Whelan's diagonal table (output index = i_e + i_de, saturated)
//! is shipped as the textbook alternative; both are `const` values.
//!
//! # Non-finite inputs
//! A NaN or ±∞ error or wrench sample is rejected with [`FuzzyError::NonFinite`] and the controller state
//! is left unchanged. The inference functions themselves ([`Flc::infer`]) clamp to [-1, 1] and treat NaN
//! as 0, so they always return a finite value in [-1, 1]. For finite inputs no public function panics and
//! every output is finite and within the configured limits.
//!
//! # Example
//! ```
//! use fuzzy_pi::{Controller, Defuzz, FuzzyPi, Gains, Limits, Mamdani, rules::TABLE_1};
//!
//! let gains = Gains::new(0.05, 0.1, 0.2)?; // K_P [1/N], K_I [1/N], K_X [mm]
//! let limits = Limits::symmetric(0.5, 20.0)?; // |Δu| ≤ 0.5 mm per step, |u| ≤ 20 mm
//! let mut c = FuzzyPi::new(Mamdani::new(TABLE_1, Defuzz::Singleton), gains, limits);
//! let step = c.step(5.0 - 3.2)?; // setpoint 5 N, measured 3.2 N
//! assert!(step.du > 0.0 && step.u <= 20.0);
//! # Ok::<(), fuzzy_pi::FuzzyError>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod adapt;
pub mod controller;
pub mod error;
pub mod inference;
pub mod membership;
pub mod rules;
pub mod wrench;

pub use adapt::{GainSchedule, OscillationGuard, StiffnessEstimator};
pub use controller::{AxisController, Controller, FuzzyPi, Gains, Limits, Pi, Step};
pub use error::{FuzzyError, Signal};
pub use inference::{Defuzz, Flc, Mamdani};
pub use membership::{Label, Partition, UNIFORM};
pub use rules::{RuleBase, MACVICAR_WHELAN, TABLE_1};
pub use wrench::{AxisConfig, WrenchController, WrenchStep, AXES};
