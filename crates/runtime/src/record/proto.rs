//! Protobuf bodies of the project's own channels, and their schemas as the `FileDescriptorSet`s
//! MCAP and Foxglove expect for `protobuf` channels.
//!
//! The bodies are `prost` messages; the descriptors are written out here field by field (there
//! is no `.proto` compiler in the build), so nothing but a test ties them together: pytest
//! decodes recorded logs with Google's protobuf runtime from the descriptors in the file, which
//! fails if a field's number, type or label differs from what was encoded.
//!
//! Times are `google.protobuf.Timestamp`, which Foxglove shows as a time; a batch of raw sensor
//! samples carries its first sample's run time in nanoseconds and the others as offsets from it.

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// `google.protobuf.Timestamp`.
#[derive(Clone, Copy, PartialEq, Message)]
pub struct Timestamp {
    /// Whole seconds.
    #[prost(int64, tag = "1")]
    pub seconds: i64,
    /// Nanoseconds within the second.
    #[prost(int32, tag = "2")]
    pub nanos: i32,
}

impl Timestamp {
    /// From run time in nanoseconds.
    pub fn from_ns(t_ns: u64) -> Timestamp {
        Timestamp {
            seconds: (t_ns / 1_000_000_000) as i64,
            nanos: (t_ns % 1_000_000_000) as i32,
        }
    }
}

/// `cellctl.Vector3`.
#[derive(Clone, Copy, PartialEq, Message)]
pub struct Vector3 {
    /// x.
    #[prost(double, tag = "1")]
    pub x: f64,
    /// y.
    #[prost(double, tag = "2")]
    pub y: f64,
    /// z.
    #[prost(double, tag = "3")]
    pub z: f64,
}

/// `cellctl.Wrench` (`/wrench/filtered`): force in N, torque in N·m, sensor frame.
#[derive(Clone, Copy, PartialEq, Message)]
pub struct Wrench {
    /// Run time of the tick.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Fx Fy Fz (N).
    #[prost(message, optional, tag = "2")]
    pub force: Option<Vector3>,
    /// Mx My Mz (N·m).
    #[prost(message, optional, tag = "3")]
    pub torque: Option<Vector3>,
}

impl Wrench {
    /// Fx Fy Fz Mx My Mz (absent parts read as 0).
    pub fn wrench(&self) -> [f64; 6] {
        let f = self.force.unwrap_or_default();
        let m = self.torque.unwrap_or_default();
        [f.x, f.y, f.z, m.x, m.y, m.z]
    }
}

/// `cellctl.WrenchBatch` (`/wrench/raw`): consecutive raw sensor samples as columns.
///
/// Times and sequence numbers are offsets from the batch's first sample: in a steady 8 kHz stream
/// every batch then has the same offsets, which compress to almost nothing, where absolute
/// nanoseconds as fixed64 made a third of the channel's compressed size.
#[derive(Clone, PartialEq, Message)]
pub struct WrenchBatch {
    /// Run time of the first sample (ns).
    #[prost(fixed64, tag = "1")]
    pub t0_ns: u64,
    /// Each sample's run time minus `t0_ns` (ns; the first is 0).
    #[prost(uint64, repeated, tag = "2")]
    pub t_offset_ns: Vec<u64>,
    /// The sensor's sequence number of the first sample.
    #[prost(uint64, tag = "3")]
    pub seq0: u64,
    /// Each sample's sequence number minus `seq0` (wrapping).
    #[prost(uint64, repeated, tag = "4")]
    pub seq_offset: Vec<u64>,
    /// Fx (N).
    #[prost(double, repeated, tag = "5")]
    pub fx: Vec<f64>,
    /// Fy (N).
    #[prost(double, repeated, tag = "6")]
    pub fy: Vec<f64>,
    /// Fz (N).
    #[prost(double, repeated, tag = "7")]
    pub fz: Vec<f64>,
    /// Mx (N·m).
    #[prost(double, repeated, tag = "8")]
    pub mx: Vec<f64>,
    /// My (N·m).
    #[prost(double, repeated, tag = "9")]
    pub my: Vec<f64>,
    /// Mz (N·m).
    #[prost(double, repeated, tag = "10")]
    pub mz: Vec<f64>,
}

impl WrenchBatch {
    /// Samples held.
    pub fn len(&self) -> usize {
        self.t_offset_ns.len()
    }
    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.t_offset_ns.is_empty()
    }
    /// Appends one sample (the run's times never decrease, so the offsets are ≥ 0).
    pub fn push(&mut self, t_ns: u64, seq: u64, w: &[f64; 6]) {
        if self.is_empty() {
            self.t0_ns = t_ns;
            self.seq0 = seq;
        }
        self.t_offset_ns.push(t_ns.saturating_sub(self.t0_ns));
        self.seq_offset.push(seq.wrapping_sub(self.seq0));
        for (col, v) in self.columns_mut().into_iter().zip(w) {
            col.push(*v);
        }
    }
    /// Empties it, keeping the capacity.
    pub fn clear(&mut self) {
        self.t_offset_ns.clear();
        self.seq_offset.clear();
        for col in self.columns_mut() {
            col.clear();
        }
    }
    fn columns_mut(&mut self) -> [&mut Vec<f64>; 6] {
        [
            &mut self.fx,
            &mut self.fy,
            &mut self.fz,
            &mut self.mx,
            &mut self.my,
            &mut self.mz,
        ]
    }
    /// The samples as (run time ns, seq, wrench); `None` when the columns differ in length or a
    /// time overflows (a malformed message).
    pub fn samples(&self) -> Option<Vec<(u64, u64, [f64; 6])>> {
        let n = self.t_offset_ns.len();
        let cols = [&self.fx, &self.fy, &self.fz, &self.mx, &self.my, &self.mz];
        if self.seq_offset.len() != n || cols.iter().any(|c| c.len() != n) {
            return None;
        }
        (0..n)
            .map(|i| {
                let t = self.t0_ns.checked_add(self.t_offset_ns[i])?;
                Some((
                    t,
                    self.seq0.wrapping_add(self.seq_offset[i]),
                    cols.map(|c| c[i]),
                ))
            })
            .collect()
    }
}

/// `cellctl.Setpoint` (`/setpoint`).
#[derive(Clone, PartialEq, Message)]
pub struct Setpoint {
    /// Run time of the tick.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// f_d per axis (N, N·m).
    #[prost(double, repeated, tag = "2")]
    pub setpoint: Vec<f64>,
    /// Force-controlled axes.
    #[prost(bool, repeated, tag = "3")]
    pub selection: Vec<bool>,
}

/// `cellctl.Controller` (`/controller`).
#[derive(Clone, PartialEq, Message)]
pub struct Controller {
    /// Run time of the tick.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The loop's mode (`taring`, `free-motion`, `force-control`, `stopping`).
    #[prost(string, tag = "2")]
    pub mode: String,
    /// e per axis.
    #[prost(double, repeated, tag = "3")]
    pub e: Vec<f64>,
    /// de per axis.
    #[prost(double, repeated, tag = "4")]
    pub de: Vec<f64>,
    /// Δu per axis.
    #[prost(double, repeated, tag = "5")]
    pub du: Vec<f64>,
    /// u per axis (mm, degrees).
    #[prost(double, repeated, tag = "6")]
    pub u: Vec<f64>,
}

/// `cellctl.Scheduler` (`/scheduler`).
#[derive(Clone, Copy, PartialEq, Message)]
pub struct Scheduler {
    /// Run time of the tick.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Lateness of this tick (ns).
    #[prost(uint64, tag = "2")]
    pub lateness_ns: u64,
    /// Overruns so far.
    #[prost(uint64, tag = "3")]
    pub overruns: u64,
    /// Skipped ticks so far.
    #[prost(uint64, tag = "4")]
    pub skipped: u64,
    /// Records the recorder dropped so far.
    #[prost(uint64, tag = "5")]
    pub dropped: u64,
}

/// A fixed-length array into a repeated field, reusing the field's allocation.
pub(crate) fn refill<T: Copy>(v: &mut Vec<T>, from: &[T]) {
    v.clear();
    v.extend_from_slice(from);
}

// ----- descriptors -----

fn field(
    name: &str,
    number: i32,
    ty: Type,
    label: Label,
    type_name: Option<&str>,
) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(label as i32),
        r#type: Some(ty as i32),
        type_name: type_name.map(Into::into),
        json_name: Some(name.into()),
        ..Default::default()
    }
}

fn scalar(name: &str, number: i32, ty: Type) -> FieldDescriptorProto {
    field(name, number, ty, Label::Optional, None)
}

fn repeated(name: &str, number: i32, ty: Type) -> FieldDescriptorProto {
    field(name, number, ty, Label::Repeated, None)
}

fn message(name: &str, number: i32, type_name: &str) -> FieldDescriptorProto {
    field(
        name,
        number,
        Type::Message,
        Label::Optional,
        Some(type_name),
    )
}

fn msg(name: &str, fields: Vec<FieldDescriptorProto>) -> DescriptorProto {
    DescriptorProto {
        name: Some(name.into()),
        field: fields,
        ..Default::default()
    }
}

fn timestamp_file() -> FileDescriptorProto {
    FileDescriptorProto {
        name: Some("google/protobuf/timestamp.proto".into()),
        package: Some("google.protobuf".into()),
        message_type: vec![msg(
            "Timestamp",
            vec![
                scalar("seconds", 1, Type::Int64),
                scalar("nanos", 2, Type::Int32),
            ],
        )],
        syntax: Some("proto3".into()),
        ..Default::default()
    }
}

const TIMESTAMP: &str = ".google.protobuf.Timestamp";
const VECTOR3: &str = ".cellctl.Vector3";

/// The `cellctl.proto` file: every project message (so each channel's schema is the same set,
/// naming its own message).
fn cellctl_file() -> FileDescriptorProto {
    use Type::{Bool, Double, Fixed64, String as Str, Uint64};
    let xyz = || {
        vec![
            scalar("x", 1, Double),
            scalar("y", 2, Double),
            scalar("z", 3, Double),
        ]
    };
    FileDescriptorProto {
        name: Some("cellctl.proto".into()),
        package: Some("cellctl".into()),
        dependency: vec!["google/protobuf/timestamp.proto".into()],
        message_type: vec![
            msg("Vector3", xyz()),
            msg(
                "Wrench",
                vec![
                    message("timestamp", 1, TIMESTAMP),
                    message("force", 2, VECTOR3),
                    message("torque", 3, VECTOR3),
                ],
            ),
            msg(
                "WrenchBatch",
                vec![
                    scalar("t0_ns", 1, Fixed64),
                    repeated("t_offset_ns", 2, Uint64),
                    scalar("seq0", 3, Uint64),
                    repeated("seq_offset", 4, Uint64),
                    repeated("fx", 5, Double),
                    repeated("fy", 6, Double),
                    repeated("fz", 7, Double),
                    repeated("mx", 8, Double),
                    repeated("my", 9, Double),
                    repeated("mz", 10, Double),
                ],
            ),
            msg(
                "Setpoint",
                vec![
                    message("timestamp", 1, TIMESTAMP),
                    repeated("setpoint", 2, Double),
                    repeated("selection", 3, Bool),
                ],
            ),
            msg(
                "Controller",
                vec![
                    message("timestamp", 1, TIMESTAMP),
                    scalar("mode", 2, Str),
                    repeated("e", 3, Double),
                    repeated("de", 4, Double),
                    repeated("du", 5, Double),
                    repeated("u", 6, Double),
                ],
            ),
            msg(
                "Scheduler",
                vec![
                    message("timestamp", 1, TIMESTAMP),
                    scalar("lateness_ns", 2, Uint64),
                    scalar("overruns", 3, Uint64),
                    scalar("skipped", 4, Uint64),
                    scalar("dropped", 5, Uint64),
                ],
            ),
        ],
        syntax: Some("proto3".into()),
        ..Default::default()
    }
}

/// The serialised `FileDescriptorSet` for the project's messages (one for every project
/// channel; the channel's schema name says which message it carries).
pub fn descriptor_set() -> Vec<u8> {
    FileDescriptorSet {
        file: vec![timestamp_file(), cellctl_file()],
    }
    .encode_to_vec()
}
