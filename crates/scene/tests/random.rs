//! `scene::random` on the default cell: 2000 seeds validate and obey every rule (re-checked
//! here by replaying each mission with its own bookkeeping, not the generator's), the
//! distribution covers what the module doc promises, a seed always gives the same scene, a
//! generated scene survives TOML, and bad specs or impossible cells give errors, not hangs.

use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_4};
use std::path::{Path, PathBuf};

use scene::random::{RandomError, RandomSpec, generate};
use scene::{MAX_GRIP_FORCE_N, MAX_TIMEOUT_S, Place, Scene, ValidScene};

/// How many seeds the distribution tests draw.
const SEEDS: u64 = 2000;

/// Rounding slack when re-checking the geometry here with the platform's trigonometry.
const GEOMETRY_TOLERANCE_M: f64 = 1e-9;

/// Rounding slack on the re-computed grip.
const FORCE_TOLERANCE_N: f64 = 1e-9;

fn default_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml")
}

fn base() -> ValidScene {
    Scene::load(&default_path(), &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn draw(base: &Scene, spec: &RandomSpec, seed: u64) -> ValidScene {
    generate(base, spec, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"))
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// What one scene showed, for the coverage test.
#[derive(Debug, Default)]
struct Seen {
    cube_count: usize,
    task_count: usize,
    /// The tallest pile at any moment of the mission, in cubes.
    tallest: usize,
    on_cube: usize,
    on_table: usize,
    /// Table places within `spacing_m` of the cube's own previous spot (free once picked).
    near_own_spot: usize,
    start_tables: BTreeSet<String>,
    target_tables: BTreeSet<String>,
    yaws: Vec<f64>,
    edges: Vec<f64>,
    masses: Vec<f64>,
    force_n: f64,
}

/// Where a cube rests during the replay.
#[derive(Debug, Clone, PartialEq)]
enum Rest {
    Table { xy: [f64; 2] },
    On(String),
}

/// Re-checks every rule of the module doc on `scene`, replaying its mission.
fn check_rules(base: &Scene, spec: &RandomSpec, scene: &Scene) -> Result<Seen, String> {
    let work: BTreeMap<&String, &scene::Table> = base
        .tables
        .iter()
        .filter(|(name, _)| name.as_str() != "center")
        .collect();
    let axis = [base.robot.base_position_m[0], base.robot.base_position_m[1]];
    let in_band = |xy: [f64; 2]| {
        let r = distance(xy, axis);
        r >= spec.radius_m[0] - GEOMETRY_TOLERANCE_M && r <= spec.radius_m[1] + GEOMETRY_TOLERANCE_M
    };
    let mut seen = Seen {
        cube_count: scene.cubes.len(),
        force_n: scene.gripper.force_n,
        ..Seen::default()
    };

    // The cell is the base's.
    if scene.tables != base.tables || scene.robot != base.robot || scene.physics != base.physics {
        return Err("the cell changed".into());
    }
    let expected: Vec<String> = (1..=scene.cubes.len()).map(|i| format!("c{i}")).collect();
    let names: BTreeSet<&String> = scene.cubes.keys().collect();
    if names != expected.iter().collect() {
        return Err(format!("cube names {names:?}"));
    }
    let colours: BTreeSet<String> = scene
        .cubes
        .values()
        .map(|c| format!("{:?}", c.color_rgb))
        .collect();
    if colours.len() != scene.cubes.len() {
        return Err("two cubes share a colour".into());
    }

    // Start layout.
    let mut rest: BTreeMap<String, Rest> = BTreeMap::new();
    for (name, cube) in &scene.cubes {
        let xy = [cube.position_m[0], cube.position_m[1]];
        let edge = cube.size_m;
        if !(spec.edge_m[0]..=spec.edge_m[1]).contains(&edge)
            || !(spec.mass_kg[0]..=spec.mass_kg[1]).contains(&cube.mass_kg)
            || cube.yaw_rad.abs() > spec.yaw_rad
            || cube.friction != 0.5
        {
            return Err(format!(
                "{name}: edge, mass, yaw or friction out of range: {cube:?}"
            ));
        }
        let half = edge / 2.0 * (cube.yaw_rad.cos().abs() + cube.yaw_rad.sin().abs());
        let table = work.iter().find(|(_, t)| {
            (0..2).all(|i| {
                (xy[i] - t.center_m[i]).abs() + half
                    <= t.size_m[i] / 2.0 - spec.table_margin_m + GEOMETRY_TOLERANCE_M
            })
        });
        let Some((table_name, table)) = table else {
            return Err(format!(
                "{name} at {xy:?} is on no work table with the margin"
            ));
        };
        if (cube.position_m[2] - (table.top_z_m + edge / 2.0)).abs() > 1e-12 {
            return Err(format!("{name} does not rest on {table_name}"));
        }
        if !in_band(xy) {
            return Err(format!("{name} at {xy:?} is outside the radius band"));
        }
        for (other, o) in &rest {
            let Rest::Table { xy: oxy } = o else { continue };
            if distance(xy, *oxy) < spec.spacing_m - GEOMETRY_TOLERANCE_M {
                return Err(format!("{name} is too close to {other}"));
            }
        }
        seen.start_tables.insert((*table_name).clone());
        seen.yaws.push(cube.yaw_rad);
        seen.edges.push(edge);
        seen.masses.push(cube.mass_kg);
        rest.insert(name.clone(), Rest::Table { xy });
    }

    // The mission, replayed.
    let [mission] = scene.missions.as_slice() else {
        return Err("not exactly one mission".into());
    };
    if mission.name != "random" {
        return Err(format!("mission {:?}", mission.name));
    }
    seen.task_count = mission.tasks.len();
    if !(spec.tasks[0]..=spec.tasks[1]).contains(&seen.task_count) {
        return Err(format!("{} tasks", seen.task_count));
    }
    let height = |rest: &BTreeMap<String, Rest>, name: &str| {
        let mut h = 1;
        let mut at = name.to_string();
        while let Some(Rest::On(below)) = rest.get(&at) {
            h += 1;
            at = below.clone();
        }
        h
    };
    let is_clear = |rest: &BTreeMap<String, Rest>, name: &str| {
        !rest.values().any(|r| *r == Rest::On(name.to_string()))
    };
    let mut heaviest_moved: f64 = 0.0;
    for (t, task) in mission.tasks.iter().enumerate() {
        let cube = scene
            .cubes
            .get(&task.cube)
            .ok_or(format!("task {t}: unknown cube"))?;
        heaviest_moved = heaviest_moved.max(cube.mass_kg);
        if !is_clear(&rest, &task.cube) {
            return Err(format!(
                "task {t} moves {} from under another cube",
                task.cube
            ));
        }
        if task.release_height_m != 0.0 || task.offset_m != [0.0, 0.0] {
            return Err(format!("task {t} has a release height or offset"));
        }
        let new_rest = match &task.place {
            Place::Table { table, at_m } => {
                let t_ = work
                    .get(table)
                    .ok_or(format!("task {t}: {table} is not a work table"))?;
                let reach = cube.size_m * FRAC_1_SQRT_2;
                if (0..2).any(|i| {
                    at_m[i].abs() + reach
                        > t_.size_m[i] / 2.0 - spec.table_margin_m + GEOMETRY_TOLERANCE_M
                }) {
                    return Err(format!("task {t}: {at_m:?} is off {table} with the margin"));
                }
                let xy = [t_.center_m[0] + at_m[0], t_.center_m[1] + at_m[1]];
                if !in_band(xy) {
                    return Err(format!("task {t}: {xy:?} is outside the radius band"));
                }
                for (other, r) in &rest {
                    let Rest::Table { xy: oxy } = r else { continue };
                    // The picked cube's own spot is free: it is clear, so alone there.
                    if other == &task.cube {
                        continue;
                    }
                    if distance(xy, *oxy) < spec.spacing_m - GEOMETRY_TOLERANCE_M {
                        return Err(format!("task {t}: too close to {other}'s pile"));
                    }
                }
                if let Some(Rest::Table { xy: old }) = rest.get(&task.cube) {
                    if distance(xy, *old) < spec.spacing_m {
                        seen.near_own_spot += 1;
                    }
                }
                seen.on_table += 1;
                seen.target_tables.insert(table.clone());
                Rest::Table { xy }
            }
            Place::OnCube { on } => {
                if on == &task.cube || !scene.cubes.contains_key(on) {
                    return Err(format!("task {t}: bad support {on}"));
                }
                if !is_clear(&rest, on) {
                    return Err(format!("task {t}: {on} is not a pile's top"));
                }
                if rest.get(&task.cube) == Some(&Rest::On(on.clone())) {
                    return Err(format!("task {t}: {} is already on {on}", task.cube));
                }
                if height(&rest, on) + 1 > spec.stack_max {
                    return Err(format!("task {t}: the stack on {on} grows past stack_max"));
                }
                seen.on_cube += 1;
                Rest::On(on.clone())
            }
        };
        rest.insert(task.cube.clone(), new_rest);
        for name in scene.cubes.keys() {
            seen.tallest = seen.tallest.max(height(&rest, name));
        }
    }

    // Gripper and budgets.
    let g = base.physics.gravity_m_s2;
    let g = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    let needed = spec.force_margin * heaviest_moved * (g + spec.lift_accel_m_s2)
        / (2.0 * base.gripper.pad_friction);
    let force = scene.gripper.force_n;
    if force < needed - FORCE_TOLERANCE_N
        || force < spec.force_n[0]
        || force > MAX_GRIP_FORCE_N
        || (force > spec.force_n[1] && force > needed + FORCE_TOLERANCE_N)
    {
        return Err(format!("grip {force} N (needed {needed} N)"));
    }
    let widest = scene.cubes.values().map(|c| c.size_m).fold(0.0, f64::max);
    if scene.gripper.open_width_m < widest + 0.01 {
        return Err("the gripper is not 1 cm wider than a cube".into());
    }
    let budget =
        (60.0 + base.verdict.settle_s + base.limits.task_timeout_s * mission.tasks.len() as f64)
            .min(MAX_TIMEOUT_S);
    if scene.limits.mission_timeout_s != budget {
        return Err(format!(
            "mission timeout {}",
            scene.limits.mission_timeout_s
        ));
    }
    Ok(seen)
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

/// The first line of the error `generate` gives for `spec` on the default cell.
fn spec_error(spec: &RandomSpec) -> String {
    match generate(&base(), spec, 0) {
        Ok(_) => panic!("{spec:?} was accepted"),
        Err(e) => e.to_string().lines().next().unwrap_or_default().to_string(),
    }
}

#[test]
fn each_invalid_field_gives_an_error_naming_it() {
    let d = RandomSpec::default;
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let cases: Vec<(RandomSpec, &str)> = vec![
        (
            RandomSpec {
                cubes: [0, 3],
                ..d()
            },
            "random.cubes[0]: must be at least 1, got 0",
        ),
        (
            RandomSpec {
                cubes: [1, 9],
                ..d()
            },
            "random.cubes[1]: must be at most 8, got 9",
        ),
        (
            RandomSpec {
                cubes: [4, 2],
                ..d()
            },
            "random.cubes: [4, 2] is not an increasing range",
        ),
        (
            RandomSpec {
                tables: names(&["left", "left"]),
                ..d()
            },
            "random.tables[1]: table \"left\" is listed twice",
        ),
        (
            RandomSpec {
                tables: names(&["left", "back"]),
                ..d()
            },
            "random.tables[1]: unknown table \"back\" (the base scene has: center, front, left, right)",
        ),
        (
            RandomSpec {
                spacing_m: 0.05,
                ..d()
            },
            "random.spacing_m: must be at least the largest cube's diagonal, random.edge_m[1] x sqrt(2) = 0.084853 m, or two cubes could touch, got 0.05",
        ),
        (
            RandomSpec {
                spacing_m: f64::NAN,
                ..d()
            },
            "random.spacing_m: must be a finite number, got nan",
        ),
        (
            RandomSpec {
                radius_m: [0.8, 0.3],
                ..d()
            },
            "random.radius_m: [0.8, 0.3] is not an increasing range",
        ),
        (
            RandomSpec {
                radius_m: [-0.1, 0.5],
                ..d()
            },
            "random.radius_m[0]: must not be negative, got -0.1",
        ),
        (
            RandomSpec {
                radius_m: [0.3, f64::INFINITY],
                ..d()
            },
            "random.radius_m[1]: must be a finite number, got inf",
        ),
        (
            RandomSpec {
                yaw_rad: -0.1,
                ..d()
            },
            "random.yaw_rad: must be between 0.0 and 3.141592653589793, got -0.1",
        ),
        (
            RandomSpec {
                yaw_rad: 4.0,
                ..d()
            },
            "random.yaw_rad: must be between 0.0 and 3.141592653589793, got 4.0",
        ),
        (
            RandomSpec {
                stack_max: 0,
                ..d()
            },
            "random.stack_max: must be at least 1, got 0",
        ),
        (
            RandomSpec {
                stack_probability: 1.5,
                ..d()
            },
            "random.stack_probability: must be between 0.0 and 1.0, got 1.5",
        ),
        (
            RandomSpec {
                stack_probability: -0.1,
                ..d()
            },
            "random.stack_probability: must be between 0.0 and 1.0, got -0.1",
        ),
        (
            RandomSpec {
                tasks: [0, 2],
                ..d()
            },
            "random.tasks[0]: must be at least 1, got 0",
        ),
        (
            RandomSpec {
                tasks: [1, 51],
                ..d()
            },
            "random.tasks[1]: must be at most 50, got 51",
        ),
        (
            RandomSpec {
                tasks: [3, 2],
                ..d()
            },
            "random.tasks: [3, 2] is not an increasing range",
        ),
        (
            RandomSpec {
                edge_m: [0.0, 0.05],
                ..d()
            },
            "random.edge_m[0]: must be positive, got 0.0",
        ),
        (
            RandomSpec {
                edge_m: [0.06, 0.04],
                ..d()
            },
            "random.edge_m: [0.06, 0.04] is not an increasing range",
        ),
        (
            RandomSpec {
                mass_kg: [0.0, 1.0],
                ..d()
            },
            "random.mass_kg[0]: must be positive, got 0.0",
        ),
        (
            RandomSpec {
                mass_kg: [1.0, 0.5],
                ..d()
            },
            "random.mass_kg: [1.0, 0.5] is not an increasing range",
        ),
        (
            RandomSpec {
                force_n: [5.0, 150.0],
                ..d()
            },
            "random.force_n[1]: must be at most 100.0, got 150.0",
        ),
        (
            RandomSpec {
                force_n: [-1.0, 40.0],
                ..d()
            },
            "random.force_n[0]: must be positive, got -1.0",
        ),
        (
            RandomSpec {
                force_n: [40.0, 5.0],
                ..d()
            },
            "random.force_n: [40.0, 5.0] is not an increasing range",
        ),
        (
            RandomSpec {
                force_margin: 0.9,
                ..d()
            },
            "random.force_margin: must be at least 1.0, got 0.9",
        ),
        (
            RandomSpec {
                lift_accel_m_s2: -1.0,
                ..d()
            },
            "random.lift_accel_m_s2: must not be negative, got -1.0",
        ),
        (
            RandomSpec {
                table_margin_m: -0.01,
                ..d()
            },
            "random.table_margin_m: must not be negative, got -0.01",
        ),
        (
            RandomSpec {
                table_margin_m: f64::NAN,
                ..d()
            },
            "random.table_margin_m: must be a finite number, got nan",
        ),
    ];
    for (spec, expected) in cases {
        let message = spec_error(&spec);
        assert!(
            message.starts_with(expected),
            "expected {expected:?}\n     got {message:?}"
        );
    }
}

#[test]
fn a_cell_the_spec_cannot_use_gives_an_error_naming_the_key() {
    let spec = RandomSpec::default();
    let first_line = |base: &Scene| match generate(base, &spec, 0) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };

    let mut narrow = base().into_scene();
    narrow.gripper.open_width_m = 0.065;
    let message = first_line(&narrow);
    assert!(
        message.starts_with("gripper.open_width_m: 0.065 m is not at least 0.01 m wider"),
        "{message}"
    );

    let mut slippery = base().into_scene();
    slippery.gripper.pad_friction = 0.0;
    let message = first_line(&slippery);
    assert!(
        message.starts_with("gripper.pad_friction: a 0.05 kg cube needs"),
        "{message}"
    );

    let mut alone = base().into_scene();
    alone.tables.retain(|name, _| name == "center");
    alone.cubes.clear();
    alone.missions.clear();
    let message = first_line(&alone);
    assert!(
        message.starts_with("random.tables: the base scene has no table besides"),
        "{message}"
    );

    let mut broken = base().into_scene();
    broken.physics.dt_s = 1.0;
    let message = first_line(&broken);
    assert!(message.contains("physics.dt_s"), "{message}");
    assert!(matches!(
        generate(&broken, &spec, 0),
        Err(RandomError::InvalidBase(_))
    ));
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
fn a_crowded_spec_errors_instead_of_hanging() {
    let spec = RandomSpec {
        cubes: [6, 6],
        tables: vec!["front".to_string()],
        spacing_m: 0.3,
        ..RandomSpec::default()
    };
    match generate(&base(), &spec, 3) {
        Err(RandomError::Crowded { attempts, seed }) => assert_eq!((attempts, seed), (1000, 3)),
        other => panic!("{other:?}"),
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

#[test]
fn spec_text_errors_name_the_key() {
    let cases = [
        (
            "cube = [1, 2]",
            "random.cube: unknown key (did you mean `cubes`?)",
        ),
        (
            "colour = 1",
            "random.colour: unknown key (expected one of: cubes, tables,",
        ),
        (
            "cubes = 3",
            "random.cubes: invalid type: integer `3`, expected",
        ),
        ("cubes = [1, 2, 3]", "random.cubes: invalid length 3"),
        (
            "spacing_m = \"wide\"",
            "random.spacing_m: invalid type: string",
        ),
        ("tables = [1]", "random.tables: invalid type: integer `1`"),
        (
            "radius_m = [0.8, 0.3]",
            "random.radius_m: [0.8, 0.3] is not an increasing range",
        ),
        ("cubes = [1, 2", "random: 1:"),
    ];
    for (text, expected) in cases {
        let message = match RandomSpec::from_toml_str(text) {
            Ok(spec) => panic!("{text:?} gave {spec:?}"),
            Err(e) => e.to_string(),
        };
        assert!(
            message.starts_with(expected),
            "{text:?}: expected {expected:?}\n got {message:?}"
        );
    }
}
