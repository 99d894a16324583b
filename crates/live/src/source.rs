//! What a sensor driver publishes from: the [`FtSource`] trait and its four implementations —
//! the emulator's plant ([`PlantRelay`]), an ATI Net F/T over RDT ([`NetFtSource`]), a recorded run
//! ([`Replay`]) and a synthetic signal ([`Synthetic`]) — and [`publish`], the driver loop that
//! moves samples from a source onto the sensor stream until the source ends or a stop is asked.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cellctl_runtime::record::{decode_as, Decoded};
use cellctl_runtime::recorder::read_log;

use crate::netft::NetFt;
use crate::signals::StopFlag;
use crate::stream::{monotonic_ns, FtPublisher, FtSubscriber, StreamStats, STATUS_SOURCE_ERROR};
use crate::{Error, Result};

/// One reading to publish: the wrench and its status flags (`stream::STATUS_*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Fx Fy Fz (N), Mx My Mz (N·m) in the sensor frame.
    pub wrench: [f64; 6],
    /// Status flags.
    pub status: u32,
}

/// A source of F/T readings.
pub trait FtSource {
    /// What this source is, for messages.
    fn describe(&self) -> String;
    /// Waits at most `timeout` and appends the readings that arrived to `out`. `Ok(false)` means
    /// the source has ended (a replay at its end); a live source never ends.
    fn poll(&mut self, timeout: Duration, out: &mut Vec<Reading>) -> Result<bool>;
    /// The source's own counters (sequence gaps of an upstream stream), when it has them.
    fn stats(&self) -> StreamStats {
        StreamStats::default()
    }
    /// Releases the source (stop a sensor's stream).
    fn close(&mut self) {}
}

/// A source chosen by name, as `cellctl sensor --source` takes it.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    /// The emulator's plant, relayed from its raw service.
    Plant {
        /// The emulator's plant name.
        plant_name: String,
    },
    /// An ATI Net F/T at `url` (`netft://HOST[:PORT]`).
    NetFt {
        /// The sensor's URL.
        url: String,
        /// Counts per N of the sensor's active calibration.
        counts_per_force: f64,
        /// Counts per N·m.
        counts_per_torque: f64,
    },
    /// The `/wrench/raw` channel of a recorded run at `speed` × its recorded rate.
    Replay {
        /// The MCAP log.
        path: PathBuf,
        /// Playback speed (2 = twice as fast).
        speed: f64,
    },
    /// 4 N + 1 N·sin(2π t) on Fz at `rate_hz`.
    Synthetic {
        /// Sample rate (Hz).
        rate_hz: f64,
    },
}

impl SourceSpec {
    /// Parses `sim`, `netft://HOST[:PORT]`, `replay:RUN.mcap` or `synthetic`; the other fields
    /// come from the arguments given.
    pub fn parse(
        source: &str,
        plant_name: &str,
        counts: (f64, f64),
        replay_speed: f64,
        rate_hz: f64,
    ) -> Result<SourceSpec> {
        if source == "sim" {
            Ok(SourceSpec::Plant {
                plant_name: plant_name.to_string(),
            })
        } else if source.starts_with("netft://") {
            Ok(SourceSpec::NetFt {
                url: source.to_string(),
                counts_per_force: counts.0,
                counts_per_torque: counts.1,
            })
        } else if let Some(path) = source.strip_prefix("replay:") {
            if !(replay_speed.is_finite() && replay_speed > 0.0) {
                return Err(Error::Invalid {
                    what: format!("--replay-speed {replay_speed}"),
                    expected: "> 0".into(),
                });
            }
            Ok(SourceSpec::Replay {
                path: PathBuf::from(path),
                speed: replay_speed,
            })
        } else if source == "synthetic" {
            Ok(SourceSpec::Synthetic { rate_hz })
        } else {
            Err(Error::Invalid {
                what: format!("--source `{source}`"),
                expected: "sim, netft://HOST[:PORT], replay:RUN.mcap or synthetic".into(),
            })
        }
    }

    /// Opens the source.
    pub fn open(&self) -> Result<Box<dyn FtSource>> {
        Ok(match self {
            SourceSpec::Plant { plant_name } => Box::new(PlantRelay::new(plant_name)?),
            SourceSpec::NetFt {
                url,
                counts_per_force,
                counts_per_torque,
            } => Box::new(NetFtSource::new(
                url,
                *counts_per_force,
                *counts_per_torque,
            )?),
            SourceSpec::Replay { path, speed } => Box::new(Replay::open(path, *speed)?),
            SourceSpec::Synthetic { rate_hz } => Box::new(Synthetic::new(*rate_hz)),
        })
    }
}

/// The raw-sensor service of the emulator's plant called `name`.
pub fn plant_service(name: &str) -> String {
    format!("cellctl/plant/{name}")
}

/// The emulator's plant: its raw readings, relayed.
#[derive(Debug)]
pub struct PlantRelay {
    service: String,
    sub: FtSubscriber,
    batch: Vec<crate::stream::FtSample>,
}

impl PlantRelay {
    /// Subscribes to the plant `plant_name`'s raw service.
    pub fn new(plant_name: &str) -> Result<PlantRelay> {
        let service = plant_service(plant_name);
        Ok(PlantRelay {
            sub: FtSubscriber::new(&service)?,
            service,
            batch: Vec::with_capacity(64),
        })
    }
}

impl FtSource for PlantRelay {
    fn describe(&self) -> String {
        format!("the plant on {}", self.service)
    }
    fn poll(&mut self, timeout: Duration, out: &mut Vec<Reading>) -> Result<bool> {
        self.sub.wait(timeout)?;
        self.batch.clear();
        self.sub.drain_into(&mut self.batch)?;
        out.extend(self.batch.iter().map(|s| Reading {
            wrench: s.wrench(),
            status: s.status,
        }));
        Ok(true)
    }
    fn stats(&self) -> StreamStats {
        self.sub.stats
    }
}

/// An ATI Net F/T over RDT.
#[derive(Debug)]
pub struct NetFtSource {
    ft: NetFt,
    last_rdt: Option<u64>,
    stats: StreamStats,
    last_heard: Instant,
}

/// A Net F/T silent this long is asked for its stream again (it forgets one after a restart).
const NETFT_RESTART: Duration = Duration::from_millis(150);

impl NetFtSource {
    /// Connects to the sensor at `url` and starts its stream.
    pub fn new(url: &str, counts_per_force: f64, counts_per_torque: f64) -> Result<NetFtSource> {
        let addr = NetFt::parse_url(url)?;
        let ft = NetFt::new(addr, counts_per_force, counts_per_torque)?;
        ft.start()?;
        Ok(NetFtSource {
            ft,
            last_rdt: None,
            stats: StreamStats::default(),
            last_heard: Instant::now(),
        })
    }
}

impl FtSource for NetFtSource {
    fn describe(&self) -> String {
        "an ATI Net F/T over RDT".into()
    }
    fn poll(&mut self, timeout: Duration, out: &mut Vec<Reading>) -> Result<bool> {
        match self.ft.recv(timeout)? {
            Some((r, w)) => {
                self.last_heard = Instant::now();
                if self
                    .stats
                    .account(&mut self.last_rdt, r.rdt_sequence as u64)
                {
                    let status = if r.status != 0 {
                        STATUS_SOURCE_ERROR
                    } else {
                        0
                    };
                    out.push(Reading { wrench: w, status });
                }
            }
            None => {
                if self.last_heard.elapsed() > NETFT_RESTART {
                    self.ft.start()?;
                    self.last_heard = Instant::now();
                }
            }
        }
        Ok(true)
    }
    fn stats(&self) -> StreamStats {
        self.stats
    }
    fn close(&mut self) {
        let _ = self.ft.stop();
    }
}

/// A recorded run's `/wrench/raw` channel, at its recorded times scaled by `speed`.
#[derive(Debug)]
pub struct Replay {
    path: PathBuf,
    samples: Vec<(u64, [f64; 6])>,
    next: usize,
    start: Option<Instant>,
    speed: f64,
}

impl Replay {
    /// Reads the log.
    pub fn open(path: &Path, speed: f64) -> Result<Replay> {
        // A log cut short replays what it holds.
        let messages = read_log(path)?.messages;
        let mut samples = Vec::new();
        for (i, m) in messages.iter().enumerate() {
            if m.topic == "/wrench/raw" {
                let bad = |message: String| Error::Replay {
                    path: path.to_path_buf(),
                    message: format!("message {i} on /wrench/raw: {message}"),
                };
                if let Decoded::Raw(batch) =
                    decode_as(&m.topic, &m.encoding, &m.data).map_err(bad)?
                {
                    samples.extend(batch.into_iter().map(|(t_ns, _, w)| (t_ns, w)));
                }
            }
        }
        if samples.is_empty() {
            return Err(Error::Replay {
                path: path.to_path_buf(),
                message: "no /wrench/raw messages to replay".into(),
            });
        }
        Ok(Replay {
            path: path.to_path_buf(),
            samples,
            next: 0,
            start: None,
            speed,
        })
    }
}

impl FtSource for Replay {
    fn describe(&self) -> String {
        format!("the replay of {}", self.path.display())
    }
    fn poll(&mut self, timeout: Duration, out: &mut Vec<Reading>) -> Result<bool> {
        let start = *self.start.get_or_insert_with(Instant::now);
        let t0 = self.samples[0].0;
        let due = |t: u64| start + Duration::from_secs_f64((t - t0) as f64 * 1e-9 / self.speed);
        let Some(&(t, _)) = self.samples.get(self.next) else {
            return Ok(false);
        };
        // Publish at the recorded times: sleep when ahead, never past the caller's timeout; a
        // replay that is behind publishes what is due at once.
        pace(due(t), timeout);
        while let Some(&(t, w)) = self.samples.get(self.next) {
            if !is_due(due(t)) {
                break;
            }
            out.push(Reading {
                wrench: w,
                status: 0,
            });
            self.next += 1;
        }
        Ok(true)
    }
}

/// 4 N + 1 N·sin(2π t) on Fz, at a fixed rate.
#[derive(Debug)]
pub struct Synthetic {
    rate_hz: f64,
    k: u64,
    next: Option<Instant>,
}

impl Synthetic {
    /// The signal at `rate_hz`.
    pub fn new(rate_hz: f64) -> Synthetic {
        Synthetic {
            rate_hz,
            k: 0,
            next: None,
        }
    }
}

impl FtSource for Synthetic {
    fn describe(&self) -> String {
        format!("a synthetic signal at {} Hz", self.rate_hz)
    }
    fn poll(&mut self, timeout: Duration, out: &mut Vec<Reading>) -> Result<bool> {
        let mut due = *self.next.get_or_insert_with(Instant::now);
        pace(due, timeout);
        while is_due(due) {
            let t = self.k as f64 / self.rate_hz;
            let fz = 4.0 + (t * std::f64::consts::TAU).sin();
            out.push(Reading {
                wrench: [0.0, 0.0, fz, 0.0, 0.0, 0.0],
                status: 0,
            });
            self.k += 1;
            due += Duration::from_secs_f64(1.0 / self.rate_hz);
        }
        self.next = Some(due);
        Ok(true)
    }
}

/// The sleep granularity a due time is rounded to.
const SLACK: Duration = Duration::from_micros(300);

/// Sleeps until shortly before `due` (never longer than `timeout`) when it is further ahead than
/// the sleep granularity.
fn pace(due: Instant, timeout: Duration) {
    let now = Instant::now();
    if due > now + SLACK {
        std::thread::sleep((due - now - Duration::from_micros(200)).min(timeout));
    }
}

/// Whether `due` has come, to within the sleep granularity.
fn is_due(due: Instant) -> bool {
    Instant::now() + SLACK >= due
}

/// What a driver run published.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PublishReport {
    /// Samples published.
    pub published: u64,
    /// Wall time (s).
    pub seconds: f64,
    /// The source's own counters.
    pub source: StreamStats,
}

/// Moves readings from `source` onto `out` (each stamped with the publisher's sequence number and
/// a fresh monotonic time) until the source ends, `stop` is set or `duration` has passed. A source
/// silent for longer than `stall` is reported once on stderr.
pub fn publish(
    source: &mut dyn FtSource,
    out: &mut FtPublisher,
    stop: &StopFlag,
    duration: Option<Duration>,
    stall: Duration,
) -> Result<PublishReport> {
    let start = Instant::now();
    let mut published = 0u64;
    let mut batch = Vec::with_capacity(64);
    let mut last = Instant::now();
    let mut warned = false;
    let poll = Duration::from_millis(5).min(stall);
    while !stop.is_set() && duration.is_none_or(|d| start.elapsed() < d) {
        batch.clear();
        if !source.poll(poll, &mut batch)? {
            break;
        }
        if batch.is_empty() {
            if !warned && last.elapsed() > stall {
                eprintln!(
                    "warning: no samples from {} for {:?}",
                    source.describe(),
                    last.elapsed()
                );
                warned = true;
            }
            continue;
        }
        last = Instant::now();
        warned = false;
        let now = monotonic_ns();
        for r in &batch {
            out.publish(now, &r.wrench, r.status)?;
            published += 1;
        }
    }
    source.close();
    Ok(PublishReport {
        published,
        seconds: start.elapsed().as_secs_f64(),
        source: source.stats(),
    })
}
