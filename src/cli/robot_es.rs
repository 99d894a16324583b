//! `cellctl robot --robot es://HOST[:PORT] …`: the same subcommands over the NX100's Ethernet
//! Server, where the protocol has them (no file transfer, no pulse-level reads of records).

use std::time::Duration;

use anyhow::{bail, Context};
use nx100::es::VarType;
use nx100::es_client::{EsClient, EsConfig, EMULATOR_PORT};
use serde_json::json;

use super::robot::{status_json, status_text, IoOp, OnOff, Out, RobotCmd, VarOp};

/// `(scheme, host, port)` of `hses://H[:P]`, `es://H[:P]` or a plain `H[:P]` (HSES).
pub(super) fn parse_url(url: &str) -> anyhow::Result<(&'static str, String, Option<u16>)> {
    let (scheme, rest) = match url.split_once("://") {
        Some(("es", r)) => ("es", r),
        Some(("hses", r)) => ("hses", r),
        Some((other, _)) => {
            bail!("--robot {url}: unknown scheme `{other}`; expected hses:// or es://")
        }
        None => ("hses", url),
    };
    let (host, port) = match rest.rsplit_once(':') {
        Some((h, p)) if !h.is_empty() => {
            let p: u16 = p
                .parse()
                .with_context(|| format!("--robot {url}: port `{p}` is not a number"))?;
            (h.to_string(), Some(p))
        }
        _ => (rest.to_string(), None),
    };
    if host.is_empty() {
        bail!("--robot {url}: no host");
    }
    Ok((scheme, host, port))
}

fn var_type(letter: &str) -> Option<VarType> {
    Some(match letter {
        "B" => VarType::B,
        "I" => VarType::I,
        "D" => VarType::D,
        "R" => VarType::R,
        "S" => VarType::S,
        _ => return None,
    })
}

fn parse_var(s: &str) -> anyhow::Result<(VarType, u16, String)> {
    let (var, n) = nx100::command::parse_var_name(s).map_err(anyhow::Error::msg)?;
    let letter = var.letter();
    let t = var_type(letter).with_context(|| {
        format!("variable `{s}`: the Ethernet Server reads and writes B, I, D, R and S here")
    })?;
    Ok((t, n, letter.to_string()))
}

fn wait(c: &mut EsClient) -> anyhow::Result<()> {
    if !c.wait_idle(Duration::from_secs(600), Duration::from_millis(20))? {
        bail!("motion still running after 600 s");
    }
    Ok(())
}

/// Runs one subcommand against the Ethernet Server at `host:port`.
pub(super) fn execute(
    host: &str,
    port: Option<u16>,
    timeout: Duration,
    cmd: RobotCmd,
    out: &Out,
) -> anyhow::Result<()> {
    let cfg = EsConfig {
        timeout: timeout.max(Duration::from_millis(200)),
        keep_alive: -1,
    };
    let mut c = EsClient::new(host, port.unwrap_or(EMULATOR_PORT), cfg)?;
    match cmd {
        RobotCmd::Status => {
            let s = c.status()?;
            out.emit(status_json(&s), || status_text(&s));
        }
        RobotCmd::Position => {
            let (p, tool) = c.position()?;
            let pulses = c.pulses()?;
            out.emit(
                json!({"xyz_mm": &p[..3], "rxyz_deg": &p[3..], "tool": tool, "pulses": pulses}),
                || {
                    format!(
                        "X {:.3} Y {:.3} Z {:.3} mm  Rx {:.4} Ry {:.4} Rz {:.4} deg  (tool {tool})\npulses {pulses:?}",
                        p[0], p[1], p[2], p[3], p[4], p[5]
                    )
                },
            );
        }
        RobotCmd::Servo { state } => {
            c.servo(matches!(state, OnOff::On))?;
            let s = c.status()?;
            out.emit(status_json(&s), || status_text(&s));
        }
        RobotCmd::Hold { state } => {
            c.hold(matches!(state, OnOff::On))?;
            let s = c.status()?;
            out.emit(status_json(&s), || status_text(&s));
        }
        RobotCmd::Reset => {
            c.reset()?;
            c.command(&nx100::es::Command::Cancel)?;
            let s = c.status()?;
            out.emit(status_json(&s), || status_text(&s));
        }
        RobotCmd::Alarms => {
            let a = c.alarms()?;
            out.emit(json!(a), || format!("alarms: {a:?}"));
        }
        RobotCmd::Var { op } => var(&mut c, op, out)?,
        RobotCmd::Io { op } => io(&mut c, op, out)?,
        RobotCmd::MoveCartesian {
            pose,
            speed,
            joint,
            incremental,
            no_wait,
        } => move_cartesian(&mut c, &pose, speed, (joint, incremental, no_wait), out)?,
        RobotCmd::Start { job, wait: w, .. } => {
            let stem = nx100::client::job_stem(&job);
            c.start(&stem)?;
            if w {
                wait(&mut c)?;
            }
            out.emit(json!({"job": stem, "finished": w}), || {
                format!("{stem} {}", if w { "finished" } else { "started" })
            });
        }
        RobotCmd::Bench { requests } => {
            if requests == 0 {
                bail!("bench --requests 0: expected at least 1");
            }
            let r = c.bench_status(requests)?;
            out.emit(
                json!({"requests": r.requests, "p50_us": r.p50_us, "p99_us": r.p99_us,
                       "max_us": r.max_us, "rate_per_s": r.rate_per_s, "reconnects": r.reconnects}),
                || format!("{} RSTATS round trips: p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; {:.0} commands/s ({} reconnects)",
                    r.requests, r.p50_us, r.p99_us, r.max_us, r.rate_per_s, r.reconnects),
            );
        }
        other => bail!(
            "{}: not available over the Ethernet Server (HSES only: files, upload, download, delete, pulse moves, cycle, job, info)",
            format!("{other:?}").split_whitespace().next().unwrap_or("this command")
        ),
    }
    Ok(())
}

fn var(c: &mut EsClient, op: VarOp, out: &Out) -> anyhow::Result<()> {
    match op {
        VarOp::Get { var, count } => {
            if count != 1 {
                bail!("var get --count: plural reads are HSES only");
            }
            let (t, n, letter) = parse_var(&var)?;
            let v = c.read_var(t, n)?;
            out.emit(json!({"var": var, "value": v}), || {
                format!("{letter}{n} = {v}")
            });
        }
        VarOp::Set { var, value } => {
            let (t, n, letter) = parse_var(&var)?;
            c.write_var(t, n, &value)?;
            out.emit(json!({"var": var, "value": value}), || {
                format!("{letter}{n} = {value}")
            });
        }
    };
    Ok(())
}

fn io(c: &mut EsClient, op: IoOp, out: &Out) -> anyhow::Result<()> {
    match op {
        IoOp::Get { byte } => {
            let v = c.read_io(byte)?;
            out.emit(json!({"byte": byte, "value": v}), || {
                format!("I/O byte {byte} = {v:#010b}")
            });
        }
        IoOp::Set { byte, value } => {
            c.write_io(byte, value)?;
            out.emit(json!({"byte": byte, "value": value}), || {
                format!("I/O byte {byte} = {value:#010b}")
            });
        }
    };
    Ok(())
}

fn move_cartesian(
    c: &mut EsClient,
    pose: &[f64],
    speed: f64,
    (joint, incremental, no_wait): (bool, bool, bool),
    out: &Out,
) -> anyhow::Result<()> {
    let p: [f64; 6] = std::array::from_fn(|i| pose[i]);
    if incremental {
        if joint {
            bail!("move-cartesian: --joint and --incremental cannot be combined");
        }
        c.move_incremental(&p, speed, 0)?;
    } else {
        c.move_to(&p, speed, joint, 0)?;
    }
    if !no_wait {
        wait(c)?;
    }
    let (now, _) = c.position()?;
    out.emit(json!({"xyz_mm": &now[..3], "rxyz_deg": &now[3..]}), || {
        format!(
            "at X {:.3} Y {:.3} Z {:.3} mm  Rx {:.4} Ry {:.4} Rz {:.4} deg",
            now[0], now[1], now[2], now[3], now[4], now[5]
        )
    });
    Ok(())
}
