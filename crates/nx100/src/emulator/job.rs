//! Jobs in the emulator: the load check (jbi.md §9.3, rules G2-G10) and execution of the subset
//! MOVJ / MOVL / TIMER / DOUT / WAIT / END.

use std::collections::HashMap;

use crate::jbi::{Inst, Job, Target};

use super::robot::{MoveKind, MoveSpec, MoveTarget, RobotModel};
use super::{general_input_byte, general_output_byte, Family, ALARM_MOTION, ALARM_UNSUPPORTED};
use crate::hses::command::Cycle;
use crate::hses::units::Speed;

/// The controller code for a job-file fault, from the parser's or validator's message (jbi.md
/// §9.1). The exact code a real controller picks for a file with several faults is unknown.
fn code_for(message: &str) -> u16 {
    let m = message.to_ascii_lowercase();
    if m.contains("job name") || m.contains("//name") && m.contains("file") {
        0x4190
    } else if m.contains("nop") || m.contains("end") && !m.contains("expected") {
        0x5130
    } else if m.contains("npos") {
        0x5180
    } else if m.contains("does not exist") {
        0x4130
    } else if m.contains("rconf") || m.contains("c0") || m.contains("position") {
        0x5120
    } else if m.contains("vj=") || m.contains("v=") || m.contains("t=") || m.contains("ot#") {
        0x5200
    } else if m.contains("comm") {
        0x5340
    } else if m.contains("/job") || m.contains("//pos") || m.contains("//inst") {
        0x5390
    } else {
        0x5110
    }
}

/// Checks a job file as the controller does on load: ASCII (5170), parse and the generator rules
/// (G2-G10), and the name matching the file name (4190). `Err((code, why))`.
pub fn load_check(file_name: &str, text: &[u8], family: Family) -> Result<(), (u16, String)> {
    let Some(stem) = file_name
        .to_ascii_uppercase()
        .strip_suffix(".JBI")
        .map(str::to_string)
    else {
        // Other files (.DAT, .CND …) are stored as they are.
        return Ok(());
    };
    if !text.is_ascii() {
        return Err((0x5170, format!("{file_name}: not ASCII")));
    }
    let s = std::str::from_utf8(text).map_err(|_| (0x5170, format!("{file_name}: not ASCII")))?;
    let job = Job::parse(s, file_name).map_err(|e| {
        let m = e.to_string();
        (code_for(&m), m)
    })?;
    if !job.name.eq_ignore_ascii_case(&stem) {
        return Err((
            0x4190,
            format!(
                "{file_name}: //NAME {} differs from the file name",
                job.name
            ),
        ));
    }
    let target = match family {
        Family::Dx100 | Family::Dx200 => Target::Dx100,
    };
    job.validate_loaded(target).map_err(|e| {
        let m = e.to_string();
        (code_for(&m), m)
    })
}

/// What one tick of a job did.
pub(crate) enum Outcome {
    Continue,
    Finished,
    Alarm { code: u32, line: u32, text: String },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// About to execute the instruction at `pc`.
    Ready,
    /// Waiting for the robot to stop.
    Moving,
    /// Waiting for time to pass.
    Timer { left_s: f64 },
    /// Waiting for a signal, with an optional timeout.
    Wait {
        byte: u16,
        bit: u8,
        on: bool,
        left_s: Option<f64>,
    },
}

/// A job being executed.
pub struct JobRun {
    /// Job name (without `.JBI`).
    pub name: String,
    job: Job,
    pc: usize,
    phase: Phase,
    /// Paused by hold, servo off, alarm or step mode; START resumes.
    pub paused: bool,
    steps: u32,
}

fn parse_wait(text: &str) -> Option<(u16, u8, bool, Option<f64>)> {
    // WAIT IN#(n)=ON|OFF [T=s]   or   WAIT OT#(n)=ON|OFF [T=s]
    let rest = text.trim().strip_prefix("WAIT ")?.trim();
    let (kind, rest) = if let Some(r) = rest.strip_prefix("IN#(") {
        (true, r)
    } else {
        (false, rest.strip_prefix("OT#(")?)
    };
    let (n, rest) = rest.split_once(')')?;
    let n: u16 = n.trim().parse().ok().filter(|n| *n >= 1)?;
    let rest = rest.trim().strip_prefix('=')?.trim();
    let (state, rest) = rest.split_once(' ').unwrap_or((rest, ""));
    let on = match state {
        "ON" => true,
        "OFF" => false,
        _ => return None,
    };
    let t = match rest.trim() {
        "" => None,
        r => Some(r.strip_prefix("T=")?.parse::<f64>().ok()?),
    };
    let (byte, bit) = if kind {
        general_input_byte(n)
    } else {
        general_output_byte(n)
    };
    Some((byte, bit, on, t))
}

impl JobRun {
    /// Parses `text` for execution.
    pub fn new(name: &str, text: &[u8]) -> Result<JobRun, String> {
        let s = std::str::from_utf8(text).map_err(|e| e.to_string())?;
        let job = Job::parse(s, &format!("{name}.JBI")).map_err(|e| e.to_string())?;
        Ok(JobRun {
            name: name.to_string(),
            job,
            pc: 0,
            phase: Phase::Ready,
            paused: false,
            steps: 0,
        })
    }

    /// Line number of the current instruction (NOP is line 0).
    pub fn line(&self) -> u32 {
        self.pc as u32 + 1
    }

    /// Motion steps executed.
    pub fn step(&self) -> u32 {
        self.steps
    }

    pub(crate) fn pause(&mut self) {
        self.paused = true;
        if self.phase == Phase::Moving {
            // The interrupted move is executed again from where the robot stopped.
            self.phase = Phase::Ready;
        }
    }

    pub(crate) fn resume(&mut self) {
        self.paused = false;
    }

    /// Runs until an instruction blocks (at most 64 instructions per tick).
    #[allow(
        clippy::too_many_lines,
        reason = "the INFORM interpreter: one arm per instruction the emulator runs"
    )]
    pub(crate) fn tick(
        &mut self,
        dt_s: f64,
        robot: &mut dyn RobotModel,
        io: &mut HashMap<u16, u8>,
        cycle: Cycle,
        (tools, active_tool): (&std::collections::BTreeMap<u8, [f64; 6]>, &mut u8),
    ) -> Outcome {
        let mut time_left = dt_s;
        for _ in 0..64 {
            if self.pc >= self.job.instructions.len() {
                // END.
                if cycle == Cycle::Continuous {
                    self.pc = 0;
                    self.phase = Phase::Ready;
                    return Outcome::Continue;
                }
                return Outcome::Finished;
            }
            let line = self.line();
            match self.phase {
                Phase::Moving => {
                    if robot.moving() {
                        return Outcome::Continue;
                    }
                    self.steps += 1;
                    self.pc += 1;
                    self.phase = Phase::Ready;
                    if cycle == Cycle::Step {
                        self.paused = true;
                        return Outcome::Continue;
                    }
                    continue;
                }
                Phase::Timer { left_s } => {
                    let left = left_s - time_left;
                    time_left = 0.0;
                    if left > 1e-12 {
                        self.phase = Phase::Timer { left_s: left };
                        return Outcome::Continue;
                    }
                    self.pc += 1;
                    self.phase = Phase::Ready;
                    continue;
                }
                Phase::Wait {
                    byte,
                    bit,
                    on,
                    left_s,
                } => {
                    let v = io.get(&byte).copied().unwrap_or(0) & (1 << bit) != 0;
                    let timed_out = left_s.is_some_and(|l| l - time_left <= 0.0);
                    if v == on || timed_out {
                        self.pc += 1;
                        self.phase = Phase::Ready;
                        continue;
                    }
                    self.phase = Phase::Wait {
                        byte,
                        bit,
                        on,
                        left_s: left_s.map(|l| l - time_left),
                    };
                    return Outcome::Continue;
                }
                Phase::Ready => {}
            }
            let inst = self.job.instructions[self.pc].clone();
            match inst {
                Inst::MovJ { pos, vj_pct, .. }
                | Inst::MovL {
                    pos,
                    v_mm_s: vj_pct,
                    ..
                } => {
                    let Some(p) = self.job.positions.get(pos) else {
                        return Outcome::Alarm {
                            code: ALARM_MOTION,
                            line,
                            text: format!("C{pos:05} DOES NOT EXIST"),
                        };
                    };
                    let (kind, speed) = if matches!(inst, Inst::MovJ { .. }) {
                        (MoveKind::Joint, Speed::joint_pct(vj_pct))
                    } else {
                        (MoveKind::Linear, Speed::linear_mm_s(vj_pct))
                    };
                    let target = if p.pulse {
                        let mut axes = [0i32; 8];
                        for (a, v) in axes.iter_mut().zip(p.values) {
                            *a = v.round() as i32;
                        }
                        MoveTarget::Pulse(axes)
                    } else {
                        // The position is the TCP of the job's tool.
                        *active_tool = p.tool;
                        MoveTarget::Cartesian(super::tools::flange_for(tools, p.tool, &p.values))
                    };
                    let spec = MoveSpec {
                        kind,
                        target,
                        speed,
                        ramped: true,
                    };
                    if let Err(e) = robot.start(&spec) {
                        return Outcome::Alarm {
                            code: ALARM_MOTION,
                            line,
                            text: e.to_string(),
                        };
                    }
                    self.phase = Phase::Moving;
                    return Outcome::Continue;
                }
                Inst::Timer { t_s } => {
                    self.phase = Phase::Timer { left_s: t_s };
                }
                Inst::Dout { output, on } => {
                    let (byte, bit) = general_output_byte(output.max(1));
                    let v = io.entry(byte).or_insert(0);
                    if on {
                        *v |= 1 << bit;
                    } else {
                        *v &= !(1 << bit);
                    }
                    robot.io_changed(byte, *v);
                    self.pc += 1;
                }
                Inst::Comment(_) => self.pc += 1,
                Inst::Other(text) => {
                    let t = text.trim();
                    if t == "NOP" || t.starts_with('*') {
                        self.pc += 1;
                    } else if let Some((byte, bit, on, left)) = parse_wait(t) {
                        self.phase = Phase::Wait {
                            byte,
                            bit,
                            on,
                            left_s: left,
                        };
                    } else {
                        return Outcome::Alarm {
                            code: ALARM_UNSUPPORTED,
                            line,
                            text: format!(
                                "UNSUPPORTED: {}",
                                t.chars().take(20).collect::<String>()
                            ),
                        };
                    }
                }
            }
        }
        Outcome::Continue
    }
}

impl std::fmt::Debug for JobRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobRun")
            .field("name", &self.name)
            .field("pc", &self.pc)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wait_lines_parse() {
        assert_eq!(parse_wait("WAIT IN#(1)=ON"), Some((1, 0, true, None)));
        assert_eq!(
            parse_wait("WAIT OT#(10)=OFF T=1.50"),
            Some((1002, 1, false, Some(1.5)))
        );
        assert_eq!(parse_wait("WAIT IN#(0)=ON"), None);
        assert_eq!(parse_wait("WAIT IN#(1)=MAYBE"), None);
    }
}
