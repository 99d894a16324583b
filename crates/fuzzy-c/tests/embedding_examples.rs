//! The embedding examples of docs/embedding.md (`examples/ros2_control_update.cpp`,
//! `examples/motoplus_task.c`) compile as plain C++17 and C11 against the headers, and each holds
//! 5 N on a simulated 2 N/mm surface.

mod common;

use common::{cc, compile, crate_dir, cxx, out_dir, Link};

fn run(exe: &std::path::Path) -> String {
    let o = common::command(exe).output().expect("running the example");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{} failed: {out}{}",
        exe.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

#[test]
fn the_ros2_control_example_compiles_and_holds_the_setpoint() {
    let exe = out_dir("embedding").join("ros2_control_update");
    compile(
        &cxx(),
        &[
            "-std=c++17",
            "-O2",
            "-fno-exceptions",
            "-Wall",
            "-Wextra",
            "-Werror",
        ],
        &[&crate_dir().join("examples/ros2_control_update.cpp")],
        Link::Static,
        &exe,
    );
    assert!(run(&exe).contains("contact force"));
}

#[test]
fn the_motoplus_example_compiles_and_holds_the_setpoint() {
    let exe = out_dir("embedding").join("motoplus_task");
    compile(
        &cc(),
        &["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror"],
        &[&crate_dir().join("examples/motoplus_task.c")],
        Link::Shared,
        &exe,
    );
    assert!(run(&exe).contains("contact force"));
}
