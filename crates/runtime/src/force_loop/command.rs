//! The `command` task's state: what the robot is sent — the nominal point, the nominal point
//! corrected by the controller in force control, or the stop sequence's back-off — numbered,
//! and the vacuum output as the path and the mode want it.

use nalgebra::{Translation3, Vector3};

use super::correction_isometry;
use crate::cell::Pose;
use crate::config::LoopConfig;
use crate::record::Mode;

/// The stop sequence: from the hold pose, straight along `dir` for `distance_m` at `speed_m_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StopPlan {
    start: Pose,
    dir: Vector3<f64>,
    distance_m: f64,
    speed_m_s: f64,
    start_tick: u64,
}

impl StopPlan {
    /// A fault latched at `tick` with the TCP at `start`: back off along `dir` (unit) by
    /// `safety.back_off_mm` at `safety.back_off_speed_mm_s`, from the next command tick on, so
    /// the first stop command is exactly the hold pose. With the tick the run ends on: the
    /// back-off's time, 50 ms to settle and one command period.
    pub(super) fn new(
        cfg: &LoopConfig,
        start: Pose,
        dir: Vector3<f64>,
        tick: u64,
    ) -> (StopPlan, u64) {
        let s = &cfg.safety;
        let distance_m = s.back_off_mm.max(0.0) * 1e-3;
        let speed_m_s = s.back_off_speed_mm_s * 1e-3;
        let every = u64::from(cfg.schedule.command_every);
        let start_tick = (tick / every + 1) * every;
        let settle_s = 0.05;
        let ticks = ((distance_m / speed_m_s + settle_s) / cfg.dt_s()).ceil() as u64 + every;
        (
            StopPlan {
                start,
                dir,
                distance_m,
                speed_m_s,
                start_tick,
            },
            start_tick + ticks,
        )
    }

    /// The stop pose at `tick`.
    pub(super) fn pose_at(&self, tick: u64, dt_s: f64) -> Pose {
        let s = ((tick.saturating_sub(self.start_tick)) as f64 * dt_s * self.speed_m_s)
            .min(self.distance_m);
        Pose::from_parts(
            Translation3::from(self.start.translation.vector + self.dir * s),
            self.start.rotation,
        )
    }
}

/// The commands sent and the output set.
#[derive(Debug, Default)]
pub(super) struct Commander {
    seq: u64,
    last_target: Option<Pose>,
    vacuum: Option<bool>,
    stop: Option<StopPlan>,
}

impl Commander {
    /// The last pose sent.
    pub(super) fn last_target(&self) -> Option<Pose> {
        self.last_target
    }

    /// The stop sequence from now on.
    pub(super) fn stop(&mut self, plan: StopPlan) {
        self.stop = Some(plan);
    }

    /// The pose to command at `tick` in `mode`: the stop sequence's when stopping; in force
    /// control the correction (tool frame) applied to `anchor` or, without one, to the nominal
    /// point; the nominal point otherwise.
    pub(super) fn target(
        &self,
        tick: u64,
        dt_s: f64,
        mode: Mode,
        nominal: &Pose,
        anchor: Option<Pose>,
        correction: &[f64; 6],
    ) -> Pose {
        match (mode, &self.stop) {
            (Mode::Stopping, Some(stop)) => stop.pose_at(tick, dt_s),
            (Mode::ForceControl, _) => anchor.unwrap_or(*nominal) * correction_isometry(correction),
            _ => *nominal,
        }
    }

    /// The number of the command about to be sent to `target`.
    pub(super) fn send(&mut self, target: Pose) -> u64 {
        let seq = self.seq;
        self.seq += 1;
        self.last_target = Some(target);
        seq
    }

    /// The vacuum the mode wants: a stop keeps whatever the gripper holds (dropping a part is
    /// never the safe reaction); otherwise the path's, off once released. `Some` when it changes
    /// (the first time always).
    pub(super) fn vacuum(&mut self, mode: Mode, path_vacuum: bool, released: bool) -> Option<bool> {
        let want = match mode {
            Mode::Stopping => self.vacuum.unwrap_or(false),
            _ => path_vacuum && !released,
        };
        (self.vacuum != Some(want)).then(|| {
            self.vacuum = Some(want);
            want
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn the_stop_starts_at_the_hold_pose_and_backs_off_at_its_speed() {
        let mut cfg = LoopConfig::default();
        cfg.schedule.command_every = 8;
        cfg.safety.back_off_mm = 20.0;
        cfg.safety.back_off_speed_mm_s = 50.0;
        let hold = Pose::translation(0.4, 0.1, 0.2);
        let up = Vector3::z();
        let (plan, end) = StopPlan::new(&cfg, hold, up, 13);
        let dt = cfg.dt_s();
        // The next command tick after 13 is 16.
        assert_eq!(plan.pose_at(16, dt), hold);
        assert_eq!(plan.pose_at(13, dt), hold);
        // 10 ms later: 0.5 mm.
        let ticks_10ms = (0.01 / dt).round() as u64;
        let z = plan.pose_at(16 + ticks_10ms, dt).translation.z;
        assert!((z - (0.2 + 0.5e-3)).abs() < 1e-12, "{z}");
        // 20 mm at 50 mm/s: 0.4 s, then it stays.
        let full = plan.pose_at(16 + (0.5 / dt) as u64, dt).translation.z;
        assert!((full - 0.22).abs() < 1e-12, "{full}");
        // The run ends after the back-off, 50 ms and one command period.
        let want = 16 + ((0.4 + 0.05) / dt).ceil() as u64 + 8;
        assert_eq!(end, want);
    }

    /// In force control the correction is a displacement in the tool frame: with the tool
    /// pointing down (180° about X), +Z of the tool is −Z of the base.
    #[test]
    fn the_correction_moves_along_the_tool_axes() {
        let c = Commander::default();
        let down = Pose::from_parts(
            Translation3::new(0.4, 0.0, 0.1),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        let corr = [1.0, 0.0, 2.0, 0.0, 0.0, 0.0];
        let t = c.target(0, 1e-3, Mode::ForceControl, &down, None, &corr);
        let want = Vector3::new(0.401, 0.0, 0.098);
        assert!((t.translation.vector - want).norm() < 1e-12, "{t:?}");
        // About an anchor when there is one; the nominal point in free motion.
        let anchor = Pose::from_parts(Translation3::new(0.5, 0.0, 0.1), down.rotation);
        let t = c.target(0, 1e-3, Mode::ForceControl, &down, Some(anchor), &corr);
        assert!((t.translation.vector - Vector3::new(0.501, 0.0, 0.098)).norm() < 1e-12);
        assert_eq!(
            c.target(0, 1e-3, Mode::FreeMotion, &down, Some(anchor), &corr),
            down
        );
    }

    #[test]
    fn a_stop_keeps_the_vacuum_and_a_release_drops_it() {
        let mut c = Commander::default();
        assert_eq!(c.vacuum(Mode::FreeMotion, true, false), Some(true));
        assert_eq!(c.vacuum(Mode::ForceControl, true, false), None);
        // Stopping: the path may say off, the gripper keeps the part.
        assert_eq!(c.vacuum(Mode::Stopping, false, false), None);
        let mut c = Commander::default();
        c.vacuum(Mode::FreeMotion, true, false);
        assert_eq!(c.vacuum(Mode::ForceControl, true, true), Some(false));
        assert_eq!(c.send(Pose::identity()), 0);
        assert_eq!(c.send(Pose::identity()), 1);
    }
}
