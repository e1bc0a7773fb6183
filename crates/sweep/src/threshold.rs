//! `--find-threshold KEY=LO:HI`: bisection for the smallest value of one key at which every
//! seed passes (the minimum gripper force, the minimum pad friction...).
//!
//! A probe at value `v` runs every seed with `KEY=v`; it passes when all of them pass (a run
//! that errors does not). The search first checks that HI passes and LO fails (else it says
//! which, and stops), then halves [LO, HI] `steps` times, keeping the largest failing value
//! below and the smallest passing one above; the threshold is the smallest passing value
//! probed, within (HI - LO) / 2^steps of the true one if success is monotonic in the key
//! (the search does not check that). Probe values are rounded to 12 significant digits.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use super::exec::{Outcome, RunRow, in_pool, run_one};
use super::values::{format_number, split_key};
use super::{Plan, PointError, SweepError, SweepSpec, keep_missions, load_point};

/// The threshold search's result file.
pub const THRESHOLD_FILE: &str = "threshold.json";

/// What to search: `KEY=LO:HI` and the number of bisection steps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThresholdSpec {
    /// The scene key.
    pub key: String,
    /// The low end, expected to fail.
    pub lo: f64,
    /// The high end, expected to pass.
    pub hi: f64,
    /// Bisection steps after the two end checks.
    pub steps: usize,
}

impl ThresholdSpec {
    /// Parses `KEY=LO:HI` (finite numbers, LO < HI).
    pub fn parse(arg: &str, steps: usize) -> Result<ThresholdSpec, SweepError> {
        let bad = |why: &str| SweepError::BadArg {
            flag: "--find-threshold",
            arg: arg.to_string(),
            why: why.to_string(),
        };
        let (key, range) =
            split_key(arg).ok_or_else(|| bad("expected KEY=LO:HI, e.g. gripper.force_n=0.1:20"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key is empty"));
        }
        let (lo, hi) = range
            .split_once(':')
            .ok_or_else(|| bad("expected KEY=LO:HI, e.g. gripper.force_n=0.1:20"))?;
        let number = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
        let (Some(lo), Some(hi)) = (number(lo), number(hi)) else {
            return Err(bad("LO and HI must be finite numbers"));
        };
        if lo >= hi {
            return Err(bad("LO must be below HI"));
        }
        Ok(ThresholdSpec {
            key: key.to_string(),
            lo,
            hi,
            steps,
        })
    }
}

/// One probe: every seed run at one value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Probe {
    /// The value probed.
    pub value: f64,
    /// Runs (seeds).
    pub runs: usize,
    /// Runs that passed.
    pub passes: usize,
    /// Runs that could not run.
    pub errors: usize,
    /// Failure kinds and their counts.
    pub failures: BTreeMap<String, usize>,
}

impl Probe {
    /// Whether every run passed.
    pub fn passed(&self) -> bool {
        self.runs > 0 && self.passes == self.runs
    }
}

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdStatus {
    /// LO failed, HI passed, and the bisection narrowed the bracket.
    Found,
    /// HI does not pass every seed: no threshold in the range.
    HiFails,
    /// LO already passes every seed: the threshold is at or below LO.
    LoPasses,
}

/// The result of one search (one per grid point of the other `--param`s).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThresholdResult {
    /// The grid point.
    pub point: usize,
    /// The grid point's values (TOML text), in parameter order.
    pub values: Vec<String>,
    /// What the search found.
    #[serde(flatten)]
    pub search: Bisection,
}

/// What a bisection found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bisection {
    /// How the search ended.
    pub status: ThresholdStatus,
    /// The smallest value found to pass every seed (`Found` and `LoPasses`).
    pub threshold: Option<f64>,
    /// The largest value found to fail (`Found` and `HiFails`).
    pub largest_failing: Option<f64>,
    /// Every probe, in the order run.
    pub probes: Vec<Probe>,
}

/// The bisection: `probe(v)` runs every seed at `v`.
pub fn bisect(
    spec: &ThresholdSpec,
    mut probe: impl FnMut(f64) -> Result<Probe, SweepError>,
) -> Result<Bisection, SweepError> {
    let mut probes = Vec::new();
    let mut run = |v: f64, probes: &mut Vec<Probe>| -> Result<bool, SweepError> {
        let p = probe(v)?;
        let passed = p.passed();
        probes.push(p);
        Ok(passed)
    };
    if !run(spec.hi, &mut probes)? {
        return Ok(Bisection {
            status: ThresholdStatus::HiFails,
            threshold: None,
            largest_failing: Some(spec.hi),
            probes,
        });
    }
    if run(spec.lo, &mut probes)? {
        return Ok(Bisection {
            status: ThresholdStatus::LoPasses,
            threshold: Some(spec.lo),
            largest_failing: None,
            probes,
        });
    }
    let (mut failing, mut passing) = (spec.lo, spec.hi);
    for _ in 0..spec.steps {
        let mid = rounded(0.5 * (failing + passing));
        if mid <= failing || mid >= passing {
            break;
        }
        if run(mid, &mut probes)? {
            passing = mid;
        } else {
            failing = mid;
        }
    }
    Ok(Bisection {
        status: ThresholdStatus::Found,
        threshold: Some(passing),
        largest_failing: Some(failing),
        probes,
    })
}

/// `x` at 12 significant digits, as probes are written.
fn rounded(x: f64) -> f64 {
    format_number(x).parse().unwrap_or(x)
}

/// Runs a threshold search of `spec.key` at every grid point of `plan` (one search when the
/// plan has no parameters), the points' searches and each probe's seeds in parallel on `jobs`
/// threads, calling `done` after every run; the results are in grid order. Fails before running anything when the key is swept by the grid too or is not a key
/// of the scene.
pub fn find_thresholds(
    plan: &Plan,
    spec: &ThresholdSpec,
    jobs: usize,
    done: &(dyn Fn(&RunRow) + Sync),
) -> Result<Vec<ThresholdResult>, SweepError> {
    if plan.grid.params.iter().any(|p| p.key == spec.key) {
        return Err(SweepError::BadArg {
            flag: "--find-threshold",
            arg: spec.key.clone(),
            why: "the key is also a --param".into(),
        });
    }
    let keys = [spec.key.as_str()];
    let overrides = |point: usize, value: f64| -> Vec<String> {
        let mut o = plan.spec.set.clone();
        o.extend(plan.grid.overrides(point));
        o.push(format!("{}={}", spec.key, format_number(value)));
        o
    };
    // Check the key (and the ends) at every point before anything runs.
    let mut fatal = Vec::new();
    for point in &plan.points {
        for end in [spec.lo, spec.hi] {
            if let Err(PointError::Fatal(lines)) =
                load_point(&plan.spec.scene, &overrides(point.index, end), &keys)
            {
                for line in lines {
                    if !fatal.contains(&line) {
                        fatal.push(line);
                    }
                }
            }
        }
    }
    if !fatal.is_empty() {
        return Err(SweepError::Grid { lines: fatal });
    }
    let seeds = plan.spec.seeds;
    in_pool(jobs, || {
        plan.points
            .par_iter()
            .map(|point| {
                let probe = |value: f64| -> Result<Probe, SweepError> {
                    let scene =
                        match load_point(&plan.spec.scene, &overrides(point.index, value), &keys) {
                            Ok(scene) => {
                                keep_missions(scene, &plan.spec.missions, &plan.spec.scene)
                                    .map_err(|e| e.to_string())
                            }
                            Err(PointError::Invalid(reason)) => Err(reason),
                            Err(PointError::Fatal(lines)) => {
                                return Err(SweepError::Grid { lines });
                            }
                        };
                    let rows: Vec<_> = (0..seeds)
                        .into_par_iter()
                        .map(|seed| {
                            let scene = super::randomized(&scene, plan.random.as_ref(), seed);
                            let row = run_one(point.index, &point.values, &scene, seed);
                            done(&row);
                            row
                        })
                        .collect();
                    let mut failures = BTreeMap::new();
                    for r in &rows {
                        for k in &r.failures {
                            *failures.entry(k.clone()).or_default() += 1;
                        }
                        if r.outcome == Outcome::Error {
                            *failures.entry("error".to_string()).or_default() += 1;
                        }
                    }
                    Ok(Probe {
                        value,
                        runs: rows.len(),
                        passes: rows.iter().filter(|r| r.outcome == Outcome::Pass).count(),
                        errors: rows.iter().filter(|r| r.outcome == Outcome::Error).count(),
                        failures,
                    })
                };
                let search = bisect(spec, probe)?;
                Ok(ThresholdResult {
                    point: point.index,
                    values: point.values.clone(),
                    search,
                })
            })
            .collect()
    })?
}

/// The JSON written to [`THRESHOLD_FILE`]: the sweep, the search and its results.
pub fn threshold_json(
    sweep: &SweepSpec,
    spec: &ThresholdSpec,
    results: &[ThresholdResult],
) -> Result<String, serde_json::Error> {
    #[derive(Serialize)]
    struct File<'a> {
        sweep: &'a SweepSpec,
        search: &'a ThresholdSpec,
        results: &'a [ThresholdResult],
    }
    serde_json::to_string_pretty(&File {
        sweep,
        search: spec,
        results,
    })
    .map(|s| s + "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn probe_step(threshold: f64) -> impl FnMut(f64) -> Result<Probe, SweepError> {
        move |value| {
            Ok(Probe {
                value,
                runs: 5,
                passes: if value >= threshold { 5 } else { 3 },
                errors: 0,
                failures: BTreeMap::new(),
            })
        }
    }

    fn spec(lo: f64, hi: f64, steps: usize) -> ThresholdSpec {
        ThresholdSpec {
            key: "gripper.force_n".into(),
            lo,
            hi,
            steps,
        }
    }

    #[test]
    fn bisection_brackets_the_threshold() {
        let Bisection {
            status,
            threshold: found,
            largest_failing: failing,
            probes,
        } = bisect(&spec(0.1, 20.0, 8), probe_step(0.613)).expect("runs");
        assert_eq!(status, ThresholdStatus::Found);
        let (found, failing) = (found.expect("found"), failing.expect("bracketed"));
        assert!(failing < 0.613 && 0.613 <= found, "{failing} {found}");
        assert!(found - failing <= 19.9 / 256.0 + 1e-9);
        assert_eq!(probes.len(), 10);
        assert_eq!(probes[0].value, 20.0);
        assert_eq!(probes[1].value, 0.1);
        assert_eq!(probes[2].value, 10.05);
    }

    #[test]
    fn a_range_that_does_not_bracket_says_which_end() {
        let Bisection {
            status,
            threshold: found,
            largest_failing: failing,
            probes,
        } = bisect(&spec(0.1, 0.5, 8), probe_step(0.613)).expect("runs");
        assert_eq!(
            (status, found, failing),
            (ThresholdStatus::HiFails, None, Some(0.5))
        );
        assert_eq!(probes.len(), 1);
        let Bisection {
            status,
            threshold: found,
            probes,
            ..
        } = bisect(&spec(1.0, 2.0, 8), probe_step(0.613)).expect("runs");
        assert_eq!((status, found), (ThresholdStatus::LoPasses, Some(1.0)));
        assert_eq!(probes.len(), 2);
    }

    #[test]
    fn parses_key_lo_hi() {
        let s = ThresholdSpec::parse("gripper.force_n=0.1:20", 8).expect("valid");
        assert_eq!(s, spec(0.1, 20.0, 8));
        for bad in [
            "gripper.force_n",
            "gripper.force_n=1",
            "k=2:1",
            "k=a:1",
            "=1:2",
        ] {
            assert!(ThresholdSpec::parse(bad, 8).is_err(), "{bad}");
        }
    }
}
