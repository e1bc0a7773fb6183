//! Run reports made by hand for the judges' tests: no physics, only the fields a judge reads.

use cellrun::RunReport;
use runner::{
    CubeResult, Failure, FailureKind, GraspReport, MissionReport, TaskReport, TaskStatus, Verdict,
};

/// A report of one mission with these cubes, tasks and failures; its verdict is `pass` when
/// there is no failure and every cube is placed.
pub fn report(cubes: Vec<CubeResult>, tasks: Vec<TaskReport>, failures: Vec<Failure>) -> RunReport {
    let verdict = if failures.is_empty() && cubes.iter().all(|c| c.ok) {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    RunReport {
        format: cellrun::REPORT_FORMAT,
        format_version: cellrun::REPORT_FORMAT_VERSION,
        verdict,
        missions: vec![MissionReport {
            name: "m".into(),
            verdict,
            cubes,
            tasks,
            failures,
            sim_time_s: 10.0,
            steps: 1200,
            order: vec![1],
            inspection: None,
        }],
        sim_time_s: 10.0,
        wall_time_s: 0.1,
        real_time_factor: 100.0,
        steps: 1200,
        solver: cellrun::SolverSteps {
            free: 0,
            contact: 1200,
            stack: 0,
            substeps: 9600,
        },
        dt_s: 1.0 / 120.0,
        seed: 0,
        state_hash: "0123456789abcdef".into(),
        warnings: Vec::new(),
        scene: String::new(),
    }
}

/// A cube `error_xy_m` from its target, placed (`ok`) or not, attempted.
pub fn cube(name: &str, ok: bool, error_xy_m: f64) -> CubeResult {
    CubeResult {
        name: name.into(),
        target_m: [0.0, 0.0, 0.725],
        final_m: [error_xy_m, 0.0, 0.725],
        error_xy_m,
        error_z_m: 0.0,
        tilt_deg: 0.0,
        at_rest: true,
        ok,
        attempted: true,
    }
}

/// A failure of `kind` on `cube` at `time_s`.
pub fn failure(kind: FailureKind, cube: &str, time_s: f64) -> Failure {
    Failure {
        kind,
        cube: Some(cube.into()),
        task: Some(1),
        time_s,
        detail: String::new(),
    }
}

/// Task `task` on `cube`, done, with a grasp at `margin` times Coulomb's bound that moved the
/// cube `slip_m` and `turn_deg` in the hand.
pub fn task(task: usize, cube: &str, margin: f64, slip_m: f64, turn_deg: f64) -> TaskReport {
    TaskReport {
        task,
        cube: cube.into(),
        status: TaskStatus::Done,
        plan: None,
        grasp: Some(GraspReport {
            force_n: margin,
            coulomb_bound_n: 1.0,
            force_margin: margin,
            grip_width_m: 0.05,
            peak_friction_utilisation: vec![0.1, 0.1],
            in_hand_slip_m: slip_m,
            in_hand_rotation_deg: turn_deg,
            load_budget_m_s2: f64::INFINITY,
            held_slowdown: 1.0,
            within_budget: true,
            planned_peak_accel_m_s2: 0.0,
            peak_accel_m_s2: 0.0,
            in_hand_at_grip_m: [0.0; 3],
            in_hand_at_release_m: [0.0, 0.0, slip_m],
        }),
        perception: None,
    }
}
