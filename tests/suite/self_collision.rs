//! Self-collision: the robot's allowed-collision matrix (derived from the URDF tree and
//! sampled configurations, written down in docs/self-collision.md), the physics letting the
//! robot's own links collide, and the watch reporting it.

use std::path::Path;
use std::time::Instant;

use control::{ArmCommand, BodyRef, Plant};
use geometry::{PairRule, SelfCollision};
use scene::{Scene, ValidScene};

fn scene(sets: &[&str]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::load(&path, &sets).expect("the scene loads")
}

/// The matrix of `scene`'s robot as the planner derives it, and how long that took, s.
fn matrix(scene: &ValidScene) -> (SelfCollision, f64) {
    let cell = sim::Cell::new(scene).expect("the cell builds");
    let model = cellrun::controller_model(scene, &cell).expect("the model matches");
    let t0 = Instant::now();
    let acm = cellrun::self_collision(scene, &cell, &model);
    (acm, t0.elapsed().as_secs_f64())
}

/// The matrix as docs/self-collision.md lists it.
fn table(acm: &SelfCollision) -> String {
    let mut out = String::from("| link | link | rule | closest (mm) |\n|---|---|---|---|\n");
    for p in &acm.pairs {
        let closest = match p.rule {
            PairRule::Adjacent => "-".to_string(),
            _ => format!("{:.0}", p.closest_m * 1e3),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {closest} |\n",
            p.a,
            p.b,
            p.rule.as_str()
        ));
    }
    out
}

#[test]
fn the_default_robots_matrix_is_the_documented_one_and_quick() {
    let (acm, seconds) = matrix(&scene(&[]));
    eprintln!(
        "matrix of {} pairs from {} samples in {:.1} ms: {} adjacent, {} always, {} never, {} checked",
        acm.pairs.len(),
        acm.samples,
        seconds * 1e3,
        acm.count(PairRule::Adjacent),
        acm.count(PairRule::Always),
        acm.count(PairRule::Never),
        acm.count(PairRule::Checked)
    );
    // The tree: each arm joint joins two links, each finger hangs on the flange link.
    for (a, b) in [
        ("base_link", "shoulder_link"),
        ("upper_arm_link", "forearm_link"),
        ("wrist_3_link", "rg2_left_finger"),
    ] {
        assert_eq!(acm.rule(a, b), Some(PairRule::Adjacent), "{a} / {b}");
    }
    // What folds into what.
    assert!(acm.checks("forearm_link", "base_link") || acm.checks("wrist_1_link", "base_link"));
    assert!(
        acm.checks("wrist_2_link", "upper_arm_link")
            || acm.checks("wrist_1_link", "upper_arm_link")
    );
    assert!(acm.checks("held cube", "forearm_link"));
    assert_eq!(
        acm.rule("held cube", "rg2_left_finger"),
        Some(PairRule::Adjacent)
    );
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/self-collision.md"),
    )
    .expect("docs/self-collision.md");
    let want = table(&acm);
    assert!(
        doc.contains(&want),
        "docs/self-collision.md does not list the matrix the planner derives; it is:\n{want}"
    );
    // Per mission, once: tens of milliseconds (the machine is shared; the bound is loose).
    assert!(seconds < 0.5, "the matrix took {:.0} ms", seconds * 1e3);
}

/// `cell`'s robot contacts between two of its own links, as `a / b (N)`.
fn self_contacts(cell: &sim::Cell) -> Vec<String> {
    Plant::contacts(cell)
        .into_iter()
        .filter(|c| matches!((&c.a, &c.b), (BodyRef::Link { .. }, BodyRef::Link { .. })))
        .map(|c| format!("{} / {} ({:.1} N)", c.a, c.b, c.force_n))
        .collect()
}

/// Drives the arm of the default cell from its home pose to `goal` in a joint-space ramp
/// through the joint motors, then holds it; the self-contacts seen on the way.
fn drive(goal: [f64; 6], seconds: f64) -> Vec<String> {
    let scene = scene(&[]);
    let mut cell = sim::Cell::new(&scene).expect("the cell builds");
    let start = Plant::arm_q(&cell);
    let steps = (seconds / Plant::dt_s(&cell)) as usize;
    let mut seen = Vec::new();
    for k in 0..steps + 200 {
        let s = (k as f64 / steps as f64).min(1.0);
        let q: [f64; 6] = std::array::from_fn(|i| start[i] + (goal[i] - start[i]) * s);
        Plant::command_arm(&mut cell, &ArmCommand::hold(q));
        Plant::step(&mut cell).expect("the step");
        for c in self_contacts(&cell) {
            if !seen.contains(&c) && seen.len() < 5 {
                seen.push(c);
            }
        }
        if !seen.is_empty() && k > steps {
            break;
        }
    }
    seen
}

#[test]
fn folding_the_arm_into_itself_makes_its_links_touch_in_the_physics() {
    let scene = scene(&[]);
    let cell = sim::Cell::new(&scene).expect("the cell builds");
    assert!(
        !cell.self_contact_pairs().is_empty(),
        "the robot's links collide with each other"
    );
    let home = scene.robot.home_q_rad;
    let mut folded = home;
    folded[2] = FOLD_ELBOW_RAD;
    folded[3] = FOLD_WRIST_1_RAD;
    let touched = drive(folded, 2.0);
    eprintln!("the fold touched: {touched:?}");
    assert!(
        !touched.is_empty(),
        "the folded arm touched nothing of itself"
    );
    // The red case: the same drive stopped a quarter of the way touches nothing.
    let mut short = home;
    short[2] = home[2] + (FOLD_ELBOW_RAD - home[2]) * 0.25;
    short[3] = home[3] + (FOLD_WRIST_1_RAD - home[3]) * 0.25;
    assert_eq!(drive(short, 1.0), Vec::<String>::new());
}

/// The fold: elbow and wrist 1 turned until the wrist meets the upper arm.
const FOLD_ELBOW_RAD: f64 = 2.9;
const FOLD_WRIST_1_RAD: f64 = 0.0;

/// Every self-contact of a run: the pairs, their most points, force and least distance.
#[derive(Default)]
struct SelfContactLog {
    seen: std::collections::BTreeMap<(String, String), (usize, f64, f64, u64)>,
    step: u64,
}

impl cellrun::Observer for SelfContactLog {
    fn stepped(&mut self, cell: &sim::Cell) {
        self.step += 1;
        for c in cell.self_contacts() {
            let e = self.seen.entry((c.a.clone(), c.b.clone())).or_insert((
                0,
                0.0,
                f64::INFINITY,
                self.step,
            ));
            e.0 = e.0.max(c.points);
            e.1 = e.1.max(c.force_n);
            e.2 = e.2.min(c.distance_m);
        }
    }
}

#[test]
fn the_default_missions_never_bring_the_arm_near_itself() {
    let mut log = SelfContactLog::default();
    let report = cellrun::run_scene_observed(&scene(&[]), 0, &mut log).expect("the scene runs");
    assert_eq!(report.verdict, runner::Verdict::Pass);
    assert!(
        log.seen.is_empty(),
        "self-contact points in the default run: {:?}",
        log.seen
    );
}
