//! The `planning` check, from the random scenes' reports (no runs of its own): at least
//! [`PLANNING_RATE`] of the random scenes' missions are planned (not refused with
//! `ik_unreachable`, `singular_path`, `no_path` or `no_order`), no run of them touches
//! anything (`collision`, the robot's own links included), and it prints the planning
//! queries' times (median, 99th percentile; not judged: they measure the machine, and the
//! speed goals live in `benches/planning.rs`) and how many needed the search.

use runner::FailureKind;

use crate::random::Seeded;
use crate::{Check, Status};

/// Random-scene missions that must be planned.
pub const PLANNING_RATE: f64 = 0.995;

/// Judges the planning of the random scenes' `reports`.
pub fn judge(reports: &[Seeded]) -> Check {
    let bound = format!(
        "at least {} % of missions planned, no collision",
        PLANNING_RATE * 100.0
    );
    let runs: Vec<_> = reports
        .iter()
        .filter_map(|(seed, r)| Some((seed, r.as_ref().ok()?)))
        .collect();
    let missions: Vec<_> = runs
        .iter()
        .flat_map(|(seed, r)| r.missions.iter().map(move |m| (*seed, m)))
        .collect();
    if missions.is_empty() {
        return Check::error("planning", "no random mission to judge", bound);
    }
    let refused: Vec<String> = missions
        .iter()
        .filter_map(|(seed, m)| {
            let f = m.failures.iter().find(|f| f.kind.is_planning())?;
            Some(format!("{seed} ({})", f.kind))
        })
        .collect();
    let collided: Vec<String> = missions
        .iter()
        .filter(|(_, m)| m.failures.iter().any(|f| f.kind == FailureKind::Collision))
        .map(|(seed, _)| seed.to_string())
        .collect();
    let mut times: Vec<f64> = Vec::new();
    let mut searched = 0;
    for (_, m) in &missions {
        for plan in m.tasks.iter().filter_map(|t| t.plan.as_ref()) {
            for q in &plan.queries {
                times.push(q.wall_time_s);
                searched += usize::from(q.method != "template");
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let at = |p: f64| {
        times
            .get(((times.len().max(1) - 1) as f64 * p).round() as usize)
            .map_or(0.0, |t| t * 1e3)
    };
    let rate = 1.0 - refused.len() as f64 / missions.len() as f64;
    let mut figure = format!(
        "{} of {} missions planned ({:.1} %), {} with a collision; {} queries, {searched} by the search, median {:.2} ms, p99 {:.1} ms",
        missions.len() - refused.len(),
        missions.len(),
        rate * 100.0,
        collided.len(),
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

    fn seeded(n: u64, failing: &[(u64, FailureKind)]) -> Vec<Seeded> {
        (0..n)
            .map(|seed| {
                let failures = failing
                    .iter()
                    .filter(|(s, _)| *s == seed)
                    .map(|(_, k)| failure(*k, "red", 0.0))
                    .collect();
                (
                    seed,
                    Ok(report(vec![cube("red", true, 0.0)], vec![], failures)),
                )
            })
            .collect()
    }

    #[test]
    fn one_refusal_in_two_hundred_passes_two_miss() {
        let check = judge(&seeded(200, &[(5, FailureKind::NoPath)]));
        assert_eq!(check.status, Status::Pass, "{check:?}");
        assert!(
            check.figure.contains("refused: 5 (no_path)"),
            "{}",
            check.figure
        );
        let two = [(5, FailureKind::NoPath), (9, FailureKind::NoOrder)];
        assert_eq!(judge(&seeded(200, &two)).status, Status::Miss);
    }

    #[test]
    fn a_single_collision_misses() {
        let check = judge(&seeded(200, &[(3, FailureKind::Collision)]));
        assert_eq!(check.status, Status::Miss, "{check:?}");
        assert!(check.figure.contains("collided: 3"), "{}", check.figure);
    }

    #[test]
    fn no_mission_cannot_pass() {
        assert_eq!(judge(&[]).status, Status::Error);
    }
}
