//! Inputs that load but go wrong while running: faults (exit 2) and missions that run and
//! fail (exit 1).

use super::case::{Case, failing_case, run_error_case};

/// Scenes that load but cannot run: the error comes while running.
pub fn faults() -> Vec<Case> {
    vec![
        // --- Faults while running ----------------------------------------------------------
        run_error_case(
            "unstable-simulation",
            // 100 g upwards, the bound: the cubes leave their table faster than 20 m/s.
            &["--set", "physics.gravity_m_s2=[0.0, 0.0, 1000.0]"],
            &["mission segregation", "cube ", "unstable at step "],
        ),
        run_error_case(
            "perturbation-too-large",
            &["--set", "perturb.position_m=1.0"],
            &[
                "mission segregation",
                "no valid start in 100 draws of [perturb]",
                "{scene}: cubes.",
                "over no table",
            ],
        ),
    ]
}

/// Missions that run and fail (exit 1) with their failure kind.
pub fn failing() -> Vec<Case> {
    vec![
        // --- Runs that fail (exit 1) ---------------------------------------------------------
        failing_case(
            "cube-out-of-reach",
            &[
                "--set",
                "tables.far.center_m=[1.5, 0.0]",
                "--set",
                "cubes.red.position_m=[1.5, 0.0, 0.725]",
            ],
            "ik_unreachable",
        ),
        failing_case(
            "target-out-of-reach",
            &["--set", "tables.left.center_m=[-1.5, 0.0]"],
            "ik_unreachable",
        ),
        failing_case(
            "tasks-in-a-cycle",
            &[
                "--set",
                "missions=[{ name = \"m\", tasks = [{ cube = \"red\", table = \"front\", at_m = [0.0, 0.0] }, { cube = \"blue\", table = \"front\", at_m = [-0.1, 0.0] }] }]",
            ],
            "no_order",
        ),
        failing_case(
            "task-timeout",
            &["--set", "limits.task_timeout_s=1"],
            "timeout",
        ),
        failing_case(
            "mission-timeout",
            &["--set", "limits.mission_timeout_s=2"],
            "timeout",
        ),
    ]
}
