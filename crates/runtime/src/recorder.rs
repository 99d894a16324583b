//! The MCAP recorder: a writer thread fed through a bounded queue, so the control task never waits
//! on the disk. Feature `mcap`, on by default: a controller that embeds the runtime without logs
//! to files leaves it, and its C zstd build, out.
//!
//! - [`Backpressure::Lossless`] blocks the sender when the queue is full; simulated runs use it so
//!   the log (and its digest) is complete and deterministic — simulated time does not suffer from
//!   waiting.
//! - [`Backpressure::Drop`] never blocks: a record that does not fit is dropped and counted (the
//!   count goes into `/scheduler`). Real-time runs use it.
//!
//! Messages are protobuf ([`crate::record::CHANNELS`]: Foxglove's well-known schemas for the TCP
//! poses and `/tf`, the project's own for the rest, raw samples in batches), the events JSON. The
//! file is written
//! in zstd-compressed chunks of at most [`CHUNK_BYTES`]: if the process is killed, every finished
//! chunk is intact, [`read_log`] reads up to the last one and says what was lost, and
//! [`recover_log`] (`cellctl log recover`) rewrites the file with its summary and index.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;

use crate::cell::Scene;
use crate::record::{topic, LogEncoder, Record, RecordSink, StreamDigest, CHANNELS, RAW_BATCH};

/// What the control task hands the writer thread.
enum Item {
    Record(Record),
    /// The cell's scene (once, before the records).
    Scene(Box<Scene>),
}
use crate::{Error, Result};

/// What to do when the writer falls behind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backpressure {
    /// Block the sender (simulation).
    Lossless,
    /// Drop and count (real time).
    Drop,
}

/// Creates `path` as an MCAP file with the project's chunking and compression.
pub fn create_writer(path: &Path) -> Result<mcap::Writer<BufWriter<File>>> {
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    mcap::WriteOptions::new()
        .compression(COMPRESSION)
        .chunk_size(Some(CHUNK_BYTES))
        .profile("")
        .library(concat!("cellctl ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(file))
        .map_err(|e| Error::Mcap {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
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
    tx: Option<SyncSender<Item>>,
    mode: Backpressure,
    dropped: Arc<AtomicU64>,
    thread: Option<JoinHandle<Result<(u64, String)>>>,
    path: PathBuf,
}

const QUEUE: usize = 1 << 16;

/// Chunk size before compression: a recorder killed mid-run loses at most the chunk it was
/// filling (at the `hammer` run's raw rate, well under a second of run).
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// Chunk compression: zstd, which the Foxglove app and the `mcap` tools read.
const COMPRESSION: Option<mcap::Compression> = Some(mcap::Compression::Zstd);

impl McapRecorder {
    /// Creates `path` and starts the writer thread.
    pub fn create(path: &Path, mode: Backpressure) -> Result<McapRecorder> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let mcap_err = |e: mcap::McapError| Error::Mcap {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut writer = create_writer(path)?;
        let mut ids = Vec::with_capacity(CHANNELS.len());
        let meta = BTreeMap::new();
        for c in &CHANNELS {
            let sid = writer
                .add_schema(c.schema_name, c.schema_encoding, &c.schema())
                .map_err(mcap_err)?;
            ids.push(
                writer
                    .add_channel(sid, c.topic, c.message_encoding, &meta)
                    .map_err(mcap_err)?,
            );
        }
        let (tx, rx) = sync_channel::<Item>(QUEUE);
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
    fn scene(&mut self, scene: &Scene) {
        // Once, before the run: worth waiting for in either mode.
        if let Some(tx) = &self.tx {
            let _ = tx.send(Item::Scene(Box::new(scene.clone())));
        }
    }
    fn record(&mut self, r: &Record) {
        let Some(tx) = &self.tx else { return };
        let ok = match self.mode {
            Backpressure::Lossless => tx.send(Item::Record(*r)).is_ok(),
            Backpressure::Drop => match tx.try_send(Item::Record(*r)) {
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
    rx: Receiver<Item>,
    mut writer: mcap::Writer<BufWriter<File>>,
    ids: Vec<u16>,
    path: &Path,
) -> Result<(u64, String)> {
    let err = |e: mcap::McapError| Error::Mcap {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut digest = StreamDigest::default();
    let mut encoder = LogEncoder::new(RAW_BATCH);
    let mut seq = [0u32; CHANNELS.len()];
    let mut put = |writer: &mut mcap::Writer<BufWriter<File>>,
                   digest: &mut StreamDigest,
                   ch: usize,
                   t: u64,
                   data: &[u8]|
     -> Result<()> {
        digest.update(topic(ch), t, data);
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
    for item in rx {
        let mut emit = |ch, t, data: &[u8]| put(&mut writer, &mut digest, ch, t, data);
        match item {
            Item::Record(r) => encoder.push(&r, emit)?,
            Item::Scene(s) => encoder.scene(&s, &mut emit)?,
        }
    }
    encoder.flush(|ch, t, data| put(&mut writer, &mut digest, ch, t, data))?;
    writer.finish().map_err(err)?;
    Ok((digest.messages(), digest.hex()))
}

pub use crate::metrics::LoggedMessage;

/// What could not be read of a log cut short (a killed recorder, a full disk, a copy in progress).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Damage {
    /// The file's size (bytes).
    pub file_bytes: u64,
    /// Bytes at the end that hold no complete record (an unfinished chunk, a missing summary).
    pub lost_bytes: u64,
    /// The log time of the last message read (ns), if any was.
    pub last_time_ns: Option<u64>,
    /// What the strict reader said.
    pub reason: String,
}

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the log is cut short ({}): the last {} of {} bytes hold no complete record and are lost",
            self.reason, self.lost_bytes, self.file_bytes
        )?;
        match self.last_time_ns {
            Some(t) => write!(f, "; the last message read is at {:.3} s", t as f64 * 1e-9),
            None => write!(f, "; no message could be read"),
        }
    }
}

/// A log as read: every message that could be read, in file order, and what could not.
#[derive(Debug, Clone)]
pub struct LogRead {
    /// The messages.
    pub messages: Vec<LoggedMessage>,
    /// `None` for a complete file.
    pub damage: Option<Damage>,
}

/// The end of the last complete record of an MCAP file (0 without the leading magic): the
/// records are framed as opcode, u64 length, body, so a cut file's complete part is found by
/// walking the lengths.
fn complete_prefix(bytes: &[u8]) -> usize {
    let magic = mcap::MAGIC.len();
    if bytes.len() < magic || &bytes[..magic] != mcap::MAGIC {
        return 0;
    }
    let mut end = magic;
    while let Some(len) = bytes
        .get(end + 1..end + 9)
        .and_then(|b| <[u8; 8]>::try_from(b).ok())
        .map(u64::from_le_bytes)
    {
        match usize::try_from(len)
            .ok()
            .and_then(|l| (end + 9).checked_add(l))
        {
            Some(next) if next <= bytes.len() => end = next,
            _ => break,
        }
    }
    end
}

/// Every message of `bytes`, through `each`, until the stream ends or fails.
fn stream_messages<'a>(
    bytes: &'a [u8],
    options: enumset::EnumSet<mcap::read::Options>,
    mut each: impl FnMut(mcap::Message<'a>),
) -> std::result::Result<(), String> {
    let stream =
        mcap::MessageStream::new_with_options(bytes, options).map_err(|e| e.to_string())?;
    for m in stream {
        each(m.map_err(|e| e.to_string())?);
    }
    Ok(())
}

/// Reads every message of an MCAP file, in file order. A file cut anywhere (a recorder killed
/// mid-chunk) still gives every message of its complete chunks and records, with the
/// [`Damage`] said; only a file that is not MCAP at all is an error.
pub fn read_log(path: &Path) -> Result<LogRead> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    read_log_bytes(path, &bytes)
}

fn logged(m: &mcap::Message<'_>) -> LoggedMessage {
    LoggedMessage {
        topic: m.channel.topic.clone(),
        encoding: m.channel.message_encoding.clone(),
        log_time_ns: m.log_time,
        data: m.data.to_vec(),
    }
}

fn read_log_bytes(path: &Path, bytes: &[u8]) -> Result<LogRead> {
    let mut messages = Vec::new();
    let Err(reason) = stream_messages(bytes, Default::default(), |m| messages.push(logged(&m)))
    else {
        return Ok(LogRead {
            messages,
            damage: None,
        });
    };
    let end = complete_prefix(bytes);
    if end == 0 {
        return Err(Error::Mcap {
            path: path.to_path_buf(),
            message: format!("{reason} (no MCAP magic at the start: not an MCAP file)"),
        });
    }
    // The complete records again, now without expecting the summary and end magic.
    messages.clear();
    let inner = stream_messages(
        &bytes[..end],
        mcap::read::Options::IgnoreEndMagic.into(),
        |m| messages.push(logged(&m)),
    );
    let reason = match inner {
        Ok(()) => reason,
        Err(e) => format!("{reason}; within the complete records: {e}"),
    };
    Ok(LogRead {
        damage: Some(Damage {
            file_bytes: bytes.len() as u64,
            lost_bytes: (bytes.len() - end) as u64,
            last_time_ns: messages.iter().map(|m| m.log_time_ns).max(),
            reason,
        }),
        messages,
    })
}

/// Rewrites the log `input` (complete or cut short) as `output`: every message that can be read,
/// on the same channels and schemas, with a summary and index. Returns what could not be read.
pub fn recover_log(input: &Path, output: &Path) -> Result<(u64, Option<Damage>)> {
    let bytes = std::fs::read(input).map_err(|e| Error::io(input, e))?;
    let read = read_log_bytes(input, &bytes)?;
    let end = match read.damage {
        Some(_) => complete_prefix(&bytes),
        None => bytes.len(),
    };
    let mcap_err = |e: mcap::McapError| Error::Mcap {
        path: output.to_path_buf(),
        message: e.to_string(),
    };
    let mut writer = create_writer(output)?;
    let options = match read.damage {
        Some(_) => mcap::read::Options::IgnoreEndMagic.into(),
        None => Default::default(),
    };
    let mut written = 0u64;
    let mut failed = None;
    // Channel ids in the input → ids in the output, added on first use.
    let mut ids: BTreeMap<u16, u16> = BTreeMap::new();
    let _ = stream_messages(&bytes[..end], options, |m| {
        if failed.is_some() {
            return;
        }
        let id = match ids.get(&m.channel.id) {
            Some(&id) => id,
            None => {
                let schema = match &m.channel.schema {
                    Some(s) => writer.add_schema(&s.name, &s.encoding, &s.data),
                    None => Ok(0),
                };
                let added = schema.and_then(|sid| {
                    writer.add_channel(
                        sid,
                        &m.channel.topic,
                        &m.channel.message_encoding,
                        &m.channel.metadata,
                    )
                });
                match added {
                    Ok(id) => {
                        ids.insert(m.channel.id, id);
                        id
                    }
                    Err(e) => {
                        failed = Some(mcap_err(e));
                        return;
                    }
                }
            }
        };
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        match writer.write_to_known_channel(&header, &m.data) {
            Ok(()) => written += 1,
            Err(e) => failed = Some(mcap_err(e)),
        }
    });
    if let Some(e) = failed {
        return Err(e);
    }
    writer.finish().map_err(mcap_err)?;
    Ok((written, read.damage))
}

impl std::fmt::Debug for McapRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapRecorder")
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}
