//! The `random` check: at least [`RANDOM_PASS_RATE`] of the random scenes pass (seeds of
//! `scene::random`'s default distribution, from [`crate::FIRST_SEED`] by default: none the
//! physics defaults were tuned on). It runs them ([`measure`]) and judges their reports
//! ([`judge`]) apart.

use cellrun::RunReport;
use rayon::prelude::*;
use runner::Verdict;
use scene::ValidScene;

use crate::options::seeds_range;
use crate::{Check, Options, Status};

/// Random scenes that must pass.
pub const RANDOM_PASS_RATE: f64 = 0.995;

/// One random scene's seed and report, or why it could not be made or run.
pub type Seeded = (u64, Result<RunReport, String>);

/// Runs the options' random scenes in `cell`, in parallel, in seed order.
pub fn measure(options: &Options, cell: &ValidScene) -> Vec<Seeded> {
    let spec = scene::random::RandomSpec::default();
    options
        .seeds()
        .into_par_iter()
        .map(|seed| {
            let run = scene::random::generate(cell, &spec, seed)
                .map_err(|e| e.to_string())
                .and_then(|scene| cellrun::run_scene(&scene, seed).map_err(|e| e.to_string()));
            (seed, run)
        })
        .collect()
}

/// Judges the pass rate of `reports`, the scenes of seeds `seeds`.
pub fn judge(reports: &[Seeded], seeds: &std::ops::Range<u64>) -> Check {
    let bound = format!("at least {} %", RANDOM_PASS_RATE * 100.0);
    let note = seeds_range(seeds);
    if reports.is_empty() {
        return Check::error("random", format!("no random scene run ({note})"), bound);
    }
    let passes =
        |r: &Result<RunReport, String>| r.as_ref().is_ok_and(|r| r.verdict == Verdict::Pass);
    let passed = reports.iter().filter(|(_, r)| passes(r)).count();
    let rate = passed as f64 / reports.len() as f64;
    let mut failed: Vec<String> = reports
        .iter()
        .filter(|(_, r)| !passes(r))
        .map(|(seed, r)| match r {
            Ok(r) => format!("{seed} ({:?})", r.failure_kinds().first()),
            Err(e) => format!("{seed} (error: {e})"),
        })
        .collect();
    failed.truncate(10);
    Check::new(
        "random",
        Status::of(rate >= RANDOM_PASS_RATE),
        format!(
            "{passed} of {} random scenes pass ({:.1} %; {note}){}",
            reports.len(),
            rate * 100.0,
            if failed.is_empty() {
                String::new()
            } else {
                format!("; failing seeds {}", failed.join(", "))
            }
        ),
        bound,
        (1.0 - rate) / (1.0 - RANDOM_PASS_RATE),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{cube, failure, report};
    use runner::FailureKind;

    fn seeded(seeds: std::ops::Range<u64>, failing: &[u64]) -> Vec<Seeded> {
        seeds
            .map(|seed| {
                let r = if failing.contains(&seed) {
                    report(
                        vec![cube("red", false, 0.01)],
                        vec![],
                        vec![failure(FailureKind::Misplaced, "red", 9.0)],
                    )
                } else {
                    report(vec![cube("red", true, 0.0)], vec![], vec![])
                };
                (seed, Ok(r))
            })
            .collect()
    }

    #[test]
    fn one_failure_in_two_hundred_passes_and_two_miss() {
        let seeds = 10_000..10_200;
        let check = judge(&seeded(seeds.clone(), &[10_005]), &seeds);
        assert_eq!(check.status, Status::Pass, "{check:?}");
        assert!(
            check.figure.contains("(99.5 %; seeds 10000-10199)"),
            "{}",
            check.figure
        );
        assert!(
            check
                .figure
                .contains("failing seeds 10005 (Some(Misplaced))")
        );
        let check = judge(&seeded(seeds.clone(), &[10_005, 10_100]), &seeds);
        assert_eq!(check.status, Status::Miss, "{check:?}");
        let mut errors = seeded(seeds.clone(), &[10_005]);
        errors[7].1 = Err("no layout".into());
        assert_eq!(judge(&errors, &seeds).status, Status::Miss);
    }

    #[test]
    fn no_scene_cannot_pass() {
        assert_eq!(judge(&[], &(10_000..10_000)).status, Status::Error);
    }
}
