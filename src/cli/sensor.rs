//! `cellctl sensor --source …`: the sensor driver process. It publishes one F/T stream on iceoryx2
//! (`cellctl/ft/<name>`) from the emulator's plant (`sim`), an ATI Net F/T (`netft://HOST`), a
//! recorded run (`replay:RUN.mcap`) or a synthetic signal; `cellctl stream-bench` measures the
//! stream itself.
//!
//! Topology with the emulator: `cellctl emulate --plant hammer` owns the plant and publishes its
//! raw readings on `cellctl/plant/<plant-name>`; this process relays them, stamping its own
//! sequence numbers and a fresh monotonic time, onto the sensor service the controller reads. Killing
//! this process therefore stops the controller's stream while the robot stays up — as losing a
//! real sensor driver would.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use cellctl::netft::NetFt;
use cellctl::stream::{
    monotonic_ns, service_name, FtPublisher, FtSubscriber, StreamStats, STATUS_SOURCE_ERROR,
};
use clap::Args;
use serde_json::json;

#[derive(Debug, Args)]
pub struct SensorArgs {
    /// `sim` (the emulator's plant), `netft://HOST[:PORT]`, `replay:RUN.mcap`, or `synthetic`.
    #[arg(long)]
    source: String,
    /// Sample rate (Hz): the synthetic source's rate, and the expected rate used to report a
    /// stalled source.
    #[arg(long, default_value_t = 8000.0)]
    rate: f64,
    /// Service to publish on (default `cellctl/ft/default`).
    #[arg(long)]
    service: Option<String>,
    /// `sim`: the emulator's `--plant-name`.
    #[arg(long, default_value = "default")]
    plant_name: String,
    /// `netft`: counts per N of the sensor's active calibration.
    #[arg(long, default_value_t = 1_000_000.0)]
    counts_per_force: f64,
    /// `netft`: counts per N·m.
    #[arg(long, default_value_t = 1_000_000.0)]
    counts_per_torque: f64,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM, or the end of a replay).
    #[arg(long)]
    duration_s: Option<f64>,
    /// `replay`: playback speed (2 = twice as fast as recorded).
    #[arg(long, default_value_t = 1.0)]
    replay_speed: f64,
    /// Print the final statistics as JSON.
    #[arg(long)]
    json: bool,
}

/// Sleeps until shortly before `due` when it is further ahead than the sleep granularity; a source
/// that is behind publishes at once (in a burst) rather than waiting.
fn pace(due: Instant) {
    let now = Instant::now();
    if due > now + Duration::from_micros(300) {
        std::thread::sleep(due - now - Duration::from_micros(200));
    }
}

fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, flag.clone()).context("installing the signal handler")?;
    }
    Ok(flag)
}

pub fn run(a: SensorArgs) -> anyhow::Result<i32> {
    if !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= 100_000.0) {
        bail!("--rate {}: expected 0 < rate <= 100000 Hz", a.rate);
    }
    if !(a.replay_speed.is_finite() && a.replay_speed > 0.0) {
        bail!("--replay-speed {}: expected > 0", a.replay_speed);
    }
    let service = a.service.clone().unwrap_or_else(|| service_name("default"));
    let stop = stop_flag()?;
    let start = Instant::now();
    let done = |stop: &AtomicBool| {
        stop.load(Ordering::Relaxed)
            || a.duration_s
                .is_some_and(|d| start.elapsed().as_secs_f64() >= d)
    };
    let mut out = FtPublisher::new(&service)?;
    let mut published = 0u64;
    let mut source_stats = StreamStats::default();
    let stall = Duration::from_secs_f64((200.0 / a.rate).max(0.05));
    eprintln!("cellctl sensor: publishing `{}` on {service}", a.source);
    if a.source == "sim" {
        let plant = cellctl::plantrobot::plant_service(&a.plant_name);
        let mut sub = FtSubscriber::new(&plant)?;
        let mut batch = Vec::with_capacity(64);
        let mut last = Instant::now();
        let mut warned = false;
        while !done(&stop) {
            sub.wait(Duration::from_millis(5))?;
            batch.clear();
            sub.drain_into(&mut batch)?;
            if batch.is_empty() {
                if !warned && last.elapsed() > stall {
                    eprintln!("warning: no samples from {plant} for {:?} (is `cellctl emulate --plant` running?)", last.elapsed());
                    warned = true;
                }
                continue;
            }
            last = Instant::now();
            warned = false;
            let now = monotonic_ns();
            for s in &batch {
                out.publish(now, &s.wrench(), s.status)?;
                published += 1;
            }
        }
        source_stats = sub.stats;
    } else if let Some(url) = a.source.strip_prefix("netft://").map(|_| a.source.as_str()) {
        let addr = NetFt::parse_url(url)?;
        let mut ft = NetFt::new(addr, a.counts_per_force, a.counts_per_torque)?;
        ft.start()?;
        let mut last_rdt = None;
        let mut silent = 0;
        while !done(&stop) {
            match ft.recv(stall)? {
                Some((r, w)) => {
                    silent = 0;
                    if source_stats.account(&mut last_rdt, r.rdt_sequence as u64) {
                        let status = if r.status != 0 {
                            STATUS_SOURCE_ERROR
                        } else {
                            0
                        };
                        out.publish(monotonic_ns(), &w, status)?;
                        published += 1;
                    }
                }
                None => {
                    silent += 1;
                    // The sensor forgets a stream after a restart: ask again.
                    if silent % 3 == 0 {
                        ft.start()?;
                    }
                }
            }
        }
        let _ = ft.stop();
    } else if let Some(path) = a.source.strip_prefix("replay:") {
        let path = std::path::Path::new(path);
        let messages = cellctl::recorder::read_log(path)?;
        let mut samples = Vec::new();
        for (i, m) in messages.iter().enumerate() {
            if m.topic == "/wrench/raw" {
                let w: cellctl::record::WrenchMsg = serde_json::from_slice(&m.data)
                    .with_context(|| format!("{}: message {i} on /wrench/raw", path.display()))?;
                samples.push((m.log_time_ns, w.wrench()));
            }
        }
        if samples.is_empty() {
            bail!("{}: no /wrench/raw messages to replay", path.display());
        }
        let t0 = samples[0].0;
        for (t, w) in samples {
            if done(&stop) {
                break;
            }
            // Publish at the recorded times: sleep when ahead by more than the sleep granularity.
            pace(start + Duration::from_secs_f64((t - t0) as f64 * 1e-9 / a.replay_speed));
            out.publish(monotonic_ns(), &w, 0)?;
            published += 1;
        }
    } else if a.source == "synthetic" {
        let period = Duration::from_secs_f64(1.0 / a.rate);
        let mut next = Instant::now();
        let mut k = 0u64;
        while !done(&stop) {
            let t = k as f64 / a.rate;
            let w = [
                0.0,
                0.0,
                4.0 + (t * std::f64::consts::TAU).sin(),
                0.0,
                0.0,
                0.0,
            ];
            out.publish(monotonic_ns(), &w, 0)?;
            published += 1;
            k += 1;
            next += period;
            pace(next);
        }
    } else {
        bail!(
            "--source `{}`: expected sim, netft://HOST[:PORT], replay:RUN.mcap or synthetic",
            a.source
        );
    }
    let secs = start.elapsed().as_secs_f64();
    let report = json!({"service": service, "published": published, "seconds": secs,
        "rate_hz": published as f64 / secs.max(1e-9), "source": source_stats});
    if a.json {
        println!("{report}");
    } else {
        println!(
            "published {published} samples in {secs:.1} s ({:.0} Hz); source: {} received, {} lost, {} duplicates, {} out of order",
            published as f64 / secs.max(1e-9),
            source_stats.received,
            source_stats.lost,
            source_stats.duplicates,
            source_stats.out_of_order
        );
    }
    Ok(cellctl::exit::OK)
}

#[derive(Debug, Args)]
pub struct StreamBenchArgs {
    /// Publish rate (Hz).
    #[arg(long, default_value_t = 8000.0)]
    rate: f64,
    /// Duration (s).
    #[arg(long, default_value_t = 10.0)]
    duration_s: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Publishes at `rate` from one thread and receives in this one (blocking on the event, no
/// spinning); reports samples lost and publish → receive latency percentiles.
pub fn bench(a: StreamBenchArgs) -> anyhow::Result<i32> {
    if !(a.rate > 0.0 && a.rate <= 100_000.0 && a.duration_s > 0.0) {
        bail!("stream-bench: expected 0 < --rate <= 100000 and --duration-s > 0");
    }
    let service = format!("cellctl/bench/{}", std::process::id());
    let mut sub = FtSubscriber::new(&service)?;
    let n = (a.rate * a.duration_s).round() as u64;
    let rate = a.rate;
    let svc = service.clone();
    let publisher = std::thread::spawn(move || -> cellctl::Result<()> {
        let mut p = FtPublisher::new(&svc)?;
        let period = Duration::from_secs_f64(1.0 / rate);
        let mut next = Instant::now() + Duration::from_millis(50);
        for _ in 0..n {
            let now = Instant::now();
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
    let deadline = Instant::now() + Duration::from_secs_f64(a.duration_s + 5.0);
    while sub.stats.received < n && Instant::now() < deadline {
        sub.wait(Duration::from_millis(10))?;
        batch.clear();
        sub.drain_into(&mut batch)?;
        let now = monotonic_ns();
        for s in &batch {
            lat_us.push(now.saturating_sub(s.t_ns) as f64 / 1000.0);
        }
        if publisher.is_finished() && batch.is_empty() {
            sub.drain_into(&mut batch)?;
            if batch.is_empty() {
                break;
            }
        }
    }
    publisher
        .join()
        .map_err(|_| anyhow::anyhow!("publisher thread panicked"))??;
    lat_us.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        lat_us
            .get(((lat_us.len() as f64 * p) as usize).min(lat_us.len().saturating_sub(1)))
            .copied()
            .unwrap_or(f64::NAN)
    };
    // Every sample carries a distinct sequence number: what did not arrive was lost.
    let lost = n - sub.stats.received.min(n);
    let r = json!({"rate_hz": a.rate, "duration_s": a.duration_s, "published": n,
        "received": sub.stats.received, "lost": lost, "p50_us": pct(0.5), "p99_us": pct(0.99),
        "max_us": pct(1.0)});
    if a.json {
        println!("{r}");
    } else {
        println!(
            "{n} samples at {} Hz over {} s: {} received, {lost} lost; publish→receive p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            a.rate,
            a.duration_s,
            sub.stats.received,
            pct(0.5),
            pct(0.99),
            pct(1.0)
        );
    }
    Ok(cellctl::exit::OK)
}
