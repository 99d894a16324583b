//! `cellctl.robot`: the HSES client and the emulated controller from Python.

use std::time::Duration;

use cadpath::arm::ArmRobot;
use nx100::emulator::server::{Emulator, Faults, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot, RobotModel};
use nx100::hses::client::{Client, ClientConfig, ClientError};
use nx100::hses::command::{parse_var_name, MoveCartesian, Value, Var};
use nx100::hses::reply::Status;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use crate::{value_err, RobotError};

fn robot_err(e: ClientError) -> PyErr {
    RobotError::new_err(e.to_string())
}

fn status_dict<'py>(py: Python<'py>, s: &Status) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("data1", s.data1)?;
    d.set_item("data2", s.data2)?;
    d.set_item("mode", if s.teach() { "teach" } else { "play" })?;
    d.set_item(
        "cycle",
        if s.step() {
            "step"
        } else if s.one_cycle() {
            "one-cycle"
        } else {
            "continuous"
        },
    )?;
    d.set_item("running", s.running())?;
    d.set_item("remote", s.remote())?;
    d.set_item("servo_on", s.servo_on())?;
    d.set_item(
        "hold",
        s.hold_pendant() || s.hold_external() || s.hold_command(),
    )?;
    d.set_item("alarm", s.alarm())?;
    d.set_item("error", s.error())?;
    Ok(d)
}

fn value_obj(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::B(x) | Value::Io(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::I(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::D(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::M(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::R(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::S(s) | Value::S32(s) => String::from_utf8_lossy(s)
            .into_owned()
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        Value::P(p) => {
            let d = PyDict::new(py);
            d.set_item("data_type", p.data_type)?;
            d.set_item("figure", p.figure)?;
            d.set_item("tool", p.tool)?;
            d.set_item("axes", p.axes.to_vec())?;
            d.into_any().unbind()
        }
        Value::Bp(r) | Value::Ex(r) => {
            let d = PyDict::new(py);
            d.set_item("data_type", r.data_type)?;
            d.set_item("axes", r.axes.to_vec())?;
            d.into_any().unbind()
        }
    })
}

fn value_from(var: Var, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    let int = |lo: i64, hi: i64| -> PyResult<i64> {
        let x: i64 = v.extract().map_err(|_| value_err("expected an integer"))?;
        if !(lo..=hi).contains(&x) {
            return Err(value_err(format!("{x}: expected {lo}..={hi}")));
        }
        Ok(x)
    };
    Ok(match var {
        Var::B => Value::B(int(0, 255)? as u8),
        Var::Io => Value::Io(int(0, 255)? as u8),
        Var::I => Value::I(int(i16::MIN as i64, i16::MAX as i64)? as i16),
        Var::M => Value::M(int(0, 65535)? as u16),
        Var::D => Value::D(int(i32::MIN as i64, i32::MAX as i64)? as i32),
        Var::R => Value::R(
            v.extract::<f64>()
                .map_err(|_| value_err("expected a number"))? as f32,
        ),
        Var::S => Value::S(
            v.extract::<String>()
                .map_err(|_| value_err("expected a str"))?
                .into_bytes(),
        ),
        Var::S32 => Value::S32(
            v.extract::<String>()
                .map_err(|_| value_err("expected a str"))?
                .into_bytes(),
        ),
        Var::P | Var::Bp | Var::Ex => {
            return Err(value_err(
                "position variables are not written from Python yet",
            ))
        }
    })
}

/// A blocking HSES client (robot port and file port).
#[pyclass(name = "Client", module = "cellctl._native")]
pub struct PyClient {
    c: Client,
}

#[pymethods]
impl PyClient {
    #[new]
    #[pyo3(signature = (host, port = 10040, file_port = 10041, timeout_ms = 500, retries = 2))]
    fn new(host: &str, port: u16, file_port: u16, timeout_ms: u64, retries: u32) -> PyResult<Self> {
        let cfg = ClientConfig {
            timeout: Duration::from_millis(timeout_ms.max(1)),
            retries,
            ..ClientConfig::default()
        };
        Ok(PyClient {
            c: Client::connect_ports(host, port, file_port, cfg).map_err(robot_err)?,
        })
    }

    /// The status words, decoded.
    fn status<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = py.detach(|| self.c.status()).map_err(robot_err)?;
        status_dict(py, &s)
    }

    /// Robot 1's position: {"xyz_mm", "rxyz_deg", "tool", "pulses"}.
    fn position<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cart = self.c.position(true).map_err(robot_err)?;
        let pulse = self.c.position(false).map_err(robot_err)?;
        let (xyz, rxyz) = cart.mm_deg();
        let d = PyDict::new(py);
        d.set_item("xyz_mm", xyz.to_vec())?;
        d.set_item("rxyz_deg", rxyz.to_vec())?;
        d.set_item("tool", cart.tool)?;
        d.set_item("pulses", pulse.axes.to_vec())?;
        Ok(d)
    }

    /// Reads a variable by its pendant name (`"D5"`); with `count > 1` a list of consecutive ones.
    #[pyo3(signature = (name, count = 1))]
    fn read_var(&mut self, py: Python<'_>, name: &str, count: u32) -> PyResult<Py<PyAny>> {
        let (var, n) = parse_var_name(name).map_err(value_err)?;
        if count == 1 {
            let v = self.c.read_var(var, n).map_err(robot_err)?;
            return value_obj(py, &v);
        }
        let vs = self.c.read_vars(var, n, count).map_err(robot_err)?;
        let items = vs
            .iter()
            .map(|v| value_obj(py, v))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyList::new(py, items)?.into_any().unbind())
    }

    /// Writes a scalar variable by name (`"D5"`, 123).
    fn write_var(&mut self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let (var, n) = parse_var_name(name).map_err(value_err)?;
        let v = value_from(var, value)?;
        self.c.write_var(n, v).map_err(robot_err)
    }

    /// Servo power on/off.
    fn servo(&mut self, on: bool) -> PyResult<()> {
        self.c.servo(on).map_err(robot_err)
    }

    /// Command hold on/off.
    fn hold(&mut self, on: bool) -> PyResult<()> {
        self.c.hold(on).map_err(robot_err)
    }

    /// Alarm reset and error cancel.
    fn reset(&mut self) -> PyResult<()> {
        self.c.reset_alarm().map_err(robot_err)?;
        self.c.cancel_error().map_err(robot_err)
    }

    /// The current alarms as dicts {"code", "data", "time", "name"}.
    fn alarms<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for a in self.c.alarms().map_err(robot_err)? {
            let d = PyDict::new(py);
            d.set_item("code", a.code)?;
            d.set_item("data", a.data)?;
            d.set_item("time", a.time)?;
            d.set_item("name", a.name)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Moves the TCP to [x, y, z (mm), rx, ry, rz (deg)] in the base frame; waits for the end
    /// unless `wait=False`.
    #[pyo3(signature = (pose, speed_mm_s = 50.0, joint = false, incremental = false, wait = true, timeout_s = 60.0))]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments
    fn move_cartesian(
        &mut self,
        py: Python<'_>,
        pose: [f64; 6],
        speed_mm_s: f64,
        joint: bool,
        incremental: bool,
        wait: bool,
        timeout_s: f64,
    ) -> PyResult<()> {
        let m =
            MoveCartesian::base_mm_deg(&pose, speed_mm_s, joint, incremental).ok_or_else(|| {
                value_err(
                "pose must be finite and in range, speed finite and > 0, not joint and incremental",
            )
            })?;
        self.c.move_cartesian(m).map_err(robot_err)?;
        if wait {
            let done = py
                .detach(|| {
                    self.c.wait_idle(
                        Duration::from_secs_f64(timeout_s.max(0.0)),
                        Duration::from_millis(10),
                    )
                })
                .map_err(robot_err)?;
            if !done {
                return Err(RobotError::new_err(format!(
                    "motion still running after {timeout_s} s"
                )));
            }
        }
        Ok(())
    }

    /// File names matching `pattern` (default `*.JBI`).
    #[pyo3(signature = (pattern = ""))]
    fn files(&mut self, pattern: &str) -> PyResult<Vec<String>> {
        self.c.files(pattern).map_err(robot_err)
    }

    /// Uploads `data` as `name` (success only after the controller checked the job).
    fn upload(&mut self, py: Python<'_>, name: &str, data: &[u8]) -> PyResult<()> {
        py.detach(|| self.c.upload(name, data)).map_err(robot_err)
    }

    /// Downloads a file.
    fn download<'py>(&mut self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyBytes>> {
        let d = py.detach(|| self.c.download(name)).map_err(robot_err)?;
        Ok(PyBytes::new(py, &d))
    }

    /// Deletes a file.
    fn delete(&mut self, name: &str) -> PyResult<()> {
        self.c.delete(name).map_err(robot_err)
    }

    /// Selects and starts a job; waits for its end with `wait=True`.
    #[pyo3(signature = (job, wait = false, timeout_s = 600.0))]
    fn start(&mut self, py: Python<'_>, job: &str, wait: bool, timeout_s: f64) -> PyResult<()> {
        self.c.select_job(job).map_err(robot_err)?;
        self.c.start_job().map_err(robot_err)?;
        if wait {
            let done = py
                .detach(|| {
                    self.c.wait_idle(
                        Duration::from_secs_f64(timeout_s.max(0.0)),
                        Duration::from_millis(10),
                    )
                })
                .map_err(robot_err)?;
            if !done {
                return Err(RobotError::new_err(format!(
                    "job still running after {timeout_s} s"
                )));
            }
        }
        Ok(())
    }

    /// Reads one I/O byte.
    fn read_io(&mut self, byte: u16) -> PyResult<u8> {
        self.c.read_io(byte).map_err(robot_err)
    }

    /// Writes one I/O byte (network inputs 2701-2956).
    fn write_io(&mut self, byte: u16, value: u8) -> PyResult<()> {
        self.c.write_io(byte, value).map_err(robot_err)
    }

    /// Client counters: sent, retries, busy, stale, foreign, malformed.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.c.stats;
        let d = PyDict::new(py);
        d.set_item("sent", s.sent)?;
        d.set_item("retries", s.retries)?;
        d.set_item("busy", s.busy)?;
        d.set_item("stale", s.stale)?;
        d.set_item("foreign", s.foreign)?;
        d.set_item("malformed", s.malformed)?;
        Ok(d)
    }
}

/// An emulated HSES controller on loopback (free ports), running until closed.
/// A client of the NX100's Ethernet Server (TCP text protocol).
#[pyclass(name = "EsClient", module = "cellctl._native")]
pub struct PyEsClient {
    c: nx100::es::client::EsClient,
}

fn es_err(e: nx100::es::client::EsClientError) -> PyErr {
    RobotError::new_err(e.to_string())
}

#[pymethods]
impl PyEsClient {
    #[new]
    #[pyo3(signature = (host, port = nx100::es::client::EMULATOR_PORT, timeout_ms = 2000, keep_alive = -1))]
    fn new(host: &str, port: u16, timeout_ms: u64, keep_alive: i32) -> PyResult<Self> {
        let cfg = nx100::es::client::EsConfig {
            timeout: Duration::from_millis(timeout_ms.max(1)),
            keep_alive,
        };
        Ok(PyEsClient {
            c: nx100::es::client::EsClient::new(host, port, cfg).map_err(es_err)?,
        })
    }

    /// RSTATS, decoded as `Client.status` is.
    fn status<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.c.status().map_err(es_err)?;
        status_dict(py, &s)
    }

    /// `{"xyz_mm": [...], "rxyz_deg": [...], "tool": n, "pulses": [...]}`.
    fn position<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (p, tool) = self.c.position().map_err(es_err)?;
        let pulses = self.c.pulses().map_err(es_err)?;
        let d = PyDict::new(py);
        d.set_item("xyz_mm", p[..3].to_vec())?;
        d.set_item("rxyz_deg", p[3..].to_vec())?;
        d.set_item("tool", tool)?;
        d.set_item("pulses", pulses.to_vec())?;
        Ok(d)
    }

    /// SVON.
    fn servo(&mut self, on: bool) -> PyResult<()> {
        self.c.servo(on).map_err(es_err)
    }

    /// HOLD.
    fn hold(&mut self, on: bool) -> PyResult<()> {
        self.c.hold(on).map_err(es_err)
    }

    /// A linear (or joint) move of the TCP to `pose` (mm, deg, base frame); waits until it ends
    /// unless `wait` is false.
    #[pyo3(signature = (pose, speed = 50.0, joint = false, wait = true))]
    fn move_to(
        &mut self,
        py: Python<'_>,
        pose: [f64; 6],
        speed: f64,
        joint: bool,
        wait: bool,
    ) -> PyResult<()> {
        let c = &mut self.c;
        py.detach(|| {
            c.move_to(&pose, speed, joint, 0)?;
            if wait {
                c.wait_idle(Duration::from_secs(600), Duration::from_millis(10))?;
            }
            Ok(())
        })
        .map_err(es_err)
    }

    /// START a job from its first line.
    fn start(&mut self, job: &str) -> PyResult<()> {
        self.c.start(job).map_err(es_err)
    }

    /// SAVEV of a D variable.
    fn read_d(&mut self, index: u16) -> PyResult<i32> {
        self.c.read_d(index).map_err(es_err)
    }

    /// LOADV of a D variable.
    fn write_d(&mut self, index: u16, value: i32) -> PyResult<()> {
        self.c.write_d(index, value).map_err(es_err)
    }
}

#[pyclass(name = "Emulator", module = "cellctl._native")]
pub struct PyEmulator {
    e: Option<Emulator>,
    robot_port: u16,
    file_port: u16,
    es_port: Option<u16>,
}

#[pymethods]
impl PyEmulator {
    #[new]
    #[pyo3(signature = (robot = "point", servo_on = false, teach = false, remote = true,
                        drop_pct = 0.0, duplicate_pct = 0.0, time_scale = 1.0, seed = 1,
                        protocol = "hses"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: &str,
        servo_on: bool,
        teach: bool,
        remote: bool,
        drop_pct: f64,
        duplicate_pct: f64,
        time_scale: f64,
        seed: u64,
        protocol: &str,
    ) -> PyResult<Self> {
        let es = match protocol {
            "hses" => false,
            "es" | "both" => true,
            other => {
                return Err(value_err(format!(
                    "protocol={other:?}: expected 'hses', 'es' or 'both'"
                )))
            }
        };
        if !(0.0..=100.0).contains(&drop_pct) || !(0.0..=100.0).contains(&duplicate_pct) {
            return Err(value_err(
                "drop_pct and duplicate_pct are percentages 0..=100",
            ));
        }
        if !(time_scale.is_finite() && time_scale > 0.0) {
            return Err(value_err(format!("time_scale={time_scale}: expected > 0")));
        }
        let model: Box<dyn RobotModel> = match robot {
            "point" => Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
            "hp6" => Box::new(ArmRobot::new(
                cadpath::hp6().map_err(|e| crate::Error::new_err(e.to_string()))?,
                [0.0; 6],
            )),
            other => {
                return Err(value_err(format!(
                    "robot={other:?}: expected 'point' or 'hp6'"
                )))
            }
        };
        let ctl = Controller::new(
            EmulatorConfig {
                servo: servo_on,
                teach,
                remote,
                ..EmulatorConfig::default()
            },
            model,
        );
        let mut sc = ServerConfig::loopback(0, 0);
        sc.faults = Faults {
            drop_pct,
            duplicate_pct,
            seed,
            ..Faults::default()
        };
        sc.time_scale = time_scale;
        if es {
            sc.es = Some(std::net::SocketAddr::from(([127, 0, 0, 1], 0)));
        }
        let e = Emulator::spawn(ctl, sc).map_err(|e| crate::Error::new_err(e.to_string()))?;
        Ok(PyEmulator {
            robot_port: e.robot_addr.port(),
            file_port: e.file_addr.port(),
            es_port: e.es_addr.map(|a| a.port()),
            e: Some(e),
        })
    }

    /// The robot-control port.
    #[getter]
    fn robot_port(&self) -> u16 {
        self.robot_port
    }

    /// The file-control port.
    #[getter]
    fn file_port(&self) -> u16 {
        self.file_port
    }

    /// The Ethernet Server port (`None` unless `protocol` is `'es'` or `'both'`).
    #[getter]
    fn es_port(&self) -> Option<u16> {
        self.es_port
    }

    /// An Ethernet Server client of this emulator.
    #[pyo3(signature = (timeout_ms = 2000, keep_alive = -1))]
    fn es_client(&self, timeout_ms: u64, keep_alive: i32) -> PyResult<PyEsClient> {
        let port = self.es_port.ok_or_else(|| {
            value_err("this emulator does not serve the Ethernet Server (protocol='hses')")
        })?;
        PyEsClient::new("127.0.0.1", port, timeout_ms, keep_alive)
    }

    /// A client connected to this emulator.
    #[pyo3(signature = (timeout_ms = 500, retries = 2))]
    fn client(&self, timeout_ms: u64, retries: u32) -> PyResult<PyClient> {
        PyClient::new(
            "127.0.0.1",
            self.robot_port,
            self.file_port,
            timeout_ms,
            retries,
        )
    }

    /// Stops the emulator.
    fn close(&mut self) {
        if let Some(e) = self.e.take() {
            e.shutdown();
        }
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &mut self,
        _t: Option<&Bound<'_, PyAny>>,
        _v: Option<&Bound<'_, PyAny>>,
        _tb: Option<&Bound<'_, PyAny>>,
    ) {
        self.close();
    }
}
