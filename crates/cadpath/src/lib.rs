//! From CAD to robot programs, in data-flow order: the cell file's schema and its resolution
//! ([`spec`]: parts, roles, pairs, motion, robot), importers ([`assembly`] glTF 2.0, [`mesh`]
//! STL/OBJ, [`robot`] URDF), kinematics ([`kinematics`], closed-form [`opw`] IK with limits and
//! singularity margins), the planner ([`plan`]: pick/place frames → moves), timed trajectories
//! ([`trajectory`]), the swept-path collision check ([`collision`], parry) and INFORM `.JBI` jobs
//! ([`jbi`], writer and parser; facts in `docs/jbi.md`).

#[cfg(feature = "emulator")]
pub mod arm;
pub mod assembly;
pub mod collision;
mod error;
pub mod generate;
pub use nx100::jbi;
pub mod kinematics;
pub mod mesh;
pub mod opw;
pub mod plan;
pub mod robot;
pub mod spec;
pub mod step;
pub mod trajectory;
pub mod visual;

pub use error::CadError;
pub use kinematics::Kinematics;
pub use opw::{OpwFit, OpwParams};
pub use robot::{Joints, Pose, Robot};

/// The shipped Motoman HP6 URDF (`examples/robots/motoman_hp6.urdf`).
pub const HP6_URDF: &str = include_str!("../../../examples/robots/motoman_hp6.urdf");

/// The shipped HP6 with its fitted OPW solver.
pub fn hp6() -> Result<Kinematics, CadError> {
    Kinematics::new(
        Robot::from_urdf_str(HP6_URDF, "motoman_hp6.urdf", None)?,
        OpwParams::HP6,
    )
}
