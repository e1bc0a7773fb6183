//! `scene::random` on the default cell: 2000 seeds validate and obey every rule (re-checked
//! here by replaying each mission with its own bookkeeping, not the generator's), the
//! distribution covers what the module doc promises, a seed always gives the same scene, a
//! generated scene survives TOML, and bad specs or impossible cells give errors, not hangs.

mod pinned;
mod rules;
mod spec_errors;
mod wide;

use std::collections::BTreeSet;
use std::f64::consts::FRAC_PI_4;
use std::path::{Path, PathBuf};

use scene::random::{RandomSpec, generate};
use scene::{Place, Scene, ValidScene};

use rules::{Seen, check_rules};

/// How many seeds the distribution tests draw.
const SEEDS: u64 = 2000;

fn default_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml")
}

fn base() -> ValidScene {
    Scene::load(&default_path(), &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn draw(base: &Scene, spec: &RandomSpec, seed: u64) -> ValidScene {
    generate(base, spec, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"))
}

fn all_seen() -> Vec<Seen> {
    let base = base();
    let spec = RandomSpec::default();
    (0..SEEDS)
        .map(|seed| {
            let scene = draw(&base, &spec, seed);
            if let Err(e) = scene.validate() {
                panic!("seed {seed}: {e}");
            }
            check_rules(&base, &spec, &scene).unwrap_or_else(|e| panic!("seed {seed}: {e}"))
        })
        .collect()
}

#[test]
fn two_thousand_seeds_validate_and_obey_every_rule() {
    // `all_seen` panics on the first seed that breaks a rule.
    assert_eq!(all_seen().len(), SEEDS as usize);
}

#[test]
fn the_default_distribution_covers_its_whole_range() {
    let seen = all_seen();
    let counts = |f: &dyn Fn(&Seen) -> usize| -> BTreeSet<usize> { seen.iter().map(f).collect() };
    assert_eq!(counts(&|s| s.cube_count), (1..=6).collect());
    assert_eq!(counts(&|s| s.task_count), (1..=8).collect());
    let tallest = counts(&|s| s.tallest);
    assert!([2, 3, 4].iter().all(|h| tallest.contains(h)), "{tallest:?}");
    assert!(tallest.iter().all(|h| *h <= 4), "{tallest:?}");

    let work: BTreeSet<String> = ["front", "left", "right"].map(String::from).into();
    let starts: BTreeSet<String> = seen.iter().flat_map(|s| s.start_tables.clone()).collect();
    let targets: BTreeSet<String> = seen.iter().flat_map(|s| s.target_tables.clone()).collect();
    assert_eq!(starts, work);
    assert_eq!(targets, work);
    assert!(seen.iter().map(|s| s.on_cube).sum::<usize>() > 0);
    assert!(seen.iter().map(|s| s.on_table).sum::<usize>() > 0);
    assert!(seen.iter().map(|s| s.near_own_spot).sum::<usize>() > 0);

    let span = |f: &dyn Fn(&Seen) -> &Vec<f64>| {
        let all = seen.iter().flat_map(|s| f(s).iter().copied());
        all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
    };
    let (lo, hi) = span(&|s| &s.yaws);
    assert!(
        lo < -0.99 * FRAC_PI_4 && hi > 0.99 * FRAC_PI_4,
        "yaw {lo} .. {hi}"
    );
    let (lo, hi) = span(&|s| &s.edges);
    assert!(lo < 0.0401 && hi > 0.0599, "edge {lo} .. {hi}");
    let (lo, hi) = span(&|s| &s.masses);
    assert!(lo < 0.052 && hi > 0.95, "mass {lo} .. {hi}");
    // Log-uniform: as many masses below sqrt(0.05) = 0.224 kg as above it.
    let masses: Vec<f64> = seen.iter().flat_map(|s| s.masses.clone()).collect();
    let below = masses.iter().filter(|m| **m < 0.05f64.sqrt()).count() as f64;
    let share = below / masses.len() as f64;
    assert!(
        (share - 0.5).abs() < 0.03,
        "{share} of the masses below 0.224 kg"
    );
    let forces: Vec<f64> = seen.iter().map(|s| s.force_n).collect();
    let (lo, hi) = forces
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(*x), hi.max(*x))
        });
    assert!(lo < 5.5 && hi > 39.5, "grip {lo} .. {hi}");
}

#[test]
fn a_seed_always_gives_the_same_scene_and_seeds_differ() {
    let base = base();
    let spec = RandomSpec::default();
    let first = draw(&base, &spec, 17).to_toml_string();
    assert_eq!(first, draw(&base, &spec, 17).to_toml_string());
    let texts: BTreeSet<String> = (0..100)
        .map(|seed| draw(&base, &spec, seed).to_toml_string())
        .collect();
    assert_eq!(texts.len(), 100);
    // A spec that differs in one field gives another scene from the same seed.
    let wider = RandomSpec {
        yaw_rad: 0.5,
        ..RandomSpec::default()
    };
    assert_ne!(first, draw(&base, &wider, 17).to_toml_string());
}

/// The cubes and tasks of one scene, with every number in full (Rust's shortest round-trip
/// form), to pin the stream.
fn fingerprint(scene: &Scene) -> String {
    let mut out = String::new();
    for (name, c) in &scene.cubes {
        out += &format!(
            "{name} {:?} {:?} {:?} {:?}\n",
            c.position_m, c.yaw_rad, c.size_m, c.mass_kg
        );
    }
    for task in scene.missions.iter().flat_map(|m| &m.tasks) {
        out += &match &task.place {
            Place::Table { table, at_m } => format!("{} -> {table} {at_m:?}\n", task.cube),
            Place::OnCube { on } => format!("{} -> on {on}\n", task.cube),
        };
    }
    out + &format!("force {:?}\n", scene.gripper.force_n)
}

#[test]
fn the_stream_is_pinned() {
    // If this changes, the generator changed what every seed means: say so in the commit.
    let scene = draw(&base(), &RandomSpec::default(), 7);
    assert_eq!(fingerprint(&scene), GOLDEN_SEED_7);
}

const GOLDEN_SEED_7: &str = "\
c1 [-0.5810960591613442, -0.010371955359914836, 0.7201678829452816] 0.6295134050211153 0.040335765890563126 0.2866683857846456
c2 [0.14514129015917124, 0.6319315547247816, 0.723280767391525] -0.5745057207874056 0.04656153478305006 0.17237701457568944
c3 [0.4477985809571662, 0.03581151249048459, 0.7287133175987673] 0.5717818988559822 0.057426635197534874 0.25840944278340505
c3 -> on c1
c2 -> right [-0.1329864493686935, -0.029202306624792618]
c3 -> front [0.017171848027129094, 0.031901670320715836]
c1 -> front [-0.10464232700060358, 0.04646511955320359]
c3 -> left [0.0979732718803307, 0.10318588508582072]
c2 -> left [-0.1367106063171955, -0.07773543291914861]
c2 -> on c1
force 16.749442664580098
";

#[test]
fn generated_scenes_survive_a_toml_round_trip() {
    let base = base();
    let spec = RandomSpec::default();
    for seed in 0..200 {
        let scene = draw(&base, &spec, seed);
        let text = scene.to_toml_string();
        let mut again = Scene::from_toml_str(&text, &default_path(), &[])
            .unwrap_or_else(|e| panic!("seed {seed}: {e}\n{text}"))
            .into_scene();
        again.source = scene.source.clone();
        assert_eq!(again, Scene::clone(&scene), "seed {seed}");
    }
}

#[test]
fn a_radius_band_that_cuts_the_tables_is_obeyed() {
    // The default band holds the default cell's work tables whole; this one cuts them.
    let base = base();
    let spec = RandomSpec {
        radius_m: [0.42, 0.6],
        ..RandomSpec::default()
    };
    let mut radii: Vec<f64> = Vec::new();
    for seed in 0..300 {
        let scene = draw(&base, &spec, seed);
        check_rules(&base, &spec, &scene).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        radii.extend(
            scene
                .cubes
                .values()
                .map(|c| c.position_m[0].hypot(c.position_m[1])),
        );
    }
    let (lo, hi) = radii
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
    assert!(lo < 0.425 && hi > 0.595, "radii {lo} .. {hi}");
}

#[test]
fn heavy_cubes_get_masses_redrawn_and_the_grip_stays_under_the_limit() {
    // Up to 20 kg: one cube in nine (above 10.3 kg) would need more than 100 N.
    let base = base();
    let spec = RandomSpec {
        mass_kg: [0.05, 20.0],
        ..RandomSpec::default()
    };
    for seed in 0..200 {
        let scene = draw(&base, &spec, seed);
        check_rules(&base, &spec, &scene).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    }
}

#[test]
fn a_spec_reads_from_a_random_table() {
    let text = r#"
cubes = [2, 3]
tables = ["left", "right"]
spacing_m = 0.15
radius_m = [0.35, 0.7]
yaw_rad = 0.5
stack_max = 3
stack_probability = 0.5
tasks = [2, 4]
edge_m = [0.045, 0.05]
mass_kg = [0.1, 0.5]
force_n = [10, 30]
force_margin = 2
lift_accel_m_s2 = 1.0
table_margin_m = 0.02
"#;
    let spec = RandomSpec::from_toml_str(text).unwrap_or_else(|e| panic!("{e}"));
    let expected = RandomSpec {
        cubes: [2, 3],
        tables: vec!["left".to_string(), "right".to_string()],
        spacing_m: 0.15,
        radius_m: [0.35, 0.7],
        yaw_rad: 0.5,
        stack_max: 3,
        stack_probability: 0.5,
        tasks: [2, 4],
        edge_m: [0.045, 0.05],
        mass_kg: [0.1, 0.5],
        force_n: [10.0, 30.0],
        force_margin: 2.0,
        lift_accel_m_s2: 1.0,
        table_margin_m: 0.02,
        ..RandomSpec::default()
    };
    assert_eq!(spec, expected);
    check_rules(&base(), &spec, &draw(&base(), &spec, 5)).unwrap_or_else(|e| panic!("{e}"));

    // Missing keys take their defaults; the spec writes itself as TOML and reads back.
    let partial = RandomSpec::from_toml_str("stack_max = 2").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        partial,
        RandomSpec {
            stack_max: 2,
            ..RandomSpec::default()
        }
    );
    let written = toml::to_string(&expected).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(RandomSpec::from_toml_str(&written).ok(), Some(expected));

    // As a `[random]` table of a larger file.
    #[derive(serde::Deserialize)]
    struct File {
        random: RandomSpec,
    }
    let file: File = toml::from_str("[random]\ncubes = [3, 3]\n").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.random.cubes, [3, 3]);
}
