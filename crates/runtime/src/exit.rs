//! Every process exit code of `cellctl`, in one place (docs/cli.md, "Exit codes"): these constants and
//! [`for_fault`] (11–16, one per safety fault cause).

use crate::safety::FaultCause;

/// Success.
pub const OK: i32 = 0;
/// Bad input: unreadable or invalid file, bad argument value.
pub const INPUT_ERROR: i32 = 1;
/// Command-line usage error (clap's own code).
pub const USAGE: i32 = 2;
/// The cell (plant or robot link) reported an error and the run ended.
pub const CELL_ERROR: i32 = 3;
/// The expected contact never came: the path (or the supervised job) ended without contact; the
/// robot is held where the path ended and the part kept.
pub const NO_CONTACT: i32 = 4;
/// A transfer met an unexpected contact and complied with it (`collision.transfer = "comply"`):
/// the force held at its setpoint, the part kept, the robot held on the contact. (Stopping on it
/// instead is the `collision` fault, exit 17.)
pub const COLLISION_HELD: i32 = 5;
/// Stopped by SIGINT/SIGTERM (128 + 2, the shell's convention): robot held, log finished.
pub const INTERRUPTED: i32 = 130;

/// The exit code of a run that ended on a latched safety fault: 10 + the cause's number.
pub const fn for_fault(cause: FaultCause) -> i32 {
    10 + cause as i32
}
