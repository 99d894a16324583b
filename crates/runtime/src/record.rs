//! What the loop records: fixed-size, `Copy` records (no allocation in the control task), their
//! encoding on named MCAP channels (protobuf, [`proto`]; JSON for the events), and a digest over
//! the encoded stream for determinism checks. One file per concern: the records, the
//! channels, the scene, the encoder, the decoder and the sinks; every item is re-exported here.

use fuzzy_pi::Step;
use serde::{Deserialize, Serialize};
use sha2::{Digest as _, Sha256};

pub mod proto;

mod channels;
mod decode;
mod encode;
mod model;
mod scene;
mod sinks;

pub use channels::*;
pub use decode::*;
pub use encode::*;
pub use model::*;
pub use scene::*;
pub use sinks::*;

use crate::cell::{BodyRole, Pose, Scene, Solid};
use crate::safety::{Fault, FaultCause};
