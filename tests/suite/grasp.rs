//! The grasp holds by friction wherever Coulomb says it must, and only there: one cube alone,
//! heavy cubes, grips just above and just below the bound over mass and pad friction, and
//! perception noise that must not fake a slip. (Each of these failed before the gripper had
//! one motor and friction was solved in rapier's biased pass.)

use std::path::Path;

use cellrun::{RunReport, run_scene};
use runner::{FailureKind, Verdict};
use scene::{Scene, ValidScene};

fn scene(sets: &[String]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml");
    Scene::load(&path, sets).expect("the scene loads")
}

fn sets(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

#[test]
fn a_single_cube_is_carried_at_20_n() {
    // The scene: the red cube alone at (-0.10, 0.50) to the left table slipped.
    let mut s = scene(&sets(&[
        "missions=[{ name = \"one\", tasks = [{ cube = \"red\", table = \"left\" }] }]",
    ]))
    .into_scene();
    s.cubes.retain(|name, _| name == "red");
    let r = run_scene(&s.validated().expect("still valid"), 0).expect("runs");
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.failure_kinds());
}

#[test]
fn one_kilogram_cubes_are_carried_at_20_n() {
    // Friction can hold 32 N against 9.8 N; no grip up to 100 N used to carry them.
    let r = run_scene(
        &scene(&sets(&[
            "cubes.red.mass_kg=1",
            "cubes.green.mass_kg=1",
            "cubes.blue.mass_kg=1",
        ])),
        0,
    )
    .expect("runs");
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.failure_kinds());
    for t in r.missions.iter().flat_map(|m| &m.tasks) {
        let g = t.grasp.as_ref().expect("a grasp");
        assert!((g.force_margin - 20.0 / g.coulomb_bound_n).abs() < 1e-9);
        assert!(
            g.peak_friction_utilisation.iter().all(|u| *u < 1.0),
            "{g:?}"
        );
    }
}

/// Coulomb's bound with the lift's acceleration, N.
fn bound(mass: f64, mu: f64) -> f64 {
    mass * (9.81 + runner::CARTESIAN_ACCEL_M_S2) / (2.0 * mu)
}

fn segregation_at(mass: f64, mu: f64, force: f64) -> RunReport {
    segregation_with(mass, mu, force, &[])
}

fn segregation_with(mass: f64, mu: f64, force: f64, extra: &[&str]) -> RunReport {
    let mut list = vec![
        format!("gripper.pad_friction={mu}"),
        format!("gripper.force_n={force}"),
    ];
    list.extend(extra.iter().map(|s| s.to_string()));
    for cube in ["red", "green", "blue"] {
        list.push(format!("cubes.{cube}.mass_kg={mass}"));
    }
    let mut s = scene(&list).into_scene();
    s.missions.retain(|m| m.name == "segregation");
    run_scene(&s.validated().expect("still valid"), 0).expect("runs")
}

#[test]
fn the_smallest_grip_that_carries_is_within_10_percent_of_coulomb() {
    // Corners of the grid: light and heavy, slippery and grippy pads, and 2 kg at 0.8,
    // which needed 1.13x the bound before the payload feed-forward (the arm rocked as it took
    // the load). 10 % below the bound the cube must slip; 10 % above it must be carried.
    for (mass, mu) in [(0.05, 0.3), (2.0, 1.2), (1.0, 0.3), (2.0, 0.8)] {
        let b = bound(mass, mu);
        let below = segregation_at(mass, mu, 0.9 * b);
        assert!(
            below
                .failure_kinds()
                .iter()
                .any(|k| matches!(k, FailureKind::Slip | FailureKind::Drop)),
            "{mass} kg, mu {mu}: at 0.9 x {b:.2} N it should slip: {:?}",
            below.failure_kinds()
        );
        let above = segregation_at(mass, mu, 1.1 * b);
        assert_eq!(
            above.verdict,
            Verdict::Pass,
            "{mass} kg, mu {mu}: at 1.1 x {b:.2} N it should be carried: {:?}",
            above.failure_kinds()
        );
    }
}

/// The highest friction utilisation |f_t| / (mu f_n) of any pad in any task of `report`.
fn peak_utilisation(report: &RunReport) -> f64 {
    report
        .missions
        .iter()
        .flat_map(|m| &m.tasks)
        .filter_map(|t| t.grasp.as_ref())
        .flat_map(|g| g.peak_friction_utilisation.iter().copied())
        .fold(0.0, f64::max)
}

#[test]
fn the_payload_feedforward_keeps_the_pads_off_the_cone_as_they_take_the_load() {
    // Why the controller feeds the gripped cube's weight forward: without it the servo's
    // integral term takes the weight only once the lift has begun, and the arm rocks as it
    // takes the load. Before the pad friction anchors that let a 2 kg cube slip at 1.1x the
    // bound; with them it is carried either way, and what the feed-forward still buys is
    // margin: the pads' peak friction stays near the lift's own demand (1 / 1.1 = 91 % of
    // mu N; measured 90-94 %), where without it they come nearer the cone (95-96 %).
    let b = bound(2.0, 0.8);
    let with = segregation_at(2.0, 0.8, 1.1 * b);
    let without = segregation_with(2.0, 0.8, 1.1 * b, &["robot.payload_feedforward=false"]);
    assert_eq!(with.verdict, Verdict::Pass, "{:?}", with.failure_kinds());
    assert_eq!(
        without.verdict,
        Verdict::Pass,
        "{:?}",
        without.failure_kinds()
    );
    let (with, without) = (peak_utilisation(&with), peak_utilisation(&without));
    eprintln!(
        "2 kg at 1.1x: peak utilisation {:.1} % with the feed-forward, {:.1} % without",
        with * 100.0,
        without * 100.0
    );
    assert!(with < 0.95, "with the feed-forward {:.1} %", with * 100.0);
    assert!(
        without > with,
        "without {:.1} %, with {:.1} %",
        without * 100.0,
        with * 100.0
    );
}

fn noisy(seed: u64, position_m: f64, yaw_rad: f64) -> RunReport {
    run_scene(
        &scene(&[
            format!("perception.position_noise_m={position_m}"),
            format!("perception.yaw_noise_rad={yaw_rad}"),
        ]),
        seed,
    )
    .expect("runs")
}

#[test]
fn a_millimetre_of_perception_noise_still_passes() {
    // sigma 1 mm and 0.5 deg: seeds 1-10 of the default scene pass.
    for seed in 1..=10 {
        let r = noisy(seed, 0.001, 0.5f64.to_radians());
        assert_eq!(
            r.verdict,
            Verdict::Pass,
            "seed {seed}: {:?}",
            r.failure_kinds()
        );
    }
}

#[test]
fn perception_noise_never_fakes_a_slip_or_a_missed_grasp() {
    // sigma 2 mm and 1 deg: placement suffers (the cube is re-measured in the hand through
    // the same noise), but the slip watch compares true poses with true poses.
    for seed in 1..=10 {
        let r = noisy(seed, 0.002, 1f64.to_radians());
        for k in r.failure_kinds() {
            assert!(
                !matches!(
                    k,
                    FailureKind::Slip | FailureKind::MissedGrasp | FailureKind::Drop
                ),
                "seed {seed}: {:?}",
                r.failure_kinds()
            );
        }
    }
}
