//! Codec errors and the meanings of status / added-status codes.

use crate::hses::codes;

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
            CodecError::Short { .. } => codes::COMMAND_SIZE,
            CodecError::Identifier { .. } => codes::IDENTIFIER,
            CodecError::HeaderSize { .. } => codes::HEADER_SIZE,
            CodecError::DataSize { declared, actual } => {
                if *declared as usize > crate::hses::sizes::MAX_DATA
                    || *actual > crate::hses::sizes::MAX_DATA
                {
                    codes::FRAME_SIZE_OVER
                } else {
                    codes::COMMAND_SIZE
                }
            }
            CodecError::Field { offset: 9, .. } => codes::DIVISION,
            CodecError::Field { offset: 10, .. } => codes::ACK,
            CodecError::Field { offset: 12, .. } => codes::BLOCK,
            CodecError::Field {
                field: "speed class",
                ..
            } => codes::SPEED,
            CodecError::Field { offset, .. } if *offset >= crate::hses::sizes::HEADER_LEN => {
                codes::RANGE
            }
            CodecError::Field { .. } => codes::COMMAND_SIZE,
            CodecError::UnknownCommand { .. } | CodecError::Service { .. } => codes::UNDEFINED,
            CodecError::Instance { .. } => codes::INSTANCE,
            CodecError::Attribute { .. } => codes::ATTRIBUTE,
            CodecError::MissingData { .. } => codes::DATA_SIZE_ZERO,
            CodecError::PayloadSize { .. } => codes::DATA_SIZE,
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
