//! Benchmarks of the simulated cell: one physics step mid-carry (the arm holding the red cube
//! in the air, every contact and motor active), one step at each solver level as the default
//! mission takes them, and the whole default mission.
//!
//! `cargo bench --bench cell`; the figures in the README's performance section are the
//! medians criterion prints.

use std::f64::consts::{FRAC_PI_2, PI};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use control::{GripperCommand, Plant};
use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::UrModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use scene::ValidScene;
use sim::Cell;

fn scene(overrides: &[String]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml");
    match scene::Scene::load(&path, overrides) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

/// A cell whose gripper holds the red cube 5 cm above the front table.
fn holding_cell() -> Cell {
    let base = scene(&[]);
    let probe = Cell::new(&base).expect("cell");
    let model = UrModel::ur5().with_tool(probe.tool0_from_tcp());
    let cube = base.cubes["red"].position_m;
    let world_from_grasp = Isometry3::from_parts(
        Translation3::from(Vector3::from(cube)),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2),
    );
    let solve = |pose: &Isometry3<f64>, near: &[f64; 6]| {
        let result = model.ik_tcp(&(probe.world_from_base().inverse() * pose), 0.0);
        model
            .nearest_within_limits(&result, near)
            .expect("reachable")
            .q
    };
    let q = solve(&world_from_grasp, &base.robot.home_q_rad);
    let q_text = q
        .iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",");
    let scene = scene(&[
        format!("robot.home_q_rad=[{q_text}]"),
        "gripper.open_width_m=0.07".into(),
    ]);
    let mut cell = Cell::new(&scene).expect("cell");
    let step = |cell: &mut Cell, seconds: f64| {
        for _ in 0..(seconds / cell.dt_s()) as usize {
            Plant::step(cell).expect("stable");
        }
    };
    step(&mut cell, 0.3);
    cell.command_gripper(&GripperCommand {
        width_m: 0.0,
        force_n: 20.0,
        speed_m_s: 0.05,
    });
    step(&mut cell, 1.0);
    let mut up = world_from_grasp;
    up.translation.vector.z += 0.05;
    let q_up = solve(&up, &q);
    for k in 0..=240 {
        let a = f64::from(k) / 240.0;
        let target: [f64; 6] = std::array::from_fn(|i| q[i] + (q_up[i] - q[i]) * a);
        cell.set_arm_targets(&target, &[0.0; 6]);
        Plant::step(&mut cell).expect("stable");
    }
    cell
}

fn step_mid_carry(c: &mut Criterion) {
    let mut cell = holding_cell();
    c.bench_function("step_mid_carry", |b| {
        b.iter(|| Plant::step(black_box(&mut cell)).expect("stable"))
    });
}

/// Times each step of a run, by the solver level it was taken at (`sim::SolverLevel`, read
/// from the cell's per-level counts).
#[derive(Default)]
struct LevelTimer {
    started: Option<(Instant, [u64; 3])>,
    /// Time and steps at each level: free, contact, stack.
    spent: [(Duration, u64); 3],
}

impl cellrun::Observer for LevelTimer {
    fn stepping(&mut self, cell: &Cell) {
        self.started = Some((Instant::now(), cell.level_steps()));
    }
    fn stepped(&mut self, cell: &Cell) {
        let Some((t0, before)) = self.started.take() else {
            return;
        };
        let took = t0.elapsed();
        let after = cell.level_steps();
        if let Some(level) = (0..3).find(|&i| after[i] > before[i]) {
            self.spent[level].0 += took;
            self.spent[level].1 += 1;
        }
    }
}

/// One physics step at each solver level (`free`, `contact`, `stack`): the mean over every
/// step the default scene's two missions take at that level, so a level that gets dearer
/// shows here even when the mission's total hides it.
fn step_by_level(c: &mut Criterion) {
    let scene = scene(&[]);
    let mut group = c.benchmark_group("step_level");
    // Each sample is a whole run (about 1.5 s): ten of them, after a short warm-up.
    group.sample_size(10).warm_up_time(Duration::from_secs(1));
    for (level, name) in ["free", "contact", "stack"].into_iter().enumerate() {
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut timer = LevelTimer::default();
                cellrun::run_scene_observed(&scene, 0, &mut timer).expect("runs");
                let (spent, steps) = timer.spent[level];
                assert!(steps > 0, "the default scene takes no {name} step");
                spent.mul_f64(iters as f64 / steps as f64)
            })
        });
    }
    group.finish();
}

fn mission_default(c: &mut Criterion) {
    let scene = scene(&[]);
    let mut group = c.benchmark_group("mission");
    group.sample_size(10);
    group.bench_function("default_both_sequences", |b| {
        b.iter(|| {
            let report = cellrun::run_scene(black_box(&scene), 0).expect("runs");
            assert_eq!(report.verdict, runner::Verdict::Pass);
            report.steps
        })
    });
    group.finish();
}

criterion_group!(benches, step_mid_carry, step_by_level, mission_default);
criterion_main!(benches);
