//! A sweep directory kept as a journal, so that a sweep stopped early loses nothing.
//!
//! [`Journal::open`] writes `sweep.json` marked partial (`"partial": {"status": "running",
//! ...}`, with a fingerprint of the scenes) and the header of `runs.csv` before anything runs.
//! [`Journal::run`] then appends one line to `runs.csv` per finished run, in the order the
//! runs finish (one `write` each, so a run is on disk once its line is: a kill, even
//! `SIGKILL`, loses only the runs under way). When every run is done, or when a signal stops
//! it, it rewrites `runs.csv` in grid order and writes the summary, the plots and the manifest
//! ([`crate::write_outputs`]): a complete sweep's files are byte for byte those of a sweep
//! that wrote them only at the end (but for `wall_time_s`), and a stopped sweep's manifest
//! stays marked partial (`stopped by SIGTERM`, the runs done and the runs of the grid).
//!
//! Opened to resume, it first checks that the directory holds this sweep: the same scene
//! file, overrides, missions, grid, seeds, random-scene distribution and shard as its
//! `sweep.json`, and (while partial) the same scenes at every point. It keeps the rows of
//! `runs.csv` (a last line cut short by a kill is dropped) and runs only the missing
//! (point, seed) pairs.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};
use std::time::Duration;

use rayon::prelude::*;

use crate::exec::{RunRow, in_pool, run_one};
use crate::output::{RUNS_FILE, SUMMARY_FILE, parse_runs_csv, read, write, write_outputs};
use crate::output::{runs_csv, runs_csv_line};
use crate::stop::{Stop, signal_name};
use crate::summary::{MANIFEST_FILE, MANIFEST_FORMAT, Manifest, Partial};
use crate::{PLOT_PNG_FILE, PLOT_SVG_FILE, Plan, SweepError, SweepSpec};

/// How often the journal looks at the stop flag while no run finishes.
const POLL: Duration = Duration::from_millis(50);

/// A sweep directory, opened for a plan: [`Journal::run`] fills it.
#[derive(Debug)]
pub struct Journal {
    plan: Arc<Plan>,
    dir: PathBuf,
    /// The rows already in the directory (resumed), in grid order.
    rows: Vec<RunRow>,
    /// The scenes' fingerprint ([`Partial::scenes`]).
    scenes: String,
}

/// What [`Journal::run`] did.
#[derive(Debug)]
pub struct Finished {
    /// Every row in the directory, in grid order.
    pub rows: Vec<RunRow>,
    /// Rows that were there before (resumed).
    pub resumed: usize,
    /// The signal that stopped the sweep before every run was done; `None`: complete.
    pub stopped: Option<i32>,
    /// The manifest written (marked partial when stopped).
    pub manifest: Manifest,
    /// The files written.
    pub files: Vec<PathBuf>,
    /// Warnings of the writing (a PNG without text when no font was found).
    pub warnings: Vec<String>,
}

impl Journal {
    /// Opens `dir` for `plan`: with `resume`, checks that it holds this sweep and keeps its
    /// runs (nothing is written when it does not); then writes the partial manifest and
    /// `runs.csv`'s header and kept rows. The summary and plots of an earlier sweep in `dir`
    /// are removed: they are written again when the sweep stops.
    pub fn open(plan: &Plan, dir: &Path, resume: bool) -> Result<Journal, SweepError> {
        let scenes = scenes_fingerprint(plan);
        let rows = if resume {
            read_done(plan, dir, &scenes)?
        } else {
            Vec::new()
        };
        std::fs::create_dir_all(dir).map_err(|source| SweepError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        for stale in [SUMMARY_FILE, PLOT_SVG_FILE, PLOT_PNG_FILE] {
            let path = dir.join(stale);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(SweepError::Io { path, source: e });
                }
                _ => {}
            }
        }
        let journal = Journal {
            plan: Arc::new(plan.clone()),
            dir: dir.to_path_buf(),
            rows,
            scenes,
        };
        journal.write_manifest(&journal.manifest(journal.rows.len(), None))?;
        let runs = runs_csv(&plan.spec.params, &journal.rows)?;
        write(&dir.join(RUNS_FILE), runs.as_bytes())?;
        Ok(journal)
    }

    /// The runs already done (resumed from the directory).
    pub fn resumed(&self) -> usize {
        self.rows.len()
    }

    /// Runs the missing (point, seed) pairs on `jobs` threads, appending each finished run to
    /// `runs.csv` and calling `done` with it, until every run is done or `stop` is set. Then
    /// writes every file: complete, or marked partial with the signal. Runs under way when
    /// `stop` is set are abandoned (they finish on their thread, unrecorded, unless the
    /// process ends first); the others do not start.
    pub fn run(
        mut self,
        jobs: usize,
        stop: &Stop,
        done: &dyn Fn(&RunRow),
    ) -> Result<Finished, SweepError> {
        let resumed = self.rows.len();
        let have: BTreeSet<(usize, u64)> = self.rows.iter().map(|r| (r.point, r.seed)).collect();
        let seeds = self.plan.spec.seeds;
        let tasks: Vec<(usize, u64)> = (0..self.plan.points.len())
            .flat_map(|p| (0..seeds).map(move |seed| (p, seed)))
            .filter(|&(p, seed)| !have.contains(&(self.plan.points[p].index, seed)))
            .collect();
        let runs_path = self.dir.join(RUNS_FILE);
        let mut file = std::fs::OpenOptions::new()
            .append(true)
            .open(&runs_path)
            .map_err(|source| SweepError::Io {
                path: runs_path.clone(),
                source,
            })?;
        let (tx, rx) = mpsc::channel();
        let worker = {
            let plan = Arc::clone(&self.plan);
            let stop = stop.clone();
            std::thread::Builder::new()
                .name("sweep-runs".into())
                .spawn(move || {
                    in_pool(jobs, || {
                        tasks.par_iter().for_each_with(tx, |tx, &(p, seed)| {
                            if stop.signal().is_some() {
                                return;
                            }
                            let point = &plan.points[p];
                            let scene = plan.scene_for(point, seed);
                            let _ = tx.send(run_one(point.index, &point.values, &scene, seed));
                        });
                    })
                })
                .map_err(|e| SweepError::Threads {
                    jobs,
                    why: e.to_string(),
                })?
        };
        let mut rows = std::mem::take(&mut self.rows);
        let mut record = |row: RunRow| -> Result<(), SweepError> {
            file.write_all(runs_csv_line(&row)?.as_bytes())
                .and_then(|()| file.flush())
                .map_err(|source| SweepError::Io {
                    path: runs_path.clone(),
                    source,
                })?;
            done(&row);
            rows.push(row);
            Ok(())
        };
        let mut stopped = None;
        loop {
            if let Some(signal) = stop.signal() {
                stopped = Some(signal);
                break;
            }
            match rx.recv_timeout(POLL) {
                Ok(row) => record(row)?,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
        // Runs that finished while the stop was being noticed are done: keep them.
        while let Ok(row) = rx.try_recv() {
            record(row)?;
        }
        if stopped.is_none() {
            match worker.join() {
                Ok(result) => result?,
                Err(_) => {
                    return Err(SweepError::Threads {
                        jobs,
                        why: "the worker thread panicked".into(),
                    });
                }
            }
        }
        rows.sort_by_key(|r| (r.point, r.seed));
        let complete = rows.len() == self.plan.runs();
        let stopped = stopped.filter(|_| !complete);
        let manifest = if complete {
            Manifest::new(&self.plan.spec, self.plan.grid.len(), self.plan.shard)
        } else {
            let status = match stopped {
                Some(signal) => format!("stopped by {}", signal_name(signal)),
                None => "incomplete".to_string(),
            };
            self.manifest(rows.len(), Some(status))
        };
        let (files, warnings) = write_outputs(&self.dir, &manifest, &rows)?;
        Ok(Finished {
            rows,
            resumed,
            stopped,
            manifest,
            files,
            warnings,
        })
    }

    /// The partial manifest with `runs_done` runs and `status` (default `running`).
    fn manifest(&self, runs_done: usize, status: Option<String>) -> Manifest {
        let mut manifest = Manifest::new(&self.plan.spec, self.plan.grid.len(), self.plan.shard);
        manifest.partial = Some(Partial {
            status: status.unwrap_or_else(|| "running".into()),
            runs_done,
            runs: self.plan.runs(),
            scenes: self.scenes.clone(),
        });
        manifest
    }

    fn write_manifest(&self, manifest: &Manifest) -> Result<(), SweepError> {
        let path = self.dir.join(MANIFEST_FILE);
        let json = serde_json::to_string_pretty(manifest).map_err(|e| SweepError::Io {
            path: path.clone(),
            source: std::io::Error::other(e),
        })?;
        write(&path, (json + "\n").as_bytes())
    }
}

/// FNV-1a, 64 bits: a fingerprint that is the same on every machine and Rust version.
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The fingerprint of the scenes `plan` runs: the base scene and every point's (its JSON, or
/// why it is invalid), in order.
pub(crate) fn scenes_fingerprint(plan: &Plan) -> String {
    let mut hash = fnv1a(0xcbf2_9ce4_8422_2325, text(&plan.base).as_bytes());
    for point in &plan.points {
        hash = fnv1a(hash, &point.index.to_le_bytes());
        hash = match &point.scene {
            Ok(scene) => fnv1a(fnv1a(hash, b"ok"), text(scene).as_bytes()),
            Err(reason) => fnv1a(fnv1a(hash, b"invalid"), reason.as_bytes()),
        };
    }
    format!("{hash:016x}")
}

/// A scene as JSON (the scene's keys in order: the same text for the same scene).
fn text(scene: &scene::Scene) -> String {
    serde_json::to_string(scene).unwrap_or_else(|e| e.to_string())
}

/// The rows of `dir` to keep for `plan`, after checking that `dir` holds this sweep.
fn read_done(plan: &Plan, dir: &Path, scenes: &str) -> Result<Vec<RunRow>, SweepError> {
    let path = dir.join(MANIFEST_FILE);
    let refuse = |path: &Path, why: String| SweepError::Resume {
        path: path.to_path_buf(),
        why,
    };
    if !dir.is_dir() {
        return Err(refuse(dir, "no such directory".into()));
    }
    if !path.is_file() {
        return Err(refuse(
            dir,
            format!("no {MANIFEST_FILE}: not a sweep's directory"),
        ));
    }
    let manifest: Manifest = serde_json::from_str(&read(&path)?)
        .map_err(|e| refuse(&path, format!("not a sweep manifest: {e}")))?;
    if manifest.format != MANIFEST_FORMAT {
        return Err(refuse(
            &path,
            format!(
                "format {}, this sweep reads {MANIFEST_FORMAT}",
                manifest.format
            ),
        ));
    }
    if let Some(why) = difference(&manifest, plan) {
        return Err(refuse(&path, why));
    }
    if manifest
        .partial
        .as_ref()
        .is_some_and(|p| p.scenes != scenes)
    {
        return Err(refuse(
            &path,
            format!(
                "the scenes differ from the ones the sweep started with ({} or the files it \
                 reads changed)",
                plan.spec.scene.display()
            ),
        ));
    }
    let runs_path = dir.join(RUNS_FILE);
    let text = match std::fs::read_to_string(&runs_path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        other => other.map_err(|source| SweepError::Io {
            path: runs_path.clone(),
            source,
        })?,
    };
    // A line cut short by a kill (no line end yet) is a run to do again.
    let whole = text.rfind('\n').map_or("", |end| &text[..=end]);
    if whole.is_empty() {
        return Ok(Vec::new());
    }
    let mut rows =
        parse_runs_csv(whole, &plan.spec.params).map_err(|why| refuse(&runs_path, why))?;
    let values: BTreeMap<usize, &Vec<String>> =
        plan.points.iter().map(|p| (p.index, &p.values)).collect();
    let mut seen = BTreeSet::new();
    for r in &rows {
        let run = format!("point {} seed {}", r.point, r.seed);
        if r.seed >= plan.spec.seeds || !values.contains_key(&r.point) {
            return Err(refuse(
                &runs_path,
                format!("{run} is not a run of this sweep"),
            ));
        }
        if values.get(&r.point) != Some(&&r.values) {
            return Err(refuse(
                &runs_path,
                format!(
                    "{run} has values {}, the grid's differ",
                    r.values.join(", ")
                ),
            ));
        }
        if !seen.insert((r.point, r.seed)) {
            return Err(refuse(&runs_path, format!("{run} is there twice")));
        }
    }
    rows.sort_by_key(|r| (r.point, r.seed));
    Ok(rows)
}

/// The first way the sweep in `manifest` differs from `plan`'s, in words.
fn difference(manifest: &Manifest, plan: &Plan) -> Option<String> {
    let (was, now): (&SweepSpec, &SweepSpec) = (&manifest.spec, &plan.spec);
    let differ = |what: &str, was: String, now: String| {
        Some(format!(
            "{what} differs: the sweep was started with {was}, this one has {now}"
        ))
    };
    let list = |flag: &str, items: &[String]| {
        if items.is_empty() {
            format!("no {flag}")
        } else {
            items
                .iter()
                .map(|i| format!("{flag} {i}"))
                .collect::<Vec<_>>()
                .join(" ")
        }
    };
    let grid = |spec: &SweepSpec| {
        let params: Vec<String> = spec
            .params
            .iter()
            .map(|p| format!("{}={}", p.key, p.values.join(",")))
            .collect();
        list("--param", &params)
    };
    let shard =
        |s: Option<crate::Shard>| s.map_or("the whole grid".into(), |s| format!("--shard {s}"));
    if was.params != now.params || manifest.points != plan.grid.len() {
        differ("the grid", grid(was), grid(now))
    } else if was.seeds != now.seeds {
        let seeds = |n: u64| format!("{n} seed{}", if n == 1 { "" } else { "s" });
        differ("the seed count", seeds(was.seeds), seeds(now.seeds))
    } else if was.scene != now.scene {
        differ(
            "the scene",
            was.scene.display().to_string(),
            now.scene.display().to_string(),
        )
    } else if was.set != now.set {
        differ(
            "the scene's overrides",
            list("--set", &was.set),
            list("--set", &now.set),
        )
    } else if was.missions != now.missions {
        differ(
            "the mission list",
            list("--mission", &was.missions),
            list("--mission", &now.missions),
        )
    } else if was.random != now.random {
        let random = |r: &Option<String>, other: &Option<String>| match (r, other) {
            (None, _) => "no --random-scenes".to_string(),
            (Some(_), None) => "--random-scenes".to_string(),
            (Some(text), Some(_)) => format!("a --random-spec of {} bytes", text.len()),
        };
        differ(
            "the random-scene distribution",
            random(&was.random, &now.random),
            random(&now.random, &was.random),
        )
    } else if manifest.shard != plan.shard {
        differ("the shard", shard(manifest.shard), shard(plan.shard))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Param, plan};

    /// A sweep whose points are invalid scenes: error rows, made without simulating.
    fn spec(values: &str) -> SweepSpec {
        SweepSpec {
            scene: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml"),
            set: Vec::new(),
            missions: Vec::new(),
            params: vec![Param::parse(&format!("physics.dt_s={values}")).expect("a --param")],
            seeds: 2,
            random: None,
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir()
            .join(format!("sweep-journal-{}", std::process::id()))
            .join(name);
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn manifest(dir: &Path) -> Manifest {
        serde_json::from_str(&read(&dir.join(MANIFEST_FILE)).expect("sweep.json"))
            .expect("a manifest")
    }

    #[test]
    fn a_stop_before_any_run_writes_an_empty_partial_sweep_that_resumes() {
        let dir = scratch("stopped");
        let plan = plan(&spec("0.5,0.6"), None).expect("plans");
        let stop = Stop::new();
        stop.request(crate::SIGINT);
        let journal = Journal::open(&plan, &dir, false).expect("opens");
        let partial = manifest(&dir).partial.expect("partial while running");
        assert_eq!((partial.status.as_str(), partial.runs_done), ("running", 0));
        let done = journal.run(1, &stop, &|_| {}).expect("runs");
        assert_eq!((done.stopped, done.rows.len()), (Some(crate::SIGINT), 0));
        let partial = manifest(&dir).partial.expect("partial");
        assert_eq!(partial.status, "stopped by SIGINT");
        assert_eq!((partial.runs_done, partial.runs), (0, 4));
        for file in [RUNS_FILE, SUMMARY_FILE, PLOT_SVG_FILE, PLOT_PNG_FILE] {
            assert!(dir.join(file).is_file(), "no {file}");
        }
        let merged = crate::merge(std::slice::from_ref(&dir))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            merged.contains("is a partial sweep (stopped by SIGINT: 0 of 4 runs)"),
            "{merged}"
        );

        let journal = Journal::open(&plan, &dir, true).expect("resumes");
        assert_eq!(journal.resumed(), 0);
        let done = journal.run(2, &Stop::new(), &|_| {}).expect("runs");
        assert_eq!((done.stopped, done.rows.len()), (None, 4));
        assert_eq!(manifest(&dir).partial, None);
        let seeds: Vec<(usize, u64)> = done.rows.iter().map(|r| (r.point, r.seed)).collect();
        assert_eq!(seeds, [(0, 0), (0, 1), (1, 0), (1, 1)]);
    }

    #[test]
    fn resume_keeps_the_rows_and_refuses_other_scenes_or_rows() {
        let dir = scratch("refused");
        let plan = plan(&spec("0.5,0.6"), None).expect("plans");
        Journal::open(&plan, &dir, false)
            .and_then(|j| j.run(1, &Stop::new(), &|_| {}))
            .expect("runs");
        let complete = read(&dir.join(RUNS_FILE)).expect("runs.csv");
        // Killed after two rows, the third cut short: the first two are kept.
        let mut lines: Vec<&str> = complete.lines().collect();
        let cut = format!(
            "{}\n{}\n{}\n{}",
            lines[0],
            lines[1],
            lines[2],
            &lines[3][..5]
        );
        write(&dir.join(RUNS_FILE), cut.as_bytes()).expect("writes");
        let mut m = manifest(&dir);
        m.partial = Some(Partial {
            status: "running".into(),
            runs_done: 2,
            runs: 4,
            scenes: scenes_fingerprint(&plan),
        });
        let json = serde_json::to_string_pretty(&m).expect("JSON") + "\n";
        write(&dir.join(MANIFEST_FILE), json.as_bytes()).expect("writes");
        let journal = Journal::open(&plan, &dir, true).expect("resumes");
        assert_eq!(journal.resumed(), 2);
        journal.run(1, &Stop::new(), &|_| {}).expect("runs");
        let resumed = read(&dir.join(RUNS_FILE)).expect("runs.csv");
        assert_eq!(resumed.lines().count(), complete.lines().count());

        // Another scene at the points (the fingerprint of another sweep).
        m.partial = Some(Partial {
            status: "stopped by SIGTERM".into(),
            runs_done: 4,
            runs: 4,
            scenes: "0000000000000000".into(),
        });
        let json = serde_json::to_string_pretty(&m).expect("JSON") + "\n";
        write(&dir.join(MANIFEST_FILE), json.as_bytes()).expect("writes");
        let err = Journal::open(&plan, &dir, true)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.to_string().contains("cannot resume: the scenes differ"),
            "{err}"
        );

        // A row twice.
        m.partial = None;
        let json = serde_json::to_string_pretty(&m).expect("JSON") + "\n";
        write(&dir.join(MANIFEST_FILE), json.as_bytes()).expect("writes");
        lines.push(lines[1]);
        write(&dir.join(RUNS_FILE), (lines.join("\n") + "\n").as_bytes()).expect("writes");
        let err = Journal::open(&plan, &dir, true)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.to_string().contains("point 0 seed 0 is there twice"),
            "{err}"
        );
    }
}
