//! The C++17 wrapper (`include/fuzzy_pi.hpp`), compiled here by the system C++ compiler with
//! `-fno-exceptions`: its own checks pass, and its closed loops on a spring give the bits of the
//! same loop written on the Rust crate.

mod common;

use std::fmt::Write as _;

use common::{compile, crate_dir, cxx, out_dir, Link};
use fuzzy_pi::{Controller, Defuzz, FuzzyPi, Gains, Limits, Mamdani, Pi, TABLE_1};

fn spring_loop(out: &mut String, mut c: impl Controller, label: &str) {
    let mut u_prev = 0.0;
    for _ in 0..3000 {
        let f = 2.0 * u_prev;
        let s = c.step(5.0 - f).unwrap();
        let _ = writeln!(out, "{label} {:016x} {:016x}", s.e.to_bits(), s.u.to_bits());
        u_prev = s.u;
    }
}

#[test]
fn the_cpp_wrapper_passes_its_checks_and_gives_the_rust_bits() {
    let exe = out_dir("cpp_wrapper").join("wrapper_test");
    compile(
        &cxx(),
        &[
            "-std=c++17",
            "-O2",
            "-fno-exceptions",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-ffp-contract=off",
        ],
        &[&crate_dir().join("tests/cpp/wrapper_test.cpp")],
        Link::Static,
        &exe,
    );
    let got = common::run(&exe, std::iter::empty::<&str>());
    let limits = Limits::new(0.05, -20.0, 20.0).unwrap();
    let mut want = String::new();
    spring_loop(
        &mut want,
        FuzzyPi::new(
            Mamdani::new(TABLE_1, Defuzz::Singleton),
            Gains {
                kp: 0.05,
                ki: 0.1,
                kx: 0.02,
            },
            limits,
        ),
        "fuzzy",
    );
    spring_loop(
        &mut want,
        Pi::new(
            Gains {
                kp: 0.01,
                ki: 0.002,
                kx: 0.0,
            },
            limits,
        ),
        "pi",
    );
    for (i, (a, b)) in got.lines().zip(want.lines()).enumerate() {
        assert_eq!(a, b, "line {} (C++ first, Rust second)", i + 1);
    }
    assert_eq!(got.lines().count(), want.lines().count());
}
