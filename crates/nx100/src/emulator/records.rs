//! The status records the emulated controller reports (docs/hses.md §4.2–§4.4, §4.10).

use super::*;

pub(super) fn clock_text(unix_s: u64) -> String {
    // Civil date from days since 1970-01-01 (proleptic Gregorian).
    let days = (unix_s / 86_400) as i64;
    let sod = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}/{m:02}/{d:02} {:02}:{:02}",
        sod / 3600,
        sod % 3600 / 60
    )
}

pub(super) fn elapsed_text(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{:06}:{:02}'{:02}", s / 3600, s % 3600 / 60, s % 60)
}

impl Controller {
    #[allow(
        clippy::too_many_lines,
        reason = "one short arm per status record of the reference, read as one table"
    )]
    pub(super) fn record(&self, record: Record, instance: u16) -> Result<Vec<u8>, Refusal> {
        let eight = |w: [i32; 8]| -> Vec<u8> { w.iter().flat_map(|v| v.to_le_bytes()).collect() };
        let group_ok = |i: u16| i == 1 || i == 101;
        Ok(match record {
            Record::Alarm | Record::AlarmDetailed => {
                if !(1..=4).contains(&instance) {
                    return Err(self.instance_error());
                }
                self.alarm_record(record, self.alarms.get(instance as usize - 1))
            }
            Record::AlarmHistory | Record::AlarmHistoryDetailed => {
                let slot = match instance {
                    1..=100 => Some(instance as usize - 1),
                    1001..=1100 | 2001..=2100 | 3001..=3100 | 4001..=4100 => None,
                    _ => return Err(self.instance_error()),
                };
                // Emulator alarms are all "major" (1-100); the other histories are empty.
                self.alarm_record(record, slot.and_then(|s| self.history.get(s)))
            }
            Record::Status => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                self.status().encode()
            }
            Record::ExecutingJob => {
                if !(1..=16).contains(&instance) {
                    return Err(self.instance_error());
                }
                let job = match (&self.run, instance) {
                    (Some(r), 1) => ExecutingJob {
                        name: r.name.clone(),
                        line: r.line(),
                        step: r.step(),
                        speed_override: 10_000,
                    },
                    (None, 1) => ExecutingJob {
                        name: self.selected.clone().unwrap_or_default(),
                        line: 0,
                        step: 0,
                        speed_override: 10_000,
                    },
                    _ => ExecutingJob {
                        name: String::new(),
                        line: 0,
                        step: 0,
                        speed_override: 10_000,
                    },
                };
                job.encode()
            }
            Record::AxisConfig => {
                if !group_ok(instance) {
                    return Err(self.instance_error());
                }
                self.robot
                    .axis_names(instance == 101)
                    .iter()
                    .flat_map(|n| field(n.as_bytes(), 4))
                    .collect()
            }
            Record::Position => {
                if !group_ok(instance) {
                    return Err(self.instance_error());
                }
                let mut d = Vec::with_capacity(52);
                let p = if instance == 1 {
                    crate::hses::command::Position {
                        axes: self.robot.pulses(),
                        ..Default::default()
                    }
                } else {
                    let t = self.active_tool;
                    let c = tools::tcp_of(&self.cfg.tools, t, &self.robot.cartesian());
                    crate::hses::command::Position::base_mm_deg(
                        [c[0], c[1], c[2]],
                        [c[3], c[4], c[5]],
                        u32::from(t),
                    )
                    .unwrap_or_default()
                };
                Value::P(p)
                    .encode(&mut d)
                    .map_err(|_| refuse(code::DATA_SIZE))?;
                d
            }
            Record::PositionError | Record::Torque => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                // The kinematic model tracks its command exactly and has no dynamics: zeros.
                eight([0; 8])
            }
            Record::EncoderTemperature => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                // A constant nominal temperature; the emulator has no thermal model.
                eight([30, 30, 30, 30, 30, 30, 0, 0])
            }
            Record::RegenerativePower => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                vec![0; 104]
            }
            Record::ConverterTemperature => {
                if !(1..=8).contains(&instance) {
                    return Err(self.instance_error());
                }
                let mut d = 30i32.to_le_bytes().to_vec();
                d.resize(24, 0);
                d
            }
            Record::ManagementTime => {
                let elapsed = match instance {
                    1 => self.now_s,
                    10 | 11 => self.servo_on_s,
                    110 | 111 => self.playback_s,
                    210 | 211 => self.moving_s,
                    _ => return Err(self.instance_error()),
                };
                ManagementTime {
                    start: clock_text(self.cfg.start_unix_s),
                    elapsed: elapsed_text(elapsed),
                }
                .encode()
            }
            Record::SystemInfo => {
                let (version, model) = match instance {
                    11 => ("CELLCTL-EMU 0.1", "EMULATED-R1"),
                    101 => ("CELLCTL-EMU 0.1", "HANDLING"),
                    _ => return Err(self.instance_error()),
                };
                SystemInfo {
                    version: version.into(),
                    model: model.into(),
                    parameter_version: "1.0".into(),
                }
                .encode()
            }
        })
    }

    pub(super) fn alarm_record(&self, record: Record, a: Option<&Alarm>) -> Vec<u8> {
        let a = a.cloned().unwrap_or(Alarm {
            code: 0,
            data: 0,
            data_type: 0,
            time: String::new(),
            name: String::new(),
        });
        if matches!(record, Record::AlarmDetailed | Record::AlarmHistoryDetailed) {
            AlarmDetailed {
                alarm: a,
                sub_info: String::new(),
                sub_string: String::new(),
                reverse: String::new(),
            }
            .encode()
        } else {
            a.encode()
        }
    }
}
