//! The `planning` check: at least [`PLANNING_RATE`] of the `wide` preset's random scenes
//! (`scene::random::RandomSpec::wide`: 3-5 tables at any bearing, pillars and walls, crowded
//! spots, tasks to reorder) are planned before anything moves (not refused with
//! `ik_unreachable`, `singular_path`, `no_path` or `no_order`; planning only, no physics, so
//! it is cheap: [`measure_wide`]), and no run of the `random` check's scenes touches anything
//! (`collision`, the robot's own links included). It prints the wide plans' query times
//! (median, 99th percentile; not judged: they measure the machine, and the speed goals live in
//! `benches/planning.rs`) and how many needed the search.

use rayon::prelude::*;
use runner::{FailureKind, TaskPlan};
use scene::ValidScene;

use crate::Options;
use crate::random::Seeded;
use crate::{Check, Status};

/// Wide-preset missions that must be planned.
pub const PLANNING_RATE: f64 = 0.995;

/// One wide scene's seed and, per mission, its task plans or the kind of its refusal; or why
/// the scene could not be made or planned.
pub type WidePlanned = (u64, Result<Vec<Result<Vec<TaskPlan>, FailureKind>>, String>);

/// Plans the options' seeds of the `wide` preset in `cell`, in parallel, in seed order: each
/// mission as `mission --plan` does, on a freshly built cell, before anything moves.
pub fn measure_wide(options: &Options, cell: &ValidScene) -> Vec<WidePlanned> {
    let spec = scene::random::RandomSpec::wide();
    options
        .seeds()
        .into_par_iter()
        .map(|seed| {
            let planned = scene::random::generate(cell, &spec, seed)
                .map_err(|e| e.to_string())
                .and_then(|scene| plan_scene(&scene, seed));
            (seed, planned)
        })
        .collect()
}

fn plan_scene(
    scene: &ValidScene,
    seed: u64,
) -> Result<Vec<Result<Vec<TaskPlan>, FailureKind>>, String> {
    let scene = runner::perturbed(scene, seed).map_err(|e| e.to_string())?;
    scene
        .missions
        .iter()
        .map(|mission| {
            let cell = sim::Cell::new(&scene).map_err(|e| e.to_string())?;
            let model = cellrun::controller_model(&scene, &cell).map_err(|e| e.to_string())?;
            let planned = cellrun::plan_on_cell(cell, &scene, mission, &model, seed)
                .map_err(|e| e.to_string())?;
            Ok(planned.map(|p| p.plans).map_err(|f| f.kind))
        })
        .collect()
}

/// Judges the planning: the wide scenes' plans `wide`, and the random runs `reports` for
/// collisions.
pub fn judge(reports: &[Seeded], wide: &[WidePlanned]) -> Check {
    let bound = format!(
        "at least {} % of wide missions planned, no collision",
        PLANNING_RATE * 100.0
    );
    let mut missions = 0;
    let mut refused: Vec<String> = Vec::new();
    let mut times: Vec<f64> = Vec::new();
    let mut searched = 0;
    for (seed, planned) in wide {
        match planned {
            Err(e) => {
                missions += 1;
                refused.push(format!("{seed} (error: {e})"));
            }
            Ok(plans) => {
                for plan in plans {
                    missions += 1;
                    match plan {
                        Err(kind) => refused.push(format!("{seed} ({kind})")),
                        Ok(tasks) => {
                            for q in tasks.iter().flat_map(|t| &t.queries) {
                                times.push(q.wall_time_s);
                                searched += usize::from(q.method != "template");
                            }
                        }
                    }
                }
            }
        }
    }
    if missions == 0 {
        return Check::error("planning", "no wide mission to judge", bound);
    }
    let collided: Vec<String> = reports
        .iter()
        .filter_map(|(seed, r)| Some((seed, r.as_ref().ok()?)))
        .filter(|(_, r)| {
            r.missions
                .iter()
                .any(|m| m.failures.iter().any(|f| f.kind == FailureKind::Collision))
        })
        .map(|(seed, _)| seed.to_string())
        .collect();
    times.sort_by(f64::total_cmp);
    let at = |p: f64| {
        times
            .get(((times.len().max(1) - 1) as f64 * p).round() as usize)
            .map_or(0.0, |t| t * 1e3)
    };
    let rate = 1.0 - refused.len() as f64 / missions as f64;
    let mut figure = format!(
        "{} of {missions} wide missions planned ({:.1} %); {} of {} random runs with a collision; {} queries, {searched} by the search, median {:.2} ms, p99 {:.1} ms",
        missions - refused.len(),
        rate * 100.0,
        collided.len(),
        reports.len(),
        times.len(),
        at(0.5),
        at(0.99),
    );
    if !refused.is_empty() {
        figure += &format!("; refused: {}", first_ten(&refused));
    }
    if !collided.is_empty() {
        figure += &format!("; collided: {}", first_ten(&collided));
    }
    Check::new(
        "planning",
        Status::of(rate >= PLANNING_RATE && collided.is_empty()),
        figure,
        bound,
        ((1.0 - rate) / (1.0 - PLANNING_RATE)).max(if collided.is_empty() { 0.0 } else { 2.0 }),
    )
}

fn first_ten(v: &[String]) -> String {
    let mut out: Vec<&str> = v.iter().map(String::as_str).take(10).collect();
    if v.len() > 10 {
        out.push("...");
    }
    out.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{cube, failure, report};

    fn runs(n: u64, collided: &[u64]) -> Vec<Seeded> {
        (0..n)
            .map(|seed| {
                let failures = if collided.contains(&seed) {
                    vec![failure(FailureKind::Collision, "red", 0.0)]
                } else {
                    vec![]
                };
                (
                    seed,
                    Ok(report(vec![cube("red", true, 0.0)], vec![], failures)),
                )
            })
            .collect()
    }

    fn wide(n: u64, refused: &[(u64, FailureKind)]) -> Vec<WidePlanned> {
        (0..n)
            .map(|seed| {
                let plan = match refused.iter().find(|(s, _)| *s == seed) {
                    Some((_, kind)) => Err(*kind),
                    None => Ok(vec![]),
                };
                (seed, Ok(vec![plan]))
            })
            .collect()
    }

    #[test]
    fn one_refusal_in_two_hundred_passes_two_miss() {
        let check = judge(&runs(10, &[]), &wide(200, &[(5, FailureKind::NoPath)]));
        assert_eq!(check.status, Status::Pass, "{check:?}");
        assert!(
            check.figure.contains("refused: 5 (no_path)"),
            "{}",
            check.figure
        );
        let two = [(5, FailureKind::NoPath), (9, FailureKind::NoOrder)];
        assert_eq!(judge(&runs(10, &[]), &wide(200, &two)).status, Status::Miss);
        let mut errors = wide(200, &[(5, FailureKind::NoPath)]);
        errors[7].1 = Err("no layout".into());
        assert_eq!(judge(&runs(10, &[]), &errors).status, Status::Miss);
    }

    #[test]
    fn a_single_collision_misses() {
        let check = judge(&runs(200, &[3]), &wide(200, &[]));
        assert_eq!(check.status, Status::Miss, "{check:?}");
        assert!(check.figure.contains("collided: 3"), "{}", check.figure);
    }

    #[test]
    fn no_mission_cannot_pass() {
        assert_eq!(judge(&runs(10, &[]), &[]).status, Status::Error);
    }
}
