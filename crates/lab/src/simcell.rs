//! The rapier plant as a [`Cell`]: the adapter between `cellsim` and the runtime.

use cellsim::Plant;

use cellctl_runtime::cell::{
    BodyRole, Cell, LinkInfo, MoveSemantics, PlannedScene, Pose, Scene, SceneBody, WrenchSample,
};
use cellctl_runtime::force_loop::VACUUM_OUTPUT;
use cellctl_runtime::{Error, Result};

/// The simulated cell: one plant step per base tick, one sensor sample per step. A command is
/// acknowledged when it reaches the servo (after the link delay), as a robot controller's reply
/// would arrive.
pub struct SimCell {
    plant: Plant,
    in_flight: std::collections::VecDeque<(f64, u64)>,
    acked: Option<u64>,
    seq: u64,
    sample: Option<WrenchSample>,
}

impl SimCell {
    /// Wraps a plant.
    pub fn new(plant: Plant) -> SimCell {
        SimCell {
            plant,
            in_flight: Default::default(),
            acked: None,
            seq: 0,
            sample: None,
        }
    }

    /// The plant (for scenario checks after a run).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
}

/// The plant's bodies as a scene (the shapes rapier simulates).
pub fn scene_of(plant: &Plant) -> Scene {
    Scene {
        robot_base: plant.config().robot_base,
        bodies: plant.bodies().into_iter().map(scene_body).collect(),
    }
}

/// A plant body as the runtime's scene body.
fn scene_body(b: cellsim::BodyView) -> SceneBody {
    SceneBody {
        name: b.name,
        role: match b.kind {
            cellsim::BodyKind::Fixed => BodyRole::Fixed,
            cellsim::BodyKind::Tool => BodyRole::Tool,
            cellsim::BodyKind::Part => BodyRole::Part,
            cellsim::BodyKind::Obstacle => BodyRole::Obstacle,
        },
        solids: b.solids,
    }
}

/// The cell a real run expects, from the scenario's plant configuration (no physics is built:
/// [`cellsim::PlantConfig::layout`]): the fixed bodies and obstacles where the plan has them and
/// the tool on the measured TCP; no parts (where a part really is, a real cell does not tell).
pub fn planned_scene(cfg: &cellsim::PlantConfig) -> PlannedScene {
    let mut scene = Scene {
        robot_base: cfg.robot_base,
        bodies: Vec::new(),
    };
    let (mut poses, mut tool) = (Vec::new(), None);
    for (b, pose) in cfg.layout() {
        let b = scene_body(b);
        if b.role == BodyRole::Part {
            continue;
        }
        if b.role == BodyRole::Tool {
            // The tool body's frame is the flange: the tool's length behind the TCP.
            let in_tcp = Pose::translation(0.0, 0.0, -cfg.tool.length_m);
            tool = Some((scene.bodies.len(), in_tcp));
        }
        poses.push(pose);
        scene.bodies.push(b);
    }
    PlannedScene { scene, poses, tool }
}

/// What the plant's servo is, as the loop sees it.
pub fn link_of(servo: &cellsim::ServoConfig) -> LinkInfo {
    match servo.motion {
        cellsim::ServoMotion::Replace => LinkInfo {
            command_period_s: servo.command_period_s,
            latency_s: servo.delay_s + servo.command_period_s + servo.lag_s,
            semantics: MoveSemantics::Replace,
        },
        // One small correction (0.1 mm): delay, the move, the in-position settle.
        cellsim::ServoMotion::MoveAndWait(p) => LinkInfo {
            command_period_s: servo.command_period_s,
            latency_s: servo.delay_s + p.duration_s(1e-4) + p.settle_s,
            semantics: MoveSemantics::Wait,
        },
    }
}

impl Cell for SimCell {
    fn link(&self) -> LinkInfo {
        link_of(&self.plant.config().servo)
    }

    fn robot_running(&self) -> bool {
        self.plant.robot_running()
    }

    fn tick(&mut self, tick: u64, dt_s: f64) -> Result<()> {
        let _ = (tick, dt_s); // the plant keeps its own step, fixed at construction
        self.plant
            .step()
            .map_err(|e| Error::cell_from("plant step", e))?;
        let now = self.plant.time_s();
        while let Some(&(due, seq)) = self.in_flight.front() {
            if due > now + 1e-9 {
                break;
            }
            self.acked = Some(seq);
            self.in_flight.pop_front();
        }
        let r = self.plant.read_sensor();
        self.seq += 1;
        self.sample = Some(WrenchSample {
            seq: self.seq,
            t_ns: (r.t_s * 1e9).round() as u64,
            wrench: r.wrench,
        });
        Ok(())
    }

    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.sample.take()
    }

    fn measured_tcp(&self) -> Pose {
        self.plant.tcp()
    }

    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> Result<()> {
        if !self.plant.command_tcp(*pose) {
            // A busy controller refuses the move: no acknowledgement, and the loop's ack
            // deadline decides.
            return Ok(());
        }
        let due = self.plant.time_s() + self.plant.config().servo.delay_s;
        self.in_flight.push_back((due, seq));
        Ok(())
    }

    fn acked_seq(&self) -> Option<u64> {
        self.acked
    }

    fn set_output(&mut self, output: u16, on: bool) -> Result<()> {
        if output != VACUUM_OUTPUT {
            return Err(Error::cell(format!(
                "digital output {output} is not wired in the simulated cell (vacuum is {VACUUM_OUTPUT})"
            )));
        }
        self.plant.set_vacuum(on);
        Ok(())
    }

    fn scene(&self) -> Option<Scene> {
        Some(scene_of(&self.plant))
    }

    fn body_pose(&self, i: usize) -> Option<Pose> {
        self.plant.body_pose(i)
    }
}

impl std::fmt::Debug for SimCell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimCell").finish_non_exhaustive()
    }
}
