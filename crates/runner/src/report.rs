//! What a mission run produces: per-cube results, per-task grasp figures and plans, failures
//! with kind and time, a verdict.

use serde::Serialize;

use crate::failure::FailureKind;
use crate::plan::TaskPlan;

/// One failure: what, which cube, when (simulated time since the mission started), and how.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// The kind.
    pub kind: FailureKind,
    /// The cube concerned, if any.
    pub cube: Option<String>,
    /// The task concerned (1-based), if any.
    pub task: Option<usize>,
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
    /// Whether a task of the mission was to move it and the mission stopped before that
    /// task began: it is then judged as it stands but left out of placement figures.
    pub attempted: bool,
}

/// How a task's grasp went: the margin the grip had, how hard the pads' friction worked
/// and how far the cube moved in the hand, from the moment the grip was made (the fingers
/// stalled and squeezed for the settle time) to the release.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspReport {
    /// The commanded grip force, N.
    pub force_n: f64,
    /// Coulomb's bound for this cube: the smallest grip whose friction carries it through the
    /// lift's acceleration, `m (|g| + a) / (2 mu)`, N.
    pub coulomb_bound_n: f64,
    /// `force_n / coulomb_bound_n`: below 1 the cube must slip.
    pub force_margin: f64,
    /// Width between the pads when the grip was made, m.
    pub grip_width_m: f64,
    /// Each pad's (finger's) largest friction utilisation `|f_t| / (mu f_n)` from the grip to
    /// the release, in finger order (left, right for the RG2): 1 is sliding.
    pub peak_friction_utilisation: Vec<f64>,
    /// Largest distance the cube's centre moved in the pad frame (the TCP frame), m.
    pub in_hand_slip_m: f64,
    /// Largest rotation of the cube in the pad frame, deg.
    pub in_hand_rotation_deg: f64,
    /// The largest load per kilogram `|a - g|` the held moves were timed to stay within,
    /// m/s^2: `control::GRIP_USAGE_LIMIT * 2 mu F / m` (docs/planning.md).
    pub load_budget_m_s2: f64,
    /// The largest uniform time scaling applied to a held move (the lift, the carry, the
    /// place descent) to keep within that budget: 1 is none, 2 twice as long.
    pub held_slowdown: f64,
    /// Whether every held move, as timed, kept within the budget (false: the weight alone, or
    /// a move even at the slowest scaling, is over it, and physics judges the grip).
    pub within_budget: bool,
    /// The largest acceleration `|a|` of the cube's centre the held moves plan, as timed,
    /// m/s^2 (from the arm's kinematics along the planned joint path).
    pub planned_peak_accel_m_s2: f64,
    /// The largest acceleration `|a|` the cube's centre had in the simulation from the grip
    /// to the release, m/s^2: ground truth, its position differenced twice over
    /// `watch::ACCEL_WINDOW_STEPS` steps.
    pub peak_accel_m_s2: f64,
    /// The cube's centre in the pad frame (the TCP frame) when the grip was made, m.
    pub in_hand_at_grip_m: [f64; 3],
    /// The cube's centre in the pad frame when the release began (or the task stopped), m.
    pub in_hand_at_release_m: [f64; 3],
}

/// How a task ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskStatus {
    /// It ran to the end (the cube released, the gripper withdrawn).
    Done,
    /// It stopped with a failure.
    Failed,
    /// The mission stopped before it began.
    NotAttempted,
}

/// One task of a mission: its plan, and how its grasp went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskReport {
    /// 1-based index in the mission.
    pub task: usize,
    /// The cube it moves.
    pub cube: String,
    /// How it ended.
    pub status: TaskStatus,
    /// The plan it executed (computed when the task began), if planning succeeded.
    pub plan: Option<TaskPlan>,
    /// The grasp's figures, if the grip was made.
    pub grasp: Option<GraspReport>,
    /// With `[perception] source = "camera"`: the cube as the camera saw it at the task's
    /// look, against the truth. Absent (not written) with the truth as the source.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perception: Option<PerceptionReport>,
}

impl TaskReport {
    /// Task `task` (1-based) of `cube`, before anything was tried: what every task's report
    /// starts as, in the runner and in the step-wise episode alike.
    pub fn not_attempted(task: usize, cube: &str) -> Self {
        Self {
            task,
            cube: cube.to_string(),
            status: TaskStatus::NotAttempted,
            plan: None,
            grasp: None,
            perception: None,
        }
    }
}

/// A task's cube as the camera saw it when the task was planned, against the truth then.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PerceptionReport {
    /// The camera.
    pub camera: String,
    /// Simulated time of the capture since the mission started, s.
    pub time_s: f64,
    /// Whether the cube was found.
    pub seen: bool,
    /// Why not, if it was not.
    pub detail: Option<String>,
    /// The perceived centre, world frame, m.
    pub perceived_m: Option<[f64; 3]>,
    /// The perceived yaw, deg, in [-45, 45) (a cube looks the same every quarter turn).
    pub perceived_yaw_deg: Option<f64>,
    /// The perceived edge length, m.
    pub perceived_size_m: Option<f64>,
    /// The true centre, m.
    pub true_m: [f64; 3],
    /// The true yaw, deg, in [-45, 45).
    pub true_yaw_deg: f64,
    /// Distance between the perceived and the true centre, mm.
    pub position_error_mm: Option<f64>,
    /// The yaw error modulo a quarter turn, deg, absolute.
    pub yaw_error_deg: Option<f64>,
    /// The edge length's error, mm, absolute.
    pub size_error_mm: Option<f64>,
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
    /// Every task, in order.
    pub tasks: Vec<TaskReport>,
    /// What went wrong, in time order.
    pub failures: Vec<Failure>,
    /// Simulated time the mission took, s.
    pub sim_time_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// The task numbers (1-based) in the order they were done: the scene's order, except
    /// where a task had to wait for a later one (its target occupied, or its cube carrying a
    /// cube that the later task moves); empty when the mission was refused before it moved.
    pub order: Vec<usize>,
    /// An inspection line's counts and pieces (`inspect` missions only; not written
    /// otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inspection: Option<InspectionReport>,
}

/// The outcome of one piece.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PieceResult {
    /// The piece (`FEEDER_NN`).
    pub name: String,
    /// Why it is defective (the feeder's draw, the truth), `None` for a good piece.
    pub defect: Option<String>,
    /// The camera's verdict, `good` or `defective`; `None` if it was never judged.
    pub seen_as: Option<String>,
    /// The colour class the camera saw.
    pub seen_class: Option<String>,
    /// The edge the camera measured, m.
    pub seen_size_m: Option<f64>,
    /// The table the controller sent it to.
    pub sent_to: Option<String>,
    /// The table it ended on (the truth), `None` if on none.
    pub ended_on: Option<String>,
    /// Its final centre (the truth), `None` if never sent.
    pub final_m: Option<[f64; 3]>,
    /// `right`, `wrong` or `missed`.
    pub outcome: String,
}

/// The line's verdict counts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectionReport {
    /// The feeder inspected.
    pub feeder: String,
    /// Pieces the feeder was to send.
    pub pieces: usize,
    /// Pieces it sent.
    pub fed: usize,
    /// Pieces on the table their truth sends them to.
    pub sorted_right: usize,
    /// Pieces on the other table.
    pub sorted_wrong: usize,
    /// Pieces on neither (including those never sent).
    pub missed: usize,
    /// Every piece, in feed order.
    pub results: Vec<PieceResult>,
}

/// `x` with at most two decimals and no trailing zeros (20 -> "20", 9.530999 -> "9.53"), for
/// scene values (a grip, a friction) in report lines: a random scene's grip is drawn, and
/// printing its every digit hides the figure.
pub fn short_number(x: f64) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::short_number;

    #[test]
    fn short_number_trims() {
        assert_eq!(short_number(20.0), "20");
        assert_eq!(short_number(9.530999285611525), "9.53");
        assert_eq!(short_number(0.5), "0.5");
        assert_eq!(short_number(0.8), "0.8");
        assert_eq!(short_number(-0.001), "0");
        assert_eq!(short_number(100.0), "100");
    }
}
