//! The rapier plant.

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rapier3d::math::Pose as RPose;
use rapier3d::prelude::*;

use crate::convert::{from_rapier, nvec, to_rapier};
use crate::scene::{Mount, ObstacleShape, PlantConfig};
use crate::servo::Servo;
use crate::{Pose, SimError, Solid};

/// One sensor sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchReading {
    /// Simulated time of the sample (s).
    pub t_s: f64,
    /// Fx Fy Fz (N), Mx My Mz (N·m): external load on the tool in the sensor frame, with bias, noise
    /// and quantisation.
    pub wrench: [f64; 6],
}

/// SplitMix64: small, seedable, identical on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1].
    pub fn next_f64(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

#[derive(Debug, Clone, Copy)]
struct ObstacleState {
    body: RigidBodyHandle,
    rest: Pose,
    axis: Option<Vector3<f64>>,
}

#[derive(Debug, Clone, Copy)]
struct Grasp {
    cup: usize,
    joint: ImpulseJointHandle,
    /// Grasp frame on the tool (the suction point).
    frame_tool: Pose,
    /// Grasp frame on the cup, chosen so both coincide when the grasp was made.
    frame_cup: Pose,
}

/// The plant. Drive it with [`Plant::command_tcp`], [`Plant::set_vacuum`] and [`Plant::step`];
/// read it with [`Plant::read_sensor`] and [`Plant::tcp`].
pub struct Plant {
    cfg: PlantConfig,
    world: PhysicsWorld,
    table: RigidBodyHandle,
    flange: RigidBodyHandle,
    tool: RigidBodyHandle,
    cups: Vec<RigidBodyHandle>,
    obstacles: Vec<ObstacleState>,
    grasp: Option<Grasp>,
    vacuum: bool,
    grasp_breaks: u32,
    /// A broken grasp has lost its seal: no new grasp until the vacuum is switched off and on.
    seal_lost: bool,
    servo: Servo,
    t_s: f64,
    steps: u64,
    rng: SplitMix64,
    tcp_offset: Pose,
    sensor_delta: [f64; 6],
    sensor_rate: [f64; 6],
    sensor_damping: [f64; 2],
    /// The largest bellows compression so far (m).
    max_compression_m: f64,
}

/// Obstacles do not touch the table: their mount *is* their support (its spring is the
/// environment stiffness), so a hammer lying on the table yields to the cup instead of being held
/// rigidly by the table top.
const TABLE_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_1,
    Group::ALL.difference(Group::GROUP_2),
    InteractionTestMode::And,
);
const OBSTACLE_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_2,
    Group::ALL.difference(Group::GROUP_1),
    InteractionTestMode::And,
);
/// The gripper body's solver group, and the solver groups of a grasped cup: the grasp joint alone
/// couples the two (with the bellows' stroke as its limit), so their contact never carries force,
/// whichever step rapier created the contact pair in (a pair created before the grasp joint keeps
/// being solved after the joint disables contacts; one created after it is filtered out).
const TOOL_SOLVER_GROUPS: InteractionGroups =
    InteractionGroups::new(Group::GROUP_3, Group::ALL, InteractionTestMode::And);
const GRASPED_SOLVER_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::ALL,
    Group::ALL.difference(Group::GROUP_3),
    InteractionTestMode::And,
);

/// How far the bellows may be compressed past its stroke before the plant refuses to go on (m):
/// the joint limit that ends the stroke is a stiff constraint, not a rigid one, and yields by
/// micrometres under the largest loads of the contact benchmark.
pub const STROKE_TOLERANCE_M: f64 = 2e-4;

/// Rotation taking local Y (parry's cylinder axis) to local Z.
fn y_to_z() -> Rotation {
    Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)
}

fn positive(field: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::Parameter {
            field: field.to_string(),
            value: v.to_string(),
            expected: "a finite number > 0",
        })
    }
}

/// Relative displacement of `b` in the frame of `a`: translation and scaled rotation axis.
fn delta(a: &Pose, b: &Pose) -> [f64; 6] {
    let rel = a.inverse() * b;
    let t = rel.translation.vector;
    let r = rel.rotation.scaled_axis();
    [t.x, t.y, t.z, r.x, r.y, r.z]
}

fn spring_joint(
    frame1: Pose,
    frame2: Pose,
    k_lin: f64,
    c_lin: f64,
    k_ang: f64,
    c_ang: f64,
) -> GenericJoint {
    let mut b = GenericJointBuilder::new(JointAxesMask::empty())
        .local_frame1(to_rapier(&frame1))
        .local_frame2(to_rapier(&frame2))
        .contacts_enabled(false);
    for (axis, k, c) in [
        (JointAxis::LinX, k_lin, c_lin),
        (JointAxis::LinY, k_lin, c_lin),
        (JointAxis::LinZ, k_lin, c_lin),
        (JointAxis::AngX, k_ang, c_ang),
        (JointAxis::AngY, k_ang, c_ang),
        (JointAxis::AngZ, k_ang, c_ang),
    ] {
        b = b
            .motor_position(axis, 0.0, k, c)
            .motor_model(axis, MotorModel::ForceBased);
    }
    b.build()
}

impl Plant {
    /// Builds the plant from `cfg`.
    #[allow(
        clippy::too_many_lines,
        reason = "the scene is built body by body in one fixed order, which the determinism tests depend on"
    )]
    pub fn new(cfg: PlantConfig) -> Result<Plant, SimError> {
        positive("physics_dt_s", cfg.physics_dt_s)?;
        positive("sensor.stiffness_n_per_m", cfg.sensor.stiffness_n_per_m)?;
        positive(
            "sensor.stiffness_nm_per_rad",
            cfg.sensor.stiffness_nm_per_rad,
        )?;
        positive("tool.mass_kg", cfg.tool.mass_kg)?;
        positive("tool.length_m", cfg.tool.length_m)?;
        positive(
            "contact_natural_frequency_hz",
            cfg.contact_natural_frequency_hz,
        )?;
        positive("contact_prediction_m", cfg.contact_prediction_m)?;
        for (i, c) in cfg.cups.iter().enumerate() {
            positive(&format!("cups[{i}].mass_kg"), c.mass_kg)?;
            positive(&format!("cups[{i}].radius_m"), c.radius_m)?;
            positive(&format!("cups[{i}].height_m"), c.height_m)?;
        }
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.80665);
        let p = &mut world.integration_parameters;
        p.dt = cfg.physics_dt_s;
        p.num_solver_iterations = cfg.solver_iterations.max(1);
        p.friction_in_bias_pass = cfg.friction_in_bias_pass;
        // length_unit is 1 (metres), so the normalised distance is in metres.
        p.normalized_prediction_distance = cfg.contact_prediction_m;
        let soft = SpringCoefficients::new(cfg.contact_natural_frequency_hz, 1.0);
        p.contact_softness = soft;
        p.static_contact_softness = soft;

        let t = &cfg.table;
        let (table, _) = world.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(
                t.top_centre_m[0],
                t.top_centre_m[1],
                t.top_centre_m[2] - 0.5 * t.thickness_m,
            )),
            ColliderBuilder::cuboid(t.half_size_m[0], t.half_size_m[1], 0.5 * t.thickness_m)
                .friction(0.6)
                .collision_groups(TABLE_GROUPS),
        );

        let tcp_offset = Pose::from_parts(
            Translation3::new(0.0, 0.0, cfg.tool.length_m),
            UnitQuaternion::identity(),
        );
        let flange_pose = cfg.robot_base * cfg.start_tcp * tcp_offset.inverse();
        let flange = world.insert_body(
            RigidBodyBuilder::kinematic_position_based().pose(to_rapier(&flange_pose)),
        );
        let tool_len = cfg.tool.length_m;
        // With a bellows, the rigid body stops the stroke short of the suction point.
        let body_len = match cfg.bellows {
            Some(b) => {
                positive("bellows.stiffness_n_per_m", b.stiffness_n_per_m)?;
                if !(b.stroke_m >= 0.0 && b.stroke_m < 0.9 * tool_len) {
                    return Err(SimError::Parameter {
                        field: "bellows.stroke_m".into(),
                        value: b.stroke_m.to_string(),
                        expected: "a stroke >= 0 and shorter than the tool",
                    });
                }
                tool_len - b.stroke_m
            }
            None => tool_len,
        };
        let (tool, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .pose(to_rapier(&flange_pose))
                .can_sleep(false),
            ColliderBuilder::cylinder(0.5 * body_len, cfg.tool.radius_m)
                .position(RPose::from_parts(
                    Vector::new(0.0, 0.0, 0.5 * body_len),
                    y_to_z(),
                ))
                .mass(cfg.tool.mass_kg)
                .friction(0.6)
                .solver_groups(TOOL_SOLVER_GROUPS),
        );
        // Sensor damping from the damping ratio and the gripper's own mass / inertia.
        let inertia = cfg.tool.mass_kg * (tool_len * tool_len / 3.0);
        let s = &cfg.sensor;
        let c_lin = 2.0 * s.damping_ratio * (s.stiffness_n_per_m * cfg.tool.mass_kg).sqrt();
        let c_ang = 2.0 * s.damping_ratio * (s.stiffness_nm_per_rad * inertia).sqrt();
        world.insert_impulse_joint(
            flange,
            tool,
            spring_joint(
                Pose::identity(),
                Pose::identity(),
                s.stiffness_n_per_m,
                c_lin,
                s.stiffness_nm_per_rad,
                c_ang,
            ),
        );

        let mut cups = Vec::with_capacity(cfg.cups.len());
        for c in &cfg.cups {
            let (h, _) = world.insert(
                RigidBodyBuilder::dynamic().pose(to_rapier(&c.pose)),
                ColliderBuilder::cylinder(0.5 * c.height_m, c.radius_m)
                    .position(RPose::from_parts(
                        Vector::new(0.0, 0.0, 0.5 * c.height_m),
                        y_to_z(),
                    ))
                    .mass(c.mass_kg)
                    .friction(0.5),
            );
            cups.push(h);
        }

        let anchor = world.insert_body(RigidBodyBuilder::fixed());
        let mut obstacles = Vec::with_capacity(cfg.obstacles.len());
        for (i, o) in cfg.obstacles.iter().enumerate() {
            positive(&format!("obstacles[{i}].mass_kg"), o.mass_kg)?;
            let collider = match o.shape {
                ObstacleShape::Box { half_extents_m: he } => {
                    ColliderBuilder::cuboid(he[0], he[1], he[2])
                }
                ObstacleShape::Hammer {
                    handle_length_m: l,
                    handle_section_m: s,
                    head_size_m: hd,
                } => ColliderBuilder::compound(vec![
                    (
                        RPose::from_translation(Vector::new(0.5 * l, 0.0, 0.5 * s)),
                        SharedShape::cuboid(0.5 * l, 0.5 * s, 0.5 * s),
                    ),
                    (
                        RPose::from_translation(Vector::new(l - 0.5 * hd[0], 0.0, 0.5 * hd[2])),
                        SharedShape::cuboid(0.5 * hd[0], 0.5 * hd[1], 0.5 * hd[2]),
                    ),
                ]),
            }
            .mass(o.mass_kg)
            .friction(0.6)
            .collision_groups(OBSTACLE_GROUPS);
            let (body, axis) = match o.mount {
                Mount::Fixed => (
                    world
                        .insert(RigidBodyBuilder::fixed().pose(to_rapier(&o.pose)), collider)
                        .0,
                    None,
                ),
                Mount::Spring {
                    axis,
                    stiffness_n_per_m,
                    damping_n_s_per_m,
                } => {
                    positive(
                        &format!("obstacles[{i}].mount.stiffness_n_per_m"),
                        stiffness_n_per_m,
                    )?;
                    let a = Vector3::from(axis);
                    let Some(a) = a.try_normalize(1e-12) else {
                        return Err(SimError::Parameter {
                            field: format!("obstacles[{i}].mount.axis"),
                            value: format!("{axis:?}"),
                            expected: "a non-zero direction",
                        });
                    };
                    // The mount carries the obstacle's weight; its spring sees only the contact.
                    // It starts at rest at its mount, so it starts asleep: rapier skips its joint
                    // and contacts until something touches it (a contact wakes it before the
                    // bodies meet). The whole run is then cheaper by about a tenth and the same bit
                    // for bit (the digests of hammer, contact, free and stiff-wall did not move).
                    let (b, _) = world.insert(
                        RigidBodyBuilder::dynamic()
                            .pose(to_rapier(&o.pose))
                            .gravity_scale(0.0)
                            .sleeping(true),
                        collider,
                    );
                    let q =
                        UnitQuaternion::rotation_between(&Vector3::x(), &a).unwrap_or_else(|| {
                            UnitQuaternion::from_axis_angle(
                                &Vector3::z_axis(),
                                std::f64::consts::PI,
                            )
                        });
                    let frame1 = Pose::from_parts(o.pose.translation, q);
                    let frame2 =
                        Pose::from_parts(Translation3::identity(), o.pose.rotation.inverse() * q);
                    let joint = GenericJointBuilder::new(
                        JointAxesMask::LIN_Y | JointAxesMask::LIN_Z | JointAxesMask::ANG_AXES,
                    )
                    .local_frame1(to_rapier(&frame1))
                    .local_frame2(to_rapier(&frame2))
                    .motor_position(JointAxis::LinX, 0.0, stiffness_n_per_m, damping_n_s_per_m)
                    .motor_model(JointAxis::LinX, MotorModel::ForceBased)
                    .contacts_enabled(false)
                    .build();
                    world.insert_impulse_joint(anchor, b, joint);
                    (b, Some(a))
                }
            };
            obstacles.push(ObstacleState {
                body,
                rest: o.pose,
                axis,
            });
        }

        let servo = Servo::new(cfg.servo, cfg.start_tcp, cfg.physics_dt_s);
        let rng = SplitMix64::new(cfg.sensor.seed);
        Ok(Plant {
            world,
            table,
            flange,
            tool,
            cups,
            obstacles,
            grasp: None,
            vacuum: false,
            grasp_breaks: 0,
            seal_lost: false,
            servo,
            t_s: 0.0,
            steps: 0,
            rng,
            tcp_offset,
            sensor_delta: [0.0; 6],
            sensor_rate: [0.0; 6],
            sensor_damping: [c_lin, c_ang],
            max_compression_m: 0.0,
            cfg,
        })
    }

    /// The configuration the plant was built from.
    pub fn config(&self) -> &PlantConfig {
        &self.cfg
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// Commands the TCP to `pose` (robot base frame) now; it takes effect after the link delay.
    /// False when a move-and-wait controller refused it because a move is still running.
    pub fn command_tcp(&mut self, pose: Pose) -> bool {
        self.servo.command(self.t_s, pose)
    }

    /// Whether the robot reports "running" (a move-and-wait controller executing or settling a
    /// move; never for a streaming one).
    pub fn robot_running(&self) -> bool {
        self.servo.running(self.t_s)
    }

    /// Moves the controller refused because it was running.
    pub fn refused_moves(&self) -> u64 {
        self.servo.refused()
    }

    /// Switches the vacuum. On: a cup within reach is grasped on the next step. Off: releases.
    pub fn set_vacuum(&mut self, on: bool) {
        if !on {
            self.seal_lost = false;
        }
        self.vacuum = on;
    }

    /// The vacuum state.
    pub fn vacuum(&self) -> bool {
        self.vacuum
    }

    /// The grasped cup, if any.
    pub fn grasped(&self) -> Option<usize> {
        self.grasp.map(|g| g.cup)
    }

    /// How often a grasp broke (pull, shear or peel limit).
    pub fn grasp_breaks(&self) -> u32 {
        self.grasp_breaks
    }

    /// The TCP pose the robot reports (its own servo state, robot base frame).
    pub fn tcp(&self) -> Pose {
        self.servo.pose()
    }

    /// The flange pose in the world.
    pub fn flange_world(&self) -> Pose {
        from_rapier(self.world.bodies[self.flange].position())
    }

    /// Pose of cup `i` (bottom centre) in the world.
    pub fn cup_pose(&self, i: usize) -> Option<Pose> {
        self.cups
            .get(i)
            .map(|h| from_rapier(self.world.bodies[*h].position()))
    }

    /// Number of cups.
    pub fn cup_count(&self) -> usize {
        self.cups.len()
    }

    /// Displacement of spring-mounted obstacle `i` from its rest pose along its mount axis (m).
    pub fn obstacle_deflection_m(&self, i: usize) -> Option<f64> {
        let o = self.obstacles.get(i)?;
        let a = o.axis?;
        let p = from_rapier(self.world.bodies[o.body].position());
        Some((p.translation.vector - o.rest.translation.vector).dot(&a))
    }

    fn try_grasp(&mut self, flange: &Pose) {
        let suction_tool = self.tcp_offset;
        let suction = flange * suction_tool;
        let tool_z = suction.rotation * Vector3::z();
        let max_tilt = self.cfg.suction.max_tilt_deg.to_radians();
        for (i, h) in self.cups.iter().enumerate() {
            let cup = from_rapier(self.world.bodies[*h].position());
            let spec = &self.cfg.cups[i];
            let top = cup * nalgebra::Point3::new(0.0, 0.0, spec.height_m);
            let dist = (top.coords - suction.translation.vector).norm();
            let cup_down = cup.rotation * -Vector3::z();
            if dist <= self.cfg.suction.reach_m && tool_z.angle(&cup_down) <= max_tilt {
                let tool_pose = from_rapier(self.world.bodies[self.tool].position());
                let frame_tool = suction_tool;
                let frame_cup = cup.inverse() * tool_pose * frame_tool;
                let sc = &self.cfg.suction;
                let m = spec.mass_kg;
                let c_lin = 2.0 * (sc.stiffness_n_per_m * m).sqrt();
                let inertia = m * spec.radius_m * spec.radius_m;
                let c_ang = 2.0 * (sc.stiffness_nm_per_rad * inertia).sqrt();
                let mut j = spring_joint(
                    frame_tool,
                    frame_cup,
                    sc.stiffness_n_per_m,
                    c_lin,
                    sc.stiffness_nm_per_rad,
                    c_ang,
                );
                if let Some(b) = self.cfg.bellows {
                    // The bellows yields along the tool Z only; the cup's lip holds it sideways.
                    // Its stroke is a limit of that axis: the part pressed towards the flange
                    // (tool -Z) stops `stroke_m` from where it was grasped. The upper limit is
                    // far beyond the pull that breaks the grasp.
                    j.set_motor_position(
                        JointAxis::LinZ,
                        0.0,
                        b.stiffness_n_per_m,
                        b.damping_n_s_per_m,
                    );
                    j.set_limits(JointAxis::LinZ, [-b.stroke_m, 1.0]);
                }
                let joint = self.world.insert_impulse_joint(self.tool, *h, j);
                self.set_grasped_solver_groups(*h, GRASPED_SOLVER_GROUPS);
                self.grasp = Some(Grasp {
                    cup: i,
                    joint,
                    frame_tool,
                    frame_cup,
                });
                return;
            }
        }
    }

    fn release(&mut self) {
        if let Some(g) = self.grasp.take() {
            self.world.remove_impulse_joint(g.joint);
            let h = self.cups[g.cup];
            self.set_grasped_solver_groups(h, InteractionGroups::all());
        }
    }

    fn set_grasped_solver_groups(&mut self, cup: RigidBodyHandle, groups: InteractionGroups) {
        for c in self.world.bodies[cup].colliders().to_vec() {
            self.world.colliders[c].set_solver_groups(groups);
        }
    }

    /// How far the grasped part is pressed into the bellows towards the flange (m, along the tool
    /// Z; negative when it is pulled away); `None` without a grasp or without a bellows.
    pub fn bellows_compression_m(&self) -> Option<f64> {
        self.cfg.bellows?;
        let g = self.grasp?;
        let tool = from_rapier(self.world.bodies[self.tool].position());
        let cup = from_rapier(self.world.bodies[self.cups[g.cup]].position());
        Some(-delta(&(tool * g.frame_tool), &(cup * g.frame_cup))[2])
    }

    /// The largest bellows compression of the run so far (m; 0 before any).
    pub fn max_bellows_compression_m(&self) -> f64 {
        self.max_compression_m
    }

    /// Pull, shear (N) and peel (N·m) the grasp currently transmits.
    pub fn grasp_load(&self) -> Option<(f64, f64, f64)> {
        let g = self.grasp?;
        let tool = from_rapier(self.world.bodies[self.tool].position());
        let cup = from_rapier(self.world.bodies[self.cups[g.cup]].position());
        let d = delta(&(tool * g.frame_tool), &(cup * g.frame_cup));
        let sc = &self.cfg.suction;
        // The cup pulled away from the suction cup moves along the tool's +Z.
        let axial = self
            .cfg
            .bellows
            .map_or(sc.stiffness_n_per_m, |b| b.stiffness_n_per_m);
        let pull = (axial * d[2]).max(0.0);
        let shear = sc.stiffness_n_per_m * (d[0] * d[0] + d[1] * d[1]).sqrt();
        let peel = sc.stiffness_nm_per_rad * (d[3] * d[3] + d[4] * d[4]).sqrt();
        Some((pull, shear, peel))
    }

    /// Advances the plant by one physics step.
    pub fn step(&mut self) -> Result<(), SimError> {
        let t_next = self.t_s + self.cfg.physics_dt_s;
        let tcp = self.servo.step(t_next);
        let flange = self.cfg.robot_base * tcp * self.tcp_offset.inverse();
        self.world.bodies[self.flange].set_next_kinematic_position(to_rapier(&flange));
        match (self.vacuum, self.grasp.is_some()) {
            (true, false) if !self.seal_lost => self.try_grasp(&flange),
            (false, true) => self.release(),
            _ => {}
        }
        self.world.step();
        self.t_s = t_next;
        self.steps += 1;
        if let Some((pull, shear, peel)) = self.grasp_load() {
            let sc = &self.cfg.suction;
            if pull > sc.pull_limit_n || shear > sc.shear_limit_n || peel > sc.peel_limit_nm {
                self.release();
                self.grasp_breaks += 1;
                self.seal_lost = true;
            }
        }
        if let (Some(c), Some(b)) = (self.bellows_compression_m(), self.cfg.bellows) {
            self.max_compression_m = self.max_compression_m.max(c);
            if c > b.stroke_m + STROKE_TOLERANCE_M {
                return Err(SimError::StrokeExceeded {
                    time_s: self.t_s,
                    compression_m: c,
                    stroke_m: b.stroke_m,
                    tolerance_m: STROKE_TOLERANCE_M,
                });
            }
        }
        let tool = from_rapier(self.world.bodies[self.tool].position());
        if !tool.translation.vector.iter().all(|v| v.is_finite()) {
            return Err(SimError::Diverged {
                time_s: self.t_s,
                what: "gripper position",
            });
        }
        let d = delta(&flange, &tool);
        let dt = self.cfg.physics_dt_s;
        self.sensor_rate = std::array::from_fn(|i| (d[i] - self.sensor_delta[i]) / dt);
        self.sensor_delta = d;
        Ok(())
    }

    /// The sensor's noise-free reading: the spring-damper's load, external-load convention.
    pub fn true_wrench(&self) -> [f64; 6] {
        let s = &self.cfg.sensor;
        let [c_lin, c_ang] = self.sensor_damping;
        let d = &self.sensor_delta;
        let r = &self.sensor_rate;
        [
            s.stiffness_n_per_m * d[0] + c_lin * r[0],
            s.stiffness_n_per_m * d[1] + c_lin * r[1],
            s.stiffness_n_per_m * d[2] + c_lin * r[2],
            s.stiffness_nm_per_rad * d[3] + c_ang * r[3],
            s.stiffness_nm_per_rad * d[4] + c_ang * r[4],
            s.stiffness_nm_per_rad * d[5] + c_ang * r[5],
        ]
    }

    /// One sensor sample now: true load + bias + Gaussian noise, quantised.
    pub fn read_sensor(&mut self) -> WrenchReading {
        let w = self.true_wrench();
        WrenchReading {
            t_s: self.t_s,
            wrench: self.cfg.sensor.measure(&w, &mut self.rng),
        }
    }

    /// World-frame gravity vector (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        nvec(self.world.gravity)
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The plant's bodies in a fixed order (the table, the gripper, the cups, the obstacles), each
    /// with the solids of its colliders: what the physics simulates, read back from rapier, so a
    /// view of the cell shows the shapes that collide.
    pub fn bodies(&self) -> Vec<BodyView> {
        self.body_handles()
            .map(|(name, kind, h)| self.body_view(name, kind, h))
            .collect()
    }

    /// The world pose of body `i` in [`Plant::bodies`]' order.
    pub fn body_pose(&self, i: usize) -> Option<Pose> {
        let (_, _, h) = self.body_handles().nth(i)?;
        Some(from_rapier(self.world.bodies[h].position()))
    }

    /// The bodies in [`Plant::bodies`]' order: name, kind, rapier handle.
    fn body_handles(&self) -> impl Iterator<Item = (&str, BodyKind, RigidBodyHandle)> {
        let cups = self.cfg.cups.iter().zip(&self.cups);
        let obstacles = self.cfg.obstacles.iter().zip(&self.obstacles);
        [
            ("table", BodyKind::Fixed, self.table),
            ("gripper", BodyKind::Tool, self.tool),
        ]
        .into_iter()
        .chain(cups.map(|(c, h)| (c.name.as_str(), BodyKind::Part, *h)))
        .chain(obstacles.map(|(o, s)| {
            let kind = match o.mount {
                Mount::Fixed => BodyKind::Fixed,
                Mount::Spring { .. } => BodyKind::Obstacle,
            };
            (o.name.as_str(), kind, s.body)
        }))
    }

    fn body_view(&self, name: &str, kind: BodyKind, h: RigidBodyHandle) -> BodyView {
        let mut solids = Vec::new();
        for c in self.world.bodies[h].colliders() {
            let c = &self.world.colliders[*c];
            let at = c
                .position_wrt_parent()
                .map_or_else(Pose::identity, from_rapier);
            push_solids(&mut solids, c.shape(), &at);
        }
        BodyView {
            name: name.to_string(),
            kind,
            solids,
        }
    }
}

/// The solids of `shape` at `at` (in the body's frame); shapes the plant does not build are left
/// out.
fn push_solids(out: &mut Vec<(Solid, Pose)>, shape: &dyn rapier3d::parry::shape::Shape, at: &Pose) {
    if let Some(b) = shape.as_cuboid() {
        let h = nvec(b.half_extents);
        out.push((
            Solid::Box {
                size_m: [2.0 * h.x, 2.0 * h.y, 2.0 * h.z],
            },
            *at,
        ));
    } else if let Some(c) = shape.as_cylinder() {
        // parry's cylinder is along its local Y; a solid's is along Z.
        let z_to_y =
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
        out.push((
            Solid::Cylinder {
                radius_m: c.radius,
                height_m: 2.0 * c.half_height,
            },
            at * z_to_y,
        ));
    } else if let Some(compound) = shape.as_compound() {
        for (p, s) in compound.shapes() {
            push_solids(out, s.as_ref(), &(at * from_rapier(p)));
        }
    }
}

/// What a body of the plant is, for a view of the cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// Does not move (the table, a welded obstacle).
    Fixed,
    /// The gripper below the sensor.
    Tool,
    /// A part the gripper handles (a cup).
    Part,
    /// An obstacle on its spring mount.
    Obstacle,
}

/// A body of the plant: its name, kind and solids (each with its pose in the body's frame).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyView {
    /// The name in the plant's configuration (`table`, `gripper`, a cup's or an obstacle's).
    pub name: String,
    /// What it is.
    pub kind: BodyKind,
    /// Its solids.
    pub solids: Vec<(Solid, Pose)>,
}

impl std::fmt::Debug for Plant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plant")
            .field("t_s", &self.t_s)
            .field("steps", &self.steps)
            .field("vacuum", &self.vacuum)
            .finish_non_exhaustive()
    }
}
