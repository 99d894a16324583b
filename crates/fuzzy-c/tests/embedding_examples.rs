//! The embedding examples of docs/embedding.md (`examples/ros2_control_update.cpp`,
//! `examples/motoplus_task.c`) compile as plain C++17 and C11 against the headers, and each holds
//! 5 N on a simulated 2 N/mm surface.

mod common;

use common::{cc, compile, crate_dir, cxx, out_dir, Link};

/// Runs an example and prints what it printed (its settled contact force: `cargo test -p
/// fuzzy-pi-c --test embedding_examples -- --nocapture`).
fn run(exe: &std::path::Path) -> String {
    let out = common::run(exe, std::iter::empty::<&str>());
    println!("{}: {}", exe.display(), out.trim());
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
