//! The `thresholds` check: over a grid of cube mass and pad friction, the smallest grip from
//! which the segregation sequence passes is within [`THRESHOLD_TOLERANCE`] of Coulomb's bound
//! m (|g| + a) / (2 mu), a the lift's acceleration.
//!
//! The search ([`search`]) walks down [`THRESHOLD_LADDER`] from 2 times the bound to the first
//! grip at which the grip gives, then bisects. Only the grip giving brackets the threshold: a
//! run whose first failure is a [`FailureKind::Slip`] or a [`FailureKind::Drop`]. A run that
//! fails first for another reason (no path, a collision, a timeout, ...) says nothing about
//! the grip, and a search that meets one stops there and the check reports it as an error
//! with the force and the failures, never as a threshold. The search is given the runs as a
//! closure, so its decisions are tested without physics.

use cellrun::RunReport;
use rayon::prelude::*;
use runner::{FailureKind, Verdict};
use scene::ValidScene;

use crate::options::load;
use crate::{Check, Options, QualityError, Status};

/// How far above Coulomb's bound the smallest passing grip may be.
pub const THRESHOLD_TOLERANCE: f64 = 0.10;

/// Grips, as multiples of Coulomb's bound, that a threshold search walks down from the top:
/// the threshold is bracketed between the first one at which the grip gives and the one above.
pub const THRESHOLD_LADDER: [f64; 12] = [
    2.0, 1.5, 1.3, 1.2, 1.15, 1.1, 1.05, 1.0, 0.95, 0.9, 0.75, 0.5,
];

/// Bisection steps of a threshold search, between two rungs of [`THRESHOLD_LADDER`] (at most
/// 0.5x apart, 0.05x near the bound): the bracket ends within 0.05 / 2^4 of the bound, 0.3 %.
const THRESHOLD_PROBES: usize = 4;

/// How one run at one grip came out, for the search.
#[derive(Debug, Clone, PartialEq)]
pub enum Rung {
    /// The sequence passed.
    Pass,
    /// The grip gave: the run's first failure is a slip or a drop.
    Gave,
    /// The run failed first for another reason: these failures, in time order.
    Other(Vec<FailureKind>),
}

impl Rung {
    /// How `report` came out: [`Rung::Gave`] when the first failure of every mission that
    /// failed is a slip or a drop (what follows it, a cube misplaced or not attempted, is its
    /// consequence), [`Rung::Other`] when any mission failed first otherwise.
    pub fn of(report: &RunReport) -> Rung {
        if report.verdict == Verdict::Pass {
            return Rung::Pass;
        }
        let gave = |kind: &FailureKind| matches!(kind, FailureKind::Slip | FailureKind::Drop);
        let firsts: Vec<FailureKind> = report
            .missions
            .iter()
            .filter_map(|m| m.failures.first().map(|f| f.kind))
            .collect();
        if !firsts.is_empty() && firsts.iter().all(gave) {
            Rung::Gave
        } else {
            Rung::Other(report.failure_kinds())
        }
    }
}

/// What a threshold search found.
#[derive(Debug, Clone, PartialEq)]
pub enum Search {
    /// The smallest grip found to pass, N, with every rung above it passing too.
    Found(f64),
    /// The grip gave at the top rung, this force (N): no threshold at or under it.
    GaveAtTop(f64),
    /// Every rung passed, down to this force (N): the threshold is below the ladder.
    PassedAtBottom(f64),
    /// A run at this force (N) failed for another reason than the grip giving: no threshold
    /// can be read from the search.
    Other(f64, Vec<FailureKind>),
}

/// The smallest grip (N) from which `run` passes, around Coulomb's `bound` (N): bisected
/// below the lowest rung of [`THRESHOLD_LADDER`] that passes with every rung above it
/// passing too, down to the first at which the grip gives.
///
/// Why walk down and not bisect [0.5, 2] at once: passing is not monotonic in the grip. At
/// 0.3 kg and pad friction 1.2 the sequence passes at 1.06x and 1.15x but fails at 1.1x and
/// 1.2x (the green cube slides out during the carry), and a plain bisection reported the
/// lucky 1.06x as the threshold. What a user needs is the grip from which the cell works.
pub fn search(
    bound: f64,
    mut run: impl FnMut(f64) -> Result<Rung, QualityError>,
) -> Result<Search, QualityError> {
    let mut hi = None;
    let mut lo = None;
    for ratio in THRESHOLD_LADDER {
        let force = ratio * bound;
        match run(force)? {
            Rung::Pass => hi = Some(force),
            Rung::Gave => {
                lo = Some(force);
                break;
            }
            Rung::Other(kinds) => return Ok(Search::Other(force, kinds)),
        }
    }
    let (mut lo, mut hi) = match (lo, hi) {
        (Some(lo), Some(hi)) => (lo, hi),
        (Some(top), None) => return Ok(Search::GaveAtTop(top)),
        (None, _) => return Ok(Search::PassedAtBottom(hi.unwrap_or(0.0))),
    };
    for _ in 0..THRESHOLD_PROBES {
        let mid = (lo + hi) / 2.0;
        match run(mid)? {
            Rung::Pass => hi = mid,
            Rung::Gave => lo = mid,
            Rung::Other(kinds) => return Ok(Search::Other(mid, kinds)),
        }
    }
    Ok(Search::Found(hi))
}

/// One cell of the threshold grid: its mass (kg) and pad friction, Coulomb's bound (N), and
/// what the search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Cube mass, kg.
    pub mass: f64,
    /// Pad friction.
    pub mu: f64,
    /// Coulomb's bound, N.
    pub bound: f64,
    /// The search's outcome.
    pub found: Search,
}

/// The segregation mission of the default scene with every cube of `mass`, pad friction
/// `mu` and grip `force`.
fn scene_at(options: &Options, mass: f64, mu: f64, force: f64) -> Result<ValidScene, QualityError> {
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
}

/// Searches every cell of the options' grid, in parallel; `g` is |g|, m/s^2.
pub fn measure(options: &Options, g: f64) -> Result<Vec<Cell>, QualityError> {
    let cells: Vec<(f64, f64)> = options
        .masses_kg
        .iter()
        .flat_map(|m| options.frictions.iter().map(move |mu| (*m, *mu)))
        .collect();
    cells
        .par_iter()
        .map(|&(mass, mu)| {
            let bound = mass * (g + runner::CARTESIAN_ACCEL_M_S2) / (2.0 * mu);
            let found = search(bound, |force| {
                let report = cellrun::run_scene(&scene_at(options, mass, mu, force)?, 0)?;
                Ok(Rung::of(&report))
            })?;
            Ok(Cell {
                mass,
                mu,
                bound,
                found,
            })
        })
        .collect()
}

/// Judges the grid's searches: a miss when a threshold is off the bound by more than the
/// tolerance or none was bracketed, an error when a search met a failure other than the grip
/// giving.
pub fn judge(cells: &[Cell]) -> Check {
    let mut worst_ratio: f64 = 0.0;
    let mut lines = Vec::new();
    let (mut missed, mut unjudged) = (false, false);
    for Cell {
        mass,
        mu,
        bound,
        found,
    } in cells
    {
        let head = format!("{mass} kg/mu {mu}");
        match found {
            Search::Found(t) => {
                let over = t / bound - 1.0;
                worst_ratio = worst_ratio.max(over.abs() / THRESHOLD_TOLERANCE);
                missed |= over.abs() > THRESHOLD_TOLERANCE;
                lines.push(format!("{head}: {t:.3} N ({:+.1} %)", over * 100.0));
            }
            Search::GaveAtTop(f) => {
                missed = true;
                worst_ratio = f64::INFINITY;
                lines.push(format!("{head}: the grip gave at the top rung, {f:.3} N"));
            }
            Search::PassedAtBottom(f) => {
                missed = true;
                worst_ratio = f64::INFINITY;
                lines.push(format!("{head}: passed down to the bottom rung, {f:.3} N"));
            }
            Search::Other(f, kinds) => {
                unjudged = true;
                worst_ratio = f64::INFINITY;
                lines.push(format!(
                    "{head}: at {f:.3} N the run failed first otherwise than by a slip or a \
                     drop {kinds:?}: no threshold"
                ));
            }
        }
    }
    if cells.is_empty() {
        unjudged = true;
        lines.push("no cell in the grid".into());
    }
    let status = if unjudged {
        Status::Error
    } else {
        Status::of(!missed)
    };
    let ratio = if unjudged { f64::INFINITY } else { worst_ratio };
    Check::new(
        "thresholds",
        status,
        lines.join("; "),
        format!(
            "within {} % of m (|g| + a) / (2 mu), bracketed by a slip or a drop",
            THRESHOLD_TOLERANCE * 100.0
        ),
        ratio,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{cube, failure, report};
    use FailureKind::{Drop, Misplaced, NoPath, NotAttempted, Slip};

    /// A run that passes from `threshold` N up and slips below it.
    fn friction(threshold: f64) -> impl FnMut(f64) -> Result<Rung, QualityError> {
        move |force| {
            Ok(if force >= threshold {
                Rung::Pass
            } else {
                Rung::Gave
            })
        }
    }

    #[test]
    fn a_slip_or_a_drop_first_is_the_grip_giving_and_nothing_else_is() {
        let placed = vec![cube("red", true, 0.0)];
        let unplaced = vec![cube("red", false, 0.1)];
        assert_eq!(Rung::of(&report(placed, vec![], vec![])), Rung::Pass);
        let slip = vec![failure(Slip, "red", 4.0), failure(Misplaced, "red", 9.0)];
        assert_eq!(
            Rung::of(&report(unplaced.clone(), vec![], slip)),
            Rung::Gave
        );
        let dropped = vec![
            failure(Drop, "red", 4.0),
            failure(NotAttempted, "blue", 4.0),
        ];
        assert_eq!(
            Rung::of(&report(unplaced.clone(), vec![], dropped)),
            Rung::Gave
        );
        // A planning failure, even with a slip after it, is not the grip giving.
        let planning = vec![failure(NoPath, "red", 1.0), failure(Slip, "blue", 6.0)];
        assert_eq!(
            Rung::of(&report(unplaced, vec![], planning)),
            Rung::Other(vec![NoPath, Slip])
        );
    }

    #[test]
    fn the_search_finds_the_grip_the_runs_give_at() {
        let Search::Found(t) = search(10.0, friction(10.2)).expect("runs") else {
            panic!("no threshold");
        };
        assert!((10.2..10.2 + 0.05 * 10.0 / 16.0 + 1e-9).contains(&t), "{t}");
        let check = judge(&[Cell {
            mass: 1.0,
            mu: 0.3,
            bound: 10.0,
            found: Search::Found(t),
        }]);
        assert_eq!(check.status, Status::Pass, "{check:?}");
        // A threshold 20 % over the bound misses.
        let Search::Found(t) = search(10.0, friction(12.0)).expect("runs") else {
            panic!("no threshold");
        };
        let cell = Cell {
            mass: 1.0,
            mu: 0.3,
            bound: 10.0,
            found: Search::Found(t),
        };
        assert_eq!(judge(&[cell]).status, Status::Miss);
    }

    #[test]
    fn a_planning_failure_at_a_low_grip_is_not_taken_for_the_threshold() {
        // The grip holds down to 0.5x, but at 0.9x the planner fails: walking down would have
        // counted 0.9x as the first failing rung and reported about 0.95x as a threshold.
        let runs = |force: f64| {
            Ok(if (force - 9.0).abs() < 1e-9 {
                Rung::Other(vec![NoPath, NotAttempted])
            } else {
                Rung::Pass
            })
        };
        let found = search(10.0, runs).expect("runs");
        assert_eq!(found, Search::Other(9.0, vec![NoPath, NotAttempted]));
        let check = judge(&[Cell {
            mass: 1.0,
            mu: 0.3,
            bound: 10.0,
            found,
        }]);
        assert_eq!(check.status, Status::Error, "{check:?}");
        assert!(!check.pass);
        assert!(check.figure.contains("NoPath"), "{}", check.figure);
        // Met during the bisection, too.
        let runs = |force: f64| {
            Ok(if force >= 10.0 {
                Rung::Pass
            } else if force > 9.6 {
                Rung::Other(vec![NoPath])
            } else {
                Rung::Gave
            })
        };
        assert!(matches!(
            search(10.0, runs).expect("runs"),
            Search::Other(..)
        ));
    }

    #[test]
    fn no_bracket_misses() {
        let gave = search(10.0, friction(100.0)).expect("runs");
        assert_eq!(gave, Search::GaveAtTop(20.0));
        let held = search(10.0, friction(0.0)).expect("runs");
        assert_eq!(held, Search::PassedAtBottom(5.0));
        for found in [gave, held] {
            let check = judge(&[Cell {
                mass: 1.0,
                mu: 0.3,
                bound: 10.0,
                found,
            }]);
            assert_eq!(check.status, Status::Miss, "{check:?}");
            assert!(check.ratio.is_infinite());
        }
        assert_eq!(judge(&[]).status, Status::Error);
    }
}
