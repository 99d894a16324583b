//! The robot-control commands the emulated controller executes: variables, system control, jobs
//! and moves, with the preconditions of docs/hses.md §5.

use super::*;

impl Controller {
    pub(super) fn execute(&mut self, req: Request) -> Result<Vec<u8>, Refusal> {
        match req {
            Request::Read {
                record,
                instance,
                element,
            } => {
                let whole = self.record(record, instance)?;
                let range = record
                    .element_range(element)
                    .ok_or_else(|| refuse(code::ATTRIBUTE))?;
                Ok(whole[range].to_vec())
            }
            Request::ReadVar {
                var,
                index,
                element,
            } => {
                self.check_var_index(var, index, false)?;
                let mut d = Vec::new();
                self.get_var(var, index)
                    .encode(&mut d)
                    .map_err(|_| refuse(code::DATA_SIZE))?;
                if element > 0 {
                    let i = element as usize - 1;
                    d = d[4 * i..4 * i + 4].to_vec();
                }
                Ok(d)
            }
            Request::WriteVar { index, value } => {
                self.check_var_index(value.var(), index, true)?;
                self.write_check()?;
                self.set_var(index, value);
                Ok(Vec::new())
            }
            Request::ReadVars { var, first, count } => self.read_vars(var, first, count),
            Request::WriteVars { first, values } => self.write_vars(first, values),
            Request::ResetAlarm => {
                self.alarms.clear();
                Ok(Vec::new())
            }
            Request::CancelError => {
                self.error = false;
                Ok(Vec::new())
            }
            Request::Hold(on) => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                self.hold_command = on;
                if on {
                    self.halt();
                }
                Ok(Vec::new())
            }
            Request::Servo(on) => self.servo_request(on),
            Request::HLock(on) => {
                self.hlock = on;
                Ok(Vec::new())
            }
            Request::SelectCycle(c) => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                self.cycle = c;
                Ok(Vec::new())
            }
            Request::DisplayMessage(m) => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                self.message = m;
                Ok(Vec::new())
            }
            Request::StartJob => self.start_job(),
            Request::SelectJob {
                instance,
                name,
                line,
            } => self.select_job(instance, &name, line),
            Request::MoveCartesian(m) => self.move_cartesian(&m),
            Request::MovePulse(m) => self.move_pulse(&m),
        }
    }

    pub(super) fn read_vars(&self, var: Var, first: u16, count: u32) -> Result<Vec<u8>, Refusal> {
        let last = first as u32 + count - 1;
        if last > u16::MAX as u32 {
            return Err(self.instance_error());
        }
        let values: Vec<Value> = (first..=last as u16)
            .map(|i| {
                self.check_var_index(var, i, false)?;
                Ok(self.get_var(var, i))
            })
            .collect::<Result<_, Refusal>>()?;
        crate::hses::reply::encode_plural(&values).map_err(|_| refuse(code::DATA_SIZE))
    }

    pub(super) fn write_vars(
        &mut self,
        first: u16,
        values: Vec<Value>,
    ) -> Result<Vec<u8>, Refusal> {
        let n = values.len() as u32;
        if first as u32 + n - 1 > u16::MAX as u32 {
            return Err(self.instance_error());
        }
        for i in 0..n as u16 {
            self.check_var_index(values[0].var(), first + i, true)?;
        }
        self.write_check()?;
        for (i, v) in values.into_iter().enumerate() {
            self.set_var(first + i as u16, v);
        }
        // §4.8: the write reply is empty by default.
        Ok(Vec::new())
    }

    pub(super) fn servo_request(&mut self, on: bool) -> Result<Vec<u8>, Refusal> {
        if on {
            if !self.remote {
                return Err(refuse(code::NOT_REMOTE));
            }
            if self.cfg.estop {
                return Err(refuse(code::SERVO_CANNOT_ON));
            }
            if !self.alarms.is_empty() {
                return Err(refuse(code::ALARM));
            }
            self.servo = true;
        } else {
            self.servo = false;
            self.halt();
        }
        Ok(Vec::new())
    }

    pub(super) fn start_job(&mut self) -> Result<Vec<u8>, Refusal> {
        self.motion_preconditions()?;
        if self.running() {
            return Err(refuse(code::RUNNING));
        }
        let name = self
            .selected
            .clone()
            .ok_or_else(|| refuse(code::NO_JOB_SELECTED))?;
        match &mut self.run {
            Some(r) if r.name == name && r.paused => r.resume(),
            _ => {
                let text = self
                    .files
                    .get(&format!("{name}.JBI"))
                    .ok_or_else(|| refuse(code::NO_SUCH_JOB))?;
                let run = JobRun::new(&name, text).map_err(|_| refuse(code::NO_SUCH_JOB))?;
                self.run = Some(run);
            }
        }
        Ok(Vec::new())
    }

    pub(super) fn select_job(
        &mut self,
        instance: u16,
        name: &[u8],
        line: u32,
    ) -> Result<Vec<u8>, Refusal> {
        if instance != 1 && !(10..=25).contains(&instance) {
            return Err(self.instance_error());
        }
        if self.running() {
            return Err(refuse(code::RUNNING));
        }
        if !self.remote {
            return Err(refuse(code::NOT_REMOTE));
        }
        let ok_char = |c: &u8| c.is_ascii_alphanumeric() || *c == b'-' || *c == b'_';
        if name.is_empty() || !name.iter().all(ok_char) {
            return Err(refuse(code::BAD_JOB_NAME));
        }
        let upper = String::from_utf8_lossy(name).to_ascii_uppercase();
        if !self.files.contains_key(&format!("{upper}.JBI")) {
            return Err(refuse(code::NO_SUCH_JOB));
        }
        let _ = line; // jobs start from their first instruction; the line is accepted
        self.run = None;
        self.selected = Some(upper);
        Ok(Vec::new())
    }

    pub(super) fn move_cartesian(&mut self, m: &MoveCartesian) -> Result<Vec<u8>, Refusal> {
        self.motion_preconditions()?;
        self.move_checks(m.robot_group, m.speed)?;
        if !(16..=19).contains(&m.frame) {
            return Err(refuse(code::FRAME));
        }
        if m.frame != 16 {
            // Only the base frame is modelled: robot/user/tool frames are not taught.
            return Err(refuse(if m.frame == 18 {
                code::USER_FRAME
            } else {
                code::FRAME
            }));
        }
        if m.tool > 63 {
            return Err(refuse(code::TOOL));
        }
        let mut target: [f64; 6] = [
            m.xyz[0].mm(),
            m.xyz[1].mm(),
            m.xyz[2].mm(),
            m.rxyz[0].deg(),
            m.rxyz[1].deg(),
            m.rxyz[2].deg(),
        ];
        let tool = m.tool as u8;
        let kind = match m.kind {
            1 => MoveKind::Joint,
            2 => MoveKind::Linear,
            3 => {
                let here = tools::tcp_of(&self.cfg.tools, tool, &self.robot.cartesian());
                for i in 0..6 {
                    target[i] += here[i];
                }
                MoveKind::Linear
            }
            _ => return Err(self.instance_error()),
        };
        // The target is the TCP of tool `m.tool`: the flange goes to target · tool⁻¹.
        let flange = tools::flange_for(&self.cfg.tools, tool, &target);
        let r = self.start_motion(MoveSpec {
            kind,
            target: MoveTarget::Cartesian(flange),
            speed: m.speed,
            ramped: false,
        });
        if r.is_ok() {
            self.active_tool = tool;
        }
        r
    }

    pub(super) fn move_pulse(&mut self, m: &MovePulse) -> Result<Vec<u8>, Refusal> {
        self.motion_preconditions()?;
        self.move_checks(m.robot_group, m.speed)?;
        if m.tool > 63 {
            return Err(refuse(code::TOOL));
        }
        let kind = match m.kind {
            1 => MoveKind::Joint,
            2 => MoveKind::Linear,
            _ => return Err(self.instance_error()),
        };
        self.start_motion(MoveSpec {
            kind,
            target: MoveTarget::Pulse(m.axes),
            speed: m.speed,
            ramped: false,
        })
    }

    /// §5 for 0x86 and the moves, in the table's order.
    pub(super) fn motion_preconditions(&self) -> Result<(), Refusal> {
        if !self.remote {
            return Err(refuse(code::NOT_REMOTE));
        }
        if self.teach {
            return Err(refuse(code::MODE));
        }
        if !self.alarms.is_empty() || self.error {
            return Err(refuse(code::ALARM));
        }
        if let Some(h) = self.held() {
            return Err(refuse(h));
        }
        if !self.servo {
            return Err(refuse(code::SERVO_OFF));
        }
        Ok(())
    }

    pub(super) fn move_checks(&self, group: u32, speed: Speed) -> Result<(), Refusal> {
        if group != 1 {
            return Err(refuse(code::GROUP));
        }
        let (_, v) = speed.wire();
        if v == 0 {
            return Err(refuse(code::SPEED_NOT_SET));
        }
        if let Speed::JointHundredthPct(p) = speed {
            if p > 10_000 {
                return Err(refuse(code::SPEED));
            }
        }
        if self.cfg.refuse_move_while_moving && self.running() {
            return Err(refuse(code::RUNNING));
        }
        Ok(())
    }

    pub(super) fn start_motion(&mut self, m: MoveSpec) -> Result<Vec<u8>, Refusal> {
        // A move over HSES replaces a running job's motion: the job is dropped, as the pendant
        // would after a manual intervention.
        self.run = None;
        self.robot.start(&m).map_err(|e| match e {
            MotionError::Speed(_) => refuse(code::SPEED),
            _ => refuse(code::RANGE),
        })?;
        self.hses_motion = self.robot.moving();
        self.counters.moves += 1;
        Ok(Vec::new())
    }
}
