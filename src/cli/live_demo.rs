//! `cellctl demo --live`: the three-process live cell on loopback for a newcomer — the emulated
//! controller with the rapier plant and the hammer, the sensor driver, and the controller — with a
//! progress display, a recorded run and a report.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use anyhow::{bail, Context};

struct Children(Vec<Child>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
        cellctl_live::stream::cleanup_dead_nodes();
    }
}

pub fn run(out: &Path) -> anyhow::Result<i32> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let exe = std::env::current_exe().context("locating the cellctl binary")?;
    let name = format!("demo-{}", std::process::id());
    let bar = indicatif::ProgressBar::new_spinner();
    bar.enable_steady_tick(Duration::from_millis(100));
    let mut children = Children(Vec::new());

    bar.set_message("starting the emulated controller (rapier plant, hammer scenario)");
    let mut emu = Command::new(&exe)
        .args([
            "emulate",
            "--port",
            "0",
            "--file-port",
            "0",
            "--plant",
            "hammer",
        ])
        .args(["--plant-name", &name, "--duration-s", "120"])
        .stdout(Stdio::piped())
        .spawn()
        .context("starting cellctl emulate")?;
    let mut line = String::new();
    BufReader::new(emu.stdout.as_mut().context("emulator stdout")?).read_line(&mut line)?;
    children.0.push(emu);
    let (robot, file) = nx100::emulator::server::parse_banner(&line)
        .map(|(r, f)| (r.port().to_string(), f.port().to_string()))
        .with_context(|| format!("emulator said `{}`", line.trim()))?;

    bar.set_message("starting the sensor driver (8 kHz over iceoryx2)");
    let service = format!("cellctl/ft/{name}");
    children.0.push(
        Command::new(&exe)
            .args(["sensor", "--source", "sim", "--plant-name", &name])
            .args(["--service", &service, "--duration-s", "120"])
            .stderr(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .context("starting cellctl sensor")?,
    );

    bar.set_message("controller: approach, contact with the hammer, 5 N held (about 7 s)");
    let record = out.join("live.mcap");
    let run = Command::new(&exe)
        .args([
            "run",
            "--robot",
            &format!("127.0.0.1:{robot}"),
            "--file-port",
            &file,
        ])
        .args(["--sensor", &service, "--scenario", "hammer", "--record"])
        .arg(&record)
        .output()
        .context("running cellctl run")?;
    bar.finish_and_clear();
    print!("{}", String::from_utf8_lossy(&run.stdout));
    let code = run
        .status
        .code()
        .unwrap_or(cellctl_runtime::exit::CELL_ERROR);
    if code != 0 {
        eprint!("{}", String::from_utf8_lossy(&run.stderr));
        bail!("the live run exited with {code}");
    }
    let report = Command::new(&exe)
        .args(["report"])
        .arg(&record)
        .arg("--out")
        .arg(out.join("report"))
        .output()
        .context("running cellctl report")?;
    if report.status.success() {
        println!(
            "recorded {} and wrote a report to {}",
            record.display(),
            out.join("report").display()
        );
    }
    Ok(cellctl_runtime::exit::OK)
}
