//! `cellctl`: the command-line front end. Exit codes are documented in `cellctl_runtime::exit`.

mod cli;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "cellctl",
    version,
    about = "CAD-based robot cell programming with fuzzy-PI force control"
)]
struct Cli {
    /// More log output (repeat for more).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// The fuzzy controller: control surfaces, step benchmark.
    #[command(subcommand)]
    Fuzzy(cli::fuzzy::FuzzyCmd),
    /// The main job: run everything that exists on the shipped example; outputs in one directory.
    Demo(cli::demo::DemoArgs),
    /// Benchmarks on the simulated cell: `bench contact`.
    #[command(subcommand)]
    Bench(cli::bench::BenchCmd),
    /// Calibrations on the simulated cell: `calibrate tool` (the tool's compliance from a press).
    #[command(subcommand)]
    Calibrate(cli::calibrate::CalibrateCmd),
    /// Run one closed-loop experiment and print its metrics.
    Experiment(cli::experiment::ExperimentArgs),
    /// The paper's Figs. 8 and 9: fuzzy-PI and PI on the hammer scenario, figures and a table.
    Paper(cli::paper::PaperArgs),
    /// Plan a cell file into checked pick-and-place moves and an INFORM job.
    Plan(cli::plan::PlanArgs),
    /// Sweep the force gains of both controllers on a scenario; write the winners.
    Tune(cli::tune::TuneArgs),
    /// Plot and summarise a recorded run (MCAP; a log cut short is read up to its last complete
    /// chunk, with a warning).
    Report(cli::report::ReportArgs),
    /// Recorded runs as files: `log recover`.
    #[command(subcommand)]
    Log(cli::log::LogCmd),
    /// Talk to a robot controller over HSES (or to `cellctl emulate`).
    Robot(cli::robot::RobotArgs),
    /// Run an emulated HSES controller that real clients can drive.
    Emulate(cli::emulate::EmulateArgs),
    /// The live cell's controller: HSES robot + iceoryx2 sensor stream + force loop, real time.
    Run(cli::run::RunArgs),
    /// The F/T sensor driver: publish a sensor stream on iceoryx2.
    Sensor(cli::sensor::SensorArgs),
    /// Measure the iceoryx2 sensor stream: samples lost and publish→receive latency.
    StreamBench(cli::sensor::StreamBenchArgs),
}

fn main() {
    let cli = Cli::parse();
    let _ = cli.verbose;
    let code = match cli.cmd {
        Cmd::Fuzzy(c) => cli::fuzzy::run(c),
        Cmd::Demo(a) => cli::demo::run(a),
        Cmd::Bench(c) => cli::bench::run(c),
        Cmd::Calibrate(c) => cli::calibrate::run(c),
        Cmd::Experiment(a) => cli::experiment::run(a),
        Cmd::Report(a) => cli::report::run(a),
        Cmd::Log(c) => cli::log::run(c),
        Cmd::Paper(a) => cli::paper::run(a),
        Cmd::Tune(a) => cli::tune::run(a),
        Cmd::Plan(a) => cli::plan::run(a),
        Cmd::Robot(a) => cli::robot::run(a),
        Cmd::Emulate(a) => cli::emulate::run(a),
        Cmd::Sensor(a) => cli::sensor::run(a),
        Cmd::Run(a) => cli::run::run(a),
        Cmd::StreamBench(a) => cli::sensor::bench(a),
    };
    match code {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(cellctl_runtime::exit::INPUT_ERROR);
        }
    }
}
