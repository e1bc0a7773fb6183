//! Measures the random-scene distribution: `cargo run -p scene --example random_distribution
//! [SEEDS] [SCENE] [PRESET]` draws seeds 0..SEEDS (default 2000) of PRESET (`seed_cell`, the
//! default, or `wide`) in the cell of SCENE (default `scenes/default.toml`) and prints how
//! often each cube count, tallest stack and task count occurs, the share of tasks that
//! stack, and (`wide`) how often each table count, pillars, walls and a task given before
//! the one it waits for occur, and the generation time per scene.

use std::collections::BTreeMap;
use std::path::PathBuf;

use scene::random::{RandomSpec, generate};
use scene::{Place, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().map_or(Ok(2000), |s| s.parse())?;
    let path = args.next().map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml"),
        PathBuf::from,
    );
    let base = Scene::load(&path, &[])?;
    let preset = args.next().unwrap_or_else(|| "seed_cell".to_string());
    let spec = RandomSpec::from_toml_str(&format!("preset = {preset:?}"))?;
    let mut cell: BTreeMap<&str, u64> = BTreeMap::new();
    let mut work: BTreeMap<usize, u64> = BTreeMap::new();
    let started = std::time::Instant::now();

    let mut cubes: BTreeMap<usize, u64> = BTreeMap::new();
    let mut tallest: BTreeMap<usize, u64> = BTreeMap::new();
    let mut tasks: BTreeMap<usize, u64> = BTreeMap::new();
    let (mut on_cube, mut all_tasks, mut raised, mut early_tasks) = (0u64, 0u64, 0u64, 0u64);
    for seed in 0..seeds {
        let scene = generate(&base, &spec, seed)?;
        let named = |p: &str| scene.tables.keys().filter(|k| k.starts_with(p)).count();
        *work.entry(named("work")).or_default() += 1;
        *cell.entry("with a pillar").or_default() += u64::from(named("pillar") > 0);
        *cell.entry("with a wall").or_default() += u64::from(named("wall") > 0);
        *cubes.entry(scene.cubes.len()).or_default() += 1;
        let mission = scene.missions.first().ok_or("no mission")?;
        *tasks.entry(mission.tasks.len()).or_default() += 1;
        // Replay the mission: what each cube stands on; the tallest pile at any moment.
        let mut under: BTreeMap<&str, Option<&str>> =
            scene.cubes.keys().map(|k| (k.as_str(), None)).collect();
        fn height(under: &BTreeMap<&str, Option<&str>>, cube: &str) -> usize {
            std::iter::successors(Some(cube), |at| under.get(at).copied().flatten())
                .take(under.len())
                .count()
        }
        let mut top = 1;
        let (order, early) = working_order(&scene);
        *cell.entry("with a task given too early").or_default() += u64::from(early > 0);
        early_tasks += early as u64;
        for task in order {
            let support = match &task.place {
                Place::OnCube { on } => Some(on.as_str()),
                Place::Table { .. } => None,
            };
            on_cube += u64::from(support.is_some());
            under.insert(task.cube.as_str(), support);
            top = top.max(height(&under, &task.cube));
        }
        all_tasks += mission.tasks.len() as u64;
        *tallest.entry(top).or_default() += 1;
        // Raised: the grip is the one the heaviest moved cube needs, not the uniform draw.
        let heaviest = mission
            .tasks
            .iter()
            .filter_map(|t| scene.cubes.get(&t.cube))
            .map(|c| c.mass_kg)
            .fold(0.0, f64::max);
        let g = scene
            .physics
            .gravity_m_s2
            .iter()
            .map(|g| g * g)
            .sum::<f64>();
        let needed = spec.force_margin * heaviest * (g.sqrt() + spec.lift_accel_m_s2)
            / (2.0 * scene.gripper.pad_friction);
        raised += u64::from((scene.gripper.force_n - needed).abs() < 1e-9);
    }

    let per_scene_ms = started.elapsed().as_secs_f64() * 1e3 / seeds.max(1) as f64;
    let share = |n: u64, of: u64| 100.0 * n as f64 / of.max(1) as f64;
    let row = |name: &str, counts: &BTreeMap<usize, u64>| {
        let cells: Vec<String> = counts
            .iter()
            .map(|(k, n)| format!("{k}: {:.1} %", share(*n, seeds)))
            .collect();
        println!("| {name} | {} |", cells.join(", "));
    };
    println!("{seeds} seeds of preset {preset} on {}\n", path.display());
    println!("| quantity | share of scenes |");
    println!("|---|---|");
    row("cubes", &cubes);
    row("tallest stack (cubes)", &tallest);
    row("tasks", &tasks);
    println!(
        "| tasks that stack (`on`) | {:.1} % of {all_tasks} tasks |",
        share(on_cube, all_tasks)
    );
    println!(
        "| grip raised to the margin | {:.1} % of scenes |",
        share(raised, seeds)
    );
    row("work tables", &work);
    for (what, n) in &cell {
        println!("| {what} | {:.1} % of scenes |", share(*n, seeds));
    }
    println!(
        "| tasks given too early | {:.1} % of {all_tasks} tasks |",
        share(early_tasks, all_tasks)
    );
    println!("| generation (with the replay here) | {per_scene_ms:.3} ms per scene |");
    Ok(())
}

/// The mission in an order that works, and how many of its tasks were given too early:
/// a task whose cube carries another, or whose table target is within 0.085 m (a 6 cm
/// cube's diagonal) of a cube still there, goes after the task that follows it (the
/// generator's reorder pairs are adjacent).
fn working_order(scene: &Scene) -> (Vec<&scene::Task>, usize) {
    let tasks: Vec<&scene::Task> = scene.missions.iter().flat_map(|m| &m.tasks).collect();
    let mut at: BTreeMap<&str, ([f64; 2], Option<&str>)> = scene
        .cubes
        .iter()
        .map(|(n, c)| (n.as_str(), ([c.position_m[0], c.position_m[1]], None)))
        .collect();
    let (mut order, mut early, mut i) = (Vec::new(), 0, 0);
    while let Some(task) = tasks.get(i) {
        let blocked = |at: &BTreeMap<&str, ([f64; 2], Option<&str>)>, task: &scene::Task| {
            at.values().any(|(_, on)| *on == Some(task.cube.as_str()))
                || matches!(&task.place, Place::Table { table, at_m } if {
                    let c = scene.tables.get(table).map_or([0.0; 2], |t| t.center_m);
                    let xy = [c[0] + at_m[0], c[1] + at_m[1]];
                    at.iter().any(|(n, (p, on))| {
                        *n != task.cube.as_str()
                            && on.is_none()
                            && (p[0] - xy[0]).hypot(p[1] - xy[1]) < 0.085
                    })
                })
        };
        let pair: Vec<&scene::Task> = match tasks.get(i + 1) {
            Some(next) if blocked(&at, task) => {
                early += 1;
                vec![*next, *task]
            }
            _ => vec![*task],
        };
        i += pair.len();
        for task in pair {
            let moved = match &task.place {
                Place::Table { table, at_m } => {
                    let c = scene.tables.get(table).map_or([0.0; 2], |t| t.center_m);
                    ([c[0] + at_m[0], c[1] + at_m[1]], None)
                }
                Place::OnCube { on } => {
                    let xy = at.get(on.as_str()).map_or([0.0; 2], |a| a.0);
                    (xy, Some(on.as_str()))
                }
            };
            at.insert(task.cube.as_str(), moved);
            order.push(task);
        }
    }
    (order, early)
}
