//! The start-pose perturbation: deterministic per seed, always a valid layout, and a
//! perturbation too large for the cell refused rather than run.

use std::path::Path;

use runner::{MissionError, perturbed};
use scene::{Scene, ValidScene};

/// The robustness perturbation: ±2 cm in x and y, ±15 deg of yaw.
const POSITION_M: f64 = 0.02;
const YAW_RAD: f64 = 0.2618;

fn default_scene(sets: &[String]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    Scene::load(&path, sets).expect("the default scene loads")
}

fn perturb_sets(position_m: f64, yaw_rad: f64) -> Vec<String> {
    vec![
        format!("perturb.position_m={position_m:?}"),
        format!("perturb.yaw_rad={yaw_rad:?}"),
    ]
}

#[test]
fn no_perturbation_leaves_the_scene_alone_whatever_the_seed() {
    let scene = default_scene(&[]);
    for seed in [0, 1, 7, u64::MAX] {
        assert_eq!(perturbed(&scene, seed).expect("no perturbation"), scene);
    }
}

#[test]
fn the_same_seed_gives_the_same_start_and_another_seed_another() {
    let scene = default_scene(&perturb_sets(POSITION_M, YAW_RAD));
    let draw = |seed| perturbed(&scene, seed).expect("a valid start");
    let a = draw(7);
    assert_eq!(a, draw(7));
    assert_ne!(a, draw(8));
    assert_ne!(a.cubes, scene.cubes);
    for (name, cube) in &a.cubes {
        let start = &scene.cubes[name];
        assert!((cube.position_m[0] - start.position_m[0]).abs() <= POSITION_M);
        assert!((cube.position_m[1] - start.position_m[1]).abs() <= POSITION_M);
        assert_eq!(
            cube.position_m[2], start.position_m[2],
            "{name} stays on its table"
        );
        assert!((cube.yaw_rad - start.yaw_rad).abs() <= YAW_RAD);
    }
}

#[test]
fn every_seed_gives_a_valid_layout_redrawing_overlaps() {
    // Three 5 cm cubes 10 cm apart. At the issue's ±2 cm and ±15 deg two neighbours could
    // just touch (turned corners reach 6.1 cm; no first draw of seeds 0..2000 overlaps); at
    // ±4 cm many first draws overlap and are drawn again.
    for (position_m, yaw_rad) in [(POSITION_M, YAW_RAD), (0.04, YAW_RAD)] {
        let scene = default_scene(&perturb_sets(position_m, yaw_rad));
        for seed in 0..1000 {
            // A `ValidScene` by its type; checked again here, as the loader would.
            let start = perturbed(&scene, seed)
                .unwrap_or_else(|e| panic!("±{position_m} m, seed {seed}: {e}"));
            assert!(
                start.validate().is_ok(),
                "±{position_m} m, seed {seed}: {:?}",
                start.validate()
            );
        }
    }
}

#[test]
fn a_perturbation_too_large_for_the_cell_is_refused_not_run() {
    // ±1 m throws every cube off the 0.4 m front table: no draw is valid, so there is no
    // valid start to build a plant from, let alone run.
    let scene = default_scene(&perturb_sets(1.0, 0.0));
    let err = perturbed(&scene, 3).expect_err("an invalid start must not be returned");
    match &err {
        MissionError::InvalidScene { why, problems } => {
            assert!(why.contains("[perturb]"), "{why}");
            assert!(!problems.is_empty());
            for line in problems {
                assert!(line.contains("default.toml: cubes."), "{line}");
            }
        }
        other => panic!("expected InvalidScene, got {other}"),
    }
    let message = err.to_string();
    assert!(
        !message.contains('\n')
            && message.starts_with("no valid start in 100 draws of [perturb] (position_m = 1")
            && message.contains("over no table"),
        "{message}"
    );
}
