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

use std::time::Duration;

use anyhow::bail;
use cellctl_live::signals::StopFlag;
use cellctl_live::source::{publish, SourceSpec};
use cellctl_live::stream::{service_name, FtPublisher};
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

pub fn run(a: SensorArgs) -> anyhow::Result<i32> {
    if !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= 100_000.0) {
        bail!("--rate {}: expected 0 < rate <= 100000 Hz", a.rate);
    }
    let spec = SourceSpec::parse(
        &a.source,
        &a.plant_name,
        (a.counts_per_force, a.counts_per_torque),
        a.replay_speed,
        a.rate,
    )?;
    let service = a.service.clone().unwrap_or_else(|| service_name("default"));
    let stop = StopFlag::on_signals()?;
    let mut out = FtPublisher::new(&service)?;
    let mut source = spec.open()?;
    let stall = Duration::from_secs_f64((200.0 / a.rate).max(0.05));
    eprintln!("cellctl sensor: publishing `{}` on {service}", a.source);
    let duration = a.duration_s.map(Duration::from_secs_f64);
    let r = publish(source.as_mut(), &mut out, &stop, duration, stall)?;
    let rate_hz = r.published as f64 / r.seconds.max(1e-9);
    if a.json {
        let report = json!({"service": service, "published": r.published, "seconds": r.seconds,
            "rate_hz": rate_hz, "source": r.source});
        println!("{report}");
    } else {
        println!(
            "published {} samples in {:.1} s ({rate_hz:.0} Hz); source: {} received, {} lost, {} duplicates, {} out of order",
            r.published, r.seconds, r.source.received, r.source.lost, r.source.duplicates, r.source.out_of_order
        );
    }
    Ok(cellctl_runtime::exit::OK)
}

#[derive(Debug, Args)]
pub struct StreamBenchArgs {
    /// Publish rate (Hz).
    #[arg(long, default_value_t = 8000.0)]
    rate: f64,
    /// Duration (s).
    #[arg(long, default_value_t = 10.0)]
    duration_s: f64,
    /// Receive by polling instead of blocking on the stream's event (a spinning core; the
    /// latency without the thread's wake-up).
    #[arg(long)]
    busy_poll: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// `cellctl stream-bench`: [`cellctl_live::stream::bench`], printed.
pub fn bench(a: StreamBenchArgs) -> anyhow::Result<i32> {
    let receive = if a.busy_poll {
        cellctl_live::stream::Receive::BusyPoll
    } else {
        cellctl_live::stream::Receive::Blocking
    };
    let r = cellctl_live::stream::bench(a.rate, a.duration_s, receive)?;
    if a.json {
        println!("{}", serde_json::to_value(r)?);
    } else {
        println!(
            "{} samples at {} Hz over {} s: {} received, {} lost; publish→receive p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            r.published, r.rate_hz, r.duration_s, r.received, r.lost, r.p50_us, r.p99_us, r.max_us
        );
    }
    Ok(cellctl_runtime::exit::OK)
}
