//! The run log's MCAP channels: topics, schema names and encodings, and each schema's bytes.

use super::*;

/// Where a channel's schema comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum SchemaSource {
    /// The project's protobuf messages ([`proto::descriptor_set`]).
    Cellctl,
    /// `foxglove.PoseInFrame`, from the Foxglove SDK.
    PoseInFrame,
    /// `foxglove.FrameTransform`, from the Foxglove SDK.
    FrameTransform,
    /// `foxglove.FrameTransforms`, from the Foxglove SDK.
    FrameTransforms,
    /// `foxglove.SceneUpdate`, from the Foxglove SDK.
    SceneUpdate,
    /// The events' JSON schema.
    EventJson,
}

/// One MCAP channel of a run log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    /// Topic.
    pub topic: &'static str,
    /// Schema name (the message type).
    pub schema_name: &'static str,
    /// `protobuf` or `jsonschema`.
    pub schema_encoding: &'static str,
    /// `protobuf` or `json`.
    pub message_encoding: &'static str,
    source: SchemaSource,
}

impl Channel {
    const fn cellctl(topic: &'static str, schema_name: &'static str) -> Channel {
        Channel {
            topic,
            schema_name,
            schema_encoding: "protobuf",
            message_encoding: "protobuf",
            source: SchemaSource::Cellctl,
        }
    }
    const fn sdk(topic: &'static str, schema_name: &'static str, source: SchemaSource) -> Channel {
        Channel {
            topic,
            schema_name,
            schema_encoding: "protobuf",
            message_encoding: "protobuf",
            source,
        }
    }
    const fn pose(topic: &'static str) -> Channel {
        Channel::sdk(topic, "foxglove.PoseInFrame", SchemaSource::PoseInFrame)
    }

    /// The schema's bytes: a serialised `FileDescriptorSet` for protobuf channels, a JSON schema
    /// for the events.
    pub fn schema(&self) -> Vec<u8> {
        use foxglove::Encode as _;
        let sdk = |s: Option<foxglove::Schema>| s.map(|s| s.data.into_owned()).unwrap_or_default();
        match self.source {
            SchemaSource::Cellctl => proto::descriptor_set(),
            SchemaSource::PoseInFrame => sdk(foxglove::messages::PoseInFrame::get_schema()),
            SchemaSource::FrameTransform => sdk(foxglove::messages::FrameTransform::get_schema()),
            SchemaSource::FrameTransforms => sdk(foxglove::messages::FrameTransforms::get_schema()),
            SchemaSource::SceneUpdate => sdk(foxglove::messages::SceneUpdate::get_schema()),
            SchemaSource::EventJson => EVENT_SCHEMA.as_bytes().to_vec(),
        }
    }
}

/// Index of `/wrench/raw` in [`CHANNELS`].
pub const RAW: usize = 0;
/// Index of `/wrench/filtered`.
pub const FILTERED: usize = 1;
/// Index of `/setpoint`.
pub const SETPOINT: usize = 2;
/// Index of `/controller`.
pub const CONTROLLER: usize = 3;
/// Index of `/tcp/commanded`.
pub const TCP_COMMANDED: usize = 4;
/// Index of `/tcp/measured`.
pub const TCP_MEASURED: usize = 5;
/// Index of `/tcp/nominal`.
pub const TCP_NOMINAL: usize = 6;
/// Index of `/scheduler`.
pub const SCHEDULER: usize = 7;
/// Index of `/events`.
pub const EVENTS: usize = 8;
/// Index of `/tf`.
pub const TF: usize = 9;
/// Index of `/scene`.
pub const SCENE: usize = 10;
/// Index of `/scene/tf`.
pub const SCENE_TF: usize = 11;
/// Index of `/scene/contact`.
pub const CONTACT: usize = 12;

/// The channels of a run log, in the order [`LogEncoder`] numbers them. Every one is protobuf
/// except `/events` (rare, and a tagged union: JSON with a JSON schema). The TCP poses, `/tf`
/// and the scene's channels are Foxglove's well-known schemas, so its 3D panel shows the cell,
/// the measured TCP moving and the contact force.
pub const CHANNELS: [Channel; 13] = [
    Channel::cellctl("/wrench/raw", "cellctl.WrenchBatch"),
    Channel::cellctl("/wrench/filtered", "cellctl.Wrench"),
    Channel::cellctl("/setpoint", "cellctl.Setpoint"),
    Channel::cellctl("/controller", "cellctl.Controller"),
    Channel::pose("/tcp/commanded"),
    Channel::pose("/tcp/measured"),
    Channel::pose("/tcp/nominal"),
    Channel::cellctl("/scheduler", "cellctl.Scheduler"),
    Channel {
        topic: "/events",
        schema_name: "cellctl.Event",
        schema_encoding: "jsonschema",
        message_encoding: "json",
        source: SchemaSource::EventJson,
    },
    Channel::sdk(
        "/tf",
        "foxglove.FrameTransform",
        SchemaSource::FrameTransform,
    ),
    Channel::sdk("/scene", "foxglove.SceneUpdate", SchemaSource::SceneUpdate),
    Channel::sdk(
        "/scene/tf",
        "foxglove.FrameTransforms",
        SchemaSource::FrameTransforms,
    ),
    Channel::sdk(
        "/scene/contact",
        "foxglove.SceneUpdate",
        SchemaSource::SceneUpdate,
    ),
];

/// Raw samples per `/wrench/raw` message in a recorded log: one control tick's worth at 8 kHz
/// and a 1 kHz loop. One message per sample made the log's per-message costs (MCAP's message
/// header and its index entry, 47 bytes) larger than the sample itself.
pub const RAW_BATCH: usize = 8;

pub(super) const EVENT_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Event","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""kind":{"type":"string"}}}"#
);

/// The topic of channel `ch` (an index into [`CHANNELS`]).
pub fn topic(ch: usize) -> &'static str {
    CHANNELS.get(ch).map_or("", |c| c.topic)
}
