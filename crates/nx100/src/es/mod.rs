//! The NX100's own remote interface: the "Ethernet Server" text protocol over TCP
//! (`docs/nx100-ethernet-server.md`, cited here as §n). The codec is socket-free: `frame`
//! (lines, the start request, the banner, the command header), `command` (typed commands to
//! bytes and back) and `answer` (the server's answers) turn typed commands into bytes and bytes
//! into typed commands and answers; nothing in them panics on any input. [`session`] is one
//! connection's exchange as a socket-free state machine, and `client` (feature `client`) the
//! blocking client around it; the emulator owns its own sockets.
//!
//! The exchange (§3, §4): the start request `CONNECT Robot_access[ Keep-Alive:n]` and the banner
//! `OK: NX Information Server(…)`, then per command `HOSTCTRL_REQUEST <CMD> <size>` → `OK: <CMD>`
//! (or `NG: …` and a close) → the data line `<fields>\r` when size > 0 → the answer (§5): data
//! ending in CR, `0000` or `ERROR: …(xxxx).` ending in CR LF.

mod answer;
#[cfg(feature = "client")]
pub mod client;
mod command;
mod frame;
pub mod session;

pub use answer::{take_answer, Answer};
pub use command::{Command, CycleMode, MoveTarget, VarType};
pub use frame::{
    banner, parse_banner, parse_header, parse_start, start_request, take_line, Banner, Header,
    StartRequest,
};

/// Longest line either side accepts (§9 rule 4).
pub const MAX_LINE: usize = 1024;

/// What is wrong with a line, a command's data or an answer. Errors in a known command's data
/// carry the interpreter-message number the controller answers with (§9 rule 4).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EsError {
    /// A line longer than [`MAX_LINE`].
    #[error("line of {len} bytes: longer than {MAX_LINE}")]
    LineTooLong {
        /// Its length so far.
        len: usize,
    },
    /// A line that is not text.
    #[error("line is not ASCII text")]
    NotText,
    /// Not the start request.
    #[error("`{line}`: expected `CONNECT Robot_access[ Keep-Alive:n]`")]
    BadStart {
        /// The line (truncated).
        line: String,
    },
    /// Not a banner.
    #[error("`{line}`: expected a banner starting with `OK`")]
    BadBanner {
        /// The line (truncated).
        line: String,
    },
    /// Not a `HOSTCTRL_REQUEST <CMD> <size>` line.
    #[error("`{line}`: expected `HOSTCTRL_REQUEST <CMD> <size>`")]
    BadHeader {
        /// The line (truncated).
        line: String,
    },
    /// A command name the protocol does not have.
    #[error("unknown command `{name}`")]
    UnknownCommand {
        /// The name.
        name: String,
    },
    /// Wrong number of fields (interpreter message 1011).
    #[error("{command}: {got} fields; expected {expected}")]
    FieldCount {
        /// The command.
        command: &'static str,
        /// Fields given.
        got: usize,
        /// What is expected.
        expected: &'static str,
    },
    /// A field out of range or not a number (1012).
    #[error("{command}: field {field} = `{value}`: expected {expected}")]
    Range {
        /// The command.
        command: &'static str,
        /// 1-based field number.
        field: usize,
        /// The value given (truncated).
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// A field too long (1013).
    #[error("{command}: field {field} has {len} characters; at most {max}")]
    TooLong {
        /// The command.
        command: &'static str,
        /// 1-based field number.
        field: usize,
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// An answer that fits no form of §5.
    #[error("answer `{text}`: expected data, `0000`, `ERROR: …(xxxx).` or `NG: …`")]
    BadAnswer {
        /// The answer (truncated).
        text: String,
    },
}

impl EsError {
    /// The interpreter-message number a controller answers this data error with (§9 rule 4).
    pub fn interpreter_code(&self) -> Option<u16> {
        match self {
            EsError::FieldCount { .. } => Some(1011),
            EsError::Range { .. } => Some(1012),
            EsError::TooLong { .. } => Some(1013),
            _ => None,
        }
    }
}

/// The meaning of an interpreter-message number: the same digits as the HSES added status
/// (2070 ↔ 0x2070, §5).
pub fn interpreter_meaning(code: u16) -> &'static str {
    let as_hex = u16::from_str_radix(&code.to_string(), 16).unwrap_or(0);
    crate::hses::codes::added_status_meaning(as_hex)
}

/// `s`, cut to 80 characters for messages.
fn clip(s: &str) -> String {
    s.chars().take(80).collect()
}

#[cfg(test)]
mod tests;
