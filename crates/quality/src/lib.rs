//! The quality suite: what "the simulation is good enough" means, as measurements against
//! bounds. Any physics setting (dt, substeps, solver iterations, contact softness, ...) that
//! passes every check is fair; one that misses any is not, however fast. `quality` (the
//! binary) prints each figure against its bound and exits 1 on a miss or a check that could
//! not judge; `scripts/pareto.sh` runs it over settings to find the cheapest that passes.
//!
//! The checks, each on the scene files of `scenes/` and the cell of `scenes/default.toml`, with
//! the suite's overrides (`--set`) applied to every scene:
//! - `placement`: the default scene passes, every cube within 1 mm (xy) of its target;
//! - `thresholds`: over a grid of cube mass and pad friction, the smallest grip from which the
//!   segregation sequence passes is within 10 % of Coulomb's bound m (|g| + a) / (2 mu), a the
//!   lift's acceleration (walking down from 2 times the bound to the first grip at which the
//!   cube slips or drops, then bisecting; a run that fails otherwise is an error, not a
//!   threshold);
//! - `in_hand`: in every task of the default scene and of the random scenes whose grip is at
//!   least 1.5 times Coulomb's bound, the cube moves less than 0.5 mm and 0.5 deg in the hand
//!   (no such grasp at all is an error, not a pass);
//! - `body_order`: one pick and place under six solver orders (0 to 3 sleeping bystanders, the
//!   robot inserted first, the cubes inserted in reverse) puts the cube in the same place in
//!   the hand within 0.1 mm;
//! - `stack_offset`: the cube released 3 cm off the stack falls off (`fell_off`), the others
//!   stay placed; `stack_drop`: cubes dropped 15 cm knock the stack (the run fails as
//!   `misplaced` or `disturbed`, with at most `drop` and `not_attempted` beside them) and every
//!   cube dropped lands on its level upright;
//! - `random`: at least 99.5 % of the random scenes pass (`scene::random`'s default
//!   distribution, seeds from [`FIRST_SEED`], 10,000: none of the seeds the physics defaults
//!   and the anchor thresholds were tuned on, [`TUNED_SEEDS`]);
//! - `planning`: at least 99.5 % of the `wide` preset's missions (the same seeds; planned
//!   only, no physics) are planned (none refused before moving), and no random run touches
//!   anything; the wide plans' query times are printed;
//! - `perception`: over the random scenes' starts, a camera 1 m above the tables (320 x 240
//!   px) finds the cubes from its pixels with a median error of at most 1 mm and 1 deg, and
//!   sees at least 95 % of them;
//! - `determinism`: the default scene run again in a second process gives the same state hash.
//!
//! Each check is a module that measures (runs scenes) and judges (reads reports) apart, so
//! that every judge is tested on reports made by hand, with the thing it checks broken.

mod body_order;
mod check;
pub mod determinism;
mod error;
#[cfg(test)]
mod fixtures;
mod in_hand;
mod options;
mod perception;
mod placement;
mod planning;
mod random;
mod stacks;
mod thresholds;

use std::time::Instant;

pub use body_order::{BODY_ORDER_M, order_scene};
pub use check::{Check, Outcome, Status};
pub use error::QualityError;
pub use in_hand::{IN_HAND_DEG, IN_HAND_M, IN_HAND_MARGIN, at_margin};
pub use options::{FIRST_SEED, Options, TUNED_SEEDS, default_root, seeds_note};
pub use perception::{PERCEPTION_DEG, PERCEPTION_MM, PERCEPTION_SEEN};
pub use placement::PLACEMENT_M;
pub use planning::PLANNING_RATE;
pub use random::RANDOM_PASS_RATE;
pub use thresholds::{THRESHOLD_LADDER, THRESHOLD_TOLERANCE};

use options::load;

/// The `perception` check alone (it is also part of [`run`]).
pub fn perception_check(options: &Options) -> Result<Check, QualityError> {
    let camera: Vec<String> = perception::CAMERA_SETS
        .iter()
        .map(|s| s.to_string())
        .collect();
    let watched = load(options, "default.toml", &camera)?;
    Ok(perception::judge(
        &perception::measure(options, &watched),
        &options.seeds(),
    ))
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

    // Placement and determinism, on the default scene.
    let default = load(options, "default.toml", &[])?;
    let wall = Instant::now();
    let first = cellrun::run_scene(&default, 0)?;
    let default_wall_s = wall.elapsed().as_secs_f64();
    checks.push(placement::judge(&first));
    let second = determinism::second_process(options);
    checks.push(determinism::judge(&first.state_hash, &second));

    // Stacks.
    let offset = cellrun::run_scene(&load(options, "stack-offset.toml", &[])?, 0)?;
    checks.push(stacks::judge_offset(&offset));
    let drop = cellrun::run_scene(&load(options, "stack-drop.toml", &[])?, 0)?;
    checks.push(stacks::judge_drop(&drop));

    // Thresholds over mass x friction.
    let g = nalgebra::Vector3::from(default.physics.gravity_m_s2).norm();
    checks.push(thresholds::judge(&thresholds::measure(options, g)?));

    // Random scenes: pass rate, and in-hand motion at a margin.
    let reports = random::measure(options, &default);
    checks.push(random::judge(&reports, &options.seeds()));
    checks.push(planning::judge(
        &reports,
        &planning::measure_wide(options, &default),
    ));
    let labelled = std::iter::once(("default".to_string(), &first)).chain(
        reports
            .iter()
            .filter_map(|(seed, r)| Some((format!("random {seed}"), r.as_ref().ok()?))),
    );
    checks.push(in_hand::judge(labelled));

    // Perception from pixels, at the random scenes' starts.
    checks.push(perception_check(options)?);

    // Body order.
    checks.push(body_order::judge(&body_order::measure(options)?));

    let pass = checks.iter().all(|c| c.pass);
    Ok(Outcome {
        sets: options.sets.clone(),
        first_seed: options.first_seed,
        checks,
        wall_per_sim_s: default_wall_s / first.sim_time_s.max(1e-9),
        default_wall_s,
        pass,
    })
}
