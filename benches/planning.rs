//! Benchmarks of the planner on hard queries: the seed's cell with a pillar between the front
//! and the left tables (`scenes/pillar.toml`), where the seed's global carry height is out of
//! reach.
//!
//! - `plan_mission/pillar`: planning both of the scene's missions whole, as `mission --plan`
//!   does (every candidate, carry height and template, and the search where needed);
//! - `search/...`: the search alone (RRT-Connect, then shortcutting) on each joint move of
//!   those plans, its start and goal taken from the plan.
//!
//! `cargo bench --bench planning`; the figures in docs/planning.md are the medians criterion
//! prints.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use scene::ValidScene;
use sim::Cell;

fn scene() -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/pillar.toml");
    match scene::Scene::load(&path, &[]) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn bench_planning(c: &mut Criterion) {
    let scene = scene();
    let options = runner::RunOptions::default();
    let mut queries = Vec::new();
    c.bench_function("plan_mission/pillar", |b| {
        b.iter(|| {
            for mission in &scene.missions {
                let mut cell = Cell::new(&scene).expect("cell");
                let model = cellrun::controller_model(&scene, &cell).expect("model");
                let plan = runner::plan_mission(&mut cell, &scene, mission, &model, &options)
                    .expect("a run")
                    .expect("a plan");
                black_box(plan);
            }
        });
    });
    let cell = Cell::new(&scene).expect("cell");
    let model = cellrun::controller_model(&scene, &cell).expect("model");
    for mission in &scene.missions {
        let mut plant = Cell::new(&scene).expect("cell");
        let plan = runner::plan_mission(&mut plant, &scene, mission, &model, &options)
            .expect("a run")
            .expect("a plan");
        for task in &plan.plans {
            for s in &task.segments {
                if s.motion == runner::plan::Motion::Joint
                    && let (Some(a), Some(b)) = (s.waypoints_q.first(), s.waypoints_q.last())
                {
                    let name = format!("{}/task{}/{}", mission.name, task.task, s.phase.as_str());
                    queries.push((name, *a, *b));
                }
            }
        }
    }
    let mut group = c.benchmark_group("search");
    for (name, a, b) in &queries {
        group.bench_function(name.as_str(), |bench| {
            bench.iter(|| {
                black_box(runner::plan::plan_joint_move(
                    &cell, &scene, &model, a, b, true,
                ))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench_planning);
criterion_main!(benches);
