//! The kinds of failure: the one vocabulary in which the planner, the execution, the watch
//! and the judge say what went wrong, and in which the report names it.
//!
//! It is the lowest module of the runner: it knows nothing of how a failure is found, of
//! plans, of plants or of the report that carries it.

use serde::Serialize;

/// Why a mission failed. Every failure carries one of these, a time and a detail; the rule
/// that raises each is in `docs/report.md`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// A pose a task needs has no IK solution within the joint limits (found before moving).
    IkUnreachable,
    /// A straight-line move would cross a singularity or flip the IK branch (refused before it
    /// started).
    SingularPath,
    /// No collision-free path was found for a task (found before moving); the detail names
    /// the body in the way.
    NoPath,
    /// No order of the mission's tasks can be done (found before moving): each remaining task
    /// waits for another (its target is occupied by, or its cube carries, a cube that another
    /// remaining task moves); the detail names the cycle.
    NoOrder,
    /// The camera perception looks through did not find the task's cube, or the cube it is
    /// to be stacked on (found before the task moves): the detail says why (no region of its
    /// colour near where it was believed to be, or too little of its top in view).
    NotSeen,
    /// The fingers closed fully: nothing between them.
    MissedGrasp,
    /// The held cube moved in the hand by more than the slip threshold.
    Slip,
    /// A held cube left the hand, or a released cube fell farther than it was released above
    /// its support.
    Drop,
    /// A cube ended tilted beyond the tolerance.
    Topple,
    /// A placed cube ended below its target by more than half its size (it fell off its
    /// support), upright.
    FellOff,
    /// The robot (or the cube it holds) touched something it must not: the detail names the
    /// link and the body. The robot touching itself is one too, naming both links
    /// (`forearm_link touched base_link`): the physics lets the links collide that no joint
    /// joins (docs/self-collision.md), and there is no separate kind for it.
    Collision,
    /// A joint's torque departed from what the arm's model expects by more than
    /// `robot.protective_stop_torque_nm`: the arm stopped where it was, as a UR's protective
    /// stop does.
    ProtectiveStop,
    /// A joint stayed farther than `robot.following_error_rad` from where it was commanded for
    /// longer than `robot.following_error_time_s`, or a move did not arrive.
    Blocked,
    /// A cube was still moving after the settle time.
    NotSettled,
    /// A cube that was not being handled moved.
    Disturbed,
    /// A cube ended upright and at rest, but outside the placement tolerance.
    Misplaced,
    /// The mission stopped before this cube's task began.
    NotAttempted,
    /// A task or the mission exceeded its simulated-time budget.
    Timeout,
}

impl FailureKind {
    /// Every kind, in declaration order.
    pub const ALL: [FailureKind; 18] = [
        Self::IkUnreachable,
        Self::SingularPath,
        Self::NoPath,
        Self::NoOrder,
        Self::NotSeen,
        Self::MissedGrasp,
        Self::Slip,
        Self::Drop,
        Self::Topple,
        Self::FellOff,
        Self::Collision,
        Self::ProtectiveStop,
        Self::Blocked,
        Self::NotSettled,
        Self::Disturbed,
        Self::Misplaced,
        Self::NotAttempted,
        Self::Timeout,
    ];

    /// The snake_case name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::IkUnreachable => "ik_unreachable",
            Self::SingularPath => "singular_path",
            Self::NoPath => "no_path",
            Self::NoOrder => "no_order",
            Self::NotSeen => "not_seen",
            Self::MissedGrasp => "missed_grasp",
            Self::Slip => "slip",
            Self::Drop => "drop",
            Self::Topple => "topple",
            Self::FellOff => "fell_off",
            Self::Collision => "collision",
            Self::ProtectiveStop => "protective_stop",
            Self::Blocked => "blocked",
            Self::NotSettled => "not_settled",
            Self::Disturbed => "disturbed",
            Self::Misplaced => "misplaced",
            Self::NotAttempted => "not_attempted",
            Self::Timeout => "timeout",
        }
    }

    /// Whether a failure of this kind is found before anything moves (planning).
    pub fn is_planning(self) -> bool {
        matches!(
            self,
            Self::IkUnreachable | Self::SingularPath | Self::NoPath | Self::NoOrder
        )
    }
}

impl std::fmt::Display for FailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
