//! Records into log messages: the one encoder behind the recorder, the stream digest and the
//! live view.

use super::*;

pub(super) fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Taring => "taring",
        Mode::FreeMotion => "free-motion",
        Mode::ForceControl => "force-control",
        Mode::Stopping => "stopping",
    }
}

pub(super) fn fg_time(t_ns: u64) -> foxglove::messages::Timestamp {
    // u32 seconds: 136 years of run time.
    foxglove::messages::Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32)
}

pub(super) fn vector3(x: f64, y: f64, z: f64) -> Option<proto::Vector3> {
    Some(proto::Vector3 { x, y, z })
}

/// Turns records into log messages: the one encoder behind the recorder, the stream digest and
/// the live view, so all three see the same bytes.
///
/// Raw samples are gathered into `/wrench/raw` batches of `raw_batch`; a batch is logged at its
/// first sample's time when it is full, or by [`LogEncoder::flush`] at the end of the run. The
/// messages it keeps between records are there for their allocations (a message's repeated
/// fields are refilled, not rebuilt).
#[derive(Clone)]
pub struct LogEncoder {
    buf: Vec<u8>,
    raw_batch: usize,
    raw: proto::WrenchBatch,
    setpoint: proto::Setpoint,
    controller: proto::Controller,
    pose: foxglove::messages::PoseInFrame,
    tf: foxglove::messages::FrameTransform,
    /// world → base, then world → each body of the scene.
    scene_tf: foxglove::messages::FrameTransforms,
    contact: foxglove::messages::SceneUpdate,
    next_arrow_ns: u64,
}

impl LogEncoder {
    /// An encoder batching `raw_batch` raw samples per message (at least 1).
    pub fn new(raw_batch: usize) -> LogEncoder {
        LogEncoder {
            buf: Vec::with_capacity(512),
            raw_batch: raw_batch.max(1),
            raw: proto::WrenchBatch::default(),
            setpoint: proto::Setpoint::default(),
            controller: proto::Controller::default(),
            pose: foxglove::messages::PoseInFrame {
                frame_id: "base".into(),
                ..Default::default()
            },
            tf: foxglove::messages::FrameTransform {
                parent_frame_id: BASE_FRAME.into(),
                child_frame_id: TCP_FRAME.into(),
                ..Default::default()
            },
            scene_tf: foxglove::messages::FrameTransforms::default(),
            contact: foxglove::messages::SceneUpdate {
                deletions: Vec::new(),
                entities: vec![foxglove::messages::SceneEntity {
                    frame_id: TCP_FRAME.into(),
                    id: "contact-force".into(),
                    frame_locked: true,
                    ..Default::default()
                }],
            },
            next_arrow_ns: 0,
        }
    }

    /// Logs the cell's scene at run time 0 on `/scene` (one entity per body, in its frame) and
    /// sets up `/scene/tf`, which [`Record::Body`] records then fill: world → base, world → each
    /// body, one message per round of bodies.
    pub fn scene<E>(
        &mut self,
        scene: &Scene,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        use prost::Message as _;
        let frame = |child: String, p: &Pose| {
            let fp = fg_pose(p);
            foxglove::messages::FrameTransform {
                timestamp: Some(fg_time(0)),
                parent_frame_id: WORLD_FRAME.into(),
                child_frame_id: child,
                translation: fp.position,
                rotation: fp.orientation,
            }
        };
        let mut transforms = vec![frame(BASE_FRAME.into(), &scene.robot_base)];
        for b in &scene.bodies {
            transforms.push(frame(body_frame(&b.name), &Pose::identity()));
        }
        self.scene_tf.transforms = transforms;
        self.buf.clear();
        scene_update(scene).encode_raw(&mut self.buf);
        emit(SCENE, 0, &self.buf)
    }

    /// The messages of `r`, in log order: none while a raw batch fills, else its channel's
    /// message, then for a measured TCP its `/tf` companion. `emit` gets the channel (an index
    /// into [`CHANNELS`]), the log time (ns) and the payload; the first error ends it.
    pub fn push<E>(
        &mut self,
        r: &Record,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        use prost::Message as _;
        self.buf.clear();
        let t_ns = r.t_ns();
        let ts = Some(proto::Timestamp::from_ns(t_ns));
        let ch = match r {
            Record::Body { body, pose, .. } => {
                if !self.body(*body, pose, t_ns) {
                    return Ok(());
                }
                SCENE_TF
            }
            Record::RawWrench { t_ns, seq, wrench } => {
                self.raw.push(*t_ns, *seq, wrench);
                if self.raw.len() < self.raw_batch {
                    return Ok(());
                }
                return self.flush(emit);
            }
            Record::FilteredWrench { wrench: w, .. } => {
                proto::Wrench {
                    timestamp: ts,
                    force: vector3(w[0], w[1], w[2]),
                    torque: vector3(w[3], w[4], w[5]),
                }
                .encode_raw(&mut self.buf);
                FILTERED
            }
            Record::Setpoint {
                setpoint,
                selection,
                ..
            } => {
                let m = &mut self.setpoint;
                m.timestamp = ts;
                proto::refill(&mut m.setpoint, setpoint);
                proto::refill(&mut m.selection, selection);
                m.encode_raw(&mut self.buf);
                SETPOINT
            }
            Record::Controller { mode, steps, .. } => {
                self.controller(ts, *mode, steps);
                CONTROLLER
            }
            Record::Tcp { which, pose, .. } => {
                self.pose.timestamp = Some(fg_time(t_ns));
                self.pose.pose = Some(fg_pose(pose));
                self.pose.encode_raw(&mut self.buf);
                match which {
                    TcpKind::Commanded => TCP_COMMANDED,
                    TcpKind::Measured => TCP_MEASURED,
                    TcpKind::Nominal => TCP_NOMINAL,
                }
            }
            Record::Scheduler {
                lateness_ns,
                overruns,
                skipped,
                dropped,
                ..
            } => {
                proto::Scheduler {
                    timestamp: ts,
                    lateness_ns: *lateness_ns,
                    overruns: *overruns,
                    skipped: *skipped,
                    dropped: *dropped,
                }
                .encode_raw(&mut self.buf);
                SCHEDULER
            }
            Record::Event { event, .. } => {
                let msg = EventMsg {
                    timestamp: Time::from_ns(t_ns),
                    event: *event,
                };
                // Numbers, strings and enums only: serialising into a Vec cannot fail.
                let _ = serde_json::to_writer(&mut self.buf, &msg);
                EVENTS
            }
        };
        emit(ch, t_ns, &self.buf)?;
        if let Record::FilteredWrench { wrench: w, .. } = r {
            if t_ns >= self.next_arrow_ns {
                self.arrow(t_ns, w);
                emit(CONTACT, t_ns, &self.buf)?;
            }
        }
        if let Record::Tcp {
            which: TcpKind::Measured,
            pose,
            ..
        } = r
        {
            self.tcp_tf(t_ns, pose);
            emit(TF, t_ns, &self.buf)?;
        }
        Ok(())
    }

    /// Puts the `/controller` message in the buffer.
    fn controller(&mut self, ts: Option<proto::Timestamp>, mode: Mode, steps: &[Step; 6]) {
        use prost::Message as _;
        let m = &mut self.controller;
        m.timestamp = ts;
        m.mode.clear();
        m.mode.push_str(mode_name(mode));
        proto::refill(&mut m.e, &steps.map(|s| s.e));
        proto::refill(&mut m.de, &steps.map(|s| s.de));
        proto::refill(&mut m.du, &steps.map(|s| s.du));
        proto::refill(&mut m.u, &steps.map(|s| s.u));
        m.encode_raw(&mut self.buf);
    }

    /// Puts the measured TCP's `/tf` message in the buffer.
    fn tcp_tf(&mut self, t_ns: u64, pose: &Pose) {
        use prost::Message as _;
        let p = fg_pose(pose);
        self.tf.timestamp = Some(fg_time(t_ns));
        self.tf.translation = p.position;
        self.tf.rotation = p.orientation;
        self.buf.clear();
        self.tf.encode_raw(&mut self.buf);
    }

    /// Takes body `body`'s pose; true (and the message in the buffer) when it completes a round.
    fn body(&mut self, body: u16, pose: &Pose, t_ns: u64) -> bool {
        use prost::Message as _;
        let i = body as usize + 1;
        let Some(tf) = self.scene_tf.transforms.get_mut(i) else {
            return false; // no scene, or not one of its bodies
        };
        let p = fg_pose(pose);
        tf.timestamp = Some(fg_time(t_ns));
        tf.translation = p.position;
        tf.rotation = p.orientation;
        if i + 1 < self.scene_tf.transforms.len() {
            return false; // not the round's last body
        }
        // The round is complete: the base (it does not move) stamped with it, so a view that
        // starts here has every frame.
        self.scene_tf.transforms[0].timestamp = Some(fg_time(t_ns));
        self.scene_tf.encode_raw(&mut self.buf);
        true
    }

    /// Puts the contact-force arrow for `w` at `t_ns` in the buffer.
    fn arrow(&mut self, t_ns: u64, w: &[f64; 6]) {
        use prost::Message as _;
        self.next_arrow_ns = (t_ns / SCENE_PERIOD_NS + 1) * SCENE_PERIOD_NS;
        let e = &mut self.contact.entities[0];
        e.timestamp = Some(fg_time(t_ns));
        fill_arrow(e, [w[0], w[1], w[2]]);
        self.buf.clear();
        self.contact.encode_raw(&mut self.buf);
    }

    /// Logs the raw samples of a batch not yet full (the end of a run); nothing if there are none.
    pub fn flush<E>(
        &mut self,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        use prost::Message as _;
        if self.raw.is_empty() {
            return Ok(());
        }
        let t0 = self.raw.t0_ns;
        self.buf.clear();
        self.raw.encode_raw(&mut self.buf);
        self.raw.clear();
        emit(RAW, t0, &self.buf)
    }
}

impl std::fmt::Debug for LogEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogEncoder")
            .field("raw_batch", &self.raw_batch)
            .field("raw_pending", &self.raw.len())
            .finish_non_exhaustive()
    }
}
