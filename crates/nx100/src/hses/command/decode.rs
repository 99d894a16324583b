//! Decoding a request family by family ([`Request::from_wire`](super::Request::from_wire)).

use super::*;

/// One request as it came off the wire, decoded family by family ([`Request::from_wire`]).
pub(super) struct Wire<'a> {
    pub(super) command: u16,
    pub(super) instance: u16,
    pub(super) attribute: u8,
    pub(super) service: u8,
    pub(super) d: &'a [u8],
}

impl Wire<'_> {
    /// `ok`, or the data-size error (missing data when there is none).
    pub(super) fn size(&self, expected: &'static str, ok: bool) -> Result<(), CodecError> {
        if ok {
            Ok(())
        } else if self.d.is_empty() {
            Err(CodecError::MissingData {
                command: self.command,
            })
        } else {
            Err(CodecError::PayloadSize {
                command: self.command,
                actual: self.d.len(),
                expected,
            })
        }
    }
    pub(super) fn unknown(&self) -> CodecError {
        CodecError::UnknownCommand {
            command: self.command,
            instance: self.instance,
            attribute: self.attribute,
            service: self.service,
        }
    }
    pub(super) fn bad_service(&self) -> CodecError {
        CodecError::Service {
            command: self.command,
            service: self.service,
        }
    }
    pub(super) fn bad_attribute(&self) -> CodecError {
        CodecError::Attribute {
            command: self.command,
            attribute: self.attribute,
        }
    }
    /// Data word `i` (call only after the size check).
    pub(super) fn word(&self, i: usize) -> u32 {
        let d = self.d;
        u32::from_le_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]])
    }
    /// Move requests: speed class and value in words 2 and 3 (call only after the size check).
    pub(super) fn speed(&self) -> Result<Speed, CodecError> {
        Speed::from_wire(self.word(2), self.word(3)).ok_or(CodecError::Field {
            field: "speed class",
            offset: 40,
            value: self.word(2),
            expected: "0 joint %, 1 V, 2 VR",
        })
    }
    pub(super) fn read(&self) -> bool {
        self.service == GET_ALL || self.service == GET_SINGLE
    }
    pub(super) fn write(&self) -> bool {
        self.service == SET_ALL || self.service == SET_SINGLE
    }

    pub(super) fn record_read(&self, record: Record) -> Result<Request, CodecError> {
        if !self.read() {
            return Err(self.bad_service());
        }
        // Whole-record reads use service 0x01 (attribute 0 or, leniently, any element the
        // record has); single reads 0x0E with attribute n.
        let element = if self.service == GET_ALL {
            0
        } else {
            self.attribute
        };
        if record.reply_size(self.attribute).is_none() {
            return Err(self.bad_attribute());
        }
        if !self.d.is_empty() {
            return Err(CodecError::PayloadSize {
                command: self.command,
                actual: self.d.len(),
                expected: "no data",
            });
        }
        Ok(Request::Read {
            record,
            instance: self.instance,
            element,
        })
    }

    pub(super) fn var_single(&self, var: Var) -> Result<Request, CodecError> {
        if var.is_record() {
            let max = (var.size() / 4) as u8;
            if self.attribute > max {
                return Err(self.bad_attribute());
            }
            if self.read() {
                return Ok(Request::ReadVar {
                    var,
                    index: self.instance,
                    element: if self.service == GET_ALL {
                        0
                    } else {
                        self.attribute
                    },
                });
            }
        } else {
            // §9 rule 8a: attribute 0 is accepted for scalars as well as 1.
            if self.attribute > 1 {
                return Err(self.bad_attribute());
            }
            if self.read() {
                return Ok(Request::ReadVar {
                    var,
                    index: self.instance,
                    element: 0,
                });
            }
        }
        if !self.write() {
            return Err(self.bad_service());
        }
        self.size("the variable's natural size", !self.d.is_empty())?;
        let value = Value::decode(var, self.d).ok_or(CodecError::PayloadSize {
            command: self.command,
            actual: self.d.len(),
            expected: "the variable's natural size",
        })?;
        Ok(Request::WriteVar {
            index: self.instance,
            value,
        })
    }

    pub(super) fn var_plural(&self, var: Var) -> Result<Request, CodecError> {
        if self.service != READ_PLURAL && self.service != WRITE_PLURAL {
            return Err(self.bad_service());
        }
        if self.attribute != 0 {
            return Err(self.bad_attribute());
        }
        let d = self.d;
        self.size("at least the 4-byte count", d.len() >= 4)?;
        let count = self.word(0) as usize;
        if check_plural(var, count).is_err() {
            return Err(CodecError::PayloadSize {
                command: self.command,
                actual: d.len(),
                expected: "a count within the 479-byte limit (and even for B and I/O)",
            });
        }
        if self.service == READ_PLURAL {
            self.size("4 bytes (the count)", d.len() == 4)?;
            return Ok(Request::ReadVars {
                var,
                first: self.instance,
                count: count as u32,
            });
        }
        self.size(
            "4 + count × element size",
            d.len() == 4 + count * var.size(),
        )?;
        let values = d[4..]
            .chunks_exact(var.size())
            .map(|c| Value::decode(var, c))
            .collect::<Option<Vec<_>>>()
            .ok_or(CodecError::PayloadSize {
                command: self.command,
                actual: d.len(),
                expected: "whole elements",
            })?;
        Ok(Request::WriteVars {
            first: self.instance,
            values,
        })
    }

    /// 0x82 reset/cancel, 0x83 HOLD/servo/HLOCK, 0x84 cycle, 0x85 message, 0x86 start.
    pub(super) fn system_control(&self) -> Result<Request, CodecError> {
        let (command, instance) = (self.command, self.instance);
        if !self.write() {
            return Err(self.bad_service());
        }
        if self.attribute > 1 {
            return Err(self.bad_attribute());
        }
        if command == 0x85 {
            self.size("up to 32 bytes", !self.d.is_empty() && self.d.len() <= 32)?;
            return Ok(Request::DisplayMessage(until_nul(self.d).to_vec()));
        }
        self.size("4 bytes", self.d.len() == 4)?;
        let v = self.word(0);
        let bad = |expected: &'static str| CodecError::Field {
            field: "command data",
            offset: 32,
            value: v,
            expected,
        };
        let flag = || match v {
            1 => Ok(true),
            2 => Ok(false),
            _ => Err(bad("1 (on) or 2 (off)")),
        };
        Ok(match (command, instance) {
            (0x82, 1) => Request::ResetAlarm,
            (0x82, 2) => Request::CancelError,
            (0x83, 1) => Request::Hold(flag()?),
            (0x83, 2) => Request::Servo(flag()?),
            (0x83, 3) => Request::HLock(flag()?),
            (0x84, 2) => Request::SelectCycle(match v {
                1 => Cycle::Step,
                2 => Cycle::OneCycle,
                3 => Cycle::Continuous,
                _ => return Err(bad("1 step, 2 one cycle, 3 continuous")),
            }),
            (0x86, 1) => Request::StartJob,
            _ => return Err(CodecError::Instance { command, instance }),
        })
    }

    pub(super) fn select_job(&self) -> Result<Request, CodecError> {
        if self.service != SET_ALL {
            return Err(self.bad_service());
        }
        // Real controllers answer a non-zero attribute with A002 (§3.2).
        if self.attribute != 0 {
            return Err(self.bad_attribute());
        }
        self.size("36 bytes (name[32], line)", self.d.len() == 36)?;
        Ok(Request::SelectJob {
            instance: self.instance,
            name: until_nul(&self.d[..32]).to_vec(),
            line: self.word(8),
        })
    }

    pub(super) fn move_cartesian(&self) -> Result<Request, CodecError> {
        if self.service != SET_ALL {
            return Err(self.bad_service());
        }
        if self.attribute > 1 {
            return Err(self.bad_attribute());
        }
        // The FS100 manual documents only the first 17 words: accept 68..=104 bytes,
        // the missing words taken as 0 (§9 rule 8).
        let n = self.d.len();
        self.size(
            "68 to 104 bytes, a multiple of 4",
            (68..=104).contains(&n) && n.is_multiple_of(4),
        )?;
        let speed = self.speed()?;
        let word = |i| self.word(i);
        Ok(Request::MoveCartesian(MoveCartesian {
            kind: self.instance,
            robot_group: word(0),
            speed,
            frame: word(4),
            xyz: [5, 6, 7].map(|i| Micrometres(word(i) as i32)),
            rxyz: [8, 9, 10].map(|i| TenThousandthDeg(word(i) as i32)),
            figure: word(13),
            extended_figure: word(14),
            tool: word(15),
            user_frame: word(16),
        }))
    }

    pub(super) fn move_pulse(&self) -> Result<Request, CodecError> {
        if self.service != SET_ALL {
            return Err(self.bad_service());
        }
        if self.attribute > 1 {
            return Err(self.bad_attribute());
        }
        self.size("88 bytes", self.d.len() == 88)?;
        let speed = self.speed()?;
        Ok(Request::MovePulse(MovePulse {
            kind: self.instance,
            robot_group: self.word(0),
            speed,
            axes: std::array::from_fn(|k| self.word(4 + k) as i32),
            tool: self.word(12),
        }))
    }
}
