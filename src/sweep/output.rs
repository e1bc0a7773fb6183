//! The sweep's files: `runs.csv`, `summary.csv`, the plots and the manifest `sweep.json`, and
//! the merge of shard outputs. Every file but the `wall_time_s` column of `runs.csv` depends
//! only on the runs' results, so the same sweep writes the same bytes whatever the job count
//! or sharding.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::csv::{csv_line, parse_csv};
use super::exec::{Outcome, RunRow};
use super::plot::{PLOT_PNG_FILE, PLOT_SVG_FILE, plot_png, plot_svg};
use super::stats::{WILSON_Z_95, distinct_runs, wilson_interval};
use super::values::{Grid, Param, Shard};
use super::{SweepError, SweepSpec};

/// One row per run.
pub const RUNS_FILE: &str = "runs.csv";
/// One row per grid point.
pub const SUMMARY_FILE: &str = "summary.csv";
/// What the sweep was: read by `merge`.
pub const MANIFEST_FILE: &str = "sweep.json";
/// The manifest's format version.
const MANIFEST_FORMAT: u32 = 1;

/// The columns of `runs.csv` after the parameters' and before `wall_time_s`.
const RUN_COLUMNS: [&str; 9] = [
    "seed",
    "verdict",
    "failures",
    "worst_xy_error_mm",
    "worst_z_error_mm",
    "sim_time_s",
    "steps",
    "state_hash",
    "detail",
];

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
}

impl Manifest {
    /// The manifest of a run of `spec` over `shard`.
    pub fn new(spec: &SweepSpec, points: usize, shard: Option<Shard>) -> Manifest {
        Manifest {
            format: MANIFEST_FORMAT,
            spec: spec.clone(),
            points,
            shard,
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

fn opt_fixed(x: Option<f64>, decimals: usize) -> String {
    x.map(|x| format!("{x:.decimals$}")).unwrap_or_default()
}

fn header(params: &[Param], after: &[&str]) -> Vec<String> {
    let mut h = vec!["point".to_string()];
    h.extend(params.iter().map(|p| p.key.clone()));
    h.extend(after.iter().map(|s| s.to_string()));
    h
}

/// `runs.csv`: a header and one row per run, in the order given.
pub fn runs_csv(params: &[Param], rows: &[RunRow]) -> String {
    let mut columns: Vec<&str> = RUN_COLUMNS.to_vec();
    columns.push("wall_time_s");
    let mut out = csv_line(&header(params, &columns));
    for r in rows {
        let mut fields = vec![r.point.to_string()];
        fields.extend(r.values.iter().cloned());
        fields.extend([
            r.seed.to_string(),
            r.outcome.as_str().to_string(),
            r.failures.join(" "),
            opt_fixed(r.worst_xy_error_mm, 3),
            opt_fixed(r.worst_z_error_mm, 3),
            opt_fixed(r.sim_time_s, 3),
            r.steps.map(|s| s.to_string()).unwrap_or_default(),
            r.state_hash.clone(),
            r.detail.clone(),
            format!("{:.3}", r.wall_time_s),
        ]);
        out.push_str(&csv_line(&fields));
    }
    out
}

/// Reads back a `runs.csv` written by [`runs_csv`] for `params`.
pub fn parse_runs_csv(text: &str, params: &[Param]) -> Result<Vec<RunRow>, String> {
    let records = parse_csv(text)?;
    let mut columns: Vec<&str> = RUN_COLUMNS.to_vec();
    columns.push("wall_time_s");
    let expected = header(params, &columns);
    let Some((head, body)) = records.split_first() else {
        return Err("empty file".into());
    };
    if head != &expected {
        return Err(format!(
            "unexpected header `{}`, expected `{}`",
            head.join(","),
            expected.join(",")
        ));
    }
    let k = params.len();
    body.iter()
        .enumerate()
        .map(|(i, f)| {
            let line = i + 2;
            if f.len() != expected.len() {
                return Err(format!(
                    "line {line}: {} fields, expected {}",
                    f.len(),
                    expected.len()
                ));
            }
            let num = |s: &str, what: &str| -> Result<Option<f64>, String> {
                if s.is_empty() {
                    return Ok(None);
                }
                s.parse()
                    .map(Some)
                    .map_err(|_| format!("line {line}: {what} `{s}` is not a number"))
            };
            let int = |s: &str, what: &str| -> Result<u64, String> {
                s.parse()
                    .map_err(|_| format!("line {line}: {what} `{s}` is not a whole number"))
            };
            let outcome = Outcome::from_name(&f[k + 2])
                .ok_or_else(|| format!("line {line}: unknown verdict `{}`", f[k + 2]))?;
            Ok(RunRow {
                point: usize::try_from(int(&f[0], "point")?)
                    .map_err(|_| format!("line {line}: point out of range"))?,
                values: f[1..=k].to_vec(),
                seed: int(&f[k + 1], "seed")?,
                outcome,
                failures: f[k + 3].split_whitespace().map(str::to_string).collect(),
                worst_xy_error_mm: num(&f[k + 4], "worst_xy_error_mm")?,
                worst_z_error_mm: num(&f[k + 5], "worst_z_error_mm")?,
                sim_time_s: num(&f[k + 6], "sim_time_s")?,
                steps: if f[k + 7].is_empty() {
                    None
                } else {
                    Some(int(&f[k + 7], "steps")?)
                },
                state_hash: f[k + 8].clone(),
                detail: f[k + 9].clone(),
                wall_time_s: num(&f[k + 10], "wall_time_s")?.unwrap_or(0.0),
            })
        })
        .collect()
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

/// `summary.csv`: a header and one row per point; `wilson_low` and `wilson_high` are over the
/// `distinct_runs` (the last column).
pub fn summary_csv(params: &[Param], summaries: &[PointSummary]) -> String {
    let mut out = csv_line(&header(
        params,
        &[
            "runs",
            "passes",
            "fails",
            "errors",
            "success_rate",
            "wilson_low",
            "wilson_high",
            "failures",
            "distinct_runs",
        ],
    ));
    for s in summaries {
        let mut fields = vec![s.point.to_string()];
        fields.extend(s.values.iter().cloned());
        fields.extend([
            s.runs.to_string(),
            s.passes.to_string(),
            s.fails.to_string(),
            s.errors.to_string(),
            format!("{:.4}", s.success_rate()),
            format!("{:.4}", s.interval.0),
            format!("{:.4}", s.interval.1),
            s.failure_kinds_text(),
            s.distinct_runs.to_string(),
        ]);
        out.push_str(&csv_line(&fields));
    }
    out
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    std::fs::write(path, bytes).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `sweep.json`, `runs.csv`, `summary.csv`, `success.svg` and `success.png` into `dir`
/// (created if needed) and returns the files written and any warnings (a PNG without text
/// when no font was found).
pub fn write_outputs(
    dir: &Path,
    manifest: &Manifest,
    rows: &[RunRow],
) -> Result<(Vec<PathBuf>, Vec<String>), SweepError> {
    std::fs::create_dir_all(dir).map_err(|source| SweepError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let params = &manifest.spec.params;
    let summaries = summarize(rows);
    let mut files = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), SweepError> {
        let path = dir.join(name);
        write(&path, bytes)?;
        files.push(path);
        Ok(())
    };
    let json = serde_json::to_string_pretty(manifest).map_err(|e| SweepError::Io {
        path: dir.join(MANIFEST_FILE),
        source: std::io::Error::other(e),
    })?;
    put(MANIFEST_FILE, (json + "\n").as_bytes())?;
    put(RUNS_FILE, runs_csv(params, rows).as_bytes())?;
    put(SUMMARY_FILE, summary_csv(params, &summaries).as_bytes())?;
    let svg = plot_svg(manifest, &summaries).map_err(|why| SweepError::Plot {
        path: dir.join(PLOT_SVG_FILE),
        why,
    })?;
    put(PLOT_SVG_FILE, svg.as_bytes())?;
    let (png, warnings) = plot_png(manifest, &summaries).map_err(|why| SweepError::Plot {
        path: dir.join(PLOT_PNG_FILE),
        why,
    })?;
    put(PLOT_PNG_FILE, &png)?;
    Ok((files, warnings))
}

fn read(path: &Path) -> Result<String, SweepError> {
    std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads the shard outputs in `dirs` (each written by a `--shard I/N` sweep) and returns the
/// manifest and rows of the whole grid, rows in grid order, as one unsharded sweep would have
/// written them. Fails unless the shards are of the same sweep and are exactly 1..=N.
pub fn merge(dirs: &[PathBuf]) -> Result<(Manifest, Vec<RunRow>), SweepError> {
    let bad = |why: String| SweepError::Merge(why);
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut seen: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut rows: Vec<RunRow> = Vec::new();
    for dir in dirs {
        let path = dir.join(MANIFEST_FILE);
        let manifest: Manifest = serde_json::from_str(&read(&path)?)
            .map_err(|e| bad(format!("{}: not a sweep manifest: {e}", path.display())))?;
        if manifest.format != MANIFEST_FORMAT {
            return Err(bad(format!(
                "{}: format {}, this sweep reads {MANIFEST_FORMAT}",
                path.display(),
                manifest.format
            )));
        }
        let shard = match manifest.shard {
            Some(s) => s,
            None if dirs.len() == 1 => Shard { index: 1, count: 1 },
            None => {
                return Err(bad(format!(
                    "{} is a whole sweep, not a shard",
                    dir.display()
                )));
            }
        };
        if let Some((first_dir, m)) = &first {
            let count = m.shard.map_or(1, |s| s.count);
            if m.spec != manifest.spec || m.points != manifest.points {
                return Err(bad(format!(
                    "{} and {} are different sweeps (their sweep.json differ)",
                    first_dir.display(),
                    dir.display()
                )));
            }
            if count != shard.count {
                return Err(bad(format!(
                    "{} is a shard of {} and {} of {}",
                    first_dir.display(),
                    count,
                    dir.display(),
                    shard.count
                )));
            }
        } else {
            first = Some((dir.clone(), manifest.clone()));
        }
        if let Some(other) = seen.insert(shard.index, dir.clone()) {
            return Err(bad(format!(
                "{} and {} are both shard {shard}",
                other.display(),
                dir.display()
            )));
        }
        let runs_path = dir.join(RUNS_FILE);
        let shard_rows = parse_runs_csv(&read(&runs_path)?, &manifest.spec.params)
            .map_err(|why| bad(format!("{}: {why}", runs_path.display())))?;
        if let Some(r) = shard_rows.iter().find(|r| !shard.contains(r.point)) {
            return Err(bad(format!(
                "{}: point {} is not in shard {shard}",
                runs_path.display(),
                r.point
            )));
        }
        rows.extend(shard_rows);
    }
    let Some((_, manifest)) = first else {
        return Err(bad("no directories to merge".into()));
    };
    let count = manifest.shard.map_or(1, |s| s.count);
    let missing: Vec<String> = (1..=count)
        .filter(|i| !seen.contains_key(i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(bad(format!("missing shards {}", missing.join(", "))));
    }
    rows.sort_by_key(|r| (r.point, r.seed));
    let grid = Grid::new(manifest.spec.params.clone())?;
    let expected = manifest.points.saturating_mul(manifest.spec.seeds as usize);
    if grid.len() != manifest.points {
        return Err(bad(format!(
            "the manifest says {} points, its parameters give {}",
            manifest.points,
            grid.len()
        )));
    }
    for (i, r) in rows.iter().enumerate() {
        let want = (
            i / manifest.spec.seeds.max(1) as usize,
            (i as u64) % manifest.spec.seeds.max(1),
        );
        if (r.point, r.seed) != want || r.values != grid.values(r.point) {
            return Err(bad(format!(
                "the runs are not the whole grid: at run {i} expected point {} seed {}, found point {} seed {}",
                want.0, want.1, r.point, r.seed
            )));
        }
    }
    if rows.len() != expected {
        return Err(bad(format!("{} runs, the grid has {expected}", rows.len())));
    }
    Ok((
        Manifest {
            shard: None,
            ..manifest
        },
        rows,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(point: usize, seed: u64, outcome: Outcome) -> RunRow {
        RunRow {
            point,
            values: vec![format!("{point}"), "[1,2]".to_string()],
            seed,
            outcome,
            failures: if outcome == Outcome::Fail {
                vec!["slip".to_string(), "disturbed".to_string()]
            } else {
                Vec::new()
            },
            detail: if outcome == Outcome::Error {
                "invalid scene: x: \"bad\", really".to_string()
            } else {
                String::new()
            },
            worst_xy_error_mm: (outcome != Outcome::Error).then_some(0.5),
            worst_z_error_mm: (outcome != Outcome::Error).then_some(0.071),
            sim_time_s: (outcome != Outcome::Error).then_some(47.5),
            steps: (outcome != Outcome::Error).then_some(11400),
            state_hash: "00ff".to_string(),
            wall_time_s: 0.75,
        }
    }

    fn params() -> Vec<Param> {
        vec![
            Param::parse("gripper.force_n=0,1").expect("valid"),
            Param::parse("cubes.red.position_m=[1,2]").expect("valid"),
        ]
    }

    #[test]
    fn runs_csv_round_trips() {
        let rows = vec![
            row(0, 0, Outcome::Pass),
            row(0, 1, Outcome::Fail),
            row(1, 0, Outcome::Error),
        ];
        let text = runs_csv(&params(), &rows);
        assert!(text.starts_with(
            "point,gripper.force_n,cubes.red.position_m,seed,verdict,failures,worst_xy_error_mm,"
        ));
        assert!(text.contains(
            "\n0,0,\"[1,2]\",1,fail,slip disturbed,0.500,0.071,47.500,11400,00ff,,0.750\n"
        ));
        let back = parse_runs_csv(&text, &params()).expect("parses");
        assert_eq!(back, rows);
        assert_eq!(runs_csv(&params(), &back), text);
        assert!(parse_runs_csv(&text, &params()[..1]).is_err());
    }

    #[test]
    fn summaries_count_and_bound_each_point() {
        let rows = vec![
            row(0, 0, Outcome::Pass),
            row(0, 1, Outcome::Fail),
            row(1, 0, Outcome::Error),
            row(1, 1, Outcome::Pass),
        ];
        let s = summarize(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[0].runs, s[0].passes, s[0].fails, s[0].errors),
            (2, 1, 1, 0)
        );
        assert_eq!(s[0].failure_kinds_text(), "disturbed=1 slip=1");
        assert_eq!((s[1].passes, s[1].errors), (1, 1));
        assert_eq!(s[1].failure_kinds_text(), "error=1");
        // Every test row has the state hash 00ff: a pass and a fail of it are two runs.
        assert_eq!(s[0].interval, wilson_interval(1, 2, WILSON_Z_95));
        assert_eq!((s[0].distinct_runs, s[0].distinct_passes), (2, 1));
        let text = summary_csv(&params(), &s);
        assert!(
            text.contains("\n0,0,\"[1,2]\",2,1,1,0,0.5000,0.0945,0.9055,disturbed=1 slip=1,2\n"),
            "{text}"
        );
    }

    #[test]
    fn identical_runs_are_one_sample_of_the_interval() {
        // Three seeds of a scene without [perturb]: one run, repeated.
        let mut rows: Vec<RunRow> = (0..3).map(|seed| row(0, seed, Outcome::Pass)).collect();
        let s = summarize(&rows);
        assert_eq!((s[0].runs, s[0].passes, s[0].distinct_runs), (3, 3, 1));
        assert_eq!(s[0].interval, wilson_interval(1, 1, WILSON_Z_95));
        assert!(s[0].interval.0 < 0.25, "{:?}", s[0].interval);
        assert_eq!(s[0].success_rate(), 1.0);
        // Three different runs: three samples.
        for (seed, r) in rows.iter_mut().enumerate() {
            r.state_hash = format!("{seed:016x}");
        }
        let s = summarize(&rows);
        assert_eq!(s[0].distinct_runs, 3);
        assert_eq!(s[0].interval, wilson_interval(3, 3, WILSON_Z_95));
        // Runs that could not run for the same reason are one; for another reason, two.
        let mut errors: Vec<RunRow> = (0..2).map(|seed| row(0, seed, Outcome::Error)).collect();
        errors[0].state_hash.clear();
        errors[1].state_hash.clear();
        assert_eq!(summarize(&errors)[0].distinct_runs, 1);
        errors[1].detail = "another reason".into();
        assert_eq!(summarize(&errors)[0].distinct_runs, 2);
        let text = summary_csv(&params(), &summarize(&rows[..1]));
        assert!(
            text.lines()
                .next()
                .is_some_and(|h| h.ends_with(",failures,distinct_runs")),
            "{text}"
        );
    }
}
