//! INFORM `.JBI` jobs: a writer for relative, base-frame, rectangular pick-and-place jobs and a
//! lenient parser that reports errors with line and column (docs/jbi.md §9).
//!
//! (Longer than 600 lines: the writer, the validator and the parser of one format, kept side by
//! side so they read as one grammar.)

/// Which controller generation the job is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// NX100: names ≤ 8 characters, 8 RCONF fields (the form NX100-era job files carry).
    Nx100,
    /// DX100 and later: names ≤ 32 characters, 24 RCONF fields.
    Dx100,
}

/// A robot step position: rectangular in the job's frame, or (`pulse`) axis pulses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rectan {
    /// X Y Z (mm), Rx Ry Rz (degrees, fixed-axis X then Y then Z); or S L U R B T pulses.
    pub values: [f64; 6],
    /// The values are encoder pulses (`///POSTYPE PULSE`), not a rectangular pose.
    pub pulse: bool,
    /// Figure: flip, lower arm, rear, R ≥ 180°, T ≥ 180°, S ≥ 180° (0/1 each).
    pub rconf: [u8; 6],
    /// Tool number.
    pub tool: u8,
}

/// One instruction.
#[derive(Debug, Clone, PartialEq)]
pub enum Inst {
    /// `MOVJ C<pos> VJ=<pct> [PL=<n>]`.
    MovJ {
        /// Position index.
        pos: usize,
        /// Percent of maximum joint speed.
        vj_pct: f64,
        /// Position level.
        pl: Option<u8>,
    },
    /// `MOVL C<pos> V=<mm/s> [PL=<n>]`.
    MovL {
        /// Position index.
        pos: usize,
        /// TCP speed (mm/s).
        v_mm_s: f64,
        /// Position level.
        pl: Option<u8>,
    },
    /// `DOUT OT#(<n>) ON|OFF`.
    Dout {
        /// General output number.
        output: u16,
        /// State.
        on: bool,
    },
    /// `TIMER T=<s>`.
    Timer {
        /// Seconds.
        t_s: f64,
    },
    /// `'text`.
    Comment(String),
    /// Anything else, kept verbatim so a read-modify-write loses nothing.
    Other(String),
}

/// A job.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Job name (= file name without `.JBI`).
    pub name: String,
    /// `///DATE` value, `YYYY/MM/DD HH:MM`.
    pub date: String,
    /// `///COMM`, if any.
    pub comment: Option<String>,
    /// C positions, C00000 upwards.
    pub positions: Vec<Rectan>,
    /// Lines of the position section this model does not interpret — position variables (P, BP,
    /// EX) with their block headers, an `//ARGINFO` section — kept verbatim so a job read back
    /// loses nothing (docs/jbi.md §9.2, P6). Counts of P, BP and EX for `///NPOS`.
    pub kept: KeptPositions,
    /// Instructions between NOP and END.
    pub instructions: Vec<Inst>,
}

/// What the parser keeps of a position section without interpreting it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeptPositions {
    /// The lines, in file order.
    pub lines: Vec<String>,
    /// Robot, base and station position variables (the last three `///NPOS` counts).
    pub variables: [usize; 3],
}

/// A malformed or refused job: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
pub struct JbiError {
    /// File name.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

fn bad(file: &str, line: usize, column: usize, message: impl Into<String>) -> JbiError {
    JbiError {
        file: file.to_string(),
        line,
        column,
        message: message.into(),
    }
}

impl Job {
    /// Checks the generator rules that do not need a controller (G2, G5, G10, G11, G14).
    pub fn validate(&self, target: Target) -> Result<(), JbiError> {
        self.check(target, true)
    }

    /// The same rules as a controller's load check applies them to a file it is given: a
    /// position that no move uses, or that two moves share, is the generator's rule (G5), not a
    /// reason to refuse a job — files exported from controllers have both.
    pub fn validate_loaded(&self, target: Target) -> Result<(), JbiError> {
        self.check(target, false)
    }

    /// G2: 1–8 (NX100) or 1–32 characters of A-Z 0-9 - _.
    fn check_name(&self, target: Target, file: &str) -> Result<(), JbiError> {
        let max = if target == Target::Nx100 { 8 } else { 32 };
        let ok_char =
            |c: char| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '-' || c == '_';
        if self.name.is_empty() || self.name.len() > max || !self.name.chars().all(ok_char) {
            return Err(bad(
                file,
                2,
                8,
                format!(
                    "job name `{}`: expected 1-{max} characters of A-Z 0-9 - _",
                    self.name
                ),
            ));
        }
        Ok(())
    }

    fn check(&self, target: Target, one_move_per_position: bool) -> Result<(), JbiError> {
        let file = format!("{}.JBI", self.name);
        self.check_name(target, &file)?;
        if let Some(c) = &self.comment {
            if c.len() > 32 || !c.is_ascii() {
                return Err(bad(
                    &file,
                    0,
                    0,
                    "COMM: expected at most 32 ASCII characters",
                ));
            }
        }
        let mut used = vec![0usize; self.positions.len()];
        for (i, inst) in self.instructions.iter().enumerate() {
            match inst {
                Inst::MovJ { pos, vj_pct, pl } => {
                    if !(0.01..=100.0).contains(vj_pct) {
                        return Err(bad(
                            &file,
                            0,
                            0,
                            format!("instruction {i}: VJ={vj_pct}: expected 0.01-100.00"),
                        ));
                    }
                    check_pos(&file, i, *pos, &mut used, *pl)?;
                }
                Inst::MovL { pos, v_mm_s, pl } => {
                    if !(v_mm_s.is_finite() && *v_mm_s >= 0.1 && *v_mm_s <= 1500.0) {
                        return Err(bad(
                            &file,
                            0,
                            0,
                            format!("instruction {i}: V={v_mm_s}: expected 0.1-1500.0 mm/s"),
                        ));
                    }
                    check_pos(&file, i, *pos, &mut used, *pl)?;
                }
                Inst::Timer { t_s } => {
                    if !(0.01..=655.35).contains(t_s) {
                        return Err(bad(
                            &file,
                            0,
                            0,
                            format!("instruction {i}: TIMER T={t_s}: expected 0.01-655.35 s"),
                        ));
                    }
                }
                Inst::Dout { output, .. } => {
                    if *output == 0 {
                        return Err(bad(
                            &file,
                            0,
                            0,
                            format!("instruction {i}: OT#(0): outputs are numbered from 1"),
                        ));
                    }
                }
                Inst::Comment(c) => {
                    if c.len() > 32 || !c.is_ascii() {
                        return Err(bad(
                            &file,
                            0,
                            0,
                            format!("instruction {i}: comment longer than 32 ASCII characters"),
                        ));
                    }
                }
                Inst::Other(_) => {}
            }
        }
        if let Some(p) = used
            .iter()
            .position(|&n| n != 1)
            .filter(|_| one_move_per_position)
        {
            return Err(bad(
                &file,
                0,
                0,
                format!("C{p:05} is used by {} moves; expected exactly one", used[p]),
            ));
        }
        for (i, p) in self.positions.iter().enumerate() {
            if p.values.iter().any(|v| !v.is_finite()) {
                return Err(bad(&file, 0, 0, format!("C{i:05} has a non-finite value")));
            }
        }
        Ok(())
    }

    /// Writes the job (CR LF line ends) after [`Job::validate`].
    pub fn write(&self, target: Target) -> Result<String, JbiError> {
        self.validate(target)?;
        let mut l: Vec<String> = vec![
            "/JOB".into(),
            format!("//NAME {}", self.name),
            "//POS".into(),
        ];
        let [pv, bp, ex] = self.kept.variables;
        l.push(format!(
            "///NPOS {},0,0,{pv},{bp},{ex}",
            self.positions.len()
        ));
        let fields = if target == Target::Nx100 { 8 } else { 24 };
        let mut block: Option<(u8, [u8; 6], bool)> = None;
        for (i, p) in self.positions.iter().enumerate() {
            if p.pulse {
                if block.map(|b| (b.0, b.2)) != Some((p.tool, true)) {
                    l.push(format!("///TOOL {}", p.tool));
                    l.push("///POSTYPE PULSE".into());
                    l.push("///PULSE".into());
                    block = Some((p.tool, p.rconf, true));
                }
                let v = p.values.map(|x| x.round() as i64);
                l.push(format!(
                    "C{i:05}={},{},{},{},{},{}",
                    v[0], v[1], v[2], v[3], v[4], v[5]
                ));
                continue;
            }
            if block.map(|b| (b.0, b.2)) != Some((p.tool, false)) {
                l.push(format!("///TOOL {}", p.tool));
                l.push("///POSTYPE BASE".into());
                l.push("///RECTAN".into());
                block = None;
            }
            if block.map(|b| (b.0, b.1)) != Some((p.tool, p.rconf)) {
                let mut rc: Vec<String> = p.rconf.iter().map(|v| v.to_string()).collect();
                rc.resize(fields, "0".into());
                l.push(format!("///RCONF {}", rc.join(",")));
                block = Some((p.tool, p.rconf, false));
            }
            let v = &p.values;
            l.push(format!(
                "C{i:05}={:.3},{:.3},{:.3},{:.4},{:.4},{:.4}",
                v[0], v[1], v[2], v[3], v[4], v[5]
            ));
        }
        l.extend(self.kept.lines.iter().cloned());
        l.push("//INST".into());
        l.push(format!("///DATE {}", self.date));
        if let Some(c) = &self.comment {
            l.push(format!("///COMM {c}"));
        }
        l.push("///ATTR SC,RW,RJ".into());
        l.push("////FRAME BASE".into());
        l.push("///GROUP1 RB1".into());
        l.push("NOP".into());
        for inst in &self.instructions {
            l.push(match inst {
                Inst::MovJ { pos, vj_pct, pl } => {
                    format!("MOVJ C{pos:05} VJ={vj_pct:.2}{}", pl_tag(*pl))
                }
                Inst::MovL { pos, v_mm_s, pl } => {
                    format!("MOVL C{pos:05} V={v_mm_s:.1}{}", pl_tag(*pl))
                }
                Inst::Dout { output, on } => {
                    format!("DOUT OT#({output}) {}", if *on { "ON" } else { "OFF" })
                }
                Inst::Timer { t_s } => format!("TIMER T={t_s:.2}"),
                Inst::Comment(c) => format!("'{c}"),
                Inst::Other(s) => s.clone(),
            });
        }
        l.push("END".into());
        let mut s = l.join("\r\n");
        s.push_str("\r\n");
        Ok(s)
    }

    /// Parses a job; `file` names it in errors. Lenient as docs/jbi.md §9.2 asks: LF or CR LF,
    /// trailing spaces, `///FRAME` or `////FRAME`, RCONF with 5-24 fields, 2-4 decimals; unknown
    /// lines are kept verbatim; NPOS mismatches and missing NOP/END are reported.
    #[allow(
        clippy::too_many_lines,
        reason = "one pass over the sections of a job file, in file order"
    )]
    pub fn parse(text: &str, file: &str) -> Result<Job, JbiError> {
        let lines: Vec<&str> = text
            .split('\n')
            .map(|l| l.trim_end_matches(['\r', ' ', '\t']))
            .collect();
        let body: Vec<(usize, &str)> = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| !l.is_empty())
            .map(|(n, l)| (n + 1, *l))
            .collect();
        let mut cursor = 0usize;
        let end_line = lines.len();
        let next = |cursor: &mut usize, want: &str| -> Result<(usize, &str), JbiError> {
            let r = body.get(*cursor).copied().ok_or_else(|| {
                bad(
                    file,
                    end_line,
                    1,
                    format!("unexpected end of file; expected {want}"),
                )
            });
            *cursor += 1;
            r
        };
        let (n, l) = next(&mut cursor, "/JOB")?;
        if l != "/JOB" {
            return Err(bad(file, n, 1, format!("`{l}`: expected /JOB")));
        }
        let (n, l) = next(&mut cursor, "//NAME")?;
        let name = l
            .strip_prefix("//NAME ")
            .ok_or_else(|| bad(file, n, 1, "expected //NAME <name>"))?
            .trim()
            .to_string();
        let (n, l) = next(&mut cursor, "//POS")?;
        if l != "//POS" {
            return Err(bad(file, n, 1, format!("`{l}`: expected //POS")));
        }
        let (npos_line, l) = next(&mut cursor, "///NPOS")?;
        let npos: Vec<&str> = l
            .strip_prefix("///NPOS ")
            .ok_or_else(|| bad(file, npos_line, 1, "expected ///NPOS"))?
            .split(',')
            .collect();
        let declared: usize = npos
            .first()
            .and_then(|v| v.trim().parse().ok())
            .ok_or_else(|| bad(file, npos_line, 9, "NPOS: expected six counts"))?;
        let mut positions = Vec::new();
        let mut tool = 0u8;
        let mut rconf = [0u8; 6];
        let mut pulse = false;
        let mut kept = KeptPositions::default();
        // Block headers not yet followed by a C position: they belong to what follows them.
        let mut headers: Vec<String> = Vec::new();
        let mut arg_info = false;
        loop {
            let Some(&(_, l)) = body.get(cursor) else {
                return Err(bad(
                    file,
                    end_line,
                    1,
                    "unexpected end of file; expected //INST",
                ));
            };
            if l == "//INST" {
                cursor += 1;
                break;
            }
            let (n, l) = next(&mut cursor, "a position line")?;
            if arg_info || l == "//ARGINFO" {
                // The job's argument declarations (DX200 and later): kept as they are.
                arg_info = true;
                kept.lines.push(l.to_string());
                continue;
            }
            let variable = ["P", "BP", "EX"].iter().position(|k| {
                l.strip_prefix(k).is_some_and(|r| {
                    r.split_once('=').is_some_and(|(d, _)| {
                        !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit())
                    })
                })
            });
            if let Some(k) = variable {
                kept.lines.append(&mut headers);
                kept.lines.push(l.to_string());
                kept.variables[k] += 1;
                continue;
            }
            if l.starts_with("///") {
                headers.push(l.to_string());
            }
            if l.starts_with("///POSTYPE ") {
                pulse = l.trim_end() == "///POSTYPE PULSE";
            }
            if let Some(v) = l.strip_prefix("///TOOL ") {
                tool = v
                    .trim()
                    .parse()
                    .map_err(|_| bad(file, n, 9, format!("TOOL `{v}`: expected a number")))?;
            } else if let Some(v) = l.strip_prefix("///RCONF ") {
                let f: Vec<&str> = v.split(',').collect();
                if !(5..=24).contains(&f.len()) {
                    return Err(bad(
                        file,
                        n,
                        10,
                        format!("RCONF has {} fields; expected 5-24", f.len()),
                    ));
                }
                rconf = [0; 6];
                for (i, x) in f.iter().take(6).enumerate() {
                    rconf[i] = match x.trim() {
                        "0" => 0,
                        "1" => 1,
                        other => {
                            return Err(bad(
                                file,
                                n,
                                10,
                                format!("RCONF field {}: `{other}`; expected 0 or 1", i + 1),
                            ))
                        }
                    };
                }
            } else if l.starts_with("///") {
                // POSTYPE, RECTAN, USER and others: accepted (this parser reads base-frame RECTAN jobs)
            } else if let Some(rest) = l.strip_prefix('C') {
                headers.clear();
                let (idx, vals) = rest
                    .split_once('=')
                    .ok_or_else(|| bad(file, n, 1, "position line: expected C<nnnnn>=<values>"))?;
                let i: usize = idx.parse().map_err(|_| {
                    bad(file, n, 2, format!("position name C{idx}: expected digits"))
                })?;
                if i != positions.len() {
                    return Err(bad(
                        file,
                        n,
                        1,
                        format!(
                            "C{idx}: expected C{:05} (positions are contiguous from 0)",
                            positions.len()
                        ),
                    ));
                }
                let v: Vec<&str> = vals.split(',').collect();
                if v.len() != 6 {
                    let expected = if pulse {
                        "6 (S,L,U,R,B,T pulses)"
                    } else {
                        "6 (X,Y,Z,Rx,Ry,Rz)"
                    };
                    return Err(bad(
                        file,
                        n,
                        idx.len() + 3,
                        format!("{} values; expected {expected}", v.len()),
                    ));
                }
                let mut values = [0.0; 6];
                let mut col = idx.len() + 3;
                for (k, x) in v.iter().enumerate() {
                    values[k] = x
                        .trim()
                        .parse()
                        .ok()
                        .filter(|f: &f64| f.is_finite())
                        .ok_or_else(|| bad(file, n, col, format!("`{x}`: expected a number")))?;
                    col += x.len() + 1;
                }
                positions.push(Rectan {
                    values,
                    pulse,
                    rconf,
                    tool,
                });
            } else {
                return Err(bad(
                    file,
                    n,
                    1,
                    format!("`{l}` in //POS: expected a position or a /// line"),
                ));
            }
        }
        if positions.len() != declared {
            return Err(bad(
                file,
                npos_line,
                9,
                format!(
                    "NPOS declares {declared} C positions, the file has {}",
                    positions.len()
                ),
            ));
        }
        for (k, kind) in ["P", "BP", "EX"].iter().enumerate() {
            let declared: usize = npos
                .get(3 + k)
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or(0);
            if kept.variables[k] != declared {
                return Err(bad(
                    file,
                    npos_line,
                    9,
                    format!(
                        "NPOS declares {declared} {kind} variables, the file has {}",
                        kept.variables[k]
                    ),
                ));
            }
        }
        let mut date = String::new();
        let mut comment = None;
        let mut seen_nop = false;
        let mut seen_end = false;
        let mut instructions = Vec::new();
        for &(n, l) in &body[cursor..] {
            if seen_end {
                return Err(bad(file, n, 1, "text after END"));
            }
            if let Some(v) = l.strip_prefix("///DATE ") {
                date = v.to_string();
            } else if let Some(v) = l.strip_prefix("///COMM ") {
                comment = Some(v.to_string());
            } else if l.starts_with("///") {
            } else if l == "NOP" {
                seen_nop = true;
            } else if l == "END" {
                seen_end = true;
            } else if !seen_nop {
                return Err(bad(file, n, 1, format!("`{l}` before NOP")));
            } else {
                instructions.push(parse_inst(l, file, n, positions.len())?);
            }
        }
        if !seen_nop || !seen_end {
            return Err(bad(file, lines.len(), 1, "missing NOP or END"));
        }
        kept.lines.append(&mut headers);
        Ok(Job {
            name,
            date,
            comment,
            positions,
            kept,
            instructions,
        })
    }
}

fn pl_tag(pl: Option<u8>) -> String {
    pl.map_or(String::new(), |p| format!(" PL={p}"))
}

fn check_pos(
    file: &str,
    i: usize,
    pos: usize,
    used: &mut [usize],
    pl: Option<u8>,
) -> Result<(), JbiError> {
    if pl.is_some_and(|p| p > 8) {
        return Err(bad(
            file,
            0,
            0,
            format!("instruction {i}: PL: expected 0-8"),
        ));
    }
    match used.get_mut(pos) {
        Some(u) => {
            *u += 1;
            Ok(())
        }
        None => Err(bad(
            file,
            0,
            0,
            format!("instruction {i}: C{pos:05} does not exist"),
        )),
    }
}

fn parse_inst(l: &str, file: &str, n: usize, npos: usize) -> Result<Inst, JbiError> {
    if let Some(c) = l.strip_prefix('\'') {
        return Ok(Inst::Comment(c.to_string()));
    }
    let words: Vec<&str> = l.split_whitespace().collect();
    let tag = |prefix: &str| words.iter().find_map(|w| w.strip_prefix(prefix));
    let num = |prefix: &str, what: &str| -> Result<f64, JbiError> {
        let v = tag(prefix)
            .ok_or_else(|| bad(file, n, 1, format!("{what}: expected {prefix}<value>")))?;
        v.parse().map_err(|_| {
            bad(
                file,
                n,
                l.find(v).unwrap_or(0) + 1,
                format!("{prefix}`{v}`: expected a number"),
            )
        })
    };
    let pl = || -> Result<Option<u8>, JbiError> {
        tag("PL=")
            .map(|v| {
                v.parse()
                    .map_err(|_| bad(file, n, 1, format!("PL=`{v}`: expected 0-8")))
            })
            .transpose()
    };
    let pos = || -> Result<usize, JbiError> {
        let w = words.get(1).copied().unwrap_or("");
        let i: usize = w
            .strip_prefix('C')
            .and_then(|d| d.parse().ok())
            .ok_or_else(|| bad(file, n, 6, format!("`{w}`: expected C<nnnnn>")))?;
        if i >= npos {
            return Err(bad(file, n, 6, format!("{w} does not exist (NPOS {npos})")));
        }
        Ok(i)
    };
    // Operands given by variables (`T=LI005`, `VJ=I000`, `MOVJ P001`) are beyond this model: the
    // instruction is kept verbatim (§9.2, P6), as any other unknown one.
    let by_variable = |prefix: &str| {
        tag(prefix).is_some_and(|v| v.starts_with(|c: char| c.is_ascii_alphabetic()))
    };
    let target_is_c = words.get(1).is_some_and(|w| w.starts_with('C'));
    let kept = match words.first().copied() {
        Some("MOVJ") => by_variable("VJ=") || !target_is_c,
        Some("MOVL") => by_variable("V=") || !target_is_c,
        Some("TIMER") => by_variable("T="),
        _ => false,
    };
    if kept {
        return Ok(Inst::Other(l.to_string()));
    }
    Ok(match words.first().copied() {
        Some("MOVJ") => Inst::MovJ {
            pos: pos()?,
            vj_pct: num("VJ=", "MOVJ")?,
            pl: pl()?,
        },
        Some("MOVL") => Inst::MovL {
            pos: pos()?,
            v_mm_s: num("V=", "MOVL")?,
            pl: pl()?,
        },
        Some("TIMER") => Inst::Timer {
            t_s: num("T=", "TIMER")?,
        },
        Some("DOUT") if words.len() == 3 && words[1].starts_with("OT#(") => {
            let o = words[1].trim_start_matches("OT#(").trim_end_matches(')');
            Inst::Dout {
                output: o
                    .parse()
                    .map_err(|_| bad(file, n, 6, format!("OT#({o}): expected an output number")))?,
                on: match words[2] {
                    "ON" => true,
                    "OFF" => false,
                    w => {
                        return Err(bad(
                            file,
                            n,
                            l.len() - w.len() + 1,
                            format!("`{w}`: expected ON or OFF"),
                        ))
                    }
                },
            }
        }
        _ => Inst::Other(l.to_string()),
    })
}
