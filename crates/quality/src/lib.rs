//! The quality suite: what "the simulation is good enough" means, as measurements against
//! bounds. Any physics setting (dt, substeps, solver iterations, contact softness, ...) that
//! passes every check is fair; one that misses any is not, however fast. `quality` (the
//! binary) prints each figure against its bound and exits 1 on a miss; `scripts/pareto.sh`
//! runs it over settings to find the cheapest that passes.
//!
//! The checks, each on the scene files of `scenes/` and the cell of `scenes/default.toml`, with
//! the suite's overrides (`--set`) applied to every scene:
//! - `placement`: the default scene passes, every cube within 1 mm (xy) of its target;
//! - `thresholds`: over a grid of cube mass and pad friction, the smallest grip from which the
//!   segregation sequence passes is within 10 % of Coulomb's bound m (|g| + a) / (2 mu), a the
//!   lift's acceleration (walking down from 2 times the bound to the first grip that fails,
//!   then bisecting);
//! - `in_hand`: in every task of the default scene and of the random scenes whose grip is at
//!   least 1.5 times Coulomb's bound, the cube moves less than 0.5 mm and 0.5 deg in the hand;
//! - `body_order`: one pick and place under six solver orders (0 to 3 sleeping bystanders, the
//!   robot inserted first, the cubes inserted in reverse) puts the cube in the same place in
//!   the hand within 0.1 mm;
//! - `stack_offset`: the cube released 3 cm off the stack falls off (`fell_off`), the others
//!   stay placed; `stack_drop`: cubes dropped 15 cm knock the stack (the run fails as
//!   `misplaced` or `disturbed`, with at most `drop` and `not_attempted` beside them) and every
//!   cube dropped lands on its level upright;
//! - `random`: at least 99.5 % of the random scenes pass (seeds 0..N of `scene::random`'s
//!   default distribution);
//! - `determinism`: the default scene twice gives the same state hash.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use runner::{FailureKind, RunOptions, Verdict};
use scene::{Scene, ValidScene};
use serde::Serialize;
use sim::{BuildOrder, Cell};

use cellrun::{RunReport, run_scene};

/// Placement bound, m.
pub const PLACEMENT_M: f64 = 0.001;
/// How far above Coulomb's bound the smallest passing grip may be.
pub const THRESHOLD_TOLERANCE: f64 = 0.10;
/// In-hand motion bounds, at a grip of at least [`IN_HAND_MARGIN`] times Coulomb's.
pub const IN_HAND_M: f64 = 0.0005;
/// In-hand rotation bound, deg.
pub const IN_HAND_DEG: f64 = 0.5;
/// The force margin above which the in-hand bounds apply.
pub const IN_HAND_MARGIN: f64 = 1.5;
/// Body-order agreement, m.
pub const BODY_ORDER_M: f64 = 1e-4;
/// Random scenes that must pass.
pub const RANDOM_PASS_RATE: f64 = 0.995;
/// Bisection steps of a threshold search, between two rungs of [`THRESHOLD_LADDER`] (at most
/// 0.5x apart, 0.05x near the bound): the bracket ends within 0.05 / 2^4 of the bound, 0.3 %.
const THRESHOLD_PROBES: usize = 4;

/// What the suite runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// The repository root (where `scenes/` is).
    pub root: PathBuf,
    /// Overrides applied to every scene (`physics.dt_s=...`).
    pub sets: Vec<String>,
    /// Random scenes in the `random` and `in_hand` checks.
    pub random_scenes: u64,
    /// Cube masses of the threshold grid, kg.
    pub masses_kg: Vec<f64>,
    /// Pad frictions of the threshold grid.
    pub frictions: Vec<f64>,
    /// Worker threads.
    pub jobs: usize,
}

impl Options {
    /// The quick form: 200 random scenes, a 2 x 2 threshold grid (0.1 and 1 kg, pad friction
    /// 0.3 and 1.2).
    pub fn quick(root: PathBuf) -> Options {
        Options {
            root,
            sets: Vec::new(),
            random_scenes: 200,
            masses_kg: vec![0.1, 1.0],
            frictions: vec![0.3, 1.2],
            jobs: 2,
        }
    }

    /// The full form: 1000 random scenes, a 4 x 3 grid (0.05, 0.3, 1 and 2 kg; pad friction
    /// 0.3, 0.8 and 1.2).
    pub fn full(root: PathBuf) -> Options {
        Options {
            random_scenes: 1000,
            masses_kg: vec![0.05, 0.3, 1.0, 2.0],
            frictions: vec![0.3, 0.8, 1.2],
            ..Options::quick(root)
        }
    }
}

/// One check's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Its name (`placement`, `thresholds`, ...).
    pub name: String,
    /// Whether it passed.
    pub pass: bool,
    /// The figure, in words with its number.
    pub figure: String,
    /// The bound, in words.
    pub bound: String,
    /// The figure over its bound (below 1 passes for an upper bound), for plots of margins.
    pub ratio: f64,
}

/// The suite's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// The overrides it ran with.
    pub sets: Vec<String>,
    /// Every check.
    pub checks: Vec<Check>,
    /// CPU-seconds of simulation per simulated second of the default scene (one core).
    pub wall_per_sim_s: f64,
    /// Wall time of the default scene's run, s.
    pub default_wall_s: f64,
    /// Whether every check passed.
    pub pass: bool,
}

/// Why the suite could not run.
#[derive(Debug, thiserror::Error)]
pub enum QualityError {
    /// A scene did not load (or an override is wrong).
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    /// A run could not happen.
    #[error(transparent)]
    Run(#[from] cellrun::RunError),
    /// Something else.
    #[error("{0}")]
    Other(String),
}

fn load(options: &Options, file: &str, extra: &[String]) -> Result<ValidScene, QualityError> {
    let mut sets = options.sets.clone();
    sets.extend(extra.iter().cloned());
    Ok(Scene::load(&options.root.join("scenes").join(file), &sets)?)
}

fn worst_xy(report: &RunReport) -> f64 {
    report
        .missions
        .iter()
        .flat_map(|m| m.cubes.iter().filter(|c| c.attempted))
        .map(|c| c.error_xy_m)
        .fold(0.0, f64::max)
}

/// Runs the suite.
pub fn run(options: &Options) -> Result<Outcome, QualityError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| QualityError::Other(e.to_string()))?;
    pool.install(|| run_checks(options))
}

fn run_checks(options: &Options) -> Result<Outcome, QualityError> {
    let mut checks = Vec::new();

    // Placement, in-hand motion of the default scene, determinism.
    let default = load(options, "default.toml", &[])?;
    let wall = Instant::now();
    let first = run_scene(&default, 0)?;
    let default_wall_s = wall.elapsed().as_secs_f64();
    let worst = worst_xy(&first);
    checks.push(Check {
        name: "placement".into(),
        pass: first.verdict == Verdict::Pass && worst <= PLACEMENT_M,
        figure: format!(
            "default scene {:?}, worst placement {:.3} mm",
            first.verdict,
            worst * 1e3
        ),
        bound: format!("passes, within {} mm", PLACEMENT_M * 1e3),
        ratio: worst / PLACEMENT_M,
    });
    let second = run_scene(&default, 0)?;
    checks.push(Check {
        name: "determinism".into(),
        pass: first.state_hash == second.state_hash,
        figure: format!("state hash {} then {}", first.state_hash, second.state_hash),
        bound: "equal".into(),
        ratio: if first.state_hash == second.state_hash {
            0.0
        } else {
            f64::INFINITY
        },
    });

    // Stacks.
    let offset = run_scene(&load(options, "stack-offset.toml", &[])?, 0)?;
    let offset_ok = offset.missions.iter().all(|m| {
        m.cubes.iter().all(|c| c.ok == (c.name != "green"))
            && m.failures
                .iter()
                .any(|f| f.kind == FailureKind::FellOff && f.cube.as_deref() == Some("green"))
    });
    checks.push(Check {
        name: "stack_offset".into(),
        pass: offset_ok,
        figure: format!("failures {:?}", offset.failure_kinds()),
        bound: "green fell_off, the others placed".into(),
        ratio: if offset_ok { 0.0 } else { f64::INFINITY },
    });
    let drop = run_scene(&load(options, "stack-drop.toml", &[])?, 0)?;
    // What the physics decides about a 15 cm drop onto a 5 cm cube is chaotic in its details:
    // the knock is charged to the cube beneath as `misplaced` when it shows at the end, as
    // `disturbed` when it moves that cube past its tolerance while the dropped one is let go
    // (then the mission stops there, and the next cube is `not_attempted`), and a dropped cube
    // that lands on a shoved cube falls a few millimetres farther (`drop`). What must hold:
    // the drops knock the stack, and nothing falls off it or over.
    use FailureKind::{Disturbed, Drop, Misplaced, NotAttempted};
    let kinds = drop.failure_kinds();
    let stands = kinds
        .iter()
        .all(|k| matches!(k, Misplaced | Disturbed | Drop | NotAttempted))
        && kinds.iter().any(|k| matches!(k, Misplaced | Disturbed))
        && drop
            .missions
            .iter()
            .flat_map(|m| &m.cubes)
            .filter(|c| c.attempted)
            .all(|c| c.tilt_deg < 3.0 && c.error_z_m.abs() < 0.003);
    checks.push(Check {
        name: "stack_drop".into(),
        pass: stands,
        figure: format!(
            "failures {:?}, worst {:.2} mm",
            drop.failure_kinds(),
            worst_xy(&drop) * 1e3
        ),
        bound: "knocks the stack (misplaced or disturbed), each dropped cube upright on its level"
            .into(),
        ratio: if stands { 0.0 } else { f64::INFINITY },
    });

    // Thresholds over mass x friction.
    let cells: Vec<(f64, f64)> = options
        .masses_kg
        .iter()
        .flat_map(|m| options.frictions.iter().map(move |mu| (*m, *mu)))
        .collect();
    let g = nalgebra::Vector3::from(default.physics.gravity_m_s2).norm();
    let found: Vec<Result<ThresholdCell, QualityError>> = cells
        .par_iter()
        .map(|&(mass, mu)| {
            let bound = mass * (g + runner::CARTESIAN_ACCEL_M_S2) / (2.0 * mu);
            threshold(options, mass, mu, bound).map(|found| ThresholdCell {
                mass,
                mu,
                bound,
                found,
            })
        })
        .collect();
    let mut worst_ratio: f64 = 0.0;
    let mut lines = Vec::new();
    let mut all = true;
    for r in found {
        let ThresholdCell {
            mass,
            mu,
            bound,
            found: t,
        } = r?;
        match t {
            Some(t) => {
                let over = t / bound - 1.0;
                worst_ratio = worst_ratio.max(over.abs() / THRESHOLD_TOLERANCE);
                all &= over.abs() <= THRESHOLD_TOLERANCE;
                lines.push(format!(
                    "{mass} kg/mu {mu}: {t:.3} N ({:+.1} %)",
                    over * 100.0
                ));
            }
            None => {
                all = false;
                worst_ratio = f64::INFINITY;
                lines.push(format!(
                    "{mass} kg/mu {mu}: no threshold in [0.5, 2] x {bound:.3} N"
                ));
            }
        }
    }
    checks.push(Check {
        name: "thresholds".into(),
        pass: all,
        figure: lines.join("; "),
        bound: format!(
            "within {} % of m (|g| + a) / (2 mu)",
            THRESHOLD_TOLERANCE * 100.0
        ),
        ratio: worst_ratio,
    });

    // Random scenes: pass rate, and in-hand motion at a margin.
    let spec = scene::random::RandomSpec::default();
    let reports: Vec<Result<RunReport, String>> = (0..options.random_scenes)
        .into_par_iter()
        .map(|seed| {
            let scene =
                scene::random::generate(&default, &spec, seed).map_err(|e| e.to_string())?;
            run_scene(&scene, seed).map_err(|e| e.to_string())
        })
        .collect();
    let passed = reports
        .iter()
        .filter(|r| r.as_ref().is_ok_and(|r| r.verdict == Verdict::Pass))
        .count();
    let rate = passed as f64 / reports.len().max(1) as f64;
    let mut failed_seeds: Vec<String> = reports
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.as_ref().is_ok_and(|r| r.verdict == Verdict::Pass))
        .map(|(seed, r)| match r {
            Ok(r) => format!("{seed} ({:?})", r.failure_kinds().first()),
            Err(e) => format!("{seed} (error: {e})"),
        })
        .collect();
    failed_seeds.truncate(10);
    checks.push(Check {
        name: "random".into(),
        pass: rate >= RANDOM_PASS_RATE,
        figure: format!(
            "{passed} of {} random scenes pass ({:.1} %){}",
            reports.len(),
            rate * 100.0,
            if failed_seeds.is_empty() {
                String::new()
            } else {
                format!("; failing seeds {}", failed_seeds.join(", "))
            }
        ),
        bound: format!("at least {} %", RANDOM_PASS_RATE * 100.0),
        ratio: (1.0 - rate) / (1.0 - RANDOM_PASS_RATE),
    });
    let labelled = std::iter::once(("default".to_string(), &first)).chain(
        reports
            .iter()
            .enumerate()
            .filter_map(|(seed, r)| Some((format!("random {seed}"), r.as_ref().ok()?))),
    );
    let (mut slip, mut turn, mut n) = (0.0f64, 0.0f64, 0usize);
    let mut worst_at = String::new();
    for (label, report) in labelled {
        for m in &report.missions {
            for t in &m.tasks {
                let Some(g) = t
                    .grasp
                    .as_ref()
                    .filter(|g| g.force_margin >= IN_HAND_MARGIN)
                else {
                    continue;
                };
                n += 1;
                if g.in_hand_slip_m / IN_HAND_M + g.in_hand_rotation_deg / IN_HAND_DEG
                    > slip / IN_HAND_M + turn / IN_HAND_DEG
                {
                    worst_at = format!("{label} task {} ({})", t.task, t.cube);
                }
                slip = slip.max(g.in_hand_slip_m);
                turn = turn.max(g.in_hand_rotation_deg);
            }
        }
    }
    checks.push(Check {
        name: "in_hand".into(),
        pass: slip < IN_HAND_M && turn < IN_HAND_DEG,
        figure: format!(
            "worst over {n} grasps: {:.3} mm, {:.3} deg (worst at {worst_at})",
            slip * 1e3,
            turn
        ),
        bound: format!(
            "under {} mm and {} deg at {}x Coulomb or more",
            IN_HAND_M * 1e3,
            IN_HAND_DEG,
            IN_HAND_MARGIN
        ),
        ratio: (slip / IN_HAND_M).max(turn / IN_HAND_DEG),
    });

    // Body order.
    let order = body_order(options)?;
    checks.push(Check {
        name: "body_order".into(),
        pass: order <= BODY_ORDER_M,
        figure: format!("in-hand poses differ by up to {:.3} mm", order * 1e3),
        bound: format!("within {} mm", BODY_ORDER_M * 1e3),
        ratio: order / BODY_ORDER_M,
    });

    let pass = checks.iter().all(|c| c.pass);
    Ok(Outcome {
        sets: options.sets.clone(),
        checks,
        wall_per_sim_s: default_wall_s / first.sim_time_s.max(1e-9),
        default_wall_s,
        pass,
    })
}

/// One cell of the threshold grid: its mass and friction, Coulomb's bound, what was found.
struct ThresholdCell {
    mass: f64,
    mu: f64,
    bound: f64,
    found: Option<f64>,
}

/// A cube's centre in the TCP frame at the grip and at the release, m.
type InHandPoses = ([f64; 3], [f64; 3]);

/// Grips, as multiples of Coulomb's bound, that a threshold search walks down from the top:
/// the threshold is bracketed between the first one that fails and the one above it.
const THRESHOLD_LADDER: [f64; 12] = [
    2.0, 1.5, 1.3, 1.2, 1.15, 1.1, 1.05, 1.0, 0.95, 0.9, 0.75, 0.5,
];

/// The smallest grip (N) from which the segregation sequence passes with every cube of `mass`
/// at pad friction `mu`: the grip found by bisection below the lowest rung of
/// [`THRESHOLD_LADDER`] that passes with every rung above it passing too. `None` if 2x the
/// bound fails or 0.5x passes.
///
/// Why walk down and not bisect [0.5, 2] at once: passing is not monotonic in the grip. At
/// 0.3 kg and pad friction 1.2 the sequence passes at 1.06x and 1.15x but fails at 1.1x and
/// 1.2x (the green cube slides out during the carry), and a plain bisection reported the
/// lucky 1.06x as the threshold. What a user needs is the grip from which the cell works.
fn threshold(
    options: &Options,
    mass: f64,
    mu: f64,
    bound: f64,
) -> Result<Option<f64>, QualityError> {
    let scene_at = |force: f64| -> Result<ValidScene, QualityError> {
        let mut sets = vec![
            format!("gripper.pad_friction={mu}"),
            format!("gripper.force_n={force}"),
        ];
        for cube in ["red", "green", "blue"] {
            sets.push(format!("cubes.{cube}.mass_kg={mass}"));
        }
        let mut scene = load(options, "default.toml", &sets)?.into_scene();
        scene.missions.retain(|m| m.name == "segregation");
        Ok(scene.validated()?)
    };
    let passes = |force: f64| -> Result<bool, QualityError> {
        Ok(run_scene(&scene_at(force)?, 0)?.verdict == Verdict::Pass)
    };
    let mut hi = None;
    let mut lo = None;
    for ratio in THRESHOLD_LADDER {
        if passes(ratio * bound)? {
            hi = Some(ratio * bound);
        } else {
            lo = Some(ratio * bound);
            break;
        }
    }
    let (Some(mut lo), Some(mut hi)) = (lo, hi) else {
        return Ok(None);
    };
    for _ in 0..THRESHOLD_PROBES {
        let mid = (lo + hi) / 2.0;
        if passes(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

/// The largest distance between the in-hand poses (at the grip and at the release) of one
/// pick and place run under six solver orders, m.
fn body_order(options: &Options) -> Result<f64, QualityError> {
    let variants = [
        (0, BuildOrder::default()),
        (1, BuildOrder::default()),
        (2, BuildOrder::default()),
        (3, BuildOrder::default()),
        (
            3,
            BuildOrder {
                robot_first: true,
                cubes_reversed: false,
            },
        ),
        (
            3,
            BuildOrder {
                robot_first: false,
                cubes_reversed: true,
            },
        ),
    ];
    let poses: Vec<Result<InHandPoses, QualityError>> = variants
        .par_iter()
        .map(|(k, order)| {
            let scene = order_scene(options, *k)?;
            let mut cell = Cell::with_order(&scene, order).map_err(cellrun::RunError::from)?;
            let model = cellrun::controller_model(&scene, &cell)?;
            let report = runner::run_mission(
                &mut cell,
                &scene,
                &scene.missions[0],
                &model,
                &RunOptions::default(),
            )
            .map_err(|e| QualityError::Other(e.to_string()))?;
            let grasp = report
                .tasks
                .first()
                .and_then(|t| t.grasp.clone())
                .ok_or_else(|| QualityError::Other(format!("no grasp with {k} bystanders")))?;
            Ok((grasp.in_hand_at_grip_m, grasp.in_hand_at_release_m))
        })
        .collect();
    let poses: Vec<InHandPoses> = poses.into_iter().collect::<Result<_, _>>()?;
    let d = |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
    let mut worst: f64 = 0.0;
    for a in &poses {
        for b in &poses {
            worst = worst.max(d(a.0, b.0)).max(d(a.1, b.1));
        }
    }
    Ok(worst)
}

/// The body-order scene: the red cube alone at the spot (-0.10, 0.50) on the front
/// table, moved to the left table, with `bystanders` cubes resting on the right table.
pub fn order_scene(options: &Options, bystanders: usize) -> Result<ValidScene, QualityError> {
    let mut sets = vec![
        "missions=[{ name = \"one\", tasks = [{ cube = \"red\", table = \"left\" }] }]".to_string(),
    ];
    let spots = [[0.45, -0.1], [0.55, 0.0], [0.45, 0.1]];
    for (i, [x, y]) in spots.iter().take(bystanders).enumerate() {
        sets.push(format!("cubes.s{i}.position_m=[{x}, {y}, 0.725]"));
    }
    let mut scene = load(options, "default.toml", &sets)?.into_scene();
    scene
        .cubes
        .retain(|name, _| name == "red" || name.starts_with('s'));
    if let Some(red) = scene.cubes.get_mut("red") {
        red.position_m = [-0.10, 0.50, 0.725];
    }
    Ok(scene.validated()?)
}

/// The repository root this crate was built in (for `scenes/`): two folders above
/// `crates/quality`.
pub fn default_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .nth(2)
        .unwrap_or(manifest)
        .to_path_buf()
}
