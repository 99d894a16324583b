//! A task: what one force-loop run is asked to do — the nominal path, the loop configuration it
//! runs with and the cell as planned — made once, from a built-in scenario or a planned cell, and
//! handed to what runs it (the simulated plant, or a real controller through the live cell).
//!
//! A run's own settings ([`RunSettings`]) go into the configuration when it is loaded
//! ([`LoopConfig::load_with`], checked there, before anything connects); the task's final
//! configuration (with what the scenario or the plan set) is checked when the task is made and
//! not again: [`crate::force_loop::run_task`] and the live run take the task as checked. A task
//! holds no simulator: its scene is a description ([`PlannedScene`]).

use crate::cell::{LinkInfo, PlannedScene};
use crate::config::LoopConfig;
use crate::path::Waypoints;
use crate::Result;

pub use crate::config::RunSettings;

/// What makes a run's task once the robot link is known (the guarded approach's speed is planned
/// for it): a built-in scenario or a planned cell (`cellctl_lab::scenarios::TaskPlan`). The live
/// run asks for the task after it has measured the link, so the planning plugs in from above.
pub trait TaskPlanner {
    /// The task for `link` (`None`: not known, as for a job the controller runs itself).
    fn plan_task(&self, link: Option<LinkInfo>) -> std::result::Result<Task, PlanError>;
}

/// Why a task could not be planned (the planner's own error: a cell file, a part, a pose).
pub type PlanError = Box<dyn std::error::Error + Send + Sync>;

/// One run's path, configuration and planned cell, its configuration checked.
#[derive(Debug, Clone)]
pub struct Task {
    config: LoopConfig,
    path: Waypoints,
    scene: PlannedScene,
}

impl Task {
    /// The task of running `path` with `config` in the cell `scene` plans; fails naming the
    /// configuration field out of its range.
    pub fn new(config: LoopConfig, path: Waypoints, scene: PlannedScene) -> Result<Task> {
        config.validate()?;
        Ok(Task {
            config,
            path,
            scene,
        })
    }

    /// The loop configuration (checked).
    pub fn config(&self) -> &LoopConfig {
        &self.config
    }

    /// The nominal path.
    pub fn path(&self) -> &Waypoints {
        &self.path
    }

    /// The cell as planned (for the log's 3D scene of a cell that cannot see its bodies).
    pub fn scene(&self) -> &PlannedScene {
        &self.scene
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ContactAxes, ControllerKind};
    use crate::path::Interp;

    fn path() -> Waypoints {
        Waypoints::down_through(
            &[
                ([0.3, 0.0, 0.3], 0.0, Interp::MinJerk),
                ([0.3, 0.0, 0.2], 1.0, Interp::Linear),
            ],
            true,
        )
        .unwrap()
    }

    #[test]
    fn the_run_settings_are_in_the_loaded_configuration() {
        let settings = RunSettings {
            controller: Some(ControllerKind::Pi),
            sensor_timeout_ms: Some(250.0),
            contact_axes: Some(ContactAxes::All),
        };
        let shipped = crate::config::Shipped::Tuned;
        let base = LoopConfig::load(None, shipped).unwrap();
        assert_ne!(base.controller.kind, ControllerKind::Pi);
        let cfg = LoopConfig::load_with(None, shipped, &settings).unwrap();
        assert_eq!(cfg.controller.kind, ControllerKind::Pi);
        assert_eq!(cfg.safety.sensor_timeout_ms, 250.0);
        assert_eq!(cfg.contact.axes, ContactAxes::All);
        // Unset settings leave the configuration as it is.
        let same = LoopConfig::load_with(None, shipped, &RunSettings::default()).unwrap();
        assert_eq!(same, base);
        let t = Task::new(cfg.clone(), path(), PlannedScene::default()).unwrap();
        assert_eq!(t.config(), &cfg);
    }

    #[test]
    fn a_setting_or_a_task_out_of_range_is_refused_naming_its_field() {
        for bad in [0.0, -1.0, f64::NAN] {
            let settings = RunSettings {
                sensor_timeout_ms: Some(bad),
                ..RunSettings::default()
            };
            let e = LoopConfig::load_with(None, crate::config::Shipped::Default, &settings)
                .unwrap_err()
                .to_string();
            assert!(e.contains("safety.sensor_timeout_ms"), "{e}");
            let mut cfg = LoopConfig::default();
            cfg.safety.sensor_timeout_ms = bad;
            let e = Task::new(cfg, path(), PlannedScene::default())
                .unwrap_err()
                .to_string();
            assert!(e.contains("safety.sensor_timeout_ms"), "{e}");
        }
    }
}
