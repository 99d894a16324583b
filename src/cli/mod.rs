//! The command line: one module per area.

pub mod bench;
pub mod calibrate;
pub mod demo;
pub mod emulate;
pub mod experiment;
pub mod fuzzy;
pub mod live_demo;
pub mod log;
pub mod paper;
pub mod plan;
pub mod report;
pub mod robot;
pub mod run;

pub mod sensor;
pub mod tune;

/// A clap parser for a library enumeration chosen by name: its names are listed in `--help` and in
/// the error for an unknown one.
pub fn named<T: cellctl_runtime::named::Named + Clone + Send + Sync + std::str::FromStr>(
) -> impl clap::builder::TypedValueParser<Value = T>
where
    <T as std::str::FromStr>::Err: std::error::Error + Send + Sync + 'static,
{
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(T::ALL.iter().map(|v| v.name()))
        .try_map(|s| s.parse::<T>())
}

/// `--live-view [ADDR]`: the run served live to the Foxglove app.
#[derive(Debug, clap::Args)]
pub struct LiveViewArgs {
    /// Serve the run live on Foxglove's WebSocket protocol (open ws://ADDR in the Foxglove app);
    /// ADDR defaults to 127.0.0.1:8765, loopback only.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    live_view: Option<std::net::SocketAddr>,
    /// Wait up to this long for the app to connect before the run starts (s).
    #[arg(long, default_value_t = 0.0, requires = "live_view")]
    live_view_wait_s: f64,
}

impl LiveViewArgs {
    /// The library's spec, with a notice on stderr of where to connect.
    pub fn spec(&self) -> anyhow::Result<Option<cellctl_live::view::LiveViewSpec>> {
        if !(self.live_view_wait_s.is_finite() && self.live_view_wait_s >= 0.0) {
            anyhow::bail!(
                "--live-view-wait-s {}: expected >= 0 s",
                self.live_view_wait_s
            );
        }
        Ok(self.live_view.map(|addr| {
            eprintln!("live view: connect the Foxglove app to ws://{addr}");
            cellctl_live::view::LiveViewSpec {
                addr,
                wait_s: self.live_view_wait_s,
            }
        }))
    }

    /// The live view as the lab's per-run sink (a view started for each simulated run).
    pub fn sink(&self) -> anyhow::Result<Option<cellctl_lab::experiment::LiveSink>> {
        Ok(self.spec()?.map(|v| {
            cellctl_lab::experiment::LiveSink::new(move || {
                v.start()
                    .map(|view| Box::new(view) as Box<dyn cellctl_runtime::record::RecordSink>)
                    .map_err(|e| e.to_string())
            })
        }))
    }
}
