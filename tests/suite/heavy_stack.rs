//! A heavy cube on a light one, and the two solver settings that keep it where it was put.
//!
//! - `physics.stack_pgs_iterations`: the `wide` preset's seed 36 stacks a 1.91 kg cube on a
//!   0.07 kg one. At one solver sweep per substep the pair slid on the table at 3.1 mm/s after
//!   the release (`not_settled`); with the stack's sweeps (the default 8, while two cubes touch
//!   and nothing is held) it settles where it was put.
//! - `physics.stack_solver_iterations`: seed 743 stacks a 1.52 kg cube on a 0.49 kg one on a
//!   0.066 kg one. At the cell's 8 substeps (and one sweep, the contact level's until the
//!   UR10e's grips) the top cube crept 5 mm as the arm retreated from the stack (`disturbed`)
//!   and the bottom one was still moving at 2.1 mm/s after the settle; at the stack's 16 it
//!   stays.

use crate::common::repo;

use cellrun::{RunReport, run_scene};
use runner::{FailureKind, Verdict};
use scene::Scene;
use scene::random::RandomSpec;

fn wide_seed(seed: u64, sets: &[&str]) -> RunReport {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let cell = Scene::load(&repo().join("scenes/default.toml"), &sets).expect("the scene loads");
    let scene = scene::random::generate(&cell, &RandomSpec::wide(), seed).expect("a scene");
    run_scene(&scene, 0).expect("it runs")
}

fn assert_passes(report: &RunReport) {
    for m in &report.missions {
        assert_eq!(m.verdict, Verdict::Pass, "{}: {:?}", m.name, m.failures);
    }
}

fn seed_36(sets: &[&str]) -> RunReport {
    wide_seed(36, sets)
}

#[test]
fn a_heavy_cube_on_a_light_one_settles_with_the_stack_sweeps() {
    assert_passes(&seed_36(&[]));
}

#[test]
fn with_one_sweep_the_same_stack_creeps_and_the_verdict_says_so() {
    // The stack's substeps off too: at 16 substeps one sweep holds this stack as well.
    let report = seed_36(&[
        "physics.stack_pgs_iterations=1",
        "physics.stack_solver_iterations=8",
    ]);
    assert!(
        report.failure_kinds().contains(&FailureKind::NotSettled),
        "{:?}",
        report.failure_kinds()
    );
}

#[test]
fn a_heavy_stack_stays_put_while_other_cubes_are_carried() {
    assert_passes(&wide_seed(743, &[]));
}

#[test]
fn at_the_cells_substeps_the_same_stack_creeps_and_the_verdict_says_so() {
    let report = wide_seed(
        743,
        &[
            "physics.stack_solver_iterations=8",
            "physics.internal_pgs_iterations=1",
        ],
    );
    assert!(
        report.failure_kinds().contains(&FailureKind::Disturbed),
        "{:?}",
        report.failure_kinds()
    );
}
