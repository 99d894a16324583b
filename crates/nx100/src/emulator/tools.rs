//! Tool files: a job's and a move's cartesian positions are the TCP of a numbered tool
//! (`docs/jbi.md` §7), which the controller turns into a flange pose with the tool's offset.

use std::collections::BTreeMap;

use crate::pose::{mm_deg_from_pose, pose_from_mm_deg};

/// The flange pose (mm, deg) that puts the TCP of `tool` at `tcp`; `tcp` itself for a tool
/// without a file (the bare flange), so a controller without tool files reports exactly what it
/// was given.
pub fn flange_for(tools: &BTreeMap<u8, [f64; 6]>, tool: u8, tcp: &[f64; 6]) -> [f64; 6] {
    match tools.get(&tool) {
        Some(t) => mm_deg_from_pose(&(pose_from_mm_deg(tcp) * pose_from_mm_deg(t).inverse())),
        None => *tcp,
    }
}

/// The TCP (mm, deg) of `tool` when the flange is at `flange`.
pub fn tcp_of(tools: &BTreeMap<u8, [f64; 6]>, tool: u8, flange: &[f64; 6]) -> [f64; 6] {
    match tools.get(&tool) {
        Some(t) => mm_deg_from_pose(&(pose_from_mm_deg(flange) * pose_from_mm_deg(t))),
        None => *flange,
    }
}
