//! The held cube's load (issue 22, item 9): every move with a cube in the hand is timed so
//! that `m |a - g|` stays within `GRIP_USAGE_LIMIT * 2 mu F`, and the report gives the planned
//! and the measured peak acceleration of the cube.
//!
//! The two failing runs, the UR10e's random seed 5 and the `wide` preset's seed 180,
//! are here with what they showed: their held moves are within the budget as timed (seed 5's
//! load is 58 % of its pads' friction, seed 180's lift is slowed 1.12x to 90 %), yet with the
//! fingers as light as their links (45 g) and the solver at one sweep per substep the pads'
//! forces were not converged and one pad slipped (normals 11.7 N and 6.5 N at a 9.3 N grip,
//! with the cube still in the hand). Slowing the moves did not help: seed 5 still slipped with
//! a lift at a fifth of its speed. The finger drive's inertia (`gripper.drive_inertia_kg`,
//! default 0.1 kg per pad) is what the light-heavy-light chain lacked: with it both pass at the
//! default solver setting, and without it (0) both still slip, which these tests also hold.
//! The UR10e's `wide` seed 7 is the same ringing at three times Coulomb's bound: a 1.7 kg cube
//! shaking between the pads as the lift starts, until the protective stop trips.

use crate::common;
use common::{repo, third_party};

use cellrun::{RunReport, run_scene};
use control::GRIP_USAGE_LIMIT;
use runner::{GraspReport, Verdict};
use scene::random::RandomSpec;
use scene::{Scene, ValidScene};

fn cell(sets: &[String]) -> ValidScene {
    Scene::load(&repo().join("scenes/default.toml"), sets).expect("the scene loads")
}

/// The UR10e's random scene `seed` of `spec` in the seed's cell, with `extra` overrides;
/// `None` without `../shared/third_party`.
fn ur10e_random(spec: &RandomSpec, seed: u64, extra: &[&str]) -> Option<RunReport> {
    let urdf = third_party("ur10e_ros2/ur10e.urdf")?;
    let mut sets = vec![
        format!("robot.urdf={:?}", urdf.display().to_string()),
        "robot.model=\"ur10e\"".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let scene = scene::random::generate(&cell(&sets), spec, seed).expect("a scene");
    Some(run_scene(&scene, 0).expect("it runs"))
}

/// The UR10e's random seed 5 in the seed's cell (the `seed_cell` preset).
fn ur10e_seed_5(extra: &[&str]) -> Option<RunReport> {
    ur10e_random(&RandomSpec::default(), 5, extra)
}

/// The `wide` preset's seed 180, with `extra` overrides.
fn wide_seed_180(extra: &[&str]) -> RunReport {
    let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    let scene = scene::random::generate(&cell(&sets), &RandomSpec::wide(), 180).expect("a scene");
    run_scene(&scene, 0).expect("it runs")
}

fn grasps(report: &RunReport) -> Vec<&GraspReport> {
    report
        .missions
        .iter()
        .flat_map(|m| &m.tasks)
        .filter_map(|t| t.grasp.as_ref())
        .collect()
}

fn assert_passes(report: &RunReport) {
    for m in &report.missions {
        assert_eq!(m.verdict, Verdict::Pass, "{}: {:?}", m.name, m.failures);
    }
}

/// Every grasp's held moves were timed within the budget, and the cube's measured peak
/// acceleration is near the planned one (the solver adds a little).
fn assert_within_budget(report: &RunReport) {
    for g in grasps(report) {
        assert!(g.within_budget, "{g:?}");
        assert!(g.planned_peak_accel_m_s2 > 0.0, "{g:?}");
        assert!(
            g.peak_accel_m_s2 < 1.5 * g.planned_peak_accel_m_s2 + 0.2,
            "measured against planned: {g:?}"
        );
    }
}

#[test]
fn the_default_scene_plans_and_measures_the_held_cubes_acceleration_unslowed() {
    let report = run_scene(&cell(&[]), 0).expect("it runs");
    assert_passes(&report);
    assert_within_budget(&report);
    for g in grasps(&report) {
        // 20 N at mu 0.8 on a 0.1 kg cube: a budget of 288 m/s^2, nothing slowed.
        assert_eq!(g.held_slowdown, 1.0);
        let budget = GRIP_USAGE_LIMIT * 2.0 * 0.8 * g.force_n / 0.1;
        assert!((g.load_budget_m_s2 - budget).abs() < 1e-9, "{g:?}");
        assert!(g.peak_accel_m_s2 > 0.4 && g.peak_accel_m_s2 < 1.0, "{g:?}");
    }
}

/// The slip of a grip the drive's inertia holds, at `gripper.drive_inertia_kg = 0`.
fn assert_slips_without_the_drive(report: &RunReport) {
    let kinds: Vec<_> = report
        .missions
        .iter()
        .flat_map(|m| &m.failures)
        .map(|f| f.kind)
        .collect();
    assert!(kinds.contains(&runner::FailureKind::Slip), "{kinds:?}");
}

#[test]
fn the_ur10e_seed_5_is_within_its_grip_and_passes() {
    let Some(report) = ur10e_seed_5(&[]) else {
        return;
    };
    assert_passes(&report);
    assert_within_budget(&report);
    // The 9.3 N grip on c3 carries 10.3 m/s^2 of 17.9: 58 % of its friction, as measured.
    for g in grasps(&report) {
        let used = g
            .peak_friction_utilisation
            .iter()
            .copied()
            .fold(0.0, f64::max);
        assert!(used < 0.7, "{g:?}");
    }
}

#[test]
fn the_ur10e_seed_5_slips_with_fingers_as_light_as_their_links() {
    let Some(report) = ur10e_seed_5(&["gripper.drive_inertia_kg=0"]) else {
        return;
    };
    assert_slips_without_the_drive(&report);
}

#[test]
fn the_wide_seed_180_lift_is_slowed_to_the_budget_and_passes() {
    let report = wide_seed_180(&[]);
    assert_passes(&report);
    assert_within_budget(&report);
    // Its 1.1x grips: the weight alone takes 86.5 % of the friction, the lift's 0.5 m/s^2 would
    // take 91 %; played 1.12x slower it takes 90 %.
    let slowed: Vec<f64> = grasps(&report)
        .iter()
        .filter(|g| g.force_margin < 1.2)
        .map(|g| g.held_slowdown)
        .collect();
    assert!(!slowed.is_empty());
    for k in slowed {
        assert!(k > 1.05 && k < 1.2, "{k}");
    }
}

#[test]
fn the_wide_seed_180_slips_with_fingers_as_light_as_their_links() {
    assert_slips_without_the_drive(&wide_seed_180(&["gripper.drive_inertia_kg=0"]));
}

/// The UR10e on the `wide` preset's seed 7, with `extra` overrides; `None` without
/// `../shared/third_party`.
fn ur10e_wide_seed_7(extra: &[&str]) -> Option<RunReport> {
    ur10e_random(&RandomSpec::wide(), 7, extra)
}

#[test]
fn the_ur10e_holds_a_heavy_cube_steady_in_the_lift() {
    // Task 1 lifts c2 (1.69 kg, 32.5 N: 3.1 times Coulomb's bound). Without the drive's
    // inertia its pad forces swung 10-50 N in opposition at half the step rate, and the elbow
    // felt 23.5 N·m from contacts where the model expected 7.3 (a protective stop).
    let Some(report) = ur10e_wide_seed_7(&[]) else {
        return;
    };
    assert_passes(&report);
    assert_within_budget(&report);
    let Some(light) = ur10e_wide_seed_7(&["gripper.drive_inertia_kg=0"]) else {
        return;
    };
    let first = &light.missions[0].failures[0];
    assert_eq!(first.kind, runner::FailureKind::ProtectiveStop, "{first:?}");
}
