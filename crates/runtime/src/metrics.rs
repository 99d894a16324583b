//! Metrics of a force-controlled contact, computed from a log (in memory or read back from MCAP).

use serde::Serialize;

#[cfg(feature = "foxglove")]
use crate::record::{decode_as, Decoded};
use crate::record::{Event, Record};

/// Metrics of one force-controlled axis after contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisMetrics {
    /// Axis index (0 = Fx … 5 = Mz).
    pub axis: usize,
    /// Setpoint (N or N·m).
    pub setpoint: f64,
    /// First touch (s, run time): the start of the force's rise through 10 % of |setpoint| that
    /// led to contact.
    pub first_touch_s: f64,
    /// Extremum in the setpoint's direction from first touch on (signed).
    pub peak: f64,
    /// Overshoot beyond the setpoint, % of |setpoint| (0 when the setpoint is 0).
    pub overshoot_pct: f64,
    /// Time from first touch until the signal stays within ±max(5 % |setpoint|, 0.25) (s); `None`
    /// if it is still outside the band at the end of the log.
    pub settling_time_s: Option<f64>,
    /// Run time at which it settled (s).
    pub settled_at_s: Option<f64>,
    /// Mean of e = setpoint − f over the last 20 % of the contact phase (from first touch).
    pub steady_state_error: f64,
    /// RMS of e over the contact phase.
    pub rms_error: f64,
    /// Integral of |e| over the contact phase (unit·s).
    pub iae: f64,
    /// Largest |correction| over the contact phase (mm or degrees).
    pub max_correction: f64,
    /// Samples in the contact phase.
    pub samples: usize,
}

/// Tolerance band half-width used for settling: ±max(5 % |setpoint|, 0.25 N).
pub fn settling_band(setpoint: f64) -> f64 {
    (0.05 * setpoint.abs()).max(0.25)
}

/// The first touch before `t_contact`: the sample after the last one at or below 10 % of
/// |setpoint| (in the setpoint's direction) before contact was declared; `t_contact` itself if the
/// force was above that level throughout.
pub fn first_touch(t: &[f64], f: &[f64], setpoint: f64, t_contact: f64) -> f64 {
    let sign = if setpoint < 0.0 { -1.0 } else { 1.0 };
    let level = 0.1 * setpoint.abs();
    let end = t.partition_point(|&x| x <= t_contact).min(f.len());
    match f[..end].iter().rposition(|&v| sign * v <= level) {
        Some(i) if i + 1 < end => t[i + 1],
        Some(_) => t_contact,
        None => t.first().copied().unwrap_or(t_contact),
    }
}

/// Computes [`AxisMetrics`] from samples `t` (s), measured `f`, correction `u`, over the contact
/// phase: from the first touch before `t_contact` (contact declared) on. Returns `None` if there
/// is no sample in the contact phase or the slices differ in length.
pub fn axis_metrics(
    axis: usize,
    t: &[f64],
    f: &[f64],
    u: &[f64],
    setpoint: f64,
    t_contact: f64,
) -> Option<AxisMetrics> {
    if t.len() != f.len() || t.len() != u.len() {
        return None;
    }
    if t.last().is_none_or(|&last| last < t_contact) {
        return None;
    }
    let t_touch = first_touch(t, f, setpoint, t_contact);
    let start = t.partition_point(|&x| x < t_touch);
    let (t, f, u) = (&t[start..], &f[start..], &u[start..]);
    let n = t.len();
    if n == 0 {
        return None;
    }
    let sign = if setpoint < 0.0 { -1.0 } else { 1.0 };
    let peak = f
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, |m, v| m.max(sign * v))
        * sign;
    let overshoot_pct = if setpoint != 0.0 {
        (100.0 * sign * (peak - setpoint) / setpoint.abs()).max(0.0)
    } else {
        0.0
    };
    let band = settling_band(setpoint);
    let settled_at_s = match f.iter().rposition(|&v| (v - setpoint).abs() > band) {
        None => Some(t[0]),
        Some(i) if i + 1 >= n => None,
        Some(i) => Some(t[i + 1]),
    };
    let settling_time_s = settled_at_s.map(|at| at - t_touch);
    let tail = (n as f64 * 0.2).ceil().max(1.0) as usize;
    let steady_state_error = f[n - tail..].iter().map(|&v| setpoint - v).sum::<f64>() / tail as f64;
    let rms_error = (f.iter().map(|&v| (setpoint - v).powi(2)).sum::<f64>() / n as f64).sqrt();
    let mut iae = 0.0;
    for k in 1..n {
        iae += (setpoint - f[k]).abs() * (t[k] - t[k - 1]);
    }
    let max_correction = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Some(AxisMetrics {
        axis,
        setpoint,
        first_touch_s: t_touch,
        settled_at_s,
        peak,
        overshoot_pct,
        settling_time_s,
        steady_state_error,
        rms_error,
        iae,
        max_correction,
        samples: n,
    })
}

/// The controller-rate time series of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LogSeries {
    /// Time (s) of each controller sample.
    pub t: Vec<f64>,
    /// Filtered contact wrench per sample.
    pub wrench: Vec<[f64; 6]>,
    /// Correction u per sample (mm / degrees).
    pub correction: Vec<[f64; 6]>,
    /// Last setpoint seen.
    pub setpoint: [f64; 6],
    /// Last selection seen.
    pub selection: [bool; 6],
    /// Time contact was declared (s).
    pub contact_time_s: Option<f64>,
    /// Time the guarded approach began (s).
    pub approach_time_s: Option<f64>,
    /// Time the part was released after contact (vacuum off, s): the contact phase ends there.
    pub release_time_s: Option<f64>,
    /// Faults logged (cause names).
    pub faults: Vec<String>,
}

impl LogSeries {
    fn push_wrench(&mut self, t_ns: u64, w: [f64; 6]) {
        self.t.push(t_ns as f64 * 1e-9);
        self.wrench.push(w);
        // The controller record of the same tick follows; keep lengths equal meanwhile.
        let last_u = self.correction.last().copied().unwrap_or([0.0; 6]);
        self.correction.push(last_u);
    }
    fn set_u(&mut self, u: [f64; 6]) {
        if let Some(last) = self.correction.last_mut() {
            *last = u;
        }
    }
    fn on_event(&mut self, t_ns: u64, e: &Event) {
        match e {
            Event::Contact { .. } if self.contact_time_s.is_none() => {
                self.contact_time_s = Some(t_ns as f64 * 1e-9)
            }
            Event::Vacuum { on: false }
                if self.contact_time_s.is_some() && self.release_time_s.is_none() =>
            {
                self.release_time_s = Some(t_ns as f64 * 1e-9)
            }
            Event::Guarded if self.approach_time_s.is_none() => {
                self.approach_time_s = Some(t_ns as f64 * 1e-9)
            }
            Event::Fault { cause, .. } => self.faults.push(cause.name().to_string()),
            _ => {}
        }
    }

    /// From in-memory records.
    pub fn from_records(records: &[Record]) -> LogSeries {
        let mut s = LogSeries::default();
        for r in records {
            match r {
                Record::FilteredWrench { t_ns, wrench } => s.push_wrench(*t_ns, *wrench),
                Record::Controller { steps, .. } => s.set_u(steps.map(|x| x.u)),
                Record::Setpoint {
                    setpoint,
                    selection,
                    ..
                } => {
                    s.setpoint = *setpoint;
                    s.selection = *selection;
                }
                Record::Event { t_ns, event } => s.on_event(*t_ns, event),
                _ => {}
            }
        }
        s
    }

    /// From messages read back from an MCAP log; a malformed message is an error naming its
    /// channel and index.
    #[cfg(feature = "foxglove")]
    pub fn from_messages(messages: &[LoggedMessage]) -> Result<LogSeries, String> {
        let mut s = LogSeries::default();
        for (i, m) in messages.iter().enumerate() {
            // Only what the series needs (the raw batches are most of a log).
            if !matches!(
                m.topic.as_str(),
                "/wrench/filtered" | "/controller" | "/setpoint" | "/events"
            ) {
                continue;
            }
            let decoded = decode_as(&m.topic, &m.encoding, &m.data)
                .map_err(|e| format!("message {i} on {}: {e}", m.topic))?;
            match decoded {
                Decoded::Filtered(w) => s.push_wrench(m.log_time_ns, w),
                Decoded::Correction(u) => s.set_u(u),
                Decoded::Setpoint(setpoint, selection) => {
                    s.setpoint = setpoint;
                    s.selection = selection;
                }
                Decoded::Event(e) => s.on_event(m.log_time_ns, &e),
                Decoded::Raw(_) | Decoded::Other => {}
            }
        }
        Ok(s)
    }

    /// Metrics of every selected axis from first touch to the release (or the end of the log);
    /// empty without contact.
    pub fn axis_metrics(&self) -> Vec<AxisMetrics> {
        let Some(tc) = self.contact_time_s else {
            return Vec::new();
        };
        (0..6)
            .filter(|&i| self.selection[i])
            .filter_map(|i| {
                // The contact phase ends when the part is released.
                let n = self
                    .release_time_s
                    .map_or(self.t.len(), |tr| self.t.partition_point(|&x| x < tr));
                let f: Vec<f64> = self.wrench[..n].iter().map(|w| w[i]).collect();
                let u: Vec<f64> = self.correction[..n].iter().map(|w| w[i]).collect();
                axis_metrics(i, &self.t[..n], &f, &u, self.setpoint[i], tc)
            })
            .collect()
    }

    /// Largest contact force magnitude |F| over the whole log (N).
    pub fn peak_force_magnitude_n(&self) -> f64 {
        self.wrench
            .iter()
            .map(|w| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt())
            .fold(0.0, f64::max)
    }
}

/// One message read back from a log (the recorder's reader makes them; the series are computed
/// from them).
#[derive(Debug, Clone)]
pub struct LoggedMessage {
    /// Channel topic.
    pub topic: String,
    /// Log time (ns).
    pub log_time_ns: u64,
    /// The channel's message encoding (`protobuf`, `json`).
    pub encoding: String,
    /// Payload (protobuf, or JSON on `/events`).
    pub data: Vec<u8>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ts(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    #[test]
    fn first_order_step_has_no_overshoot_and_known_settling() {
        // f = 5(1 − e^{−t/τ}), τ = 0.1 s: enters the ±0.25 N band (5 %) at t = τ·ln 20.
        let t = ts(5001, 1e-3);
        let f: Vec<f64> = t.iter().map(|&x| 5.0 * (1.0 - (-x / 0.1).exp())).collect();
        let u = vec![0.0; t.len()];
        let m = axis_metrics(2, &t, &f, &u, 5.0, 0.0).unwrap();
        assert_eq!(m.overshoot_pct, 0.0);
        let expect = 0.1 * 20f64.ln();
        assert!((m.settling_time_s.unwrap() - expect).abs() < 2e-3, "{m:?}");
        assert!(m.steady_state_error.abs() < 1e-6);
        // IAE of the exponential: 5τ
        assert!((m.iae - 0.5).abs() < 5e-3, "{}", m.iae);
    }

    #[test]
    fn overshoot_and_peak_of_a_known_signal() {
        let t = ts(1000, 1e-3);
        let f: Vec<f64> = t.iter().map(|&x| if x < 0.2 { 8.0 } else { 5.0 }).collect();
        let u: Vec<f64> = t.iter().map(|&x| -x).collect();
        let m = axis_metrics(2, &t, &f, &u, 5.0, 0.0).unwrap();
        assert_eq!(m.peak, 8.0);
        assert!((m.overshoot_pct - 60.0).abs() < 1e-9);
        assert!((m.settling_time_s.unwrap() - 0.2).abs() < 1e-9);
        assert!((m.max_correction - 0.999).abs() < 1e-9);
        // rms: 3 N for 20 % of the time
        assert!((m.rms_error - (9.0f64 * 0.2).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn negative_setpoints_mirror_and_unsettled_signals_report_none() {
        let t = ts(100, 0.01);
        let f: Vec<f64> = t.iter().map(|_| -7.0).collect();
        let u = vec![0.0; 100];
        let m = axis_metrics(0, &t, &f, &u, -5.0, 0.0).unwrap();
        assert_eq!(m.peak, -7.0);
        assert!((m.overshoot_pct - 40.0).abs() < 1e-9);
        assert_eq!(m.settling_time_s, None);
        assert!((m.steady_state_error - 2.0).abs() < 1e-12);
    }

    #[test]
    fn contact_phase_starts_at_first_touch() {
        // A transfer transient (3 N at 0.10–0.15 s), free motion, the rise from 0.30 s, contact
        // declared at 0.50 s: the contact phase starts at the rise, not at the transient or the
        // declaration.
        let t = ts(100, 0.01);
        let f: Vec<f64> = t
            .iter()
            .map(|&x| match x {
                x if (0.095..0.155).contains(&x) => 3.0,
                x if x < 0.295 => 0.0,
                x if x < 0.495 => 100.0,
                _ => 5.0,
            })
            .collect();
        let u = vec![0.0; 100];
        let m = axis_metrics(2, &t, &f, &u, 5.0, 0.5).unwrap();
        assert!((m.first_touch_s - 0.3).abs() < 1e-9, "{m:?}");
        assert_eq!(m.peak, 100.0);
        assert_eq!(m.samples, 70);
        assert!((m.settling_time_s.unwrap() - 0.2).abs() < 1e-9);
        assert!((m.settled_at_s.unwrap() - 0.5).abs() < 1e-9);
        assert!(axis_metrics(2, &t, &f, &u, 5.0, 2.0).is_none());
    }
}
