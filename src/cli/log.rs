//! `cellctl log …`: recorded runs as files.

use std::path::PathBuf;

use clap::{Args, Subcommand};

#[derive(Debug, Subcommand)]
pub enum LogCmd {
    /// Rewrite a log, complete or cut short (a killed run), with every message that can be read,
    /// a summary and an index.
    Recover(RecoverArgs),
}

#[derive(Debug, Args)]
pub struct RecoverArgs {
    /// The log to read.
    input: PathBuf,
    /// Where to write the recovered log.
    #[arg(short = 'o', long)]
    out: PathBuf,
}

pub fn run(c: LogCmd) -> anyhow::Result<i32> {
    match c {
        LogCmd::Recover(a) => {
            if a.input == a.out {
                anyhow::bail!(
                    "-o {}: the recovered log must not overwrite its input",
                    a.out.display()
                );
            }
            let (messages, damage) = cellctl_runtime::recorder::recover_log(&a.input, &a.out)?;
            match damage {
                Some(d) => eprintln!("warning: {}: {d}", a.input.display()),
                None => eprintln!("{}: complete, nothing lost", a.input.display()),
            }
            println!("wrote {} ({messages} messages)", a.out.display());
            Ok(cellctl_runtime::exit::OK)
        }
    }
}
