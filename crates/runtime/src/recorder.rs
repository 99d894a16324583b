//! The MCAP recorder: a writer thread fed through a bounded queue, so the control task never waits
//! on the disk.
//!
//! - [`Backpressure::Lossless`] blocks the sender when the queue is full; simulated runs use it so
//!   the log (and its digest) is complete and deterministic — simulated time does not suffer from
//!   waiting.
//! - [`Backpressure::Drop`] never blocks: a record that does not fit is dropped and counted (the
//!   count goes into `/scheduler`). Real-time runs use it.
//!
//! Messages are JSON with JSON-schema channels (Foxglove opens them without plugins; TCP poses use
//! the well-known `foxglove.PoseInFrame` and `foxglove.FrameTransform` schemas). The file is written
//! in chunks of at most 256 KiB: if the process is killed, every finished chunk is intact and
//! `mcap recover RUN.mcap -o fixed.mcap` (the `mcap` CLI) rebuilds the index.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;

use crate::record::{Record, RecordSink, StreamDigest, TcpKind, CHANNELS, TF_CHANNEL};
use crate::{Error, Result};

/// What to do when the writer falls behind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backpressure {
    /// Block the sender (simulation).
    Lossless,
    /// Drop and count (real time).
    Drop,
}

/// What the writer thread reports when the log is closed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecorderSummary {
    /// The file.
    pub path: PathBuf,
    /// Messages written (all channels, including `/tf`).
    pub messages: u64,
    /// Records dropped by backpressure.
    pub dropped: u64,
    /// Digest of the message stream ([`StreamDigest`]).
    pub digest: String,
}

/// A running MCAP recorder.
pub struct McapRecorder {
    tx: Option<SyncSender<Record>>,
    mode: Backpressure,
    dropped: Arc<AtomicU64>,
    thread: Option<JoinHandle<Result<(u64, String)>>>,
    path: PathBuf,
}

const QUEUE: usize = 1 << 16;

impl McapRecorder {
    /// Creates `path` and starts the writer thread.
    pub fn create(path: &Path, mode: Backpressure) -> Result<McapRecorder> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        let mcap_err = |e: mcap::McapError| Error::Mcap {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(None)
            .chunk_size(Some(256 * 1024))
            .profile("")
            .library(concat!("cellctl ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        let mut ids = Vec::with_capacity(CHANNELS.len());
        let meta = BTreeMap::new();
        for (topic, schema, text) in CHANNELS.iter().chain(std::iter::once(&TF_CHANNEL)) {
            let sid = writer
                .add_schema(schema, "jsonschema", text.as_bytes())
                .map_err(mcap_err)?;
            ids.push(
                writer
                    .add_channel(sid, topic, "json", &meta)
                    .map_err(mcap_err)?,
            );
        }
        let (tx, rx) = sync_channel::<Record>(QUEUE);
        let p = path.to_path_buf();
        let thread = std::thread::Builder::new()
            .name("cellctl-recorder".into())
            .spawn(move || write_loop(rx, writer, ids, &p))
            .map_err(|e| Error::io(path, e))?;
        Ok(McapRecorder {
            tx: Some(tx),
            mode,
            dropped: Arc::new(AtomicU64::new(0)),
            thread: Some(thread),
            path: path.to_path_buf(),
        })
    }

    /// Closes the log: drains the queue, writes the summary section, joins the thread.
    pub fn finish(mut self) -> Result<RecorderSummary> {
        self.close()
    }

    fn close(&mut self) -> Result<RecorderSummary> {
        self.tx = None; // closes the queue; the thread drains and finishes the file
        let joined = match self.thread.take() {
            Some(t) => t.join().map_err(|_| Error::Mcap {
                path: self.path.clone(),
                message: "recorder thread panicked".into(),
            })?,
            None => Err(Error::Mcap {
                path: self.path.clone(),
                message: "recorder already closed".into(),
            }),
        };
        let (messages, digest) = joined?;
        Ok(RecorderSummary {
            path: self.path.clone(),
            messages,
            dropped: self.dropped.load(Ordering::Relaxed),
            digest,
        })
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.close();
        }
    }
}

impl RecordSink for McapRecorder {
    fn record(&mut self, r: &Record) {
        let Some(tx) = &self.tx else { return };
        let ok = match self.mode {
            Backpressure::Lossless => tx.send(*r).is_ok(),
            Backpressure::Drop => match tx.try_send(*r) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => false,
            },
        };
        if !ok {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
    fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

fn write_loop(
    rx: Receiver<Record>,
    mut writer: mcap::Writer<BufWriter<File>>,
    ids: Vec<u16>,
    path: &Path,
) -> Result<(u64, String)> {
    let err = |e: mcap::McapError| Error::Mcap {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut digest = StreamDigest::default();
    let mut buf = Vec::with_capacity(512);
    let mut seq = [0u32; CHANNELS.len() + 1];
    let mut put = |writer: &mut mcap::Writer<BufWriter<File>>,
                   digest: &mut StreamDigest,
                   ch: usize,
                   t: u64,
                   data: &[u8]|
     -> Result<()> {
        let topic = if ch < CHANNELS.len() {
            CHANNELS[ch].0
        } else {
            TF_CHANNEL.0
        };
        digest.update(topic, t, data);
        seq[ch] = seq[ch].wrapping_add(1);
        writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ids[ch],
                    sequence: seq[ch],
                    log_time: t,
                    publish_time: t,
                },
                data,
            )
            .map_err(err)
    };
    for r in rx {
        let ch = r.encode(&mut buf);
        put(&mut writer, &mut digest, ch, r.t_ns(), &buf)?;
        if let Record::Tcp {
            t_ns,
            which: TcpKind::Measured,
            pose,
        } = r
        {
            Record::encode_tf(t_ns, &pose, &mut buf);
            put(&mut writer, &mut digest, CHANNELS.len(), t_ns, &buf)?;
        }
    }
    writer.finish().map_err(err)?;
    Ok((digest.messages(), digest.hex()))
}

/// One message read back from a log.
#[derive(Debug, Clone)]
pub struct LoggedMessage {
    /// Channel topic.
    pub topic: String,
    /// Log time (ns).
    pub log_time_ns: u64,
    /// JSON payload.
    pub data: Vec<u8>,
}

/// Reads every message of an MCAP file, in file order.
pub fn read_log(path: &Path) -> Result<Vec<LoggedMessage>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| Error::Mcap {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut out = Vec::new();
    for m in stream {
        let m = m.map_err(|e| Error::Mcap {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        out.push(LoggedMessage {
            topic: m.channel.topic.clone(),
            log_time_ns: m.log_time,
            data: m.data.into_owned(),
        });
    }
    Ok(out)
}

impl std::fmt::Debug for McapRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapRecorder")
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}
