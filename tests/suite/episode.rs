//! The step-wise episode (`runner::Episode`, started by `cellrun::start_episode`): driven by
//! its expert (the runner's planner) at 20 Hz it does the default scene's missions and is judged
//! as the runner judges; a bad action is an error; the same seed gives the same episode.

use crate::common::repo;
use runner::{EpisodeAction, EpisodeStatus, Verdict};

const PERIOD_S: f64 = 0.05;

fn default_scene() -> scene::ValidScene {
    scene::Scene::load(&repo().join("scenes/default.toml"), &[]).expect("the default scene")
}

/// Runs mission `index` under its expert to the end: the status, the report's verdict and
/// failures, the steps and the final state hash.
fn expert_run(index: usize) -> (EpisodeStatus, Option<Verdict>, Vec<String>, u64, u64) {
    let scene = default_scene();
    let mut episode = cellrun::start_episode(&scene, 0, index).expect("the episode starts");
    let mut status = EpisodeStatus::Running;
    while status == EpisodeStatus::Running {
        let action = episode
            .expert_action(PERIOD_S)
            .expect("the expert has advice until the end");
        status = episode.step(&action, PERIOD_S).expect("the step runs");
    }
    let report = episode.report();
    (
        status,
        report.map(|r| r.verdict),
        report
            .map(|r| {
                r.failures
                    .iter()
                    .map(|f| format!("{}: {}", f.kind, f.detail))
                    .collect()
            })
            .unwrap_or_default(),
        episode.steps(),
        episode.plant().state_hash(),
    )
}

#[test]
fn the_expert_does_both_default_missions_at_20_hz_and_passes_the_runners_judge() {
    for index in 0..default_scene().missions.len() {
        let (status, verdict, failures, _, _) = expert_run(index);
        assert_eq!(
            status,
            EpisodeStatus::Finished,
            "mission {index}: {failures:?}"
        );
        assert_eq!(
            verdict,
            Some(Verdict::Pass),
            "mission {index}: {failures:?}"
        );
    }
    // Every task done by the fingers, every cube judged on its target.
    let scene = default_scene();
    let mut episode = cellrun::start_episode(&scene, 0, 1).expect("the episode starts");
    while let Some(action) = episode.expert_action(PERIOD_S) {
        episode.step(&action, PERIOD_S).expect("the step runs");
    }
    let report = episode.report().expect("judged");
    eprintln!(
        "stacking under the expert: {:.1} s simulated, {} steps, order {:?}",
        report.sim_time_s, report.steps, report.order
    );
    assert!(
        report
            .tasks
            .iter()
            .all(|t| t.status == runner::TaskStatus::Done)
    );
    assert!(report.tasks.iter().all(|t| t.grasp.is_some()));
    assert_eq!(
        report.cubes.iter().filter(|c| c.ok && c.attempted).count(),
        3
    );
}

#[test]
fn the_same_seed_gives_the_same_episode() {
    let a = expert_run(0);
    let b = expert_run(0);
    assert_eq!((a.3, a.4), (b.3, b.4));
}

#[test]
fn a_non_finite_action_is_an_error_and_a_mission_past_the_list_is_refused() {
    let scene = default_scene();
    let mut episode = cellrun::start_episode(&scene, 0, 0).expect("the episode starts");
    let bad = EpisodeAction {
        q_target_rad: [f64::NAN; 6],
        gripper_width_m: 0.05,
    };
    let err = episode
        .step(&bad, PERIOD_S)
        .expect_err("a NaN target is refused");
    assert!(err.to_string().contains("action"), "{err}");
    assert_eq!(episode.steps(), 0, "nothing stepped");
    let Err(err) = cellrun::start_episode(&scene, 0, 7) else {
        panic!("mission 7 of two is refused");
    };
    assert!(err.to_string().contains("segregation"), "{err}");
}

#[test]
fn an_arm_driven_into_the_table_is_a_collision_and_a_failed_verdict() {
    let scene = default_scene();
    let mut episode = cellrun::start_episode(&scene, 0, 0).expect("the episode starts");
    // Shoulder lift pitched down: the arm sweeps towards the table it stands on.
    let mut q = episode.commanded_q();
    let mut status = EpisodeStatus::Running;
    for _ in 0..200 {
        q[1] += 0.05;
        q[2] -= 0.02;
        let action = EpisodeAction {
            q_target_rad: q,
            gripper_width_m: 0.08,
        };
        status = episode.step(&action, PERIOD_S).expect("the step runs");
        if status != EpisodeStatus::Running {
            break;
        }
    }
    assert_eq!(status, EpisodeStatus::Finished);
    let report = episode.report().expect("judged");
    assert_eq!(report.verdict, Verdict::Fail);
    assert!(!report.failures.is_empty(), "{report:?}");
}
