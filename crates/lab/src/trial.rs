//! A robustness study's trial as an experiment: the trial's inputs (a flat JSON object with the
//! study's names, `python -m cellctl.study SPEC --trial N` prints one; a results row works too)
//! turned into the [`ExperimentSpec`] the study's `contact_trial` runs, so `cellctl experiment
//! --trial-inputs FILE` re-runs any row — same inputs, same digest — and can record it.

use serde_json::{Map, Value};

use crate::experiment::{ExperimentSpec, Scenario};
use crate::{Error, Result};
use cellctl_runtime::config::{ControllerKind, LoopConfig};

/// The inputs a trial knows (`cellctl.study.trial.KNOWN`), besides `config.<key>`.
pub const INPUT_NAMES: &[&str] = &[
    "controller",
    "link",
    "delay_scale",
    "stiffness_n_per_m",
    "cad_error_mm",
    "base_error_x_mm",
    "base_error_y_mm",
    "base_error_z_mm",
    "payload_mass_kg",
    "sensor_noise_n",
    "sensor_bias_x_n",
    "sensor_bias_y_n",
    "sensor_bias_z_n",
    "seed",
    "plant",
];

/// What a results row holds besides the inputs: the trial's index, its error and its metrics.
/// A row given as inputs has these ignored.
pub const ROW_OUTPUTS: &[&str] = &[
    "trial",
    "error",
    "contact",
    "first_touch_s",
    "peak_force_n",
    "bound_n",
    "peak_ratio",
    "settled",
    "settling_s",
    "time_to_settled_s",
    "rms_error_n",
    "faults",
    "lost_contact",
    "max_bellows_compression_mm",
    "end",
    "collision",
    "transfer_peak_residual_n",
    "digest",
    "wall_time_s",
    "judged_by",
];

struct Inputs<'a> {
    map: &'a Map<String, Value>,
    origin: &'a str,
}

impl Inputs<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> Error {
        Error::TrialInput {
            origin: self.origin.to_string(),
            key: key.to_string(),
            message: message.into(),
        }
    }
    fn number(&self, key: &str) -> Result<Option<f64>> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_f64()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| self.err(key, format!("{v}: expected a finite number"))),
        }
    }
    fn text(&self, key: &str) -> Result<Option<&str>> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.err(key, format!("{v}: expected a name (a string)"))),
        }
    }
    fn named<T: cellctl_runtime::named::Named>(&self, key: &str, default: T) -> Result<T> {
        match self.text(key)? {
            None => Ok(default),
            Some(s) => {
                cellctl_runtime::named::parse_named(s).map_err(|e| self.err(key, e.to_string()))
            }
        }
    }
}

/// The TOML value of a `config.<key>` input.
fn toml_value(v: &Value) -> Option<String> {
    match v {
        Value::Bool(b) => Some(b.to_string()),
        Value::Number(n) => n.as_f64().filter(|x| x.is_finite()).map(|_| n.to_string()),
        // A JSON string is a valid TOML basic string.
        Value::String(_) => Some(v.to_string()),
        _ => None,
    }
}

/// The experiment a study's trial with these inputs runs (scenario `contact`, as the study's
/// `contact_trial`); `origin` names the source in errors. Unknown names are refused by name.
pub fn spec_from_inputs(map: &Map<String, Value>, origin: &str) -> Result<ExperimentSpec> {
    let i = Inputs { map, origin };
    for key in map.keys() {
        let known = INPUT_NAMES.contains(&key.as_str())
            || ROW_OUTPUTS.contains(&key.as_str())
            || key.starts_with("config.");
        if !known {
            return Err(i.err(
                key,
                format!(
                    "not a trial input: expected one of {} or config.<key>",
                    INPUT_NAMES.join(", ")
                ),
            ));
        }
    }
    let controller = i.named("controller", ControllerKind::FuzzyPi)?;
    let mut spec = ExperimentSpec::new(Scenario::Contact, controller);
    let k = i.number("stiffness_n_per_m")?.unwrap_or(1e5);
    if k <= 0.0 {
        return Err(i.err(
            "stiffness_n_per_m",
            format!("{k}: expected a stiffness > 0 N/m"),
        ));
    }
    spec.stiffness_n_per_m = Some(k);
    spec.seed = match map.get("seed") {
        None | Some(Value::Null) => 1,
        Some(v) => v
            .as_u64()
            .ok_or_else(|| i.err("seed", format!("{v}: expected a whole number >= 0")))?,
    };
    spec.offset_mm = 0.0;
    let mut lines: Vec<(String, String)> = Vec::new();
    for (key, v) in map.iter().filter(|(k, _)| k.starts_with("config.")) {
        let value = toml_value(v).ok_or_else(|| {
            i.err(
                key,
                format!("{v}: expected a number, a boolean or a string"),
            )
        })?;
        lines.push((key["config.".len()..].to_string(), value));
    }
    lines.sort();
    if !lines.is_empty() {
        let text: String = lines.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
        spec.config = LoopConfig::from_toml(&text, &format!("{origin} (config.* inputs)"))?;
    }
    for (slot, axis) in spec.base_error_mm.iter_mut().zip(["x", "y", "z"]) {
        *slot = i.number(&format!("base_error_{axis}_mm"))?.unwrap_or(0.0);
    }
    let v = &mut spec.variant;
    v.link = i.named("link", v.link)?;
    if let Some(name) = i.text("plant")? {
        v.plant = crate::fastplant::PlantKind::parse_for_study(name, v.link)
            .map_err(|e| i.err("plant", e.to_string()))?;
    }
    v.cad_error_mm = i.number("cad_error_mm")?.unwrap_or(0.0);
    v.delay_scale = i.number("delay_scale")?;
    v.payload_mass_kg = i.number("payload_mass_kg")?;
    v.sensor_noise_n = i.number("sensor_noise_n")?;
    let bias_keys = ["sensor_bias_x_n", "sensor_bias_y_n", "sensor_bias_z_n"];
    if bias_keys.iter().any(|k| map.contains_key(*k)) {
        // The sensor's own bias on the axes not given.
        let default = cellsim::PlantConfig::default().sensor.bias;
        let mut b = [0.0; 3];
        for (n, key) in bias_keys.iter().enumerate() {
            b[n] = i.number(key)?.unwrap_or(default[n]);
        }
        v.sensor_bias_n = Some(b);
    }
    v.validate()?;
    Ok(spec)
}

/// [`spec_from_inputs`] on JSON text: one object.
pub fn spec_from_json(text: &str, origin: &str) -> Result<ExperimentSpec> {
    let value: Value = serde_json::from_str(text).map_err(|e| Error::TrialInput {
        origin: origin.to_string(),
        key: "(file)".into(),
        message: format!("not JSON: {e}"),
    })?;
    match value {
        Value::Object(map) => spec_from_inputs(&map, origin),
        other => Err(Error::TrialInput {
            origin: origin.to_string(),
            key: "(file)".into(),
            message: format!(
                "a JSON {}: expected one object of trial inputs",
                match other {
                    Value::Array(_) => "array",
                    _ => "value",
                }
            ),
        }),
    }
}
