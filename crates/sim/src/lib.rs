//! The simulated cell: the only crate that names rapier3d, parry3d or urdf-rs.
//!
//! It owns URDF loading (validation, mesh resolution, gripper mounting, motors from
//! `effort`, `<mimic>` as multibody DOF couplings), the rapier world built from a validated
//! [`scene::Scene`] (floor, tables, cubes, arm), fixed-dt stepping with a sanity check of the
//! state after every step, exact pairwise friction, and read-only observations (joint states,
//! TCP and cube poses, pad contact forces, robot-table contacts). It also owns every
//! conversion between nalgebra `f64` and rapier's `f32` glam types ([`convert`]).
//!
//! It does not plan, decide or judge: trajectories, grasp logic and verdicts live in
//! `control` and `runner`. Nothing here moves a cube except the physics: cube bodies are
//! created dynamic and never written after construction.

pub mod camera;
pub mod cell;
pub mod convert;
mod describe;
pub mod description;
mod linkage;
mod plant;
pub mod render;
pub mod snapshot;
pub mod urdf_chain;

use std::path::PathBuf;

pub use cell::{ARM_DOF, BASE_LINK, BuildOrder, Cell, SelfContact, SolverLevel, TOOL0_LINK};
pub use control::GripperCommand;
pub use description::Description;

/// Why a cell could not be built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be read.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, not a `source`, so it prints once).
        error: std::io::Error,
    },
    /// A URDF is malformed or does not fit this simulator.
    #[error("{}: {element}: {message}", path.display())]
    Urdf {
        /// The URDF file.
        path: PathBuf,
        /// The element, e.g. `joint 'elbow_joint'`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// The world could not be assembled from valid inputs (a bug, or an unsupported layout).
    #[error("building the cell: {element}: {message}")]
    Build {
        /// The element concerned.
        element: String,
        /// What went wrong.
        message: String,
    },
    /// The scene's start pose puts a joint outside its URDF limits.
    #[error(
        "start pose: {key} puts joint {joint} at {value:.4}, outside its limits [{lower:.4}, {upper:.4}]"
    )]
    StartOutsideLimits {
        /// The scene key that sets it: `robot.home_q_rad[i]` or `gripper.open_width_m`.
        key: String,
        /// The joint.
        joint: String,
        /// The requested value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A body's state became NaN or infinite.
    #[error("step {step}: the state of {body} is not finite")]
    NonFinite {
        /// The step at which it was detected.
        step: u64,
        /// The body's name.
        body: String,
    },
    /// A command with a NaN or infinite value was refused; nothing was stepped.
    #[error("step {step}: refused the {command}: {field} is not finite")]
    NonFiniteCommand {
        /// The step it would have been applied at.
        step: u64,
        /// `arm command` or `gripper command`.
        command: String,
        /// The offending field, e.g. `width_m` or `q_target[1]`.
        field: String,
    },
    /// A body moves faster than any body in this cell should.
    #[error("step {step}: {body} moves at {speed_m_s:.1} m/s: the simulation is unstable")]
    Unstable {
        /// The step at which it was detected.
        step: u64,
        /// The body's name.
        body: String,
        /// Its speed.
        speed_m_s: f64,
    },
}
