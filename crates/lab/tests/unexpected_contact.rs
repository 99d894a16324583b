//! A surface higher than the CAD band, met on the transfer down to it: detected by what the motion
//! does not explain, complied with or stopped on as configured, on every link profile, with the
//! bellows; and the transfers of surfaces inside the band declare nothing.
//!
//! The force a touch can reach is bounded here from the chain's physics, written out in the test:
//! the force rises at k_s·v (k_s: the bellows in series with the surface) from the touch until the
//! robot stops, τ = detection (the samples and the low-pass) plus the link after it; the robot is
//! moving at most at the planned speed where the surface is. Peaks must stay within that, within
//! the 30 N, with no force-limit fault and the part never released.

use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
use cellctl_lab::link::LinkProfile;
use cellctl_lab::scenarios::Variant;
use cellctl_runtime::config::{CollisionReaction, ControllerKind, LoopConfig};
use cellctl_runtime::record::EndReason;

fn spec(
    link: LinkProfile,
    k: f64,
    above_band_mm: f64,
    reaction: CollisionReaction,
) -> ExperimentSpec {
    let mut s = ExperimentSpec::new(Scenario::Contact, ControllerKind::FuzzyPi);
    s.stiffness_n_per_m = Some(k);
    s.config = LoopConfig::default();
    s.config.collision.transfer = reaction;
    s.variant = Variant {
        link,
        cad_error_mm: s.config.approach.uncertainty_mm + above_band_mm,
        ..Default::default()
    };
    s
}

/// The bellows' stiffness and stroke as the plant builds them (N/m, m).
fn bellows() -> (f64, f64) {
    let b = cellsim::Bellows::default();
    (b.stiffness_n_per_m, b.stroke_m)
}

#[test]
fn a_surface_above_the_band_is_met_softly_on_every_link_and_complied_with() {
    let (k_b, stroke_m) = bellows();
    for link in [
        LinkProfile::Stream1Khz,
        LinkProfile::Rt4Ms,
        LinkProfile::HsesStep,
        LinkProfile::Slow150Ms,
    ] {
        for above in [5.0, 25.0] {
            let s = spec(link, 1e6, above, CollisionReaction::Comply);
            let r = run_experiment(&s, None).expect("run");
            let what = format!(
                "{} {above} mm above the band: {:?} {:?}",
                link.name(),
                r.end,
                r.collision
            );
            let c = r.collision.expect(&what);
            assert_eq!(c.reaction, CollisionReaction::Comply, "{what}");
            assert_eq!(r.end, EndReason::CollisionHeld, "{what}");
            assert_eq!(r.exit_code, cellctl_runtime::exit::COLLISION_HELD, "{what}");
            assert!(
                r.faults.is_empty() && !r.placed,
                "{what}: faults {:?}",
                r.faults
            );
            // The force control took over: the hold ends at the setpoint.
            let m = r.axes.first().expect("the controlled axis");
            assert!(m.settling_time_s.is_some(), "{what}: not settled");
            assert!(
                r.peak_force_n <= 30.0,
                "{what}: peak {:.2} N",
                r.peak_force_n
            );
            // Never bottomed: the bellows' stroke is where a rigid contact would begin.
            let comp = r.max_bellows_compression_mm.expect("bellows");
            assert!(
                comp < stroke_m * 1e3 - 0.5,
                "{what}: compression {comp:.2} mm"
            );
            // The contact force (the bellows' stiffness × its compression) within the chain's
            // bound: detection margin plus k_s·v·τ at the fastest speed planned there.
            let link_info = cellctl_lab::simcell::link_of(&link.servo());
            let tau = cellctl_runtime::approach::collision_reaction_s(&s.config, &link_info);
            let v = s.config.approach.fast_speed_mm_s * 1e-3;
            let k_s = 1.0 / (1.0 / k_b + 1.0 / 1e6);
            let bound = s.config.collision.margin_n + k_s * v * tau;
            let contact_n = k_b * comp * 1e-3;
            assert!(
                contact_n <= bound * 1.1,
                "{what}: contact {contact_n:.2} N over the chain's bound {bound:.2} N"
            );
        }
    }
}

#[test]
fn stop_latches_a_collision_and_backs_off_along_the_path_with_the_part() {
    use cellctl_runtime::record::{Event, Record, TcpKind};
    for link in [LinkProfile::Stream1Khz, LinkProfile::HsesStep] {
        let s = spec(link, 1e5, 15.0, CollisionReaction::Stop);
        let built = cellctl_lab::scenarios::build_with(
            s.scenario,
            s.stiffness(),
            s.offset_mm,
            s.base_error_mm,
            s.seed,
            &s.config,
            &s.variant,
        )
        .expect("build");
        let mut cell =
            cellctl_lab::simcell::SimCell::new(cellsim::Plant::new(built.plant).expect("plant"));
        let (r, log, _) =
            cellctl_lab::experiment::run_cell(&s, &built.config, &mut cell, &built.path, None)
                .expect("run");
        let what = format!(
            "{}: {:?} {:?} {:?}",
            link.name(),
            r.end,
            r.faults,
            r.collision
        );
        assert_eq!(r.end, EndReason::Fault, "{what}");
        let causes: Vec<_> = r.faults.iter().map(|f| f.cause.name()).collect();
        assert_eq!(causes, vec!["collision"], "{what}");
        assert_eq!(r.exit_code, 17, "{what}");
        assert_eq!(
            r.exit_code,
            cellctl_runtime::exit::for_fault(cellctl_runtime::safety::FaultCause::Collision)
        );
        let mut vacuum = Vec::new();
        let mut z = Vec::new();
        let mut peak: f64 = 0.0;
        for rec in &log.records {
            match rec {
                Record::Event {
                    event: Event::Vacuum { on },
                    ..
                } => vacuum.push(*on),
                Record::Tcp {
                    t_ns,
                    which: TcpKind::Measured,
                    pose,
                } => z.push((*t_ns as f64 * 1e-9, pose.translation.z)),
                Record::FilteredWrench { wrench, .. } => peak = peak.max(wrench[2]),
                _ => {}
            }
        }
        assert!(peak <= 30.0, "{what}: peak {peak:.2} N");
        // The part kept: the vacuum went on at the start and never off.
        assert_eq!(vacuum, vec![true], "{what}");
        // Backed off up the descent it came down: the TCP ends above where it stood at the
        // collision, by about the back-off distance.
        let t_hit = r.collision.expect("collision").time_s;
        let z_hit = z.iter().find(|(t, _)| *t >= t_hit).expect("a pose after").1;
        let lowest = z
            .iter()
            .filter(|(t, _)| *t >= t_hit)
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        let z_end = z.last().expect("poses").1;
        let back_m = s.config.safety.back_off_mm * 1e-3;
        assert!(
            z_end - lowest > 0.8 * back_m && z_end > z_hit,
            "{what}: z at the collision {z_hit:.4} m, lowest {lowest:.4}, end {z_end:.4}; expected {back_m} m up"
        );
    }
}

#[test]
fn the_benchmark_cells_transfers_declare_nothing() {
    // Inside the band (the benchmark's CAD errors), with sensor noise and bias of the study's
    // extremes: no collision, and the largest unexplained force well under the margin.
    for link in [
        LinkProfile::Stream1Khz,
        LinkProfile::HsesStep,
        LinkProfile::Slow150Ms,
    ] {
        for (noise, bias) in [(0.06, [0.5, -0.5, 1.2]), (0.01, [0.0, 0.0, -0.6])] {
            let mut s = spec(link, 1e4, 0.0, CollisionReaction::Stop);
            s.variant.cad_error_mm = 8.0;
            s.variant.sensor_noise_n = Some(noise);
            s.variant.sensor_bias_n = Some(bias);
            let r = run_experiment(&s, None).expect("run");
            let what = format!("{} noise {noise} bias {bias:?}", link.name());
            assert_eq!(r.collision, None, "{what}");
            assert!(r.faults.is_empty(), "{what}: {:?}", r.faults);
            let peak = r.transfer_peak_residual_n.expect("a transfer");
            assert!(
                peak < 0.5 * s.config.collision.margin_n,
                "{what}: unexplained {peak:.2} N against the margin {} N",
                s.config.collision.margin_n
            );
        }
    }
}
