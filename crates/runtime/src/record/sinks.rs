//! Where records go: the sink trait, the in-memory log with its digest, and the combinators.

use super::*;

#[cfg(feature = "foxglove")]
/// SHA-256 over the encoded message stream: for each message the topic, a 0 byte, the log time
/// (u64 LE), the payload length (u64 LE) and the payload. Independent of MCAP chunking.
#[derive(Clone, Default)]
pub struct StreamDigest {
    hasher: Sha256,
    messages: u64,
}

#[cfg(feature = "foxglove")]
impl StreamDigest {
    /// Adds one message.
    pub fn update(&mut self, topic: &str, log_time_ns: u64, payload: &[u8]) {
        self.hasher.update(topic.as_bytes());
        self.hasher.update([0u8]);
        self.hasher.update(log_time_ns.to_le_bytes());
        self.hasher.update((payload.len() as u64).to_le_bytes());
        self.hasher.update(payload);
        self.messages += 1;
    }
    /// Messages hashed.
    pub fn messages(&self) -> u64 {
        self.messages
    }
    /// Hex digest.
    pub fn hex(&self) -> String {
        let d = self.hasher.clone().finalize();
        d.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// Where the loop sends its records. Implementations must not block the control task for long.
pub trait RecordSink {
    /// Takes one record.
    fn record(&mut self, r: &Record);
    /// Takes the cell's scene, once, before the run's first record (a sink that shows or logs
    /// the cell keeps it; [`Record::Body`] records index its bodies).
    fn scene(&mut self, scene: &Scene) {
        let _ = scene;
    }
    /// Records dropped because the sink could not keep up.
    fn dropped(&self) -> u64 {
        0
    }
}

/// Keeps records in memory (tests, in-process metrics) and digests them exactly like the MCAP
/// recorder does.
#[derive(Debug)]
pub struct MemoryLog {
    /// The records, in order (raw wrench samples only if `keep_raw`).
    pub records: Vec<Record>,
    keep_raw: bool,
    #[cfg(feature = "foxglove")]
    digest: StreamDigest,
    #[cfg(feature = "foxglove")]
    encoder: LogEncoder,
}

impl Default for MemoryLog {
    fn default() -> Self {
        MemoryLog::new(false)
    }
}

impl MemoryLog {
    /// A log; `keep_raw = false` digests raw samples but does not store them (8 kHz adds up).
    pub fn new(keep_raw: bool) -> Self {
        MemoryLog {
            records: Vec::new(),
            keep_raw,
            #[cfg(feature = "foxglove")]
            digest: StreamDigest::default(),
            #[cfg(feature = "foxglove")]
            encoder: LogEncoder::new(RAW_BATCH),
        }
    }
    #[cfg(feature = "foxglove")]
    /// Digest of everything recorded so far, as the recorder's file would have it if the run
    /// ended now (the raw batch being filled included).
    pub fn digest(&self) -> String {
        let mut d = self.digest.clone();
        let _ = self
            .encoder
            .clone()
            .flush(|ch, t_ns, data| digest_into(&mut d, ch, t_ns, data));
        d.hex()
    }
}

/// Adds a message numbered as [`LogEncoder`] numbers them to `d`.
#[cfg(feature = "foxglove")]
pub fn digest_into(
    d: &mut StreamDigest,
    ch: usize,
    t_ns: u64,
    data: &[u8],
) -> std::result::Result<(), std::convert::Infallible> {
    d.update(topic(ch), t_ns, data);
    Ok(())
}

impl RecordSink for MemoryLog {
    #[cfg(feature = "foxglove")]
    fn scene(&mut self, scene: &Scene) {
        let d = &mut self.digest;
        let _ = self
            .encoder
            .scene(scene, |ch, t_ns, data| digest_into(d, ch, t_ns, data));
    }
    fn record(&mut self, r: &Record) {
        #[cfg(feature = "foxglove")]
        {
            let d = &mut self.digest;
            let _ = self
                .encoder
                .push(r, |ch, t_ns, data| digest_into(d, ch, t_ns, data));
        }
        if self.keep_raw || !matches!(r, Record::RawWrench { .. }) {
            self.records.push(*r);
        }
    }
}

/// Sends every record to two sinks.
pub struct Tee<'a>(pub &'a mut dyn RecordSink, pub &'a mut dyn RecordSink);

impl RecordSink for Tee<'_> {
    fn record(&mut self, r: &Record) {
        self.0.record(r);
        self.1.record(r);
    }
    fn scene(&mut self, scene: &Scene) {
        self.0.scene(scene);
        self.1.scene(scene);
    }
    fn dropped(&self) -> u64 {
        self.0.dropped() + self.1.dropped()
    }
}

/// An output chosen at run time (a live view handed in from above).
impl<S: RecordSink + ?Sized> RecordSink for Box<S> {
    fn record(&mut self, r: &Record) {
        (**self).record(r);
    }
    fn scene(&mut self, scene: &Scene) {
        (**self).scene(scene);
    }
    fn dropped(&self) -> u64 {
        (**self).dropped()
    }
}

/// An output that may not have been asked for: records go to it when it is there.
impl<S: RecordSink> RecordSink for Option<S> {
    fn record(&mut self, r: &Record) {
        if let Some(s) = self {
            s.record(r);
        }
    }
    fn scene(&mut self, scene: &Scene) {
        if let Some(s) = self {
            s.scene(scene);
        }
    }
    fn dropped(&self) -> u64 {
        self.as_ref().map_or(0, RecordSink::dropped)
    }
}

#[cfg(feature = "foxglove")]
impl std::fmt::Debug for StreamDigest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamDigest")
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

impl std::fmt::Debug for Tee<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tee").finish_non_exhaustive()
    }
}

/// A sink that keeps nothing (a run without a recorder).
#[derive(Debug, Clone, Copy, Default)]
pub struct NullSink;

impl RecordSink for NullSink {
    fn record(&mut self, _: &Record) {}
}
