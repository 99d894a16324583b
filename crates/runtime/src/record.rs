//! What the loop records: fixed-size, `Copy` records (no allocation in the control task), their
//! encoding on named MCAP channels (protobuf, [`proto`]; JSON for the events), and a digest over
//! the encoded stream for determinism checks. One file per concern: the records, the
//! channels, the scene, the encoder, the decoder and the sinks; every item is re-exported here.
//! The encoding, its channels and scene entities and the digest are the feature `foxglove`
//! (default on, through `mcap`); without it the records and the sinks remain.

use fuzzy_pi::Step;
use serde::{Deserialize, Serialize};
#[cfg(feature = "foxglove")]
use sha2::{Digest as _, Sha256};

#[cfg(feature = "foxglove")]
pub mod proto;

#[cfg(feature = "foxglove")]
mod channels;
#[cfg(feature = "foxglove")]
mod decode;
#[cfg(feature = "foxglove")]
mod encode;
mod model;
#[cfg(feature = "foxglove")]
mod scene;
mod sinks;

#[cfg(feature = "foxglove")]
pub use channels::*;
#[cfg(feature = "foxglove")]
pub use decode::*;
#[cfg(feature = "foxglove")]
pub use encode::*;
pub use model::*;
#[cfg(feature = "foxglove")]
pub use scene::*;
pub use sinks::*;

#[cfg(feature = "foxglove")]
use crate::cell::{BodyRole, Solid};
use crate::cell::{Pose, Scene};
use crate::safety::{Fault, FaultCause};
