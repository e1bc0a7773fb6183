//! What a mission run produces: per-cube results, failures with kind and time, a verdict.

use serde::Serialize;

/// Why a mission failed. Every failure carries one of these, a time and a detail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// A pose the task needs has no IK solution within the joint limits (found before moving).
    IkUnreachable,
    /// A straight-line move would cross a singularity or flip the IK branch (refused before it
    /// started).
    SingularPath,
    /// The fingers closed fully: nothing between them.
    MissedGrasp,
    /// The held cube moved in the hand by more than the slip threshold.
    Slip,
    /// The held cube left the hand.
    Drop,
    /// A cube ended tilted beyond the tolerance.
    Topple,
    /// The arm or gripper touched a table or the floor.
    Collision,
    /// A cube was still moving after the settle time.
    NotSettled,
    /// A cube that was not being handled moved.
    Disturbed,
    /// A cube ended upright and at rest, but outside the placement tolerance.
    Misplaced,
    /// A task or the mission exceeded its simulated-time budget.
    Timeout,
}

impl FailureKind {
    /// The snake_case name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::IkUnreachable => "ik_unreachable",
            Self::SingularPath => "singular_path",
            Self::MissedGrasp => "missed_grasp",
            Self::Slip => "slip",
            Self::Drop => "drop",
            Self::Topple => "topple",
            Self::Collision => "collision",
            Self::NotSettled => "not_settled",
            Self::Disturbed => "disturbed",
            Self::Misplaced => "misplaced",
            Self::Timeout => "timeout",
        }
    }
}

impl std::fmt::Display for FailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One failure: what, which cube, when (simulated time since the mission started), and how.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// The kind.
    pub kind: FailureKind,
    /// The cube concerned, if any.
    pub cube: Option<String>,
    /// Simulated time since the mission started, s.
    pub time_s: f64,
    /// A human sentence with the numbers.
    pub detail: String,
}

/// Pass or fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every cube placed, no failure.
    Pass,
    /// At least one failure.
    Fail,
}

/// How one cube ended, judged against its target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CubeResult {
    /// The cube.
    pub name: String,
    /// Where its centre should be, world frame, m.
    pub target_m: [f64; 3],
    /// Where its centre is after the settle, m.
    pub final_m: [f64; 3],
    /// Horizontal distance from the target, m.
    pub error_xy_m: f64,
    /// Vertical error (final - target), m.
    pub error_z_m: f64,
    /// Angle between the cube's z axis (nearest face normal to world z) and world z, deg.
    pub tilt_deg: f64,
    /// Whether it was at rest at the end.
    pub at_rest: bool,
    /// Whether it counts as placed.
    pub ok: bool,
}

/// One mission's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionReport {
    /// The mission's name from the scene.
    pub name: String,
    /// Pass or fail.
    pub verdict: Verdict,
    /// Every cube of the scene, judged.
    pub cubes: Vec<CubeResult>,
    /// What went wrong, in time order.
    pub failures: Vec<Failure>,
    /// Simulated time the mission took, s.
    pub sim_time_s: f64,
    /// Steps taken.
    pub steps: u64,
}
