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
    /// More output from the libraries underneath: `-v` the shared-memory transport's warnings
    /// (iceoryx2; without it only its errors), `-vv` its information, `-vvv` its debug output.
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

/// The error and its causes, each said once: a cause whose message the text already holds (an
/// error that prints its source, then the source itself) is not repeated.
fn error_text(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let m = cause.to_string();
        if m.is_empty() || out.contains(&m) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&m);
    }
    out
}

fn main() {
    let cli = Cli::parse();
    cellctl_live::stream::set_transport_verbosity(cli.verbose);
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
            eprintln!("error: {}", error_text(&e));
            std::process::exit(cellctl_runtime::exit::INPUT_ERROR);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example commands the documentation gives, as they are written: every `cellctl …` and
    /// `cargo run --release -- …` in a code span or a shell block of README.md and docs/ without
    /// placeholders (`[…]`, `<…>`, `a|b`, `…`).
    fn documented_commands() -> Vec<(String, String)> {
        let mut out = Vec::new();
        let mut files = vec![(
            "README.md".to_string(),
            include_str!("../README.md").to_string(),
        )];
        for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/docs")).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "md") {
                files.push((
                    path.display().to_string(),
                    std::fs::read_to_string(&path).unwrap(),
                ));
            }
        }
        for (file, text) in files {
            let mut candidates: Vec<String> = Vec::new();
            let mut in_block = false;
            for line in text.lines() {
                if line.trim_start().starts_with("```") {
                    in_block = !in_block;
                    continue;
                }
                if in_block {
                    candidates.push(line.trim().to_string());
                } else {
                    candidates.extend(line.split('`').skip(1).step_by(2).map(str::to_string));
                }
            }
            for c in candidates {
                let c = c.split(" #").next().unwrap_or("").trim().to_string();
                let rest = c
                    .strip_prefix("cargo run --release -- ")
                    .or_else(|| c.strip_prefix("cellctl "));
                let Some(rest) = rest else { continue };
                if [
                    "[", "<", "|", "…", "...", "&&", ">", "$", "X,Y,Z", "(", "/ ",
                ]
                .iter()
                .any(|p| rest.contains(p))
                {
                    continue;
                }
                out.push((file.clone(), format!("cellctl {rest}")));
            }
        }
        out
    }

    /// A documented command must parse. A mention that names a command with some of its
    /// arguments (`cellctl run`, `cellctl run --job JOB.JBI`) is not refused for what it leaves
    /// out; a value or a flag that the CLI does not take is.
    #[test]
    fn every_documented_example_command_parses() {
        use clap::error::ErrorKind;
        let commands = documented_commands();
        let mut parsed = 0;
        let mut failures = Vec::new();
        for (file, c) in &commands {
            let words: Vec<&str> = c.split_whitespace().collect();
            match Cli::try_parse_from(&words) {
                Ok(_) => parsed += 1,
                Err(e) => match e.kind() {
                    ErrorKind::MissingRequiredArgument
                    | ErrorKind::MissingSubcommand
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                    | ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion => {}
                    ErrorKind::InvalidValue if e.to_string().contains("a value is required") => {}
                    _ => failures.push(format!(
                        "{file}: `{c}`: {}",
                        e.to_string().lines().next().unwrap_or("")
                    )),
                },
            }
        }
        assert!(
            parsed > 20,
            "only {parsed} documented commands parsed: {commands:?}"
        );
        assert!(failures.is_empty(), "{}", failures.join("\n"));
    }

    /// The CLI reference's synopsis (docs/cli.md) names every flag of every command (and the
    /// commands its lines start with exist): it is tested against the CLI's own definition.
    #[test]
    fn the_cli_reference_names_every_flag() {
        use clap::CommandFactory;
        let reference = include_str!("../docs/cli.md");
        let start = reference
            .find("```sh\ncellctl fuzzy surface")
            .expect("the synopsis block");
        let block = &reference[start + 6..];
        let block = &block[..block.find("```").unwrap()];
        // Lines per command: `cellctl NAME …` and its indented continuation lines.
        let mut text_of: std::collections::BTreeMap<String, String> = Default::default();
        let mut current = String::new();
        for line in block.lines() {
            if let Some(rest) = line.strip_prefix("cellctl ") {
                current = rest.split_whitespace().next().unwrap_or("").to_string();
            }
            let entry = text_of.entry(current.clone()).or_default();
            entry.push_str(line);
            entry.push('\n');
        }
        let cli = Cli::command();
        let mut missing = Vec::new();
        for name in text_of.keys().filter(|k| !k.is_empty()) {
            if cli.find_subcommand(name).is_none() {
                missing.push(format!(
                    "`cellctl {name}` is in the synopsis but not a command"
                ));
            }
        }
        for sub in cli.get_subcommands() {
            let name = sub.get_name();
            let Some(text) = text_of.get(name) else {
                missing.push(format!("`cellctl {name}` has no synopsis line"));
                continue;
            };
            let mut commands = vec![sub.clone()];
            commands.extend(sub.get_subcommands().cloned());
            for c in &commands {
                for arg in c.get_arguments() {
                    if arg.is_hide_set() {
                        continue;
                    }
                    if let Some(long) = arg.get_long() {
                        if ["help", "version", "verbose"].contains(&long) {
                            continue;
                        }
                        let flag = format!("--{long}");
                        let found = text.match_indices(&flag).any(|(i, _)| {
                            !text[i + flag.len()..]
                                .chars()
                                .next()
                                .is_some_and(|ch| ch.is_ascii_alphanumeric() || ch == '-')
                        });
                        let short = arg.get_short().is_some_and(|ch| {
                            let f = format!("-{ch} ");
                            text.contains(&f)
                        });
                        if !found && !short {
                            missing.push(format!("cellctl {name} ({}): {flag}", c.get_name()));
                        }
                    }
                }
            }
        }
        assert!(
            missing.is_empty(),
            "missing from docs/cli.md's synopsis:\n{}",
            missing.join("\n")
        );
    }
}
