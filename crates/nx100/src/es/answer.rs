//! Answers (§4 step 2, §5): `OK: <CMD>` and `NG: …` to a header, then data (ending in CR),
//! `0000` or `ERROR: <text>(xxxx).` (ending in CR LF).

use super::{clip, EsError, MAX_LINE};

/// One answer of the server.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Answer {
    /// `OK: <CMD>`: the header was accepted.
    Ok(String),
    /// `NG: <message>`: refused; the server closes the connection.
    Ng(String),
    /// `0000`: done, no data.
    Done,
    /// `ERROR: <text>(xxxx).`: refused with an interpreter message.
    Error {
        /// The text before the number.
        text: String,
        /// The interpreter-message number, when the answer has one.
        code: Option<u16>,
    },
    /// Data: a comma-separated list (a read's answer).
    Data(String),
}

/// Answers framed by their first bytes (§5): these end in CR LF, the rest (data) in CR.
const CRLF_FORMS: [&str; 4] = ["0000", "ERROR", "OK", "NG:"];

impl Answer {
    /// The bytes the server sends.
    pub fn encode(&self) -> String {
        match self {
            Answer::Ok(cmd) => format!("OK: {cmd}\r\n"),
            Answer::Ng(m) => format!("NG: {m}\r\n"),
            Answer::Done => "0000\r\n".into(),
            Answer::Error {
                text,
                code: Some(c),
            } => format!("ERROR: {text}({c:04}).\r\n"),
            Answer::Error { text, code: None } => format!("ERROR: {text}.\r\n"),
            Answer::Data(d) => format!("{d}\r"),
        }
    }

    /// The `ERROR` answer a controller gives when `command` fails with interpreter message
    /// `code` (`ERROR: START is not successful(4040).`).
    pub fn not_successful(command: &str, code: u16) -> Answer {
        Answer::Error {
            text: format!("{command} is not successful"),
            code: Some(code),
        }
    }

    /// A data answer's fields as numbers (spaces after commas tolerated, §5); `None` for other
    /// answers or a field that is not a number.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        let Answer::Data(d) = self else {
            return None;
        };
        d.split(',')
            .map(|f| f.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect()
    }

    fn parse_line(line: &str) -> Result<Answer, EsError> {
        let bad = || EsError::BadAnswer { text: clip(line) };
        if line == "0000" {
            return Ok(Answer::Done);
        }
        if let Some(rest) = line.strip_prefix("NG:") {
            return Ok(Answer::Ng(rest.trim().to_string()));
        }
        if let Some(rest) = line.strip_prefix("OK") {
            let name = rest.trim_start_matches(':').trim();
            if name.is_empty() {
                return Err(bad());
            }
            return Ok(Answer::Ok(name.to_string()));
        }
        if let Some(rest) = line.strip_prefix("ERROR") {
            let body = rest.trim_start_matches(':').trim().trim_end_matches('.');
            // `…(xxxx)` at the end carries the interpreter message.
            if let Some(open) = body.rfind('(') {
                if let Some(num) = body[open + 1..].strip_suffix(')') {
                    if let Ok(code) = num.trim().parse::<u16>() {
                        return Ok(Answer::Error {
                            text: body[..open].trim().to_string(),
                            code: Some(code),
                        });
                    }
                }
            }
            return Ok(Answer::Error {
                text: body.to_string(),
                code: None,
            });
        }
        Err(bad())
    }
}

/// Takes one answer from the front of `buf` (leading line feeds are skipped). `at_end`: no more
/// bytes will come, so a final CR ends the answer. Returns the answer and the bytes consumed, or
/// `None` when it is not complete yet.
pub fn take_answer(buf: &[u8], at_end: bool) -> Result<Option<(Answer, usize)>, EsError> {
    let skip = buf.iter().take_while(|&&b| b == b'\n').count();
    let b = &buf[skip..];
    if b.is_empty() {
        return Ok(None);
    }
    let crlf_form = CRLF_FORMS.iter().any(|f| b.starts_with(f.as_bytes()));
    // Too short to tell which form it is (a data answer could start like a prefix).
    let undecided = !crlf_form
        && CRLF_FORMS
            .iter()
            .any(|f| f.len() > b.len() && f.as_bytes().starts_with(b));
    if undecided && !at_end {
        return Ok(None);
    }
    let end = if crlf_form {
        // To LF (CR LF, or a bare LF from a lenient server); a bare CR at the very end when
        // nothing more comes.
        match b.iter().position(|&c| c == b'\n') {
            Some(i) => Some((i, i + 1)),
            None if at_end => Some((b.len(), b.len())),
            None => None,
        }
    } else {
        b.iter().position(|&c| c == b'\r').map(|i| (i, i + 1))
    };
    let Some((stop, used)) = end else {
        if b.len() > MAX_LINE {
            return Err(EsError::LineTooLong { len: b.len() });
        }
        return Ok(None);
    };
    if stop > MAX_LINE {
        return Err(EsError::LineTooLong { len: stop });
    }
    let line = std::str::from_utf8(&b[..stop]).map_err(|_| EsError::NotText)?;
    let line = line.trim_end_matches('\r');
    if !line.is_ascii() {
        return Err(EsError::NotText);
    }
    let answer = if crlf_form {
        Answer::parse_line(line)?
    } else {
        Answer::Data(line.to_string())
    };
    Ok(Some((answer, skip + used)))
}
