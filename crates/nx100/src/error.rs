//! Codec errors and the meanings of status / added-status codes.

/// A datagram that does not decode, with what was wrong and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CodecError {
    /// Fewer than 32 bytes.
    #[error("datagram of {len} bytes: shorter than the 32-byte header")]
    Short {
        /// Bytes received.
        len: usize,
    },
    /// The first four bytes are not `YERC`.
    #[error("bad identifier {found:02x?} at offset 0; expected \"YERC\"")]
    Identifier {
        /// The bytes found.
        found: [u8; 4],
    },
    /// Header size field is not 0x20.
    #[error("header size {found} at offset 4; expected 32")]
    HeaderSize {
        /// Value found.
        found: u16,
    },
    /// Data size field disagrees with the datagram length or exceeds 479.
    #[error(
        "data size {declared} at offset 6, but the datagram carries {actual} data bytes (max 479)"
    )]
    DataSize {
        /// Declared.
        declared: u16,
        /// Actual bytes after the header.
        actual: usize,
    },
    /// A field has a value the protocol does not allow.
    #[error("{field} = {value:#x} at offset {offset}: {expected}")]
    Field {
        /// Field name.
        field: &'static str,
        /// Offset in the datagram.
        offset: usize,
        /// Value found.
        value: u32,
        /// What was expected.
        expected: &'static str,
    },
    /// A command number the codec does not know.
    #[error("unknown command {command:#06x} (instance {instance}, attribute {attribute}, service {service:#04x})")]
    UnknownCommand {
        /// Command.
        command: u16,
        /// Instance.
        instance: u16,
        /// Attribute.
        attribute: u8,
        /// Service.
        service: u8,
    },
    /// The command does not support this service.
    #[error("command {command:#06x} does not support service {service:#04x}")]
    Service {
        /// Command.
        command: u16,
        /// Service.
        service: u8,
    },
    /// The attribute (element) does not exist for the command.
    #[error("command {command:#06x} has no attribute {attribute}")]
    Attribute {
        /// Command.
        command: u16,
        /// Attribute.
        attribute: u8,
    },
    /// The instance does not exist for the command.
    #[error("command {command:#06x} has no instance {instance}")]
    Instance {
        /// Command.
        command: u16,
        /// Instance.
        instance: u16,
    },
    /// The command needs data but the data part is empty.
    #[error("command {command:#06x} needs data but the data part is empty")]
    MissingData {
        /// Command.
        command: u16,
    },
    /// The data part has the wrong size for the command.
    #[error("command {command:#06x}: {actual} data bytes; expected {expected}")]
    PayloadSize {
        /// Command.
        command: u16,
        /// Bytes found.
        actual: usize,
        /// What was expected.
        expected: &'static str,
    },
    /// A value cannot be encoded (too long a name, too many plural elements, out of range).
    #[error("cannot encode {what}: {reason}")]
    Encode {
        /// What.
        what: &'static str,
        /// Why.
        reason: String,
    },
}

impl CodecError {
    /// The added-status code an emulated controller answers this error with (§9 header-validation
    /// table; §3.2 codes). `None` for errors that only arise when encoding.
    pub fn added_status(&self) -> Option<u16> {
        Some(match self {
            CodecError::Short { .. } => 0xE4A7,
            CodecError::Identifier { .. } => 0xE4A6,
            CodecError::HeaderSize { .. } => 0xE4A5,
            CodecError::DataSize { declared, actual } => {
                if *declared as usize > crate::MAX_DATA || *actual > crate::MAX_DATA {
                    0xE49E
                } else {
                    0xE4A7
                }
            }
            CodecError::Field { offset: 9, .. } => 0xE4A3,
            CodecError::Field { offset: 10, .. } => 0xE4A2,
            CodecError::Field { offset: 12, .. } => 0xE4A1,
            CodecError::Field {
                field: "speed class",
                ..
            } => 0xB009,
            CodecError::Field { offset, .. } if *offset >= crate::HEADER_LEN => 0xB004,
            CodecError::Field { .. } => 0xE4A7,
            CodecError::UnknownCommand { .. } | CodecError::Service { .. } => 0xA000,
            CodecError::Instance { .. } => 0xA001,
            CodecError::Attribute { .. } => 0xA002,
            CodecError::MissingData { .. } => 0xE49D,
            CodecError::PayloadSize { .. } => 0xB003,
            CodecError::Encode { .. } => return None,
        })
    }

    /// The bare status byte a strict emulator uses instead of 0x1F + added code (§3.1).
    pub fn strict_status(&self) -> u8 {
        match self {
            CodecError::UnknownCommand { .. } | CodecError::Service { .. } => 0x08,
            CodecError::Attribute { .. } => 0x09,
            CodecError::Instance { .. } => 0x28,
            _ => 0x1F,
        }
    }
}

/// The meaning of a non-zero status byte (reply offset 25).
pub fn status_meaning(status: u8) -> &'static str {
    match status {
        0x00 => "normal reply",
        0x08 => "requested command is not defined",
        0x09 => "invalid element (attribute) number",
        0x28 => "requested instance does not exist",
        0x1F => "abnormal reply (see the added status)",
        _ => "unknown status",
    }
}

/// The meaning of an added-status word (reply offset 28), from the vendor manual's families.
pub fn added_status_meaning(code: u16) -> &'static str {
    match code {
        0x1010 => "command error",
        0x1011 => "wrong number of command operands",
        0x1012 => "command operand out of range",
        0x1013 => "command operand length error",
        0x1020 => "disk full of files",
        0x2010 => "manipulator operating (running)",
        0x2020 => "hold by programming pendant",
        0x2030 => "hold by playback panel",
        0x2040 => "external hold",
        0x2050 => "command hold",
        0x2060 => "error or alarm occurring",
        0x2070 => "servo off",
        0x2080 => "incorrect mode (teach/play)",
        0x2090 => "file being accessed by another function",
        0x2100 => "command remote not set",
        0x2110 => "this data cannot be accessed",
        0x2120 => "this data cannot be loaded",
        0x2130 => "editing in progress",
        0x2150 => "coordinate conversion function running",
        0x3010 => "turn servo power on",
        0x3040 => "perform home positioning",
        0x3050 => "confirm positions",
        0x3070 => "current value not made",
        0x3220 => "panel lock: mode/cycle prohibit signal on",
        0x3230 => "panel lock: start prohibit signal on",
        0x3350 => "user frame not taught",
        0x3360 => "user frame destroyed",
        0x3370 => "incorrect control group",
        0x3380 => "incorrect base-axis data",
        0x3390 => "relative-job conversion prohibited",
        0x3430 => "robot calibration data not defined",
        0x3450 => "servo power cannot be turned on",
        0x3460 => "coordinate system cannot be set",
        0x4010 => "memory full (job registration)",
        0x4012 => "memory full (position data)",
        0x4020 => "job editing prohibited",
        0x4030 => "a job with the same name exists",
        0x4040 => "specified job does not exist",
        0x4060 => "set an execution job first",
        0x4120 => "position data destroyed",
        0x4130 => "position data does not exist",
        0x4140 => "incorrect position-variable type",
        0x4190 => "invalid character in job name",
        0x4200 => "invalid character in label name",
        0x4230 => "instruction not valid on this system",
        0x4480 => "teach the user frame",
        0x4490 => "relative job / independent control function not permitted",
        0xA000 => "undefined command",
        0xA001 => "instance error",
        0xA002 => "attribute error",
        0xA100 => "reply data part too large (hardware limit)",
        0xA101 => "reply data part too large (software limit)",
        0xB001 => "undefined position variable",
        0xB002 => "use of this data prohibited",
        0xB003 => "request data size error",
        0xB004 => "data out of range",
        0xB005 => "data undefined",
        0xB006 => "specified application not registered",
        0xB007 => "specified type not registered",
        0xB008 => "control-group setting error",
        0xB009 => "speed setting error",
        0xB00A => "operating speed not set",
        0xB00B => "operation coordinate system setting error",
        0xB00C => "type (figure) setting error",
        0xB00D => "tool number setting error",
        0xB00E => "user-frame number setting error",
        0xC001 | 0xC002 | 0xC003 | 0xC800 | 0xE289 | 0xE28A | 0xE2AA | 0xE2B0 | 0xE4A8 | 0xE4A9 => {
            "system error"
        }
        0xCFFF => "other error",
        0xE28B => "communication cut: receive timeout",
        0xE28C => "target file cannot be overwritten",
        0xE29C => "requested file does not exist or has size 0",
        0xE2A0 => "wrong path requested",
        0xE2A7 => "file is not in the requested file list",
        0xE2AF => "deletion requested for a file that cannot be deleted",
        0xE2B1 => "directory cannot be deleted",
        0xE2B2 => "file send/receive requested while remote is OFF",
        0xE2B3 => "file not found",
        0xE2B4 => "requested path too long",
        0xE49D => "format error: data size 0",
        0xE49E => "format error: frame size over",
        0xE49F => "format error: frame size 0",
        0xE4A1 => "format error: block number",
        0xE4A2 => "format error: ACK",
        0xE4A3 => "format error: processing division",
        0xE4A4 => "format error: access level",
        0xE4A5 => "format error: header size",
        0xE4A6 => "format error: identifier",
        0xE4A7 => "format error: requested command size differs from the frame",
        0xE444 | 0xD8F1 | 0xD8FA | 0xFFF6 => "controller busy",
        0xFFFE => "remote mode detected, communication disconnected",
        _ => "unknown added status",
    }
}
