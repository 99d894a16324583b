//! The guarded approach's numbers, shared by the path planners, the force loop and the contact
//! benchmark.
//!
//! When the tool touches a surface at speed v, the force keeps rising at k_eff·v until the robot
//! reacts, τ later: the impact adds about k_eff·v·τ to the force at detection. k_eff is the
//! environment in series with the tool (1/k_eff = 1/k_env + 1/k_tool), τ the reaction time:
//! detection (the contact samples at the controller rate and the low-pass's delay) plus the link
//! (transport delay and servo lag for a streaming link; a whole move for a move-and-wait link,
//! which cannot stop a move in progress). The guarded speed that keeps that excess within ΔF for
//! the stiffest environment expected is therefore
//!
//! ```text
//! v = ΔF / (k_eff,max · τ)
//! ```

use crate::cell::{LinkInfo, MoveSemantics};
use crate::config::LoopConfig;

/// 1/(1/a + 1/b), with 0 meaning "rigid" for `b`.
pub fn series_n_per_m(k_env: f64, k_tool: f64) -> f64 {
    if k_tool > 0.0 {
        1.0 / (1.0 / k_env + 1.0 / k_tool)
    } else {
        k_env
    }
}

/// The low-pass's delay, taken as 1/(2π·f_c) (s).
pub fn filter_delay_s(cfg: &LoopConfig) -> f64 {
    1.0 / (2.0 * std::f64::consts::PI * cfg.conditioning.lowpass_hz)
}

/// `samples` controller periods plus the low-pass's delay (s).
fn detection_after_s(cfg: &LoopConfig, samples: u32) -> f64 {
    let ctrl = cfg.dt_s() * cfg.schedule.controller_every as f64;
    samples.max(1) as f64 * ctrl + filter_delay_s(cfg)
}

/// The detection delay of the loop (s): `contact.samples` controller periods plus the low-pass's
/// delay.
pub fn detection_s(cfg: &LoopConfig) -> f64 {
    detection_after_s(cfg, cfg.contact.samples)
}

/// The link's part of τ (s): transport, lag and half a command period for a streaming link; the
/// move in progress for a move-and-wait link.
fn link_reaction_s(link: &LinkInfo) -> f64 {
    match link.semantics {
        MoveSemantics::Replace => link.latency_s + 0.5 * link.command_period_s,
        MoveSemantics::Wait => link.latency_s,
    }
}

/// τ: touch → the robot stops pressing further (s).
pub fn reaction_s(cfg: &LoopConfig, link: &LinkInfo) -> f64 {
    detection_s(cfg) + link_reaction_s(link)
}

/// τ for an unexpected contact on a transfer (s): `collision.samples` controller periods, the
/// low-pass's delay and the link. A move-and-wait link's transfer moves are longer than the small
/// correction its latency is measured with (each covers the path's advance during the previous
/// one), and the move in progress runs to its end before the stop: two latencies.
pub fn collision_reaction_s(cfg: &LoopConfig, link: &LinkInfo) -> f64 {
    let link_s = match link.semantics {
        MoveSemantics::Replace => link_reaction_s(link),
        MoveSemantics::Wait => 2.0 * link.latency_s,
    };
    detection_after_s(cfg, cfg.collision.samples) + link_s
}

/// The transfer speed from which an unexpected contact with the stiffest environment adds at most
/// `collision.max_excess_n` beyond the detection margin before the loop reacts (m/s):
/// ΔF / (k_eff,max·τ), capped at `approach.fast_speed_mm_s`. The transfer runs at it from
/// `collision.above_band_mm` above the band down to the band.
pub fn transfer_speed_m_s(cfg: &LoopConfig, link: &LinkInfo) -> f64 {
    let v = cfg.collision.max_excess_n / (k_eff_max_n_per_m(cfg) * collision_reaction_s(cfg, link));
    v.min(cfg.approach.fast_speed_mm_s * 1e-3)
}

/// The stiffest contact expected at the tool (N/m).
pub fn k_eff_max_n_per_m(cfg: &LoopConfig) -> f64 {
    series_n_per_m(
        cfg.approach.k_max_n_per_m,
        cfg.approach.tool_stiffness_n_per_m,
    )
}

/// The guarded speed (m/s): ΔF / (k_eff,max·τ), capped.
pub fn guarded_speed_m_s(cfg: &LoopConfig, link: &LinkInfo) -> f64 {
    let v = cfg.approach.max_excess_n / (k_eff_max_n_per_m(cfg) * reaction_s(cfg, link));
    v.min(cfg.approach.max_guarded_speed_mm_s * 1e-3)
}

/// The force bound of a contact with environment `k_env` touched at `v_m_s`: the setpoint plus
/// the impact excess k_eff·v·τ (N).
pub fn force_bound_n(
    cfg: &LoopConfig,
    link: &LinkInfo,
    setpoint_n: f64,
    k_env: f64,
    v_m_s: f64,
) -> f64 {
    let k_eff = series_n_per_m(k_env, cfg.approach.tool_stiffness_n_per_m);
    setpoint_n.abs() + k_eff * v_m_s * reaction_s(cfg, link)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guarded_speed_keeps_the_excess_at_the_stiffest_contact() {
        let cfg = LoopConfig::default();
        for link in [
            LinkInfo {
                command_period_s: 0.001,
                latency_s: 0.014,
                semantics: MoveSemantics::Replace,
            },
            LinkInfo::UNKNOWN,
        ] {
            let v = guarded_speed_m_s(&cfg, &link);
            let excess = force_bound_n(&cfg, &link, 0.0, cfg.approach.k_max_n_per_m, v);
            assert!(
                excess <= cfg.approach.max_excess_n * (1.0 + 1e-12),
                "{excess}"
            );
            assert!(v > 0.0);
        }
        assert_eq!(series_n_per_m(1e6, 0.0), 1e6);
        assert!((series_n_per_m(1e3, 1e3) - 500.0).abs() < 1e-9);
    }
}
