//! The sweep's files: `runs.csv`, `summary.csv`, the plots and the manifest `sweep.json`, and
//! the merge of shard outputs. Every file but the `wall_time_s` column of `runs.csv` depends
//! only on the runs' results, so the same sweep writes the same bytes whatever the job count
//! or sharding.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::SweepError;
use crate::csv::{reader, write_csv};
use crate::exec::{Outcome, RunRow};
use crate::plot::{PLOT_PNG_FILE, PLOT_SVG_FILE, plot_png, plot_svg};
use crate::summary::{MANIFEST_FILE, MANIFEST_FORMAT, Manifest, PointSummary, summarize};
use crate::values::{Grid, Param, Shard};

/// One row per run.
pub const RUNS_FILE: &str = "runs.csv";
/// One row per grid point.
pub const SUMMARY_FILE: &str = "summary.csv";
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

fn opt_fixed(x: Option<f64>, decimals: usize) -> String {
    x.map(|x| format!("{x:.decimals$}")).unwrap_or_default()
}

fn header(params: &[Param], after: &[&str]) -> Vec<String> {
    let mut h = vec!["point".to_string()];
    h.extend(params.iter().map(|p| p.key.clone()));
    h.extend(after.iter().map(|s| s.to_string()));
    h
}

/// Every column of `runs.csv` after the parameters'.
fn run_columns() -> Vec<&'static str> {
    let mut columns: Vec<&str> = RUN_COLUMNS.to_vec();
    columns.push("wall_time_s");
    columns
}

/// `runs.csv`: a header and one row per run, in the order given.
pub fn runs_csv(params: &[Param], rows: &[RunRow]) -> Result<String, SweepError> {
    let head = header(params, &run_columns());
    write_csv(
        RUNS_FILE,
        std::iter::once(head).chain(rows.iter().map(run_fields)),
    )
}

/// One row of `runs.csv`, with its line end: what a running sweep appends as a run finishes
/// (the header and the rows' lines, one after the other, are [`runs_csv`]'s text).
pub(crate) fn runs_csv_line(row: &RunRow) -> Result<String, SweepError> {
    write_csv(RUNS_FILE, [run_fields(row)])
}

fn run_fields(r: &RunRow) -> Vec<String> {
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
    fields
}

/// A row of `runs.csv` without the parameters' values, read by column name.
#[derive(Deserialize)]
struct RunColumns {
    point: usize,
    seed: u64,
    verdict: String,
    failures: String,
    worst_xy_error_mm: Option<f64>,
    worst_z_error_mm: Option<f64>,
    sim_time_s: Option<f64>,
    steps: Option<u64>,
    state_hash: String,
    detail: String,
    wall_time_s: Option<f64>,
}

/// `column: why` for a field that does not read as its column's type.
fn field_error(e: &csv::Error, names: &csv::StringRecord) -> String {
    match e.kind() {
        csv::ErrorKind::Deserialize { err, .. } => {
            let column = err
                .field()
                .and_then(|i| names.get(usize::try_from(i).ok()?))
                .unwrap_or("a column");
            format!("{column}: {}", err.kind())
        }
        _ => e.to_string(),
    }
}

/// Reads back a `runs.csv` written by [`runs_csv`] for `params`.
pub fn parse_runs_csv(text: &str, params: &[Param]) -> Result<Vec<RunRow>, String> {
    let expected = header(params, &run_columns());
    let mut records = reader(text).into_records();
    let head = match records.next() {
        None => return Err("empty file".into()),
        Some(head) => head.map_err(|e| e.to_string())?,
    };
    if !head.iter().eq(expected.iter().map(String::as_str)) {
        return Err(format!(
            "unexpected header `{}`, expected `{}`",
            head.iter().collect::<Vec<_>>().join(","),
            expected.join(",")
        ));
    }
    let k = params.len();
    // The row without the parameters' values: `point` and the fixed columns.
    let without_values = |record: &csv::StringRecord| -> csv::StringRecord {
        record
            .iter()
            .take(1)
            .chain(record.iter().skip(k + 1))
            .collect()
    };
    let names = without_values(&head);
    records
        .map(|record| {
            let record = record.map_err(|e| e.to_string())?;
            let line = record.position().map_or(0, |p| p.line());
            if record.len() != expected.len() {
                return Err(format!(
                    "line {line}: {} fields, expected {}",
                    record.len(),
                    expected.len()
                ));
            }
            let row: RunColumns = without_values(&record)
                .deserialize(Some(&names))
                .map_err(|e| format!("line {line}: {}", field_error(&e, &names)))?;
            let outcome = Outcome::from_name(&row.verdict)
                .ok_or_else(|| format!("line {line}: unknown verdict `{}`", row.verdict))?;
            Ok(RunRow {
                point: row.point,
                values: record.iter().skip(1).take(k).map(str::to_string).collect(),
                seed: row.seed,
                outcome,
                failures: row
                    .failures
                    .split_whitespace()
                    .map(str::to_string)
                    .collect(),
                worst_xy_error_mm: row.worst_xy_error_mm,
                worst_z_error_mm: row.worst_z_error_mm,
                sim_time_s: row.sim_time_s,
                steps: row.steps,
                state_hash: row.state_hash,
                detail: row.detail,
                wall_time_s: row.wall_time_s.unwrap_or(0.0),
            })
        })
        .collect()
}

/// `summary.csv`: a header and one row per point; `wilson_low` and `wilson_high` are over the
/// `distinct_runs` (the last column).
pub fn summary_csv(params: &[Param], summaries: &[PointSummary]) -> Result<String, SweepError> {
    let head = header(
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
    );
    let body = summaries.iter().map(|s| {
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
        fields
    });
    write_csv(SUMMARY_FILE, std::iter::once(head).chain(body))
}

/// Writes `bytes` to `path` whole or not at all: into `path` with `.part` added, renamed
/// over `path` once written, so a kill while writing leaves the old file.
pub(crate) fn write(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let mut part = path.as_os_str().to_owned();
    part.push(".part");
    let part = PathBuf::from(part);
    std::fs::write(&part, bytes)
        .and_then(|()| std::fs::rename(&part, path))
        .map_err(|source| SweepError::Io {
            path: path.to_path_buf(),
            source,
        })
}

/// Writes `sweep.json`, `runs.csv`, `summary.csv`, `success.svg` and `success.png` into `dir`
/// (created if needed) and returns the files written and any warnings (a PNG without text
/// when no font was found). The manifest is written last (though listed first): a directory
/// whose manifest says complete has every other file.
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
    put(RUNS_FILE, runs_csv(params, rows)?.as_bytes())?;
    put(SUMMARY_FILE, summary_csv(params, &summaries)?.as_bytes())?;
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
    let path = dir.join(MANIFEST_FILE);
    write(&path, (json + "\n").as_bytes())?;
    files.insert(0, path);
    Ok((files, warnings))
}

pub(crate) fn read(path: &Path) -> Result<String, SweepError> {
    std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A shard that is not complete cannot be merged.
fn refuse_partial(dir: &Path, manifest: &Manifest) -> Result<(), SweepError> {
    match &manifest.partial {
        None => Ok(()),
        Some(p) => Err(SweepError::Merge(format!(
            "{} is a partial sweep ({}: {} of {} runs): finish it with `sweep --resume`",
            dir.display(),
            p.status,
            p.runs_done,
            p.runs
        ))),
    }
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
        refuse_partial(dir, &manifest)?;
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
    use crate::stats::{WILSON_Z_95, wilson_interval};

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
        let text = runs_csv(&params(), &rows).expect("writes");
        assert!(text.starts_with(
            "point,gripper.force_n,cubes.red.position_m,seed,verdict,failures,worst_xy_error_mm,"
        ));
        assert!(text.contains(
            "\n0,0,\"[1,2]\",1,fail,slip disturbed,0.500,0.071,47.500,11400,00ff,,0.750\n"
        ));
        let back = parse_runs_csv(&text, &params()).expect("parses");
        assert_eq!(back, rows);
        assert_eq!(runs_csv(&params(), &back).expect("writes"), text);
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
        let text = summary_csv(&params(), &s).expect("writes");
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
        let text = summary_csv(&params(), &summarize(&rows[..1])).expect("writes");
        assert!(
            text.lines()
                .next()
                .is_some_and(|h| h.ends_with(",failures,distinct_runs")),
            "{text}"
        );
    }
}
