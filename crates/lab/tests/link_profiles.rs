//! Each link profile measured from the plant's own servo: the delay before a commanded step shows
//! in the reported TCP, and whether a move sent while one runs replaces it or is refused.

use cellctl_lab::link::LinkProfile;
use cellsim::{Plant, PlantConfig, Pose};
use nalgebra::{Translation3, Vector3};

fn plant(link: LinkProfile) -> Plant {
    let cfg = PlantConfig {
        servo: link.servo(),
        ..PlantConfig::default()
    };
    Plant::new(cfg).expect("plant")
}

fn shifted(p: &Pose, dz: f64) -> Pose {
    Pose::from_parts(
        Translation3::from(p.translation.vector + Vector3::new(0.0, 0.0, dz)),
        p.rotation,
    )
}

/// Time until the reported TCP has moved `fraction` of a 1 mm step commanded at t = 0 (s).
fn time_to(p: &mut Plant, fraction: f64) -> f64 {
    let start = p.tcp();
    assert!(p.command_tcp(shifted(&start, -0.001)));
    loop {
        p.step().unwrap();
        let moved = (start.translation.z - p.tcp().translation.z) / 0.001;
        if moved >= fraction || p.time_s() > 2.0 {
            return p.time_s();
        }
    }
}

#[test]
fn streaming_links_show_a_step_after_delay_plus_period_plus_lag() {
    for (link, delay, period, lag) in [
        (LinkProfile::Stream1Khz, 0.006, 0.001, 0.008),
        (LinkProfile::Rt4Ms, 0.004, 0.004, 0.008),
        (LinkProfile::Slow150Ms, 0.070, 0.050, 0.030),
    ] {
        // Nothing moves before the transport delay.
        let t_first = time_to(&mut plant(link), 1e-6);
        assert!(
            t_first >= delay - 1e-9 && t_first <= delay + period + 1e-3,
            "{link:?}: {t_first}"
        );
        // 63 % of the step after about delay + the interpolation ramp + the lag.
        let t63 = time_to(&mut plant(link), 0.632);
        let expect = delay + period + lag;
        assert!(
            (t63 - expect).abs() <= 0.5 * period + 2e-3,
            "{link:?}: {t63} vs {expect}"
        );
    }
}

#[test]
fn a_streamed_setpoint_replaces_the_one_in_progress() {
    let mut p = plant(LinkProfile::Stream1Khz);
    let start = p.tcp();
    assert!(p.command_tcp(shifted(&start, -0.010)));
    for _ in 0..8 {
        p.step().unwrap();
    }
    assert!(p.command_tcp(start), "streaming never refuses");
    for _ in 0..8000 {
        p.step().unwrap();
    }
    // The second setpoint won: back at the start, not 10 mm down.
    assert!((p.tcp().translation.z - start.translation.z).abs() < 1e-5);
    assert!(!p.robot_running());
}

#[test]
fn hses_step_runs_one_move_at_a_time_and_refuses_the_next_while_running() {
    let mut p = plant(LinkProfile::HsesStep);
    let start = p.tcp();
    let down = shifted(&start, -1e-4);
    assert!(p.command_tcp(down));
    assert!(p.robot_running());
    p.step().unwrap();
    assert!(!p.command_tcp(start), "refused while running");
    assert_eq!(p.refused_moves(), 1);
    let mut t_clear = None;
    for _ in 0..8000 {
        p.step().unwrap();
        if !p.robot_running() {
            t_clear = Some(p.time_s());
            break;
        }
    }
    // 10 ms delay + a 0.1 mm triangular move at 3 m/s² (11.5 ms) + 24 ms settle ≈ 45.5 ms.
    let t = t_clear.expect("running clears");
    assert!((t - 0.0455).abs() < 1e-3, "{t}");
    assert!((p.tcp().translation.z - down.translation.z).abs() < 1e-9);
    // Idle again: the next move is taken.
    assert!(p.command_tcp(start));
}

/// A link written to JSON (the benchmark's and the studies' rows) is named as the CLI and the
/// study specs accept it, and reads back as itself.
#[test]
fn a_link_is_written_under_the_name_it_is_parsed_by() {
    for link in [
        LinkProfile::Stream1Khz,
        LinkProfile::Rt4Ms,
        LinkProfile::HsesStep,
        LinkProfile::Slow150Ms,
    ] {
        let json = serde_json::to_value(link).unwrap();
        assert_eq!(json.as_str(), Some(link.name()));
        assert_eq!(link.name().parse::<LinkProfile>().unwrap(), link);
    }
}
