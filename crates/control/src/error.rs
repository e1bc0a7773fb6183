//! The planning error: why a move was refused before it started.

use crate::JOINT_NAMES;
use crate::singularity::SingularityKind;

/// Why a move was refused. Every planner checks the whole move before returning, so a move
/// that would pass a singularity, flip an IK branch or leave the workspace never starts.
///
/// `at_fraction` is the fraction of the path (0 = start, 1 = goal) of the first offending
/// sample.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Some pose on the path has no IK solution (outside the workspace, or no solution within
    /// the joint limits).
    #[error("unreachable at {:.1} % of the move: {reason}", at_fraction * 100.0)]
    Unreachable {
        /// Fraction of the path of the first unreachable sample.
        at_fraction: f64,
        /// What the IK said (or "no IK solution within the joint limits").
        reason: String,
    },
    /// The path comes too close to a singular configuration.
    #[error("{kind} singularity at {:.1} % of the move", at_fraction * 100.0)]
    Singular {
        /// Fraction of the path of the first singular sample.
        at_fraction: f64,
        /// Which singularity.
        kind: SingularityKind,
    },
    /// The IK solution nearest the previous sample is on another branch (shoulder, elbow or
    /// wrist configuration) than the start.
    #[error("IK branch would flip at {:.1} % of the move", at_fraction * 100.0)]
    BranchFlip {
        /// Fraction of the path where the branch changes.
        at_fraction: f64,
    },
    /// A joint would move more than the allowed step between two consecutive path samples.
    #[error(
        "{} would jump {jump_rad:.4} rad between samples at {:.1} % of the move",
        JOINT_NAMES.get(*joint).copied().unwrap_or("joint ?"),
        at_fraction * 100.0
    )]
    JointJump {
        /// Index of the joint, 0 (shoulder pan) to 5 (wrist 3).
        joint: usize,
        /// Fraction of the path of the sample after the jump.
        at_fraction: f64,
        /// Size of the jump.
        jump_rad: f64,
    },
    /// Interpolating the joint samples would leave the line by more than the tolerance
    /// (only possible with a sample spacing far coarser than the default).
    #[error(
        "the interpolated path leaves the line by {error_m:.6} m at {:.1} % of the move",
        at_fraction * 100.0
    )]
    PathDeviation {
        /// Fraction of the path of the worst check point.
        at_fraction: f64,
        /// Distance between the TCP and the line point there.
        error_m: f64,
    },
    /// An input (start joints, goal pose) or an IK result is NaN or infinite.
    #[error("non-finite {what}")]
    NonFinite {
        /// Which value.
        what: &'static str,
    },
    /// A speed, acceleration, spacing or threshold is out of its range.
    #[error("invalid {name} = {value}: {requirement}")]
    InvalidParameter {
        /// Name of the parameter (with its unit suffix).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(name: &'static str, value: f64) -> Result<f64, PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PlanError::InvalidParameter {
            name,
            value,
            requirement: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn require_non_negative(name: &'static str, value: f64) -> Result<f64, PlanError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(PlanError::InvalidParameter {
            name,
            value,
            requirement: "must be finite and >= 0",
        })
    }
}
