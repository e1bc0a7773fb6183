//! Measures the random-scene distribution: `cargo run -p scene --example random_distribution
//! [SEEDS] [SCENE]` draws seeds 0..SEEDS (default 2000) of the default spec in the cell of
//! SCENE (default `scenes/default.toml`) and prints how often each cube count, tallest stack
//! and task count occurs, and the share of tasks that stack.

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
    let spec = RandomSpec::default();

    let mut cubes: BTreeMap<usize, u64> = BTreeMap::new();
    let mut tallest: BTreeMap<usize, u64> = BTreeMap::new();
    let mut tasks: BTreeMap<usize, u64> = BTreeMap::new();
    let (mut on_cube, mut all_tasks, mut raised) = (0u64, 0u64, 0u64);
    for seed in 0..seeds {
        let scene = generate(&base, &spec, seed)?;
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
        for task in &mission.tasks {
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

    let share = |n: u64, of: u64| 100.0 * n as f64 / of.max(1) as f64;
    let row = |name: &str, counts: &BTreeMap<usize, u64>| {
        let cells: Vec<String> = counts
            .iter()
            .map(|(k, n)| format!("{k}: {:.1} %", share(*n, seeds)))
            .collect();
        println!("| {name} | {} |", cells.join(", "));
    };
    println!("{seeds} seeds of the default spec on {}\n", path.display());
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
    Ok(())
}
