//! The `wide` preset: many seeds build a cell and a mission by the wide rules (re-checked
//! by `rules`), cover what the preset promises (table counts, pillars, walls, crowding,
//! reorder cases, heavy cubes, thin grips), and the checks go red on a broken scene.

use std::collections::BTreeSet;

use scene::random::{RandomSpec, generate};
use scene::{Place, Scene, Table};

use super::rules::{Seen, check_rules};
use super::{base, draw};

/// How many seeds the wide tests draw.
const SEEDS: u64 = 1000;

fn wide_seen() -> Vec<Seen> {
    let base = base();
    let spec = RandomSpec::wide();
    (0..SEEDS)
        .map(|seed| {
            let scene = draw(&base, &spec, seed);
            check_rules(&base, &spec, &scene).unwrap_or_else(|e| panic!("seed {seed}: {e}"))
        })
        .collect()
}

#[test]
fn wide_seeds_obey_every_rule_and_cover_the_preset() {
    let seen = wide_seen();
    let share =
        |f: &dyn Fn(&Seen) -> bool| seen.iter().filter(|s| f(s)).count() as f64 / SEEDS as f64;
    let counts = |f: &dyn Fn(&Seen) -> usize| -> BTreeSet<usize> { seen.iter().map(f).collect() };
    assert_eq!(counts(&|s| s.work_tables), (3..=5).collect());
    assert_eq!(counts(&|s| s.pillars), (0..=2).collect());
    assert_eq!(counts(&|s| s.walls), (0..=2).collect());
    assert_eq!(counts(&|s| s.cube_count), (2..=8).collect());
    let with_pillar = share(&|s| s.pillars > 0);
    assert!(
        (0.55..0.8).contains(&with_pillar),
        "{with_pillar} with a pillar"
    );
    let occupied = share(&|s| s.reorder_occupied > 0);
    let covered = share(&|s| s.reorder_covered > 0);
    assert!(
        occupied > 0.05 && covered > 0.05,
        "reorder cases: occupied {occupied}, covered {covered}"
    );
    let crowded = share(&|s| s.crowded_starts > 0);
    assert!(
        crowded > 0.2,
        "{crowded} of the scenes start closer than 0.12 m"
    );
    let masses: Vec<f64> = seen.iter().flat_map(|s| s.masses.clone()).collect();
    let heaviest = masses.iter().copied().fold(0.0, f64::max);
    let rechecked: usize = seen.iter().map(|s| s.first_picks).sum();
    assert!(
        rechecked > SEEDS as usize,
        "{rechecked} first picks re-checked"
    );
    assert!(heaviest > 1.9 && heaviest <= 2.0, "heaviest {heaviest}");
}

#[test]
fn the_grip_goes_down_to_its_margin() {
    // Some scenes' grip is exactly 1.1 times Coulomb's bound for the heaviest moved cube.
    let base = base();
    let spec = RandomSpec::wide();
    let per_kg = (9.81 + spec.lift_accel_m_s2) / (2.0 * base.gripper.pad_friction);
    let at_margin = (0..300)
        .filter(|seed| {
            let scene = draw(&base, &spec, *seed);
            let heaviest = scene.missions[0]
                .tasks
                .iter()
                .filter_map(|t| scene.cubes.get(&t.cube))
                .map(|c| c.mass_kg)
                .fold(0.0, f64::max);
            (scene.gripper.force_n / (heaviest * per_kg) - 1.1).abs() < 1e-9
        })
        .count();
    assert!(at_margin > 10, "{at_margin} of 300 at the 1.1 margin");
}

#[test]
fn a_wide_seed_is_the_same_scene_each_time_and_the_toml_preset_gives_it() {
    let base = base();
    let spec = RandomSpec::from_toml_str("preset = \"wide\"").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(spec, RandomSpec::wide());
    let a = draw(&base, &spec, 7).to_toml_string();
    assert_eq!(a, draw(&base, &RandomSpec::wide(), 7).to_toml_string());
    // An explicit key overrides the preset's default, and the rest stay the preset's.
    let spec = RandomSpec::from_toml_str("preset = \"wide\"\npillars = [2, 2]")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        spec,
        RandomSpec {
            pillars: [2, 2],
            ..RandomSpec::wide()
        }
    );
    let scene = draw(&base, &spec, 3);
    assert!(scene.tables.contains_key("pillar2"));
}

/// The first wide scene (from seed 0 on) with a pillar, a wall and a reorder case.
fn rich_scene() -> (Scene, u64) {
    let base = base();
    let spec = RandomSpec::wide();
    (0..200)
        .find_map(|seed| {
            let scene = draw(&base, &spec, seed);
            let s = check_rules(&base, &spec, &scene).ok()?;
            (s.pillars > 0 && s.walls > 0 && s.reorder_occupied + s.reorder_covered > 0)
                .then(|| (Scene::clone(&scene), seed))
        })
        .unwrap_or_else(|| panic!("no rich scene in 200 seeds"))
}

#[test]
fn the_wide_checks_go_red_on_a_broken_scene() {
    let base = base();
    let spec = RandomSpec::wide();
    let (scene, seed) = rich_scene();
    check_rules(&base, &spec, &scene).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    let broken = |edit: &dyn Fn(&mut Scene)| {
        let mut s = scene.clone();
        edit(&mut s);
        check_rules(&base, &spec, &s).err()
    };
    let first_work = |s: &mut Scene| -> Table { s.tables["work1"].clone() };
    // A pillar moved onto a work table; a work table raised above 0.80 m; one too many.
    assert!(
        broken(&|s| {
            let c = first_work(s).center_m;
            if let Some(p) = s.tables.get_mut("pillar1") {
                p.center_m = c;
            }
        })
        .is_some()
    );
    assert!(
        broken(&|s| {
            if let Some(t) = s.tables.get_mut("work1") {
                t.top_z_m = 0.85;
            }
        })
        .is_some()
    );
    assert!(
        broken(&|s| {
            let far = Table {
                center_m: [3.0, 3.0],
                ..first_work(s)
            };
            s.tables.insert("work9".into(), far);
        })
        .is_some()
    );
    // A wall far from every table is not "beside" one.
    assert!(
        broken(&|s| {
            if let Some(w) = s.tables.get_mut("wall1") {
                w.center_m = [2.0, -2.0];
            }
        })
        .is_some()
    );
    // Fingers far thicker than the scene was drawn for meet a neighbour or a wall.
    let fat = RandomSpec {
        finger_m: [0.2, 0.2],
        ..RandomSpec::wide()
    };
    let red = check_rules(&base, &fat, &scene).err().unwrap_or_default();
    assert!(red.contains("no face pair"), "{red}");
    // The mission in the reordered (working) order needs no reordering, and with a spec
    // that promises none the given order is refused.
    let strict = RandomSpec {
        reorder_probability: 0.0,
        ..RandomSpec::wide()
    };
    assert!(check_rules(&base, &strict, &scene).is_err());
    // A task whose blocker no later task moves: drop every task after the first blocked one.
    let mut cut = scene.clone();
    let (blocked, _) = first_blocked(&cut);
    cut.missions[0].tasks.truncate(blocked + 1);
    if cut.missions[0].tasks.len() >= spec.tasks[0] {
        assert!(check_rules(&base, &spec, &cut).is_err());
    }
}

/// The index of the first task whose cube is covered or whose table spot is where a cube
/// sits, replaying the given order naively, and that cube's name.
fn first_blocked(scene: &Scene) -> (usize, String) {
    let mut at: std::collections::BTreeMap<String, ([f64; 2], Option<String>)> = scene
        .cubes
        .iter()
        .map(|(n, c)| (n.clone(), ([c.position_m[0], c.position_m[1]], None)))
        .collect();
    for (i, task) in scene.missions[0].tasks.iter().enumerate() {
        if let Some((above, _)) = at
            .iter()
            .find(|(_, (_, on))| on.as_deref() == Some(&task.cube))
        {
            return (i, above.clone());
        }
        let (xy, on) = match &task.place {
            Place::Table { table, at_m } => {
                let c = scene.tables[table].center_m;
                ([c[0] + at_m[0], c[1] + at_m[1]], None)
            }
            Place::OnCube { on } => (at[on].0, Some(on.clone())),
        };
        if on.is_none() {
            let hit = at
                .iter()
                .find(|(n, (p, _))| *n != &task.cube && (p[0] - xy[0]).hypot(p[1] - xy[1]) < 0.085);
            if let Some((n, _)) = hit {
                return (i, n.clone());
            }
        }
        at.insert(task.cube.clone(), (xy, on));
    }
    panic!("no blocked task")
}

#[test]
fn generation_of_a_wide_scene_is_quick() {
    let base = base();
    let spec = RandomSpec::wide();
    let start = std::time::Instant::now();
    for seed in 0..200 {
        if let Err(e) = generate(&base, &spec, seed) {
            panic!("seed {seed}: {e}");
        }
    }
    let per_scene = start.elapsed().as_secs_f64() / 200.0;
    eprintln!("wide: {:.3} ms per scene", per_scene * 1e3);
    assert!(per_scene < 0.05, "{per_scene} s per scene");
}
