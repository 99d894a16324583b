//! The added-status codes (docs/hses.md §3.2): one table that gives each code its constant, its
//! meaning ([`added_status_meaning`]) and, for the busy family, the client's retry rule.

macro_rules! added_status {
    ($($name:ident = $code:literal, $meaning:literal;)*) => {
        $(
            #[doc = $meaning]
            pub const $name: u16 = $code;
        )*

        /// The meaning of an added-status word (reply offset 28), from the vendor manual's families.
        pub fn added_status_meaning(code: u16) -> &'static str {
            match code {
                $($code => $meaning,)*
                _ => "unknown added status",
            }
        }

        /// Every code of the table, in order.
        pub const ALL: &[u16] = &[$($code),*];
    };
}

added_status! {
    COMMAND_ERROR = 0x1010, "command error";
    WRONG_NUMBER_OF_COMMAND_OPERANDS = 0x1011, "wrong number of command operands";
    COMMAND_OPERAND_OUT_OF_RANGE = 0x1012, "command operand out of range";
    COMMAND_OPERAND_LENGTH_ERROR = 0x1013, "command operand length error";
    DISK_FULL_OF_FILES = 0x1020, "disk full of files";
    RUNNING = 0x2010, "manipulator operating (running)";
    HOLD_PENDANT = 0x2020, "hold by programming pendant";
    HOLD_PANEL = 0x2030, "hold by playback panel";
    HOLD_EXTERNAL = 0x2040, "external hold";
    HOLD_COMMAND = 0x2050, "command hold";
    ALARM = 0x2060, "error or alarm occurring";
    SERVO_OFF = 0x2070, "servo off";
    MODE = 0x2080, "incorrect mode (teach/play)";
    FILE_BEING_ACCESSED_BY_ANOTHER = 0x2090, "file being accessed by another function";
    NOT_REMOTE = 0x2100, "command remote not set";
    THIS_DATA_CANNOT_BE_ACCESSED = 0x2110, "this data cannot be accessed";
    THIS_DATA_CANNOT_BE_LOADED = 0x2120, "this data cannot be loaded";
    EDITING_IN_PROGRESS = 0x2130, "editing in progress";
    COORDINATE_CONVERSION_FUNCTION_RUNNING = 0x2150, "coordinate conversion function running";
    TURN_SERVO_POWER_ON = 0x3010, "turn servo power on";
    PERFORM_HOME_POSITIONING = 0x3040, "perform home positioning";
    CONFIRM_POSITIONS = 0x3050, "confirm positions";
    CURRENT_VALUE_NOT_MADE = 0x3070, "current value not made";
    PANEL_LOCK_MODE_CYCLE_PROHIBIT = 0x3220, "panel lock: mode/cycle prohibit signal on";
    PANEL_LOCK_START_PROHIBIT_SIGNAL = 0x3230, "panel lock: start prohibit signal on";
    USER_FRAME_NOT_TAUGHT = 0x3350, "user frame not taught";
    USER_FRAME_DESTROYED = 0x3360, "user frame destroyed";
    INCORRECT_CONTROL_GROUP = 0x3370, "incorrect control group";
    INCORRECT_BASE_AXIS_DATA = 0x3380, "incorrect base-axis data";
    RELATIVE_JOB_CONVERSION_PROHIBITED = 0x3390, "relative-job conversion prohibited";
    ROBOT_CALIBRATION_DATA_NOT_DEFINED = 0x3430, "robot calibration data not defined";
    SERVO_CANNOT_ON = 0x3450, "servo power cannot be turned on";
    COORDINATE_SYSTEM_CANNOT_BE_SET = 0x3460, "coordinate system cannot be set";
    MEMORY_FULL_JOB_REGISTRATION = 0x4010, "memory full (job registration)";
    MEMORY_FULL_POSITION_DATA = 0x4012, "memory full (position data)";
    JOB_EDITING_PROHIBITED = 0x4020, "job editing prohibited";
    A_JOB_WITH_THE_SAME = 0x4030, "a job with the same name exists";
    NO_SUCH_JOB = 0x4040, "specified job does not exist";
    NO_JOB_SELECTED = 0x4060, "set an execution job first";
    POSITION_DATA_DESTROYED = 0x4120, "position data destroyed";
    POSITION_DATA_DOES_NOT_EXIST = 0x4130, "position data does not exist";
    INCORRECT_POSITION_VARIABLE_TYPE = 0x4140, "incorrect position-variable type";
    BAD_JOB_NAME = 0x4190, "invalid character in job name";
    INVALID_CHARACTER_IN_LABEL_NAME = 0x4200, "invalid character in label name";
    INSTRUCTION_NOT_VALID_ON_THIS = 0x4230, "instruction not valid on this system";
    TEACH_THE_USER_FRAME = 0x4480, "teach the user frame";
    RELATIVE_JOB_INDEPENDENT_CONTROL_FUNCTION = 0x4490, "relative job / independent control function not permitted";
    UNDEFINED = 0xA000, "undefined command";
    INSTANCE = 0xA001, "instance error";
    ATTRIBUTE = 0xA002, "attribute error";
    REPLY_DATA_PART_TOO_LARGE_A100 = 0xA100, "reply data part too large (hardware limit)";
    REPLY_DATA_PART_TOO_LARGE_A101 = 0xA101, "reply data part too large (software limit)";
    UNDEFINED_POSITION_VARIABLE = 0xB001, "undefined position variable";
    PROHIBITED = 0xB002, "use of this data prohibited";
    DATA_SIZE = 0xB003, "request data size error";
    RANGE = 0xB004, "data out of range";
    DATA_UNDEFINED = 0xB005, "data undefined";
    SPECIFIED_APPLICATION_NOT_REGISTERED = 0xB006, "specified application not registered";
    SPECIFIED_TYPE_NOT_REGISTERED = 0xB007, "specified type not registered";
    GROUP = 0xB008, "control-group setting error";
    SPEED = 0xB009, "speed setting error";
    SPEED_NOT_SET = 0xB00A, "operating speed not set";
    FRAME = 0xB00B, "operation coordinate system setting error";
    FIGURE = 0xB00C, "type (figure) setting error";
    TOOL = 0xB00D, "tool number setting error";
    USER_FRAME = 0xB00E, "user-frame number setting error";
    SYSTEM_C001 = 0xC001, "system error";
    SYSTEM_C002 = 0xC002, "system error";
    SYSTEM_C003 = 0xC003, "system error";
    SYSTEM_C800 = 0xC800, "system error";
    SYSTEM_E289 = 0xE289, "system error";
    SYSTEM_E28A = 0xE28A, "system error";
    SYSTEM_E2AA = 0xE2AA, "system error";
    SYSTEM_E2B0 = 0xE2B0, "system error";
    SYSTEM_E4A8 = 0xE4A8, "system error";
    SYSTEM_E4A9 = 0xE4A9, "system error";
    OTHER_ERROR = 0xCFFF, "other error";
    RECEIVE_TIMEOUT = 0xE28B, "communication cut: receive timeout";
    NO_OVERWRITE = 0xE28C, "target file cannot be overwritten";
    REQUESTED_FILE_DOES_NOT_EXIST = 0xE29C, "requested file does not exist or has size 0";
    WRONG_PATH_REQUESTED = 0xE2A0, "wrong path requested";
    FILE_IS_NOT_IN_THE = 0xE2A7, "file is not in the requested file list";
    CANNOT_DELETE = 0xE2AF, "deletion requested for a file that cannot be deleted";
    DIRECTORY_CANNOT_BE_DELETED = 0xE2B1, "directory cannot be deleted";
    FILE_REMOTE_OFF = 0xE2B2, "file send/receive requested while remote is OFF";
    FILE_NOT_FOUND = 0xE2B3, "file not found";
    REQUESTED_PATH_TOO_LONG = 0xE2B4, "requested path too long";
    DATA_SIZE_ZERO = 0xE49D, "format error: data size 0";
    FRAME_SIZE_OVER = 0xE49E, "format error: frame size over";
    FRAME_SIZE_ZERO = 0xE49F, "format error: frame size 0";
    BLOCK = 0xE4A1, "format error: block number";
    ACK = 0xE4A2, "format error: ACK";
    DIVISION = 0xE4A3, "format error: processing division";
    ACCESS_LEVEL = 0xE4A4, "format error: access level";
    HEADER_SIZE = 0xE4A5, "format error: header size";
    IDENTIFIER = 0xE4A6, "format error: identifier";
    COMMAND_SIZE = 0xE4A7, "format error: requested command size differs from the frame";
    BUSY = 0xE444, "controller busy";
    BUSY_D8F1 = 0xD8F1, "controller busy";
    BUSY_D8FA = 0xD8FA, "controller busy";
    BUSY_FFF6 = 0xFFF6, "controller busy";
    REMOTE_MODE_DETECTED_COMMUNICATION_DISCONNECTED = 0xFFFE, "remote mode detected, communication disconnected";
}

/// Busy answers: the command was not executed, so it may be sent again after a back-off (§10).
pub const BUSY_CODES: [u16; 4] = [BUSY, BUSY_D8F1, BUSY_D8FA, BUSY_FFF6];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_each_code_once_and_every_code_a_meaning() {
        let mut seen = std::collections::BTreeSet::new();
        for &c in ALL {
            assert!(seen.insert(c), "{c:#06x} twice");
            assert_ne!(added_status_meaning(c), "unknown added status", "{c:#06x}");
        }
        for c in BUSY_CODES {
            assert_eq!(added_status_meaning(c), "controller busy");
        }
        assert_eq!(added_status_meaning(0x1234), "unknown added status");
    }
}
