//! Unexpected contact along the path: the force-loop task that watches the transfer segments,
//! where no contact is planned.
//!
//! On every control step of a transfer the filtered contact wrench is compared with what the
//! motion explains. Gravity of the tool and the held part is already removed by the conditioner
//! (and the tare took the rest of the static load), so what remains in free motion is the inertial
//! load of the moving mass m (tool and part, `conditioning.tool_mass_kg`), at most m·|a| for the
//! planned acceleration a, and the sensor's noise. The robot follows the plan a link latency and a
//! filter delay late, so the allowance is the largest planned |a| over that window (plus a
//! further 50 ms for the servo's lag), times m:
//!
//! ```text
//! residual = |F| − m · max |a_plan|(window)
//! ```
//!
//! A residual above `collision.margin_n` for `collision.samples` consecutive control steps is an
//! unexpected contact. The margin covers what the model leaves out: sensor noise, the tool's own
//! swing on its compliance, and the jerks a stalled host adds to a streamed motion (see the
//! measured peaks in docs/contact.md).

use nalgebra::Vector3;

use crate::config::CollisionReaction;

/// What the detector decided this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// |F| when declared (N).
    pub force_n: f64,
    /// The part of |F| the motion explains (N).
    pub explained_n: f64,
    /// The contact force's direction in the tool frame (unit, or zero).
    pub direction: Vector3<f64>,
}

/// The detector's state: a window of planned accelerations and a run of samples above the margin.
#[derive(Debug, Clone)]
pub struct CollisionDetector {
    margin_n: f64,
    samples: u32,
    moving_mass_kg: f64,
    /// Planned |a| of the last `window.len()` control steps (m/s²), a ring.
    window: Vec<f64>,
    next: usize,
    above: u32,
    /// Largest residual seen (N): how close the transfer came to the margin.
    peak_residual_n: f64,
}

impl CollisionDetector {
    /// A detector declaring contact after `samples` steps with the residual above `margin_n`;
    /// `window_steps` control steps of planned acceleration are remembered.
    pub fn new(margin_n: f64, samples: u32, moving_mass_kg: f64, window_steps: usize) -> Self {
        CollisionDetector {
            margin_n,
            samples: samples.max(1),
            moving_mass_kg,
            window: vec![0.0; window_steps.max(1)],
            next: 0,
            above: 0,
            peak_residual_n: f64::NEG_INFINITY,
        }
    }

    /// One control step of a transfer: the planned acceleration magnitude `accel_m_s2` and the
    /// filtered contact force `force` (N, tool frame). Returns the detection on the step it is
    /// declared.
    pub fn step(&mut self, accel_m_s2: f64, force: &[f64; 3]) -> Option<Detection> {
        self.window[self.next] = if accel_m_s2.is_finite() {
            accel_m_s2.abs()
        } else {
            0.0
        };
        self.next = (self.next + 1) % self.window.len();
        let a_max = self.window.iter().copied().fold(0.0, f64::max);
        let explained_n = self.moving_mass_kg * a_max;
        let f = Vector3::from(*force);
        let force_n = f.norm();
        let residual = force_n - explained_n;
        self.peak_residual_n = self.peak_residual_n.max(residual);
        if residual > self.margin_n {
            self.above += 1;
        } else {
            self.above = 0;
        }
        (self.above >= self.samples).then(|| Detection {
            force_n,
            explained_n,
            direction: if force_n > 0.0 {
                f / force_n
            } else {
                Vector3::zeros()
            },
        })
    }

    /// Not on a transfer this step (guarded, in contact, stopping): the run of samples restarts.
    pub fn idle(&mut self) {
        self.above = 0;
    }

    /// The largest residual seen so far (N; `None` before the first step).
    pub fn peak_residual_n(&self) -> Option<f64> {
        self.peak_residual_n
            .is_finite()
            .then_some(self.peak_residual_n)
    }
}

/// The reaction to a detection: `comply` needs the contact along a force-controlled axis (at least
/// half of |F| on the selected axes), else the loop can only stop.
pub fn reaction_for(
    wanted: CollisionReaction,
    direction: &Vector3<f64>,
    selection: &[bool; 6],
) -> CollisionReaction {
    let on_selected = (0..3)
        .filter(|&i| selection[i])
        .map(|i| direction[i] * direction[i])
        .sum::<f64>()
        .sqrt();
    match wanted {
        CollisionReaction::Comply if on_selected >= 0.5 => CollisionReaction::Comply,
        _ => CollisionReaction::Stop,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertial_load_within_the_allowance_is_no_contact() {
        // 0.3 kg accelerated at 10 m/s² reads 3 N: explained, not a contact.
        let mut d = CollisionDetector::new(2.0, 3, 0.3, 4);
        for _ in 0..10 {
            assert_eq!(d.step(10.0, &[0.0, 0.0, 3.0]), None);
        }
        assert!((d.peak_residual_n().unwrap() - 0.0).abs() < 1e-12);
    }

    #[test]
    fn the_allowance_outlives_the_acceleration_by_the_window() {
        let mut d = CollisionDetector::new(2.0, 1, 0.3, 3);
        assert_eq!(d.step(10.0, &[0.0, 0.0, 4.0]), None);
        // The plan stopped accelerating; the robot, late, still does.
        assert_eq!(d.step(0.0, &[0.0, 0.0, 4.0]), None);
        assert_eq!(d.step(0.0, &[0.0, 0.0, 4.0]), None);
        let hit = d.step(0.0, &[0.0, 0.0, 4.0]).expect("window passed");
        assert!((hit.force_n - 4.0).abs() < 1e-12 && hit.explained_n == 0.0);
    }

    #[test]
    fn a_contact_needs_consecutive_samples() {
        let mut d = CollisionDetector::new(2.0, 3, 0.0, 1);
        assert_eq!(d.step(0.0, &[3.0, 0.0, 0.0]), None);
        assert_eq!(d.step(0.0, &[3.0, 0.0, 0.0]), None);
        assert_eq!(d.step(0.0, &[1.0, 0.0, 0.0]), None);
        assert_eq!(d.step(0.0, &[3.0, 0.0, 0.0]), None);
        assert_eq!(d.step(0.0, &[3.0, 0.0, 0.0]), None);
        let hit = d.step(0.0, &[0.0, 3.0, 0.0]).expect("three in a row");
        assert_eq!(hit.direction, Vector3::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn comply_needs_the_contact_on_a_controlled_axis() {
        let z = [false, false, true, false, false, false];
        let down = Vector3::new(0.0, 0.0, 1.0);
        let side = Vector3::new(1.0, 0.0, 0.0);
        let c = CollisionReaction::Comply;
        assert_eq!(reaction_for(c, &down, &z), CollisionReaction::Comply);
        assert_eq!(reaction_for(c, &side, &z), CollisionReaction::Stop);
        assert_eq!(
            reaction_for(CollisionReaction::Stop, &down, &z),
            CollisionReaction::Stop
        );
    }
}
