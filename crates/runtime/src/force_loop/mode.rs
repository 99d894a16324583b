//! The loop's mode and how the run ends, the state the `control` task steps: taring → free
//! motion along the nominal path → (contact) force control → held, released or ended; a latched
//! fault switches to stopping. In free motion it detects contact (guarded part of the path) and
//! unexpected contact (elsewhere: [`CollisionDetector`]).

use nalgebra::Vector3;

use crate::cell::Pose;
use crate::collision::{CollisionDetector, Detection};
use crate::config::{AfterContact, CollisionReaction, ContactAxes, LoopConfig};
use crate::path::NominalPath;
use crate::record::{EndReason, Event, Mode};

use super::CollisionReport;

/// The span over which the planned acceleration is differenced (s): long enough to smooth a path
/// of linear segments through sampled points.
const ACCEL_SPAN_S: f64 = 0.01;

/// The planned acceleration's magnitude at `t_s` (m/s²) and the planned velocity there (m/s).
pub(super) fn planned_motion(path: &dyn NominalPath, t_s: f64) -> (f64, Vector3<f64>) {
    let h = ACCEL_SPAN_S;
    let p = |t: f64| path.sample(t).pose.translation.vector;
    let (a, b, c) = (p(t_s - h), p(t_s), p(t_s + h));
    (((c - 2.0 * b + a) / (h * h)).norm(), (b - a) / h)
}

/// What a free-motion tick found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Free {
    /// Nothing: the path time advanced.
    Moving,
    /// Contact on the guarded part of the path, |F| on the watched axes (N).
    Contact(f64),
    /// An unexpected contact off the guarded part.
    Collision(Detection),
}

/// The mode machine.
pub(super) struct Supervisor {
    mode: Mode,
    /// Consecutive control ticks above the contact threshold on the guarded path.
    above: u32,
    contact_tick: Option<u64>,
    path_t_s: f64,
    guarded_logged: bool,
    released: bool,
    end: Option<(EndReason, u64)>,
    collision: CollisionDetector,
    collided: Option<CollisionReport>,
    /// Force control after an unexpected contact works about the pose measured then, not the
    /// nominal point (which the transfer's speed has carried ahead).
    anchor: Option<Pose>,
    /// Where the stop sequence backs off to (unit, base frame): along the path back, after a
    /// collision; `None`: the tool's −Z.
    back_dir: Option<Vector3<f64>>,
    // From the configuration and the link.
    dt_s: f64,
    ctrl_dt_s: f64,
    link_latency_s: f64,
    threshold_n: f64,
    samples: u32,
    /// Which of Fx Fy Fz contact detection watches.
    watched: [bool; 3],
    selection: [bool; 6],
    hold_s: f64,
    after: AfterContact,
    transfer: CollisionReaction,
}

impl Supervisor {
    /// At the start of a run: taring. `window_steps` is the collision detector's residual window.
    pub(super) fn new(cfg: &LoopConfig, link_latency_s: f64, window_steps: usize) -> Self {
        let dt_s = cfg.dt_s();
        let sel = cfg.controller.selection;
        let any = sel[..3].iter().any(|&s| s);
        let all = cfg.contact.axes == ContactAxes::All || !any;
        Supervisor {
            mode: Mode::Taring,
            above: 0,
            contact_tick: None,
            path_t_s: 0.0,
            guarded_logged: false,
            released: false,
            end: None,
            collision: CollisionDetector::new(
                cfg.collision.margin_n,
                cfg.collision.samples,
                cfg.conditioning.tool_mass_kg,
                window_steps,
            ),
            collided: None,
            anchor: None,
            back_dir: None,
            dt_s,
            ctrl_dt_s: dt_s * f64::from(cfg.schedule.controller_every),
            link_latency_s,
            threshold_n: cfg.contact.threshold_n,
            samples: cfg.contact.samples.max(1),
            watched: [all || sel[0], all || sel[1], all || sel[2]],
            selection: sel,
            hold_s: cfg.contact.hold_s,
            after: cfg.contact.after,
            transfer: cfg.collision.transfer,
        }
    }

    pub(super) fn mode(&self) -> Mode {
        self.mode
    }

    /// Where along the nominal path the loop is (s).
    pub(super) fn path_t_s(&self) -> f64 {
        self.path_t_s
    }

    /// Whether the part was released in controlled contact.
    pub(super) fn released(&self) -> bool {
        self.released
    }

    pub(super) fn contact_tick(&self) -> Option<u64> {
        self.contact_tick
    }

    pub(super) fn collided(&self) -> Option<CollisionReport> {
        self.collided
    }

    pub(super) fn anchor(&self) -> Option<Pose> {
        self.anchor
    }

    pub(super) fn back_dir(&self) -> Option<Vector3<f64>> {
        self.back_dir
    }

    pub(super) fn peak_residual_n(&self) -> Option<f64> {
        self.collision.peak_residual_n()
    }

    /// How and when the run is to end, if decided.
    pub(super) fn end(&self) -> Option<(EndReason, u64)> {
        self.end
    }

    /// Ends at `tick` for `reason` unless an end is already decided.
    pub(super) fn end_at(&mut self, reason: EndReason, tick: u64) {
        if self.end.is_none() {
            self.end = Some((reason, tick));
        }
    }

    /// Ends at `tick` for `reason`, whatever was decided before (the cell failed, a fault).
    pub(super) fn end_now(&mut self, reason: EndReason, tick: u64) {
        self.end = Some((reason, tick));
    }

    /// Switches mode; the event when it changes.
    pub(super) fn set_mode(&mut self, mode: Mode) -> Option<Event> {
        (self.mode != mode).then(|| {
            self.mode = mode;
            Event::Mode { mode }
        })
    }

    /// The first control tick on the guarded part of the path, in free motion: its event, once.
    pub(super) fn note_guarded(&mut self, path_guarded: bool) -> Option<Event> {
        (self.mode == Mode::FreeMotion && !self.guarded_logged && path_guarded).then(|| {
            self.guarded_logged = true;
            Event::Guarded
        })
    }

    /// The tare is complete with `bias`: its event, then free motion.
    pub(super) fn tared(&mut self, bias: [f64; 6], mut event: impl FnMut(Event)) {
        event(Event::Tare { bias });
        if let Some(e) = self.set_mode(Mode::FreeMotion) {
            event(e);
        }
    }

    /// A free-motion control tick on the filtered wrench `f`: contact on the guarded part of the
    /// path once `contact.samples` ticks in a row are above the threshold on the watched axes; off
    /// it, an unexpected contact when the collision detector finds a force the planned motion
    /// does not explain; otherwise the path time advances, and at the path's end the run is set
    /// to end (no contact on a path that expected one, complete otherwise) once the robot is
    /// there, about three link latencies later.
    pub(super) fn free_motion(&mut self, tick: u64, f: &[f64; 6], path: &dyn NominalPath) -> Free {
        // The force components contact detection looks at, on the approach and on the transfers
        // alike (`contact.axes = selected`: a host's stalls make a streamed transfer jerky, and
        // its inertial load shows on the other axes).
        let mut watched = [f[0], f[1], f[2]];
        for (w, &on) in watched.iter_mut().zip(&self.watched) {
            if !on {
                *w = 0.0;
            }
        }
        let mag = watched.iter().map(|v| v * v).sum::<f64>().sqrt();
        let guarded = path.guarded(self.path_t_s);
        if mag > self.threshold_n && guarded {
            self.above += 1;
        } else {
            self.above = 0;
        }
        let hit = if guarded {
            self.collision.idle();
            None
        } else {
            let (accel, _) = planned_motion(path, self.path_t_s);
            self.collision.step(accel, &watched)
        };
        if let Some(hit) = hit {
            return Free::Collision(hit);
        }
        if self.above >= self.samples {
            return Free::Contact(mag);
        }
        self.path_t_s += self.ctrl_dt_s;
        if self.path_t_s >= path.duration_s() {
            self.path_t_s = path.duration_s();
            // A path that expected contact and ends without it is its own outcome: the robot
            // stays where the path ended, the vacuum as the path left it.
            let dwell = (3.0 * self.link_latency_s / self.dt_s).ceil() as u64;
            let reason = if path.expects_contact() {
                EndReason::NoContact
            } else {
                EndReason::PathComplete
            };
            self.end_at(reason, tick + dwell);
        }
        Free::Moving
    }

    /// An unexpected contact at `tick`, the TCP at `measured`: the reaction the configuration
    /// gives for its direction, and its event. Complying anchors force control at `measured`;
    /// either way a stop backs off along the path it came.
    pub(super) fn on_collision(
        &mut self,
        tick: u64,
        hit: &Detection,
        path: &dyn NominalPath,
        measured: Pose,
    ) -> (CollisionReaction, Event) {
        let reaction =
            crate::collision::reaction_for(self.transfer, &hit.direction, &self.selection);
        self.collided = Some(CollisionReport {
            time_s: tick as f64 * self.dt_s,
            force_n: hit.force_n,
            explained_n: hit.explained_n,
            reaction,
        });
        let (_, v) = planned_motion(path, self.path_t_s);
        self.back_dir = (v.norm() > 1e-4).then(|| -v.normalize());
        if reaction == CollisionReaction::Comply {
            self.anchor = Some(measured);
        }
        (
            reaction,
            Event::Collision {
                force_n: hit.force_n,
                explained_n: hit.explained_n,
                reaction,
            },
        )
    }

    /// Contact declared at `tick` with |F| `force_n`: force control. An end decided because the
    /// path ran out is taken back. Its events, in order.
    pub(super) fn enter_force_control(
        &mut self,
        tick: u64,
        force_n: f64,
        mut event: impl FnMut(Event),
    ) {
        self.contact_tick = Some(tick);
        if matches!(
            self.end,
            Some((EndReason::PathComplete | EndReason::NoContact, _))
        ) {
            self.end = None;
        }
        event(Event::Contact { force_n });
        if let Some(e) = self.set_mode(Mode::ForceControl) {
            event(e);
        }
    }

    /// A force-control tick: once the contact has been held `contact.hold_s`, what follows it.
    /// A surface the plan did not expect is never where the part belongs: held, then ended.
    pub(super) fn hold(&mut self, tick: u64) {
        let since = tick - self.contact_tick.unwrap_or(tick);
        if (since as f64 * self.dt_s) < self.hold_s {
            return;
        }
        let after = self.collided.map_or(Some(self.after), |_| None);
        match after {
            None => self.end_at(EndReason::CollisionHeld, tick),
            Some(AfterContact::HoldThenEnd) => self.end_at(EndReason::ContactHeld, tick),
            Some(AfterContact::HoldThenRelease) => {
                if !self.released {
                    self.released = true;
                    // Give the valve and the part 0.25 s before ending.
                    let dwell = (0.25 / self.dt_s) as u64;
                    self.end_at(EndReason::Released, tick + dwell);
                }
            }
        }
    }

    /// A latched fault at `tick`: stopping, the run to end at `end_tick`.
    pub(super) fn stop(&mut self, end_tick: u64) -> Option<Event> {
        self.end = Some((EndReason::Fault, end_tick));
        self.set_mode(Mode::Stopping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::Waypoints;

    fn fz(n: f64) -> [f64; 6] {
        [0.0, 0.0, n, 0.0, 0.0, 0.0]
    }

    fn free(cfg: &LoopConfig) -> Supervisor {
        let mut s = Supervisor::new(cfg, 0.002, 10);
        s.tared([0.0; 6], |_| {});
        assert_eq!(s.mode(), Mode::FreeMotion);
        s
    }

    /// 3 cm down at 2 cm/s, then 1 s dwelling: a guarded approach throughout.
    fn approach() -> Waypoints {
        Waypoints::vertical_approach([0.4, 0.0, 0.05], 0.03, 0.02, 1.0)
    }

    #[test]
    fn contact_needs_its_samples_in_a_row_above_the_threshold() {
        let mut cfg = LoopConfig::default();
        cfg.contact.samples = 3;
        let th = cfg.contact.threshold_n;
        let path = approach();
        let mut s = free(&cfg);
        let above = fz(1.5 * th);
        // Two above, one below, two above: never three in a row.
        for f in [above, above, fz(0.0), above, above] {
            assert_eq!(s.free_motion(0, &f, &path), Free::Moving);
        }
        let t = s.path_t_s();
        let ctrl_dt_s = cfg.dt_s() * f64::from(cfg.schedule.controller_every);
        assert!((t - 5.0 * ctrl_dt_s).abs() < 1e-12, "path time {t}");
        assert_eq!(s.free_motion(9, &above, &path), Free::Contact(1.5 * th));
        // The path time stops where the contact was declared.
        assert_eq!(s.path_t_s(), t);
        let mut events = Vec::new();
        s.enter_force_control(9, 1.5 * th, |e| events.push(e));
        assert_eq!(s.mode(), Mode::ForceControl);
        assert_eq!(s.contact_tick(), Some(9));
        assert_eq!(
            events,
            [
                Event::Contact { force_n: 1.5 * th },
                Event::Mode {
                    mode: Mode::ForceControl
                }
            ]
        );
    }

    /// `contact.axes = selected` ignores a force on an axis force control does not drive.
    #[test]
    fn only_the_watched_axes_make_contact() {
        let mut cfg = LoopConfig::default();
        cfg.contact.axes = ContactAxes::Selected;
        cfg.contact.samples = 1;
        let th = cfg.contact.threshold_n;
        let path = approach();
        let mut s = free(&cfg);
        let sideways = [3.0 * th, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(s.free_motion(0, &sideways, &path), Free::Moving);
        cfg.contact.axes = ContactAxes::All;
        let mut s = free(&cfg);
        assert_eq!(s.free_motion(0, &sideways, &path), Free::Contact(3.0 * th));
    }

    /// The path runs out without contact: the run ends three link latencies later as no contact,
    /// and a contact in that time takes the end back.
    #[test]
    fn a_path_that_ends_without_contact_ends_the_run_as_no_contact() {
        let cfg = LoopConfig::default();
        let path = approach();
        let mut s = free(&cfg);
        let ctrl_dt_s = cfg.dt_s() * f64::from(cfg.schedule.controller_every);
        // The path time advances a control period a tick until it reaches the path's end.
        let mut tick = 0;
        while s.end().is_none() {
            assert_eq!(s.free_motion(tick, &fz(0.0), &path), Free::Moving);
            assert!(
                tick as f64 * ctrl_dt_s <= path.duration_s() + 1e-9,
                "tick {tick}"
            );
            tick += 1;
        }
        let last = tick - 1;
        assert!((last + 1) as f64 * ctrl_dt_s >= path.duration_s() - 1e-9);
        assert_eq!(s.path_t_s(), path.duration_s());
        let dwell = (3.0 * 0.002 / cfg.dt_s()).ceil() as u64;
        assert_eq!(s.end(), Some((EndReason::NoContact, last + dwell)));
        let ticks = tick;
        s.enter_force_control(ticks, 5.0, |_| {});
        assert_eq!(s.end(), None);
    }

    #[test]
    fn after_the_hold_the_part_is_released_or_the_run_ends() {
        let mut cfg = LoopConfig::default();
        cfg.contact.hold_s = 0.5;
        let hold_ticks = (0.5 / cfg.dt_s()).round() as u64;
        for (after, end) in [
            (
                AfterContact::HoldThenEnd,
                (EndReason::ContactHeld, 100 + hold_ticks),
            ),
            (
                AfterContact::HoldThenRelease,
                (
                    EndReason::Released,
                    100 + hold_ticks + (0.25 / cfg.dt_s()) as u64,
                ),
            ),
        ] {
            cfg.contact.after = after;
            let mut s = free(&cfg);
            s.enter_force_control(100, 5.0, |_| {});
            s.hold(100 + hold_ticks - 1);
            assert_eq!((s.end(), s.released()), (None, false), "{after:?}");
            s.hold(100 + hold_ticks);
            assert_eq!(s.end(), Some(end), "{after:?}");
            assert_eq!(s.released(), after == AfterContact::HoldThenRelease);
        }
    }

    /// Complying with an unexpected contact anchors force control at the measured pose, and its
    /// end is "collision held" whatever the configuration says to do after a contact; a stop
    /// backs off against the planned velocity.
    #[test]
    fn an_unexpected_contact_is_held_and_never_released() {
        let mut cfg = LoopConfig::default();
        cfg.contact.after = AfterContact::HoldThenRelease;
        cfg.collision.transfer = CollisionReaction::Comply;
        cfg.contact.hold_s = 0.1;
        let path = approach();
        let mut s = free(&cfg);
        // Halfway down: the planned velocity is −Z at 2 cm/s.
        for tick in 0..(0.75 / (cfg.dt_s() * f64::from(cfg.schedule.controller_every))) as u64 {
            s.free_motion(tick, &fz(0.0), &path);
        }
        let hit = Detection {
            force_n: 6.0,
            explained_n: 0.1,
            direction: Vector3::z(),
        };
        let measured = Pose::translation(0.4, 0.0, 0.035);
        let (reaction, event) = s.on_collision(1000, &hit, &path, measured);
        assert_eq!(reaction, CollisionReaction::Comply);
        assert!(matches!(event, Event::Collision { force_n, .. } if force_n == 6.0));
        assert_eq!(s.anchor(), Some(measured));
        let back = s.back_dir().expect("moving");
        assert!((back - Vector3::z()).norm() < 1e-9, "{back:?}");
        s.enter_force_control(1000, 6.0, |_| {});
        s.hold(1000 + (0.1 / cfg.dt_s()).round() as u64);
        assert_eq!(s.end().map(|e| e.0), Some(EndReason::CollisionHeld));
        assert!(!s.released());
    }
}
