//! The random-scene workload in the suite: scenes nobody wrote, from `scene::random`'s broad
//! default distribution in the default cell, must pass; and the minimal scenes where
//! the arm used to swing over its head into the tables are regression tests.

use std::path::Path;

use cellrun::run_scene;
use runner::Verdict;
use scene::{Scene, ValidScene};

/// Generated scenes the suite runs (the CI budget allows about this many; `quality` and
/// `sweep --random-scenes` run hundreds).
const SCENES: u64 = 40;

fn cell() -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml");
    Scene::load(&path, &[]).expect("the default scene loads")
}

/// In-hand motion bounds at a grip of at least 1.5x Coulomb's bound (the grasp issue's).
const IN_HAND_M: f64 = 5e-4;
const IN_HAND_DEG: f64 = 0.5;
/// The seeds: past the seeds 0-199 the physics defaults and the pad friction anchors were
/// tuned on (as the quality suite's).
const FIRST_SEED: u64 = quality::FIRST_SEED;

/// Every scene passes, and every grasp moves the cube under 0.5 mm and 0.5° in the hand from
/// the grip to the release (without the pad friction anchors the worst grasp of seeds 0-39
/// moved 1.17 mm and 3.75°). The bounds are the grasp issue's at 1.5x Coulomb's bound or
/// more, and the generator grips every cube so (`RandomSpec::force_margin`): a grasp under it
/// would escape them, and fails the test.
#[test]
fn forty_random_scenes_pass_and_hold_their_cubes_still() {
    let base = cell();
    let spec = scene::random::RandomSpec::default();
    let mut failed = Vec::new();
    let mut moved = Vec::new();
    let mut weak = Vec::new();
    let mut judged = 0usize;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for seed in FIRST_SEED..FIRST_SEED + SCENES {
        let s = scene::random::generate(&base, &spec, seed).expect("a scene");
        let r = run_scene(&s, seed).expect("it runs");
        if r.verdict != Verdict::Pass {
            failed.push((seed, r.failure_kinds()));
        }
        for m in &r.missions {
            for t in &m.tasks {
                let Some(g) = &t.grasp else { continue };
                judged += 1;
                // The generator promises the margin; a grasp under it would escape the
                // bounds below, so it is a failure of its own.
                if !quality::at_margin(g.force_margin) {
                    weak.push((seed, t.task, g.force_margin));
                }
                worst = (
                    worst.0.max(g.in_hand_slip_m),
                    worst.1.max(g.in_hand_rotation_deg),
                );
                if g.in_hand_slip_m >= IN_HAND_M || g.in_hand_rotation_deg >= IN_HAND_DEG {
                    moved.push((seed, t.task, g.in_hand_slip_m, g.in_hand_rotation_deg));
                }
            }
        }
    }
    eprintln!(
        "worst in-hand motion over {judged} grasps: {:.3} mm, {:.3}°",
        worst.0 * 1e3,
        worst.1
    );
    assert!(judged > 0, "no grasp to judge");
    assert!(
        weak.is_empty(),
        "gripped under {}x Coulomb (seed, task, margin): {weak:?}",
        quality::IN_HAND_MARGIN
    );
    assert!(
        failed.is_empty(),
        "{} of {SCENES} failed: {failed:?}",
        failed.len()
    );
    assert!(
        moved.is_empty(),
        "moved in the hand (seed, task, m, deg): {moved:?}"
    );
}

/// The default cell with only `cubes` (name, x, y) resting on the tables and one mission of
/// `tasks` (cube, target table).
fn minimal(cubes: &[(&str, f64, f64)], tasks: &[(&str, &str)]) -> ValidScene {
    let mut s = cell().into_scene();
    let template = s.cubes["red"].clone();
    s.cubes.clear();
    for (name, x, y) in cubes {
        let mut c = template.clone();
        c.position_m = [*x, *y, 0.725];
        s.cubes.insert(name.to_string(), c);
    }
    s.missions = vec![scene::Mission {
        name: "m".into(),
        tasks: tasks
            .iter()
            .map(|(cube, table)| scene::Task {
                cube: cube.to_string(),
                place: scene::Place::Table {
                    table: table.to_string(),
                    at_m: [0.0, 0.0],
                },
                release_height_m: 0.0,
                offset_m: [0.0, 0.0],
            })
            .collect(),
        rules: Vec::new(),
        inspect: None,
    }];
    s.validated().expect("valid")
}

#[test]
fn the_half_turn_from_the_right_table_to_the_left_stays_on_its_branch() {
    // The scene: red on the right table to the left table, a bystander on the front
    // table. The arm went over its head and its elbow housing hit the left table at 341 N.
    let s = minimal(
        &[("red", 0.45, 0.10), ("blue", 0.15, 0.55)],
        &[("red", "left")],
    );
    let r = run_scene(&s, 0).expect("runs");
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.missions[0].failures);
    let plan = r.missions[0].tasks[0].plan.as_ref().expect("a plan");
    assert_eq!(
        plan.branches[0], plan.branches[1],
        "one branch for the whole task"
    );
}

#[test]
fn two_tasks_across_the_cell_pass_without_crushing_a_cube() {
    // The minimal case: a to the left table, then b (on the right table) to the front.
    let s = minimal(
        &[("a", -0.10, 0.45), ("b", 0.45, 0.10)],
        &[("a", "left"), ("b", "front")],
    );
    let r = run_scene(&s, 0).expect("runs");
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.missions[0].failures);
}
