//! `cellctl report`: a recorded run read back, plotted and summarised.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::plot::{time_series, Panel, Series};
use crate::{Error, Result};
use cellctl_runtime::metrics::{settling_band, AxisMetrics, LogSeries};
use cellctl_runtime::recorder::read_log;

/// Axis names and units, Fx..Mz.
pub const AXIS_NAMES: [&str; 6] = [
    "Fx [N]",
    "Fy [N]",
    "Fz [N]",
    "Mx [N·m]",
    "My [N·m]",
    "Mz [N·m]",
];
const CORRECTION_NAMES: [&str; 6] = [
    "x [mm]", "y [mm]", "z [mm]", "rx [deg]", "ry [deg]", "rz [deg]",
];

/// The summary a report writes.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The log.
    pub log: PathBuf,
    /// Messages in the log.
    pub messages: usize,
    /// Length of the log (s).
    pub duration_s: f64,
    /// Contact declared at (s).
    pub contact_time_s: Option<f64>,
    /// Largest |F| (N).
    pub peak_force_magnitude_n: f64,
    /// Faults logged.
    pub faults: Vec<String>,
    /// Per selected axis, after contact.
    pub axes: Vec<AxisMetrics>,
    /// Size of the log file (bytes).
    pub log_bytes: u64,
    /// Log size per second of run (MB/s, 10⁶ bytes).
    pub log_mb_per_s: f64,
    /// What could not be read, when the file was cut short (a killed recorder).
    pub damage: Option<String>,
}

/// Files a report wrote.
#[derive(Debug, Clone, Serialize)]
pub struct ReportFiles {
    /// Wrench plot.
    pub force_png: PathBuf,
    /// Correction plot.
    pub correction_png: PathBuf,
    /// JSON summary.
    pub summary_json: PathBuf,
    /// Markdown summary.
    pub summary_md: PathBuf,
}

/// Six panels Fx..Mz of one or more runs, setpoint and settling band marked on selected axes.
pub fn wrench_panels(runs: &[(&str, &LogSeries)]) -> Vec<Panel> {
    (0..6)
        .map(|i| {
            let mut p = Panel {
                y_desc: AXIS_NAMES[i].to_string(),
                ..Panel::default()
            };
            for (label, s) in runs {
                p.series.push(Series {
                    label: label.to_string(),
                    points: s.t.iter().zip(&s.wrench).map(|(&t, w)| (t, w[i])).collect(),
                });
                if s.selection[i] {
                    let sp = s.setpoint[i];
                    p.setpoint = Some(sp);
                    p.band = Some((sp - settling_band(sp), sp + settling_band(sp)));
                }
            }
            p
        })
        .collect()
}

fn correction_panels(s: &LogSeries) -> Vec<Panel> {
    (0..6)
        .map(|i| Panel {
            y_desc: CORRECTION_NAMES[i].to_string(),
            series: vec![Series {
                label: "correction u".into(),
                points: s
                    .t
                    .iter()
                    .zip(&s.correction)
                    .map(|(&t, u)| (t, u[i]))
                    .collect(),
            }],
            ..Panel::default()
        })
        .collect()
}

/// Markdown table of axis metrics.
pub fn metrics_markdown(axes: &[AxisMetrics]) -> String {
    let mut md = String::from(
        "| axis | setpoint | peak | overshoot % | settling s | steady-state error | RMS error | IAE | max correction |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for m in axes {
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.1} | {} | {:.3} | {:.3} | {:.4} | {:.3} |\n",
            AXIS_NAMES[m.axis],
            m.setpoint,
            m.peak,
            m.overshoot_pct,
            m.settling_time_s
                .map_or("not settled".into(), |s| format!("{s:.3}")),
            m.steady_state_error,
            m.rms_error,
            m.iae,
            m.max_correction
        ));
    }
    md
}

/// Reads `log`, writes `force.png`, `correction.png`, `summary.json` and `summary.md` into `out`.
pub fn write_report(log: &Path, out: &Path) -> Result<(Summary, ReportFiles)> {
    let read = read_log(log)?;
    let messages = read.messages;
    let series =
        LogSeries::from_messages(&messages).map_err(|message| cellctl_runtime::Error::Log {
            path: log.to_path_buf(),
            message,
        })?;
    if series.t.is_empty() {
        return Err(cellctl_runtime::Error::Log {
            path: log.to_path_buf(),
            message: "no /wrench/filtered messages: not a cellctl force-loop log".into(),
        }
        .into());
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let summary = Summary {
        log: log.to_path_buf(),
        messages: messages.len(),
        duration_s: series.t.last().copied().unwrap_or(0.0),
        contact_time_s: series.contact_time_s,
        peak_force_magnitude_n: series.peak_force_magnitude_n(),
        faults: series.faults.clone(),
        axes: series.axis_metrics(),
        log_bytes: std::fs::metadata(log).map_or(0, |m| m.len()),
        log_mb_per_s: 0.0,
        damage: read.damage.as_ref().map(ToString::to_string),
    };
    let summary = Summary {
        log_mb_per_s: if summary.duration_s > 0.0 {
            summary.log_bytes as f64 * 1e-6 / summary.duration_s
        } else {
            0.0
        },
        ..summary
    };
    let files = ReportFiles {
        force_png: out.join("force.png"),
        correction_png: out.join("correction.png"),
        summary_json: out.join("summary.json"),
        summary_md: out.join("summary.md"),
    };
    let name = log
        .file_name()
        .map_or("run".into(), |n| n.to_string_lossy().into_owned());
    time_series(
        &files.force_png,
        &format!("{name}: contact wrench"),
        &wrench_panels(&[("measured", &series)]),
        2,
    )?;
    time_series(
        &files.correction_png,
        &format!("{name}: displacement correction"),
        &correction_panels(&series),
        2,
    )?;
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    std::fs::write(&files.summary_json, json).map_err(|e| Error::io(&files.summary_json, e))?;
    let mut md = format!(
        "# Run report: {name}\n\n- duration: {:.3} s\n- contact at: {}\n- peak |F|: {:.3} N\n- faults: {}\n\n",
        summary.duration_s,
        summary.contact_time_s.map_or("no contact".into(), |t| format!("{t:.3} s")),
        summary.peak_force_magnitude_n,
        if summary.faults.is_empty() { "none".into() } else { summary.faults.join(", ") }
    );
    md.push_str(&metrics_markdown(&summary.axes));
    std::fs::write(&files.summary_md, md).map_err(|e| Error::io(&files.summary_md, e))?;
    Ok((summary, files))
}
