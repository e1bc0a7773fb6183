//! The data a sweep's outputs are made of: the manifest (`sweep.json`) and one summary per
//! grid point, which `output` writes and `plot` draws.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::SweepSpec;
use crate::exec::{Outcome, RunRow};
use crate::stats::{WILSON_Z_95, distinct_runs, wilson_interval};
use crate::values::Shard;

/// What the sweep was: read by `merge`.
pub const MANIFEST_FILE: &str = "sweep.json";
/// The manifest's format version.
pub(crate) const MANIFEST_FORMAT: u32 = 1;

/// `sweep.json`: what a sweep directory holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// The format version (1).
    pub format: u32,
    /// The sweep.
    pub spec: SweepSpec,
    /// The number of points of the whole grid.
    pub points: usize,
    /// The slice of the grid the directory holds; `None`: all of it.
    pub shard: Option<Shard>,
    /// Present while the directory holds only some of the runs (a sweep running, or stopped
    /// early); absent once every run is done, so a complete sweep's manifest is the same
    /// whether it was ever stopped and resumed or not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partial: Option<Partial>,
}

/// What a partial sweep directory holds, and what `--resume` checks before adding to it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Partial {
    /// `running` (the sweep is running, or was killed before it could say more) or
    /// `stopped by SIGTERM` (or `SIGINT`): the runs done then are in `runs.csv`.
    pub status: String,
    /// Runs in `runs.csv` when the manifest was written.
    pub runs_done: usize,
    /// Runs of the directory's grid (or shard) when complete.
    pub runs: usize,
    /// A fingerprint of the scenes the runs ran (every grid point's scene as loaded, hex):
    /// a resumed sweep must run the same ones.
    pub scenes: String,
}

impl Manifest {
    /// The manifest of a run of `spec` over `shard`.
    pub fn new(spec: &SweepSpec, points: usize, shard: Option<Shard>) -> Manifest {
        Manifest {
            format: MANIFEST_FORMAT,
            spec: spec.clone(),
            points,
            shard,
            partial: None,
        }
    }
}

/// The results of one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSummary {
    /// The grid point.
    pub point: usize,
    /// Its parameter values (TOML text).
    pub values: Vec<String>,
    /// Runs (seeds) at the point.
    pub runs: usize,
    /// Runs that passed.
    pub passes: usize,
    /// Runs that ran and failed.
    pub fails: usize,
    /// Runs that could not run (they count as not passing).
    pub errors: usize,
    /// Distinct runs: runs with the same `state_hash` ran the same simulation (the seeds of a
    /// scene without `[perturb]` or perception noise) and count once; runs that could not run
    /// count once per distinct reason.
    pub distinct_runs: usize,
    /// Distinct runs that passed.
    pub distinct_passes: usize,
    /// The Wilson 95% interval of the success rate, over the distinct runs (identical runs
    /// are one sample, not independent ones).
    pub interval: (f64, f64),
    /// How often each failure kind happened (`error` for runs that could not run).
    pub failure_kinds: BTreeMap<String, usize>,
}

impl PointSummary {
    /// Passes over runs (0 when there are no runs).
    pub fn success_rate(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.passes as f64 / self.runs as f64
        }
    }

    /// `slip=5 drop=1`: the failure kinds and their counts, by name.
    pub fn failure_kinds_text(&self) -> String {
        self.failure_kinds
            .iter()
            .map(|(k, n)| format!("{k}={n}"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// What makes a run the same as another: its state hash, or for a run that could not run,
/// the reason.
fn run_identity(row: &RunRow) -> String {
    if row.state_hash.is_empty() {
        format!("{}: {}", row.outcome.as_str(), row.detail)
    } else {
        row.state_hash.clone()
    }
}

/// One summary per grid point that has rows, in point order.
pub fn summarize(rows: &[RunRow]) -> Vec<PointSummary> {
    let mut by_point: BTreeMap<usize, PointSummary> = BTreeMap::new();
    let mut identities: BTreeMap<usize, Vec<(String, bool)>> = BTreeMap::new();
    for r in rows {
        identities
            .entry(r.point)
            .or_default()
            .push((run_identity(r), r.outcome == Outcome::Pass));
        let s = by_point.entry(r.point).or_insert_with(|| PointSummary {
            point: r.point,
            values: r.values.clone(),
            runs: 0,
            passes: 0,
            fails: 0,
            errors: 0,
            distinct_runs: 0,
            distinct_passes: 0,
            interval: (0.0, 1.0),
            failure_kinds: BTreeMap::new(),
        });
        s.runs += 1;
        match r.outcome {
            Outcome::Pass => s.passes += 1,
            Outcome::Fail => s.fails += 1,
            Outcome::Error => {
                s.errors += 1;
                *s.failure_kinds.entry("error".to_string()).or_default() += 1;
            }
        }
        for kind in &r.failures {
            *s.failure_kinds.entry(kind.clone()).or_default() += 1;
        }
    }
    by_point
        .into_values()
        .map(|mut s| {
            let runs = identities.get(&s.point).map_or(&[][..], Vec::as_slice);
            (s.distinct_runs, s.distinct_passes) =
                distinct_runs(runs.iter().map(|(id, pass)| (id.as_str(), *pass)));
            s.interval = wilson_interval(s.distinct_passes, s.distinct_runs, WILSON_Z_95);
            s
        })
        .collect()
}
