//! Running a plan: every (point, seed) an independent run of `run_scene`, in parallel.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use rayon::prelude::*;
use runner::Verdict;
use scene::ValidScene;

use super::{Plan, SweepError};
use cellrun::{RunReport, run_scene};

/// How one run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every mission passed.
    Pass,
    /// The run happened and some mission failed.
    Fail,
    /// The run could not happen: the scene is invalid at this point, the simulation failed,
    /// or the run panicked.
    Error,
}

impl Outcome {
    /// The name written in `runs.csv`: `pass`, `fail`, `error`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Pass => "pass",
            Self::Fail => "fail",
            Self::Error => "error",
        }
    }

    /// The outcome named `name` ([`Outcome::as_str`]).
    pub fn from_name(name: &str) -> Option<Outcome> {
        match name {
            "pass" => Some(Self::Pass),
            "fail" => Some(Self::Fail),
            "error" => Some(Self::Error),
            _ => None,
        }
    }
}

/// One run of a sweep: a row of `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The grid point (0-based, grid order).
    pub point: usize,
    /// The point's parameter values (TOML text), in parameter order.
    pub values: Vec<String>,
    /// The seed (`k` for the point's `k`-th run).
    pub seed: u64,
    /// Pass, fail or error.
    pub outcome: Outcome,
    /// The failure kinds of every mission, in mission and time order (`slip`, `drop`, ...).
    pub failures: Vec<String>,
    /// The first failure in words (`segregation: red: ...`), or the error's message.
    pub detail: String,
    /// The largest horizontal placement error of any cube of any mission, mm (none: error).
    pub worst_xy_error_mm: Option<f64>,
    /// The largest vertical placement error (absolute) of any cube of any mission, mm.
    pub worst_z_error_mm: Option<f64>,
    /// Simulated time over the run's missions, s.
    pub sim_time_s: Option<f64>,
    /// Physics steps over the run's missions.
    pub steps: Option<u64>,
    /// The run's final-state hash (equal for equal runs), hex.
    pub state_hash: String,
    /// Wall-clock time of the run, s: the only field that differs between identical sweeps.
    pub wall_time_s: f64,
}

impl RunRow {
    /// The row of a run that could not happen.
    fn error(point: usize, values: &[String], seed: u64, message: String, wall_s: f64) -> RunRow {
        RunRow {
            point,
            values: values.to_vec(),
            seed,
            outcome: Outcome::Error,
            failures: Vec::new(),
            detail: message.replace(['\n', '\r'], " "),
            worst_xy_error_mm: None,
            worst_z_error_mm: None,
            sim_time_s: None,
            steps: None,
            state_hash: String::new(),
            wall_time_s: wall_s,
        }
    }

    /// The row of a run that happened.
    fn from_report(point: usize, values: &[String], seed: u64, report: &RunReport) -> RunRow {
        let failures = report
            .failure_kinds()
            .iter()
            .map(|k| k.as_str().to_string())
            .collect();
        let detail = report
            .missions
            .iter()
            .find_map(|m| {
                m.failures.first().map(|f| {
                    let cube = f
                        .cube
                        .as_deref()
                        .map(|c| format!("{c}: "))
                        .unwrap_or_default();
                    format!(
                        "{}: {cube}{} at {:.2} s: {}",
                        m.name, f.kind, f.time_s, f.detail
                    )
                })
            })
            .unwrap_or_default()
            .replace(['\n', '\r'], " ");
        let cubes = || report.missions.iter().flat_map(|m| m.cubes.iter());
        RunRow {
            point,
            values: values.to_vec(),
            seed,
            outcome: match report.verdict {
                Verdict::Pass => Outcome::Pass,
                Verdict::Fail => Outcome::Fail,
            },
            failures,
            detail,
            worst_xy_error_mm: Some(cubes().map(|c| c.error_xy_m * 1e3).fold(0.0, f64::max)),
            worst_z_error_mm: Some(cubes().map(|c| c.error_z_m.abs() * 1e3).fold(0.0, f64::max)),
            sim_time_s: Some(report.sim_time_s),
            steps: Some(report.steps),
            state_hash: report.state_hash.clone(),
            wall_time_s: report.wall_time_s,
        }
    }
}

/// Runs `scene` (or records why it cannot run) with `seed`: never fails and never panics. A
/// [`cellrun::RunError`] or a panic inside the simulation becomes an `error` row.
pub fn run_one(
    point: usize,
    values: &[String],
    scene: &Result<ValidScene, String>,
    seed: u64,
) -> RunRow {
    let wall = Instant::now();
    let scene = match scene {
        Ok(scene) => scene,
        Err(reason) => {
            return RunRow::error(
                point,
                values,
                seed,
                format!("invalid scene: {reason}"),
                wall.elapsed().as_secs_f64(),
            );
        }
    };
    match catch_unwind(AssertUnwindSafe(|| run_scene(scene, seed))) {
        Ok(Ok(report)) => RunRow::from_report(point, values, seed, &report),
        Ok(Err(e)) => RunRow::error(
            point,
            values,
            seed,
            e.to_string(),
            wall.elapsed().as_secs_f64(),
        ),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            RunRow::error(
                point,
                values,
                seed,
                format!("the simulation panicked: {what}"),
                wall.elapsed().as_secs_f64(),
            )
        }
    }
}

/// Runs every (point, seed) of `plan` on `jobs` threads, calling `done` after each run (from
/// the worker threads, in completion order), and returns the rows in grid order, seeds
/// ascending within a point, whatever `jobs` is.
pub fn run_plan(
    plan: &Plan,
    jobs: usize,
    done: &(dyn Fn(&RunRow) + Sync),
) -> Result<Vec<RunRow>, SweepError> {
    let tasks: Vec<(usize, u64)> = (0..plan.points.len())
        .flat_map(|p| (0..plan.spec.seeds).map(move |seed| (p, seed)))
        .collect();
    in_pool(jobs, || {
        tasks
            .par_iter()
            .map(|&(p, seed)| {
                let point = &plan.points[p];
                let row = run_one(
                    point.index,
                    &point.values,
                    &plan.scene_for(point, seed),
                    seed,
                );
                done(&row);
                row
            })
            .collect()
    })
}

/// Runs `work` in a pool of `jobs` threads.
pub(crate) fn in_pool<T: Send>(
    jobs: usize,
    work: impl FnOnce() -> T + Send,
) -> Result<T, SweepError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|e| SweepError::Threads {
            jobs,
            why: e.to_string(),
        })?;
    Ok(pool.install(work))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_invalid_scene_is_an_error_row() {
        let row = run_one(
            3,
            &["0.5".to_string()],
            &Err("physics.dt_s: too big".into()),
            2,
        );
        assert_eq!(row.outcome, Outcome::Error);
        assert_eq!(row.point, 3);
        assert_eq!(row.seed, 2);
        assert_eq!(row.detail, "invalid scene: physics.dt_s: too big");
        assert_eq!(row.worst_xy_error_mm, None);
    }

    #[test]
    fn outcomes_round_trip_their_names() {
        for o in [Outcome::Pass, Outcome::Fail, Outcome::Error] {
            assert_eq!(Outcome::from_name(o.as_str()), Some(o));
        }
        assert_eq!(Outcome::from_name("maybe"), None);
    }
}
