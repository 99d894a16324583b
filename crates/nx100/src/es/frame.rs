//! Lines, the start request, the banner and the command header (§3, §4).

use super::{clip, EsError, MAX_LINE};

/// Takes one line from the front of `buf`: up to LF, CR LF or a bare CR. A CR at the very end of
/// `buf` ends a line only when `at_end` (no more bytes can come to pair it with an LF). Returns
/// the line without its terminator and the bytes consumed, or `None` when no line is complete.
pub fn take_line(buf: &[u8], at_end: bool) -> Result<Option<(&str, usize)>, EsError> {
    if let Some(i) = buf.iter().position(|&b| b == b'\n' || b == b'\r') {
        let used = match buf[i] {
            b'\n' => i + 1,
            _ if i + 1 < buf.len() => {
                if buf[i + 1] == b'\n' {
                    i + 2
                } else {
                    i + 1
                }
            }
            _ if at_end => i + 1,
            // A CR at the end: an LF may still come to pair with it.
            _ => return Ok(None),
        };
        if i > MAX_LINE {
            return Err(EsError::LineTooLong { len: i });
        }
        let line = &buf[..i];
        if !line.is_ascii() {
            return Err(EsError::NotText);
        }
        let line = std::str::from_utf8(line).map_err(|_| EsError::NotText)?;
        return Ok(Some((line, used)));
    }
    if buf.len() > MAX_LINE {
        return Err(EsError::LineTooLong { len: buf.len() });
    }
    Ok(None)
}

/// The start request as parsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StartRequest {
    /// Commands the connection serves (`None`: one, then the server closes; −1: unlimited).
    pub keep_alive: Option<i32>,
}

/// `CONNECT Robot_access[ Keep-Alive:n]\r\n`, as a client sends it (hyphenated, §3).
pub fn start_request(keep_alive: Option<i32>) -> String {
    match keep_alive {
        Some(n) => format!("CONNECT Robot_access Keep-Alive:{n}\r\n"),
        None => "CONNECT Robot_access\r\n".to_string(),
    }
}

/// Parses a start request line, case-insensitively, with `Keep-Alive:n` or `KeepAlive:n`
/// (n = 2..32767 or −1; §3).
pub fn parse_start(line: &str) -> Result<StartRequest, EsError> {
    let bad = || EsError::BadStart { line: clip(line) };
    let words: Vec<&str> = line.split_whitespace().collect();
    match words.as_slice() {
        [c, r] if c.eq_ignore_ascii_case("CONNECT") && r.eq_ignore_ascii_case("Robot_access") => {
            Ok(StartRequest { keep_alive: None })
        }
        [c, r, k]
            if c.eq_ignore_ascii_case("CONNECT") && r.eq_ignore_ascii_case("Robot_access") =>
        {
            let (key, n) = k.split_once(':').ok_or_else(bad)?;
            let key = key.to_ascii_lowercase();
            if key != "keep-alive" && key != "keepalive" {
                return Err(bad());
            }
            let n: i32 = n.trim().parse().map_err(|_| bad())?;
            if n == -1 || (2..=32767).contains(&n) {
                Ok(StartRequest {
                    keep_alive: Some(n),
                })
            } else {
                Err(bad())
            }
        }
        _ => Err(bad()),
    }
}

/// A banner as parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Banner {
    /// The product letters (`NX`, `DX`, `YR`), when the banner names them.
    pub product: Option<String>,
    /// The Keep-Alive count the server granted, when it says one.
    pub keep_alive: Option<i32>,
}

/// `OK: <product> Information Server(<version>)[ Keep-Alive:<n>].\r\n` (§3).
pub fn banner(product: &str, version: &str, keep_alive: Option<i32>) -> String {
    match keep_alive {
        Some(n) => format!("OK: {product} Information Server({version}) Keep-Alive:{n}.\r\n"),
        None => format!("OK: {product} Information Server({version}).\r\n"),
    }
}

/// Parses a banner: any line that begins with `OK` (the variants differ in spacing and letters).
pub fn parse_banner(line: &str) -> Result<Banner, EsError> {
    let rest = line
        .strip_prefix("OK")
        .ok_or_else(|| EsError::BadBanner { line: clip(line) })?;
    let rest = rest.trim_start_matches(':').trim_start();
    let product = rest
        .split_whitespace()
        .next()
        .filter(|w| w.len() == 2 && w.bytes().all(|b| b.is_ascii_uppercase()))
        .map(str::to_string);
    let keep_alive = rest
        .to_ascii_lowercase()
        .split("keep-alive:")
        .nth(1)
        .and_then(|t| {
            let digits: String = t
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '-')
                .collect();
            digits.parse().ok()
        });
    Ok(Banner {
        product,
        keep_alive,
    })
}

/// A command header as parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// The command name, upper case.
    pub name: String,
    /// The declared size of the data line, its terminator included (0: no data line).
    pub size: usize,
}

/// Parses `HOSTCTRL_REQUEST <CMD> <size>`.
pub fn parse_header(line: &str) -> Result<Header, EsError> {
    let bad = || EsError::BadHeader { line: clip(line) };
    let mut words = line.split_ascii_whitespace();
    let (Some(h), Some(name), Some(size), None) =
        (words.next(), words.next(), words.next(), words.next())
    else {
        return Err(bad());
    };
    if h != "HOSTCTRL_REQUEST"
        || name.is_empty()
        || name.len() > 16
        || !name.bytes().all(|b| b.is_ascii_alphanumeric())
    {
        return Err(bad());
    }
    let size: usize = size.parse().map_err(|_| bad())?;
    if size > super::MAX_LINE {
        return Err(bad());
    }
    Ok(Header {
        name: name.to_ascii_uppercase(),
        size,
    })
}
