//! `cellctl._native`: the Rust core for Python. The pure-Python package `cellctl` re-exports it in
//! submodules (`cellctl.fuzzy`, `cellctl.sim`, `cellctl.cad`, `cellctl.log`).
//!
//! No panic crosses into Python: every fallible call returns a Python exception — `ValueError` for
//! bad arguments, `cellctl.Error` (or a subclass) for everything else, with the Rust error's message.
//!
//! (Longer than 600 lines: the bindings of four Python modules, each a thin conversion layer;
//! the robot bindings are in `robot.rs`.)

use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use cellctl_lab::experiment::{run_experiment, ExperimentResult, ExperimentSpec, Scenario};
use cellctl_lab::surface::{DefuzzName, RulesName};
use cellctl_runtime::config::{ControllerKind, LoopConfig};
use cellctl_runtime::named::{parse_named, Named};
use fuzzy_pi::{Controller, FuzzyPi, Gains, Limits, Mamdani, Pi};

create_exception!(
    _native,
    Error,
    PyException,
    "Base class of cellctl's errors."
);
create_exception!(
    _native,
    SimError,
    Error,
    "A simulated run could not be set up or failed."
);
create_exception!(
    _native,
    PlanError,
    Error,
    "A cell could not be planned (file, robot, reach, collision)."
);
create_exception!(
    _native,
    LogError,
    Error,
    "A recorded log could not be read."
);
create_exception!(
    _native,
    RobotError,
    Error,
    "The robot controller refused a request, did not answer, or sent a bad reply."
);

mod robot;

fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The value of a library enumeration named `name`, given as Python argument `arg`.
fn named<T: Named>(arg: &str, name: &str) -> PyResult<T> {
    parse_named(name).map_err(|e| value_err(format!("{arg}={name:?}: {e}")))
}

fn rules(name: &str) -> PyResult<RulesName> {
    named("rules", name)
}

fn defuzz(name: &str) -> PyResult<DefuzzName> {
    named("defuzz", name)
}

fn scenario(name: &str) -> PyResult<Scenario> {
    named("scenario", name)
}

fn controller(name: &str) -> PyResult<ControllerKind> {
    named("controller", name)
}

/// Steps a copy of `c` through `errors` with the GIL released; returns (u per sample, the controller
/// after the last sample) so the caller keeps the state, as stepping one sample at a time would.
fn run_signal<C: Controller + Send>(
    py: Python<'_>,
    mut c: C,
    errors: &[f64],
) -> PyResult<(Vec<f64>, C)> {
    let e = errors.to_vec();
    py.detach(move || -> Result<(Vec<f64>, C), String> {
        let mut u = Vec::with_capacity(e.len());
        for (i, &x) in e.iter().enumerate() {
            u.push(c.step(x).map_err(|err| format!("sample {i}: {err}"))?.u);
        }
        Ok((u, c))
    })
    .map_err(value_err)
}

/// The paper's incremental fuzzy-PI controller on one axis.
#[pyclass(module = "cellctl._native")]
pub struct FuzzyPI {
    inner: FuzzyPi<Mamdani>,
}

#[pymethods]
impl FuzzyPI {
    #[new]
    #[pyo3(signature = (kp, ki, kx, rules="table1", defuzz="singleton", du_limit=1.0, u_limit=100.0))]
    fn new(
        kp: f64,
        ki: f64,
        kx: f64,
        rules: &str,
        defuzz: &str,
        du_limit: f64,
        u_limit: f64,
    ) -> PyResult<Self> {
        let m = Mamdani::new(self::rules(rules)?.rules(), self::defuzz(defuzz)?.defuzz());
        let g = Gains::new(kp, ki, kx).map_err(value_err)?;
        let l = Limits::symmetric(du_limit, u_limit).map_err(value_err)?;
        Ok(FuzzyPI {
            inner: FuzzyPi::new(m, g, l),
        })
    }

    /// One control period with error e = setpoint − measurement; returns the output u.
    fn step(&mut self, error: f64) -> PyResult<f64> {
        self.inner.step(error).map(|s| s.u).map_err(value_err)
    }

    /// Forgets the history (u = 0).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The current output u.
    #[getter]
    fn output(&self) -> f64 {
        self.inner.output()
    }

    /// Steps through a whole error signal (GIL released); returns u per sample.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        errors: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (u, c) = run_signal(py, self.inner, errors.as_slice().map_err(value_err)?)?;
        self.inner = c;
        Ok(PyArray1::from_vec(py, u))
    }
}

/// The incremental PI baseline on one axis.
#[pyclass(module = "cellctl._native", name = "PI")]
pub struct PyPi {
    inner: Pi,
}

#[pymethods]
impl PyPi {
    #[new]
    #[pyo3(signature = (kp, ki, du_limit=1.0, u_limit=100.0))]
    fn new(kp: f64, ki: f64, du_limit: f64, u_limit: f64) -> PyResult<Self> {
        let g = Gains::new(kp, ki, 0.0).map_err(value_err)?;
        let l = Limits::symmetric(du_limit, u_limit).map_err(value_err)?;
        Ok(PyPi {
            inner: Pi::new(g, l),
        })
    }
    /// One control period; returns u.
    fn step(&mut self, error: f64) -> PyResult<f64> {
        self.inner.step(error).map(|s| s.u).map_err(value_err)
    }
    /// Forgets the history.
    fn reset(&mut self) {
        self.inner.reset();
    }
    /// The current output u.
    #[getter]
    fn output(&self) -> f64 {
        self.inner.output()
    }
    /// Steps through a whole error signal (GIL released).
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        errors: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (u, c) = run_signal(py, self.inner, errors.as_slice().map_err(value_err)?)?;
        self.inner = c;
        Ok(PyArray1::from_vec(py, u))
    }
}

/// (e grid, de grid, du matrix).
type Surface<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// The control surface on a grid×grid lattice: (e, de, du) with du[i, j] at de = grid[i], e = grid[j].
#[pyfunction]
#[pyo3(signature = (grid=21, rules="table1", defuzz="singleton"))]
fn surface<'py>(py: Python<'py>, grid: usize, rules: &str, defuzz: &str) -> PyResult<Surface<'py>> {
    if !(2..=4001).contains(&grid) {
        return Err(value_err(format!("grid={grid}: expected 2..=4001")));
    }
    let s = cellctl_lab::surface::surface(
        self::rules(rules)?.rules(),
        self::defuzz(defuzz)?.defuzz(),
        grid,
    );
    let du = PyArray2::from_vec2(py, &s.du).map_err(value_err)?;
    Ok((
        PyArray1::from_slice(py, &s.grid),
        PyArray1::from_slice(py, &s.grid),
        du,
    ))
}

/// The 6-axis wrench controller of the force loop, built from a loop configuration (TOML text, as
/// `--config` takes; defaults otherwise): selection, setpoints, deadbands, gains and limits.
#[pyclass(module = "cellctl._native", name = "WrenchController")]
pub struct PyWrench {
    inner: fuzzy_pi::WrenchController,
}

#[pymethods]
impl PyWrench {
    #[new]
    #[pyo3(signature = (config = None, controller = None))]
    fn new(config: Option<&str>, controller: Option<&str>) -> PyResult<Self> {
        let mut cfg = match config {
            Some(text) => LoopConfig::from_toml(text, "config").map_err(value_err)?,
            None => LoopConfig::default(),
        };
        if let Some(name) = controller {
            cfg.controller.kind = self::controller(name)?;
        }
        Ok(PyWrench {
            inner: cellctl_runtime::force_loop::build_controller(&cfg).map_err(value_err)?,
        })
    }

    /// One control period on the measured contact wrench [Fx, Fy, Fz (N), Mx, My, Mz (N·m)];
    /// returns the correction [x, y, z (mm), rx, ry, rz (deg)] in the tool frame.
    fn step(&mut self, wrench: [f64; 6]) -> PyResult<[f64; 6]> {
        self.inner
            .step(&wrench)
            .map(|s| s.correction)
            .map_err(value_err)
    }

    /// Forgets every axis's history (correction 0).
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[allow(clippy::too_many_arguments)]
fn make_spec(
    scenario_name: &str,
    controller_name: &str,
    stiffness: Option<f64>,
    seed: u64,
    offset_mm: f64,
    kp: Option<f64>,
    ki: Option<f64>,
    kx: Option<f64>,
    config: Option<&str>,
) -> PyResult<ExperimentSpec> {
    let mut s = ExperimentSpec::new(scenario(scenario_name)?, controller(controller_name)?);
    if let Some(k) = stiffness {
        if !(k.is_finite() && k > 0.0) {
            return Err(value_err(format!(
                "stiffness={k}: expected a finite stiffness > 0 N/m"
            )));
        }
    }
    s.stiffness_n_per_m = stiffness;
    s.seed = seed;
    s.offset_mm = offset_mm;
    if let Some(text) = config {
        s.config = LoopConfig::from_toml(text, "config").map_err(value_err)?;
    }
    let g = match s.controller {
        ControllerKind::FuzzyPi => &mut s.config.controller.fuzzy_pi.force,
        ControllerKind::Pi => &mut s.config.controller.pi.force,
    };
    for (slot, v, name) in [
        (&mut g.kp, kp, "kp"),
        (&mut g.ki, ki, "ki"),
        (&mut g.kx, kx, "kx"),
    ] {
        if let Some(v) = v {
            if !v.is_finite() {
                return Err(value_err(format!("{name}={v}: expected a finite gain")));
            }
            *slot = v;
        }
    }
    Ok(s)
}

/// One experiment's metrics (attributes) and time series (NumPy arrays).
#[pyclass(module = "cellctl._native", name = "Result", get_all)]
pub struct PyResult_ {
    controller: String,
    scenario: String,
    stiffness_n_per_m: f64,
    seed: u64,
    contact: bool,
    peak_force_n: f64,
    overshoot_pct: Option<f64>,
    settling_time_s: Option<f64>,
    steady_state_error_n: Option<f64>,
    rms_error_n: Option<f64>,
    placed: bool,
    faults: Vec<String>,
    exit_code: i32,
    sim_time_s: f64,
    wall_time_s: f64,
    digest: String,
    t: Py<PyArray1<f64>>,
    wrench: Py<PyArray2<f64>>,
    correction: Py<PyArray2<f64>>,
    setpoint: Py<PyArray1<f64>>,
}

#[pymethods]
impl PyResult_ {
    fn __repr__(&self) -> String {
        let opt = |v: Option<f64>| v.map_or("None".to_string(), |x| format!("{x:.3}"));
        format!(
            "Result(controller='{}', scenario='{}', peak_force_n={:.3}, overshoot_pct={}, settling_time_s={}, faults={:?})",
            self.controller,
            self.scenario,
            self.peak_force_n,
            opt(self.overshoot_pct),
            opt(self.settling_time_s),
            self.faults
        )
    }
    /// The metrics as a dict (the same keys as `cellctl experiment --json`).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("controller", &self.controller)?;
        d.set_item("scenario", &self.scenario)?;
        d.set_item("stiffness_n_per_m", self.stiffness_n_per_m)?;
        d.set_item("contact", self.contact)?;
        d.set_item("peak_force_n", self.peak_force_n)?;
        d.set_item("overshoot_pct", self.overshoot_pct)?;
        d.set_item("settling_time_s", self.settling_time_s)?;
        d.set_item("steady_state_error_n", self.steady_state_error_n)?;
        d.set_item("rms_error_n", self.rms_error_n)?;
        d.set_item("placed", self.placed)?;
        d.set_item("faults", self.faults.clone())?;
        d.set_item("sim_time_s", self.sim_time_s)?;
        d.set_item("digest", &self.digest)?;
        Ok(d)
    }
}

fn to_py(py: Python<'_>, r: ExperimentResult) -> PyResult<PyResult_> {
    let rows = |v: &[[f64; 6]]| -> Vec<Vec<f64>> { v.iter().map(|w| w.to_vec()).collect() };
    Ok(PyResult_ {
        controller: r.controller.to_string(),
        scenario: r.scenario.to_string(),
        stiffness_n_per_m: r.stiffness_n_per_m,
        seed: r.seed,
        contact: r.contact,
        peak_force_n: r.peak_force_n,
        overshoot_pct: r.overshoot_pct,
        settling_time_s: r.settling_time_s,
        steady_state_error_n: r.steady_state_error_n,
        rms_error_n: r.rms_error_n,
        placed: r.placed,
        faults: r.faults.iter().map(|s| s.to_string()).collect(),
        exit_code: r.exit_code,
        sim_time_s: r.sim_time_s,
        wall_time_s: r.wall_time_s,
        digest: r.digest.clone(),
        t: PyArray1::from_slice(py, &r.series.t).unbind(),
        wrench: PyArray2::from_vec2(py, &rows(&r.series.wrench))
            .map_err(value_err)?
            .unbind(),
        correction: PyArray2::from_vec2(py, &rows(&r.series.correction))
            .map_err(value_err)?
            .unbind(),
        setpoint: PyArray1::from_slice(py, &r.series.setpoint).unbind(),
    })
}

/// Runs one closed-loop experiment (GIL released while it runs).
#[pyfunction]
#[pyo3(signature = (scenario, controller="fuzzy-pi", stiffness=None, seed=1, offset_mm=-10.0, kp=None, ki=None, kx=None, config=None))]
#[allow(clippy::too_many_arguments)]
fn experiment(
    py: Python<'_>,
    scenario: &str,
    controller: &str,
    stiffness: Option<f64>,
    seed: u64,
    offset_mm: f64,
    kp: Option<f64>,
    ki: Option<f64>,
    kx: Option<f64>,
    config: Option<&str>,
) -> PyResult<PyResult_> {
    let spec = make_spec(
        scenario, controller, stiffness, seed, offset_mm, kp, ki, kx, config,
    )?;
    let r = py
        .detach(|| run_experiment(&spec, None))
        .map_err(|e| SimError::new_err(e.to_string()))?;
    to_py(py, r)
}

/// Runs many experiments in parallel on all cores (GIL released). Each item is a dict of
/// `experiment`'s keyword arguments; results come back in the same order.
#[pyfunction]
#[pyo3(signature = (specs, threads=None))]
fn sweep(
    py: Python<'_>,
    specs: Vec<Bound<'_, PyDict>>,
    threads: Option<usize>,
) -> PyResult<Vec<PyResult_>> {
    let mut built = Vec::with_capacity(specs.len());
    for d in &specs {
        let get_s = |k: &str| -> PyResult<Option<String>> {
            d.get_item(k)?.map(|v| v.extract::<String>()).transpose()
        };
        let get_f = |k: &str| -> PyResult<Option<f64>> {
            d.get_item(k)?.map(|v| v.extract::<f64>()).transpose()
        };
        let scenario =
            get_s("scenario")?.ok_or_else(|| value_err("each spec needs a 'scenario'"))?;
        let controller = get_s("controller")?.unwrap_or_else(|| "fuzzy-pi".into());
        let seed = d
            .get_item("seed")?
            .map(|v| v.extract::<u64>())
            .transpose()?
            .unwrap_or(1);
        let config = get_s("config")?;
        built.push(make_spec(
            &scenario,
            &controller,
            get_f("stiffness")?,
            seed,
            get_f("offset_mm")?.unwrap_or(-10.0),
            get_f("kp")?,
            get_f("ki")?,
            get_f("kx")?,
            config.as_deref(),
        )?);
    }
    let n = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let results = py.detach(|| {
        let next = std::sync::atomic::AtomicUsize::new(0);
        let slots: Vec<std::sync::Mutex<Option<cellctl_lab::Result<ExperimentResult>>>> =
            built.iter().map(|_| std::sync::Mutex::new(None)).collect();
        std::thread::scope(|s| {
            for _ in 0..n {
                s.spawn(|| loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(spec) = built.get(i) else { break };
                    let r = run_experiment(spec, None);
                    if let Ok(mut slot) = slots[i].lock() {
                        *slot = Some(r);
                    }
                });
            }
        });
        slots
            .into_iter()
            .map(|m| m.into_inner().ok().flatten())
            .collect::<Vec<_>>()
    });
    results
        .into_iter()
        .map(|r| match r {
            Some(Ok(r)) => to_py(py, r),
            Some(Err(e)) => Err(SimError::new_err(e.to_string())),
            None => Err(SimError::new_err("a sweep worker failed")),
        })
        .collect()
}

/// Runs one cell of the contact benchmark with the given uncertain inputs (GIL released): the
/// unit of work of `cellctl.study`. Returns the cell's metrics as a dict.
#[pyfunction]
#[pyo3(signature = (
    controller="fuzzy-pi", link="stream-1khz", stiffness=1e5, cad_error_mm=0.0,
    base_error_mm=(0.0, 0.0, 0.0), delay_scale=None, payload_mass_kg=None, sensor_noise_n=None,
    sensor_bias_n=None, seed=1, config=None, plant="full", bellows=None, record=None,
))]
#[allow(clippy::too_many_arguments)]
fn contact_trial<'py>(
    py: Python<'py>,
    controller: &str,
    link: &str,
    stiffness: f64,
    cad_error_mm: f64,
    base_error_mm: (f64, f64, f64),
    delay_scale: Option<f64>,
    payload_mass_kg: Option<f64>,
    sensor_noise_n: Option<f64>,
    sensor_bias_n: Option<(f64, f64, f64)>,
    seed: u64,
    config: Option<&str>,
    plant: &str,
    bellows: Option<bool>,
    record: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = [base_error_mm.0, base_error_mm.1, base_error_mm.2];
    if base.iter().any(|v| !v.is_finite()) {
        return Err(value_err(format!(
            "base_error_mm={base:?}: expected three finite errors (mm)"
        )));
    }
    let mut spec = make_spec(
        "contact",
        controller,
        Some(stiffness),
        seed,
        0.0,
        None,
        None,
        None,
        config,
    )?;
    spec.base_error_mm = base;
    spec.variant = cellctl_lab::scenarios::Variant {
        link: named("link", link)?,
        cad_error_mm,
        delay_scale,
        payload_mass_kg,
        sensor_noise_n,
        sensor_bias_n: sensor_bias_n.map(|b| [b.0, b.1, b.2]),
        plant: cellctl_lab::fastplant::PlantKind::parse_for_study(plant, named("link", link)?)
            .map_err(value_err)?,
        bellows,
        ..Default::default()
    };
    spec.variant.validate().map_err(value_err)?;
    let started = std::time::Instant::now();
    let c = py
        .detach(|| cellctl_lab::bench::contact_trial_recorded(&spec, record.as_deref()))
        .map_err(|e| SimError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("controller", c.controller)?;
    d.set_item("plant", c.plant.name())?;
    d.set_item("link", c.link.name())?;
    d.set_item("stiffness_n_per_m", c.stiffness_n_per_m)?;
    d.set_item("cad_error_mm", c.cad_error_mm)?;
    d.set_item("contact", c.first_touch_s.is_some())?;
    d.set_item("first_touch_s", c.first_touch_s)?;
    d.set_item("peak_force_n", c.peak_force_n)?;
    d.set_item("bound_n", c.bound_n)?;
    d.set_item("peak_ratio", c.peak_ratio)?;
    d.set_item("settled", c.settled)?;
    d.set_item("settling_s", c.settling_s)?;
    d.set_item("time_to_settled_s", c.time_to_settled_s)?;
    d.set_item("rms_error_n", c.rms_error_n)?;
    d.set_item("faults", c.faults.clone())?;
    d.set_item("lost_contact", c.lost_contact)?;
    d.set_item("max_bellows_compression_mm", c.max_bellows_compression_mm)?;
    d.set_item("end", c.end.name())?;
    d.set_item("collision", c.collision.map(|r| r.name()))?;
    d.set_item("transfer_peak_residual_n", c.transfer_peak_residual_n)?;
    d.set_item("digest", c.digest)?;
    d.set_item("wall_time_s", started.elapsed().as_secs_f64())?;
    Ok(d)
}

/// The contact chain along the tool axis of the cell `contact_trial` would run with the same
/// arguments, as the plant's configuration describes it (JSON text; `cellctl.sim.contact_chain`
/// gives a dict): masses, springs, dampers, the stroke, the geometry along the axis.
#[pyfunction]
#[pyo3(signature = (
    link="stream-1khz", stiffness=1e5, cad_error_mm=0.0, base_error_mm=(0.0, 0.0, 0.0),
    payload_mass_kg=None, bellows=None, config=None,
))]
#[allow(clippy::too_many_arguments)]
fn contact_chain_json(
    link: &str,
    stiffness: f64,
    cad_error_mm: f64,
    base_error_mm: (f64, f64, f64),
    payload_mass_kg: Option<f64>,
    bellows: Option<bool>,
    config: Option<&str>,
) -> PyResult<String> {
    let mut spec = make_spec(
        "contact",
        "fuzzy-pi",
        Some(stiffness),
        1,
        0.0,
        None,
        None,
        None,
        config,
    )?;
    spec.base_error_mm = [base_error_mm.0, base_error_mm.1, base_error_mm.2];
    if spec.base_error_mm.iter().any(|v| !v.is_finite()) {
        return Err(value_err(format!(
            "base_error_mm={:?}: expected three finite errors (mm)",
            spec.base_error_mm
        )));
    }
    spec.variant = cellctl_lab::scenarios::Variant {
        link: named("link", link)?,
        cad_error_mm,
        payload_mass_kg,
        bellows,
        ..Default::default()
    };
    spec.variant.validate().map_err(value_err)?;
    let chain =
        cellctl_lab::bench::contact_chain(&spec).map_err(|e| SimError::new_err(e.to_string()))?;
    serde_json::to_string(&chain).map_err(value_err)
}

/// Plans a cell file (`cell.toml`, `.gltf`, `.glb`, and `.step`/`.stp` in a wheel built with the
/// `step` feature): a dict with parts, moves, cycle time, the job
/// text and the trajectory sampled at `rate_hz` as arrays.
#[pyfunction]
#[pyo3(signature = (cell, rate_hz=100.0, robot=None))]
fn plan<'py>(
    py: Python<'py>,
    cell: &str,
    rate_hz: f64,
    robot: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 10_000.0) {
        return Err(value_err(format!(
            "rate_hz={rate_hz}: expected 0 < rate <= 10000"
        )));
    }
    let path = std::path::Path::new(cell);
    let robot_path = robot.map(std::path::Path::new);
    let err = |e: cadpath::CadError| PlanError::new_err(e.to_string());
    let p = cadpath::plan::plan_file_with_robot(path, robot_path).map_err(err)?;
    let kin = cadpath::plan::kinematics_for(path, robot_path).map_err(err)?;
    let samples = p.trajectory.sample(&kin, rate_hz).map_err(err)?;
    let d = PyDict::new(py);
    let parts = serde_json::to_string(&p.parts).map_err(value_err)?;
    d.set_item("parts_json", parts)?;
    d.set_item(
        "moves",
        PyArray2::from_vec2(
            py,
            &p.moves.iter().map(|m| m.tcp.to_vec()).collect::<Vec<_>>(),
        )
        .map_err(value_err)?,
    )?;
    d.set_item(
        "move_joints_deg",
        PyArray2::from_vec2(
            py,
            &p.moves
                .iter()
                .map(|m| m.joints_deg.to_vec())
                .collect::<Vec<_>>(),
        )
        .map_err(value_err)?,
    )?;
    d.set_item("cycle_time_s", p.cycle_time_s)?;
    d.set_item(
        "jbi",
        p.job
            .write(cadpath::jbi::Target::Dx100)
            .map_err(|e| err(e.into()))?,
    )?;
    d.set_item(
        "t",
        PyArray1::from_vec(py, samples.iter().map(|s| s.t_s).collect()),
    )?;
    // Samples in the controller's robot frame, as the job's positions are.
    let in_robot: Vec<_> = samples.iter().map(|s| p.in_robot_frame(&s.tcp)).collect();
    let tcp: Vec<Vec<f64>> = in_robot
        .iter()
        .map(|t| {
            let t = t.translation.vector;
            vec![t.x, t.y, t.z]
        })
        .collect();
    d.set_item("tcp_m", PyArray2::from_vec2(py, &tcp).map_err(value_err)?)?;
    let quat: Vec<Vec<f64>> = in_robot
        .iter()
        .map(|t| {
            let q = t.rotation.quaternion();
            vec![q.i, q.j, q.k, q.w]
        })
        .collect();
    d.set_item(
        "tcp_quat_xyzw",
        PyArray2::from_vec2(py, &quat).map_err(value_err)?,
    )?;
    d.set_item("frame", &p.frame)?;
    d.set_item("flange", &p.flange)?;
    d.set_item("tool", p.tool)?;
    d.set_item("tool_file", p.tool_file.to_vec())?;
    let f = p.robot_frame.translation.vector;
    d.set_item("robot_frame_xyz_m", vec![f.x, f.y, f.z])?;
    let q: Vec<Vec<f64>> = samples.iter().map(|s| s.joints.to_vec()).collect();
    d.set_item(
        "joints_rad",
        PyArray2::from_vec2(py, &q).map_err(value_err)?,
    )?;
    d.set_item(
        "vacuum",
        PyArray1::from_vec(py, samples.iter().map(|s| s.vacuum).collect()),
    )?;
    Ok(d)
}

/// Forward kinematics of the shipped HP6: flange position (m) and quaternion (x, y, z, w).
#[pyfunction]
fn hp6_fk(q: [f64; 6]) -> PyResult<([f64; 3], [f64; 4])> {
    let k = cadpath::hp6().map_err(|e| PlanError::new_err(e.to_string()))?;
    let p = k.fk(&q);
    let t = p.translation.vector;
    let r = p.rotation.quaternion();
    Ok(([t.x, t.y, t.z], [r.i, r.j, r.k, r.w]))
}

/// Inverse kinematics of the shipped HP6: joints closest to `seed` reaching the flange pose.
#[pyfunction]
#[pyo3(signature = (position, quaternion, seed=[0.0; 6]))]
fn hp6_ik(position: [f64; 3], quaternion: [f64; 4], seed: [f64; 6]) -> PyResult<[f64; 6]> {
    let k = cadpath::hp6().map_err(|e| PlanError::new_err(e.to_string()))?;
    let [x, y, z, w] = quaternion;
    let q = nalgebra::UnitQuaternion::try_new(nalgebra::Quaternion::new(w, x, y, z), 1e-12)
        .ok_or_else(|| value_err("quaternion has zero length"))?;
    let p = cadpath::Pose::from_parts(
        nalgebra::Translation3::new(position[0], position[1], position[2]),
        q,
    );
    k.ik(&p, &seed)
        .map_err(|e| PlanError::new_err(e.to_string()))
}

/// Reads a recorded run: time, filtered wrench (N×6), correction (N×6), setpoint, contact time.
#[pyfunction]
fn read_log<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyDict>> {
    let read = cellctl_runtime::recorder::read_log(std::path::Path::new(path))
        .map_err(|e| LogError::new_err(e.to_string()))?;
    let msgs = read.messages;
    let s = cellctl_runtime::metrics::LogSeries::from_messages(&msgs)
        .map_err(|e| LogError::new_err(format!("{path}: {e}")))?;
    let d = PyDict::new(py);
    let rows = |v: &[[f64; 6]]| -> Vec<Vec<f64>> { v.iter().map(|w| w.to_vec()).collect() };
    d.set_item("t", PyArray1::from_slice(py, &s.t))?;
    d.set_item(
        "wrench",
        PyArray2::from_vec2(py, &rows(&s.wrench)).map_err(value_err)?,
    )?;
    d.set_item(
        "correction",
        PyArray2::from_vec2(py, &rows(&s.correction)).map_err(value_err)?,
    )?;
    d.set_item("setpoint", PyArray1::from_slice(py, &s.setpoint))?;
    d.set_item("contact_time_s", s.contact_time_s)?;
    d.set_item("faults", s.faults.clone())?;
    d.set_item("messages", msgs.len())?;
    d.set_item("damage", read.damage.map(|dm| format!("{path}: {dm}")))?;
    Ok(d)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // Whether this wheel reads STEP cells (built with the `step` feature).
    m.add("STEP", cfg!(feature = "step"))?;
    m.add("Error", py.get_type::<Error>())?;
    m.add("SimError", py.get_type::<SimError>())?;
    m.add("PlanError", py.get_type::<PlanError>())?;
    m.add("LogError", py.get_type::<LogError>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add_class::<robot::PyClient>()?;
    m.add_class::<robot::PyEmulator>()?;
    m.add_class::<robot::PyEsClient>()?;
    m.add_class::<FuzzyPI>()?;
    m.add_class::<PyPi>()?;
    m.add_class::<PyWrench>()?;
    m.add_class::<PyResult_>()?;
    m.add_function(wrap_pyfunction!(surface, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(contact_trial, m)?)?;
    m.add_function(wrap_pyfunction!(contact_chain_json, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(hp6_fk, m)?)?;
    m.add_function(wrap_pyfunction!(hp6_ik, m)?)?;
    m.add_function(wrap_pyfunction!(read_log, m)?)?;
    Ok(())
}
