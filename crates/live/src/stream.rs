//! The F/T sensor stream between processes: iceoryx2 shared-memory publish-subscribe (the
//! thread-safe IPC flavour, because the emulator publishes from its ticker thread).
//!
//! One fixed-size `#[repr(C)]` sample ([`FtSample`]) per sensor reading on the service
//! `cellctl/ft/<sensor>` ([`service_name`]). QoS: each subscriber buffers 1024 samples (128 ms at
//! 8 kHz) with safe overflow — when a reader falls further behind, the oldest samples are
//! overwritten and the loss shows as a sequence gap. The buffer is that deep because a host that is
//! not real-time can stall a reader for tens of milliseconds; the controller only
//! ever acts on the newest sample, so depth costs no latency. No history for late joiners (a
//! controller must never act on an old sample); one publisher, up to 8 subscribers. A matching
//! event service of the same name lets a reader block until a sample arrives instead of spinning.
//!
//! Gaps, duplicates and out-of-order samples are detected by sequence number and counted in
//! [`StreamStats`]; a stale (crashed) publisher shows as no new sample, which the force loop's
//! safety monitor turns into its sensor-timeout fault.

use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::{Error, Result};

/// Status flag: the sensor reports saturation (a gauge out of range).
pub const STATUS_SATURATED: u32 = 1;
/// Status flag: the source had an error (bad packet, device status word non-zero).
pub const STATUS_SOURCE_ERROR: u32 = 2;

/// Subscriber buffer (samples).
pub const BUFFER: usize = 1024;

/// One F/T sample on the wire: 72 bytes, no pointers, the same layout in every process.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("cellctl::FtSample")]
pub struct FtSample {
    /// Sequence number assigned by the publisher (+1 per sample).
    pub seq: u64,
    /// Monotonic timestamp of the reading (ns; the source's clock).
    pub t_ns: u64,
    /// Fx Fy Fz (N): external load on the tool, sensor frame.
    pub force_n: [f64; 3],
    /// Mx My Mz (N·m).
    pub torque_nm: [f64; 3],
    /// Status flags (`STATUS_*`).
    pub status: u32,
    /// Zero; keeps the size a multiple of 8.
    pub reserved: u32,
}

impl FtSample {
    /// The six wrench components.
    pub fn wrench(&self) -> [f64; 6] {
        [
            self.force_n[0],
            self.force_n[1],
            self.force_n[2],
            self.torque_nm[0],
            self.torque_nm[1],
            self.torque_nm[2],
        ]
    }
    /// From a wrench.
    pub fn from_wrench(seq: u64, t_ns: u64, w: &[f64; 6], status: u32) -> FtSample {
        FtSample {
            seq,
            t_ns,
            force_n: [w[0], w[1], w[2]],
            torque_nm: [w[3], w[4], w[5]],
            status,
            reserved: 0,
        }
    }
}

/// The service name of sensor `sensor`.
pub fn service_name(sensor: &str) -> String {
    format!("cellctl/ft/{sensor}")
}

fn err(service: &str, what: &str, e: impl std::fmt::Debug) -> Error {
    Error::Stream {
        service: service.to_string(),
        message: format!("{what}: {e:?}"),
    }
}

fn node(service: &str) -> Result<Node<ipc_threadsafe::Service>> {
    // iceoryx2 warns on stderr that no config file exists; the defaults are what we want.
    set_log_level(LogLevel::Error);
    // The process handles SIGINT itself (cellctl run stops the robot first).
    NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc_threadsafe::Service>()
        .map_err(|e| err(service, "creating the iceoryx2 node", e))
}

fn name(service: &str) -> Result<ServiceName> {
    ServiceName::new(service).map_err(|e| err(service, "service name", e))
}

type PubSub = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    ipc_threadsafe::Service,
    FtSample,
    (),
>;
type Events = iceoryx2::service::port_factory::event::PortFactory<ipc_threadsafe::Service>;

/// The node, the publish-subscribe service with the documented QoS, and the event service of
/// `service` (created if absent, so either side may start first).
fn open(service: &str) -> Result<(Node<ipc_threadsafe::Service>, PubSub, Events)> {
    let node = node(service)?;
    let n = name(service)?;
    let ps = node
        .service_builder(&n)
        .publish_subscribe::<FtSample>()
        .subscriber_max_buffer_size(BUFFER)
        .history_size(0)
        .enable_safe_overflow(true)
        .max_publishers(1)
        .max_subscribers(8)
        .open_or_create()
        .map_err(|e| err(service, "opening the publish-subscribe service", e))?;
    let ev = node
        .service_builder(&n)
        .event()
        .open_or_create()
        .map_err(|e| err(service, "opening the event service", e))?;
    Ok((node, ps, ev))
}

/// Publishes samples on one service.
pub struct FtPublisher {
    service: String,
    _node: Node<ipc_threadsafe::Service>,
    publisher: Publisher<ipc_threadsafe::Service, FtSample, ()>,
    notifier: Notifier<ipc_threadsafe::Service>,
    next_seq: u64,
}

impl FtPublisher {
    /// Creates (or opens) `service` and a publisher on it.
    pub fn new(service: &str) -> Result<FtPublisher> {
        let (node, ps, ev) = open(service)?;
        let publisher = ps.publisher_builder().create().map_err(|e| {
            err(
                service,
                "creating the publisher (is another one running?)",
                e,
            )
        })?;
        let notifier = ev
            .notifier_builder()
            .create()
            .map_err(|e| err(service, "creating the notifier", e))?;
        Ok(FtPublisher {
            service: service.to_string(),
            _node: node,
            publisher,
            notifier,
            next_seq: 1,
        })
    }

    /// Publishes `wrench` with the next sequence number; returns the number used.
    pub fn publish(&mut self, t_ns: u64, wrench: &[f64; 6], status: u32) -> Result<u64> {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.publish_sample(&FtSample::from_wrench(seq, t_ns, wrench, status))?;
        Ok(seq)
    }

    /// Publishes a sample as it is (its sequence number included), e.g. for a relay that keeps
    /// the source's numbering.
    pub fn publish_sample(&mut self, s: &FtSample) -> Result<()> {
        self.publisher
            .send_copy(*s)
            .map_err(|e| err(&self.service, "sending a sample", e))?;
        // Wake blocked readers; a reader that polls does not need it, so a failure is not fatal.
        let _ = self.notifier.notify();
        Ok(())
    }
}

/// Sequence-number bookkeeping of a subscriber.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct StreamStats {
    /// Samples received.
    pub received: u64,
    /// Samples missing (sum of the gaps between consecutive sequence numbers).
    pub lost: u64,
    /// Samples whose sequence number was seen already.
    pub duplicates: u64,
    /// Samples older than the newest one seen.
    pub out_of_order: u64,
}

impl StreamStats {
    /// Accounts for sequence number `seq` after `last`; returns true if it is the newest.
    pub fn account(&mut self, last: &mut Option<u64>, seq: u64) -> bool {
        self.received += 1;
        match *last {
            None => {
                *last = Some(seq);
                true
            }
            Some(l) if seq == l => {
                self.duplicates += 1;
                false
            }
            Some(l) if seq < l => {
                self.out_of_order += 1;
                // It filled part of a gap counted as lost before.
                self.lost = self.lost.saturating_sub(1);
                false
            }
            Some(l) => {
                self.lost += seq - l - 1;
                *last = Some(seq);
                true
            }
        }
    }
}

/// Receives samples from one service.
pub struct FtSubscriber {
    service: String,
    _node: Node<ipc_threadsafe::Service>,
    subscriber: Subscriber<ipc_threadsafe::Service, FtSample, ()>,
    listener: Listener<ipc_threadsafe::Service>,
    last: Option<u64>,
    /// Counters.
    pub stats: StreamStats,
}

impl FtSubscriber {
    /// Opens (or creates, so the reader may start first) `service`.
    pub fn new(service: &str) -> Result<FtSubscriber> {
        let (node, ps, ev) = open(service)?;
        let subscriber = ps
            .subscriber_builder()
            .create()
            .map_err(|e| err(service, "creating the subscriber", e))?;
        let listener = ev
            .listener_builder()
            .create()
            .map_err(|e| err(service, "creating the listener", e))?;
        Ok(FtSubscriber {
            service: service.to_string(),
            _node: node,
            subscriber,
            listener,
            last: None,
            stats: StreamStats::default(),
        })
    }

    /// Receives everything buffered; returns the newest sample (by sequence number), if any.
    pub fn drain_latest(&mut self) -> Result<Option<FtSample>> {
        let mut newest = None;
        while let Some(s) = self
            .subscriber
            .receive()
            .map_err(|e| err(&self.service, "receiving", e))?
        {
            let s = *s;
            if self.stats.account(&mut self.last, s.seq) {
                newest = Some(s);
            }
        }
        Ok(newest)
    }

    /// Receives everything buffered, in order, into `out` (counting as `drain_latest` does).
    pub fn drain_into(&mut self, out: &mut Vec<FtSample>) -> Result<()> {
        while let Some(s) = self
            .subscriber
            .receive()
            .map_err(|e| err(&self.service, "receiving", e))?
        {
            let s = *s;
            if self.stats.account(&mut self.last, s.seq) {
                out.push(s);
            }
        }
        Ok(())
    }

    /// Blocks until a sample is announced or `timeout` passes (no busy spinning).
    pub fn wait(&mut self, timeout: Duration) -> Result<()> {
        self.listener
            .timed_wait(|_| {}, timeout)
            .map(|_| ())
            .map_err(|e| err(&self.service, "waiting for a sample", e))
    }
}

/// CLOCK_MONOTONIC in ns: one clock for every process on the host, so a reader can compute the
/// publish → receive latency of a sample stamped by another process.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    if rc != 0 {
        return 0;
    }
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Removes the shared-memory resources of dead iceoryx2 nodes (processes that crashed or were
/// killed); returns how many nodes were cleaned. Safe to call any time: live nodes are untouched.
pub fn cleanup_dead_nodes() -> usize {
    let mut n = 0;
    let _ = Node::<ipc_threadsafe::Service>::list(Config::global_config(), |state| {
        if let NodeState::<ipc_threadsafe::Service>::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                n += 1;
            }
        }
        CallbackProgression::Continue
    });
    n
}

impl std::fmt::Debug for FtPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FtPublisher")
            .field("service", &self.service)
            .field("next_seq", &self.next_seq)
            .finish_non_exhaustive()
    }
}

impl std::fmt::Debug for FtSubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FtSubscriber")
            .field("service", &self.service)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

/// What [`bench`] measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BenchReport {
    /// Publish rate (Hz).
    pub rate_hz: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Samples published.
    pub published: u64,
    /// Samples received.
    pub received: u64,
    /// Samples that never arrived.
    pub lost: u64,
    /// Publish → receive latency, median (µs).
    pub p50_us: f64,
    /// 99th percentile (µs).
    pub p99_us: f64,
    /// Largest (µs).
    pub max_us: f64,
}

/// How the bench's receiver waits for samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Receive {
    /// Block on the stream's event until a sample is announced (what `cellctl sensor` users and
    /// the job supervisor do): no CPU while idle, the thread's wake-up latency on every sample.
    #[default]
    Blocking,
    /// Poll the subscriber in a loop (a real-time controller's dedicated core): a sample is seen
    /// as soon as it is in shared memory, at the price of a spinning core.
    BusyPoll,
}

/// Publishes at `rate_hz` for `duration_s` from one thread and receives in this one (blocking on
/// the event or busy-polling, as `receive` says); reports samples lost and publish → receive
/// latency percentiles. The receiver gives up 5 s after the publisher's last due time.
pub fn bench(rate_hz: f64, duration_s: f64, receive: Receive) -> Result<BenchReport> {
    if !(rate_hz > 0.0 && rate_hz <= 100_000.0 && duration_s > 0.0 && duration_s.is_finite()) {
        return Err(Error::Invalid {
            what: format!("stream bench at {rate_hz} Hz for {duration_s} s"),
            expected: "0 < rate <= 100000 Hz and a duration > 0 s".into(),
        });
    }
    let service = format!("cellctl/bench/{}", std::process::id());
    let mut sub = FtSubscriber::new(&service)?;
    let n = (rate_hz * duration_s).round() as u64;
    let svc = service.clone();
    let publisher = std::thread::spawn(move || -> Result<()> {
        let mut p = FtPublisher::new(&svc)?;
        let period = Duration::from_secs_f64(1.0 / rate_hz);
        let mut next = std::time::Instant::now() + Duration::from_millis(50);
        for _ in 0..n {
            let now = std::time::Instant::now();
            if next > now {
                // Sleep to the due time (no spinning: two cores are shared with the reader).
                std::thread::sleep(next - now);
            }
            p.publish(monotonic_ns(), &[0.0, 0.0, 5.0, 0.0, 0.0, 0.0], 0)?;
            next += period;
        }
        Ok(())
    });
    let mut lat_us = Vec::with_capacity(n as usize);
    let mut batch = Vec::new();
    let deadline = std::time::Instant::now() + Duration::from_secs_f64(duration_s + 5.0);
    while sub.stats.received < n && std::time::Instant::now() < deadline {
        match receive {
            Receive::Blocking => sub.wait(Duration::from_millis(10))?,
            Receive::BusyPoll => std::hint::spin_loop(),
        }
        batch.clear();
        sub.drain_into(&mut batch)?;
        let now = monotonic_ns();
        for s in &batch {
            lat_us.push(now.saturating_sub(s.t_ns) as f64 / 1000.0);
        }
        if batch.is_empty() && publisher.is_finished() {
            sub.drain_into(&mut batch)?;
            if batch.is_empty() {
                break;
            }
        }
    }
    publisher.join().map_err(|_| Error::Stream {
        service: service.clone(),
        message: "the publisher thread panicked".into(),
    })??;
    lat_us.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        lat_us
            .get(((lat_us.len() as f64 * p) as usize).min(lat_us.len().saturating_sub(1)))
            .copied()
            .unwrap_or(f64::NAN)
    };
    // Every sample carries a distinct sequence number: what did not arrive was lost.
    Ok(BenchReport {
        rate_hz,
        duration_s,
        published: n,
        received: sub.stats.received,
        lost: n - sub.stats.received.min(n),
        p50_us: pct(0.5),
        p99_us: pct(0.99),
        max_us: pct(1.0),
    })
}

/// How much the shared-memory transport (iceoryx2) may print: 0 errors only (its warnings, such as
/// running without a configuration file, are not a user's concern), 1 warnings, 2 information,
/// 3 or more debug. `IOX2_LOG_LEVEL` in the environment overrides it.
pub fn set_transport_verbosity(verbosity: u8) {
    let level = match verbosity {
        0 => LogLevel::Error,
        1 => LogLevel::Warn,
        2 => LogLevel::Info,
        _ => LogLevel::Debug,
    };
    set_log_level_from_env_or(level);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_accounting_counts_gaps_duplicates_and_reordering() {
        let mut s = StreamStats::default();
        let mut last = None;
        for seq in [1, 2, 5, 5, 4, 6] {
            s.account(&mut last, seq);
        }
        assert_eq!(s.received, 6);
        assert_eq!(s.duplicates, 1);
        assert_eq!(s.out_of_order, 1);
        // 3 and 4 were missing after 5; 4 arrived late: one lost.
        assert_eq!(s.lost, 1);
        assert_eq!(last, Some(6));
    }

    #[test]
    fn the_sample_layout_is_fixed() {
        assert_eq!(std::mem::size_of::<FtSample>(), 72);
        assert_eq!(std::mem::align_of::<FtSample>(), 8);
    }
}
