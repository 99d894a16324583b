//! From CAD to robot programs: robot kinematics read from URDF (forward kinematics, closed-form OPW
//! inverse kinematics with limits and singularity margins) and INFORM `.JBI` jobs (writer and
//! parser).
//!
//! Not yet here (issue 5): glTF / STL assemblies, task derivation from CAD, trajectory timing and
//! collision checks.

pub mod assembly;
pub mod collision;
mod error;
pub mod jbi;
pub mod kinematics;
pub mod mesh;
pub mod opw;
pub mod plan;
pub mod robot;
pub mod spec;
pub mod trajectory;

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
