//! Parameter sweeps: run a scene's missions over a grid of `--set` overrides and several seeds,
//! and learn where the cell stops working (the `sweep` binary is a thin shell around this).
//!
//! A sweep is a [`SweepSpec`]: a scene, base overrides, an optional mission filter, a grid of
//! parameters ([`Param`], `KEY=VALUES`, the first one varying slowest) and a seed count. Seed
//! `k` of every grid point is `k` (`0..seeds`), so the same seed gives the same start
//! perturbation (`[perturb]`, see `runner::perturbed`) at every point. [`plan`] loads the scene
//! once per grid point before anything runs: an unknown key or malformed value is a
//! [`SweepError`], while a value the scene rejects (a `physics.dt_s` too large, a negative
//! force) only makes that point's runs `error` rows. [`run_plan`] runs every (point, seed) of
//! the plan in parallel (rayon) and returns the rows in grid order whatever the job count;
//! [`write_outputs`] writes `runs.csv`, `summary.csv` (Wilson 95% intervals), `success.svg`,
//! `success.png` and the manifest `sweep.json`; [`merge`] combines the outputs of shards
//! ([`Shard`], `I/N`: grid point `i` belongs to shard `i % N + 1`) into the output of the
//! whole grid, byte for byte. [`find_thresholds`] bisects one key for the smallest value that
//! passes every seed. [`Journal`] runs a plan into a directory that loses nothing when the
//! sweep is stopped ([`Stop`], set by SIGINT / SIGTERM): `runs.csv` grows a line per finished
//! run, a stopped sweep writes what it has marked partial, and `--resume` runs the rest.
//!
//! It knows nothing of the command line's flags, progress bars or exit codes: it returns data
//! and writes only the files it is asked to.

mod csv;
mod exec;
mod journal;
mod output;
mod plot;
mod stats;
mod stop;
mod summary;
mod table;
mod threshold;
mod values;

use std::path::PathBuf;

use scene::{Problem, Scene, SceneError, ValidScene};
use serde::{Deserialize, Serialize};

pub use csv::parse_csv;
pub use exec::{Outcome, RunRow, run_one, run_plan};
pub use journal::{Finished, Journal};
pub use output::{
    RUNS_FILE, SUMMARY_FILE, merge, parse_runs_csv, runs_csv, summary_csv, write_outputs,
};
pub use plot::{PLOT_PNG_FILE, PLOT_SVG_FILE, plot_png, plot_svg};
pub use stats::{WILSON_Z_95, wilson_interval};
pub use stop::{SIGINT, SIGTERM, Stop, signal_name};
pub use summary::{MANIFEST_FILE, Manifest, Partial, PointSummary, summarize};
pub use table::summary_table;
pub use threshold::{
    Bisection, Probe, THRESHOLD_FILE, ThresholdResult, ThresholdSpec, ThresholdStatus, bisect,
    find_thresholds, threshold_json,
};
pub use values::{Grid, MAX_POINTS, MAX_VALUES, Param, Shard, format_number, parse_values};

/// Why a sweep could not run (as opposed to runs that ran and failed, or errored at one point).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--param KEY=VALUES` (or `--find-threshold KEY=LO:HI`) that does not parse.
    #[error("{flag} {arg}: {why}")]
    BadArg {
        /// The flag (`--param`, `--find-threshold`, `--shard`).
        flag: &'static str,
        /// The argument as given.
        arg: String,
        /// What is wrong with it.
        why: String,
    },
    /// The command line asks for nothing that can run.
    #[error("{0}")]
    Usage(String),
    /// The scene (with the base overrides) does not load.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Some grid point's overrides are not overrides of this scene (unknown key, value that is
    /// not TOML): one line per distinct problem, each naming the file and key.
    #[error("{}", lines.join("\n"))]
    Grid {
        /// The problems, one line each.
        lines: Vec<String>,
    },
    /// `--mission NAME` names no mission of the scene.
    #[error("{scene}: no mission named `{name}` (the scene has: {known})")]
    UnknownMission {
        /// The scene file.
        scene: String,
        /// The name asked for.
        name: String,
        /// The scene's missions, comma-separated.
        known: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A CSV file's text could not be made.
    #[error("{file}: {why}")]
    Csv {
        /// The file (`runs.csv`, `summary.csv`).
        file: &'static str,
        /// What the CSV writer said.
        why: String,
    },
    /// Shard outputs that cannot be merged (different sweeps, missing or repeated shards).
    #[error("merge: {0}")]
    Merge(String),
    /// A plot could not be drawn or encoded.
    #[error("plot {}: {why}", path.display())]
    Plot {
        /// The plot file.
        path: PathBuf,
        /// What went wrong.
        why: String,
    },
    /// `--resume` of a directory that does not hold this sweep (or no sweep at all).
    #[error("{}: cannot resume: {why}", path.display())]
    Resume {
        /// The directory or file that says so.
        path: PathBuf,
        /// What differs, or what is missing.
        why: String,
    },
    /// SIGINT and SIGTERM could not be caught.
    #[error("cannot catch signals: {why}")]
    Signals {
        /// The signal and what the operating system said.
        why: String,
    },
    /// The worker threads could not be started.
    #[error("cannot start {jobs} worker threads: {why}")]
    Threads {
        /// The requested job count.
        jobs: usize,
        /// The reason.
        why: String,
    },
}

impl SweepError {
    /// One line per cause, as a binary prints them (a scene error gives one line per problem).
    pub fn lines(&self) -> Vec<String> {
        match self {
            Self::Scene(e) => e.lines(),
            Self::Grid { lines } => lines.clone(),
            other => other.to_string().lines().map(str::to_string).collect(),
        }
    }
}

/// What a sweep runs: written to `sweep.json` and compared by [`merge`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// The scene file, as given.
    pub scene: PathBuf,
    /// Overrides applied to every run before the grid's (`--set`, then the perturb flags).
    pub set: Vec<String>,
    /// Only these missions run (in scene order); empty: every mission.
    pub missions: Vec<String>,
    /// The grid's parameters; the first varies slowest and is the plot's x axis.
    pub params: Vec<Param>,
    /// Seeds per grid point: seed `k` is `k`, for `k` in `0..seeds`.
    pub seeds: u64,
    /// Random scenes instead of the scene's own cubes and missions: seed `k` of a point runs
    /// `scene::random::generate(point's scene, spec, k)`. The spec's TOML text (`""`: the
    /// default distribution); `None`: the scene as it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<String>,
}

impl SweepSpec {
    /// The grid of this spec's parameters.
    pub fn grid(&self) -> Result<Grid, SweepError> {
        Grid::new(self.params.clone())
    }
}

/// A grid point, planned: its values and its scene (or why the scene is invalid there).
#[derive(Debug, Clone)]
pub struct PlannedPoint {
    /// Index in the whole grid (0-based, grid order).
    pub index: usize,
    /// One value (TOML text) per parameter, in parameter order.
    pub values: Vec<String>,
    /// The validated, mission-filtered scene, or the one-line reason it is invalid here.
    pub scene: Result<ValidScene, String>,
}

/// A sweep ready to run: every grid point of the shard loaded.
#[derive(Debug, Clone)]
pub struct Plan {
    /// What was asked for.
    pub spec: SweepSpec,
    /// The grid.
    pub grid: Grid,
    /// The slice of the grid this plan runs; `None`: all of it.
    pub shard: Option<Shard>,
    /// The planned points of the shard, in grid order.
    pub points: Vec<PlannedPoint>,
    /// The base scene (base overrides, mission filter, no grid values).
    pub base: ValidScene,
    /// The random-scene distribution, parsed from [`SweepSpec::random`].
    pub random: Option<scene::random::RandomSpec>,
}

impl Plan {
    /// The number of runs: points times seeds.
    pub fn runs(&self) -> usize {
        self.points.len().saturating_mul(self.spec.seeds as usize)
    }

    /// The scene seed `seed` of `point` runs: the point's scene, or the random scene
    /// generated in its cell from `seed`.
    pub fn scene_for(&self, point: &PlannedPoint, seed: u64) -> Result<ValidScene, String> {
        randomized(&point.scene, self.random.as_ref(), seed)
    }

    /// True when no valid point's scene has a `[perturb]` or perception noise: every seed of a point
    /// then runs the same simulation (never for random scenes).
    pub fn seeds_are_identical(&self) -> bool {
        if self.random.is_some() {
            return false;
        }
        let quiet = |s: &ValidScene| {
            s.perturb.position_m == 0.0
                && s.perturb.yaw_rad == 0.0
                && s.perception.position_noise_m == 0.0
                && s.perception.yaw_noise_rad == 0.0
        };
        quiet(&self.base)
            && self
                .points
                .iter()
                .all(|p| p.scene.as_ref().ok().is_none_or(quiet))
    }
}

/// `scene`, or with `random` the random scene generated in its cell from `seed`.
pub(crate) fn randomized(
    scene: &Result<ValidScene, String>,
    random: Option<&scene::random::RandomSpec>,
    seed: u64,
) -> Result<ValidScene, String> {
    let scene = scene.as_ref().map_err(String::clone)?;
    match random {
        None => Ok(scene.clone()),
        Some(spec) => scene::random::generate(scene, spec, seed)
            .map_err(|e| format!("random scene {seed}: {e}")),
    }
}

/// Loads the scene at every grid point (all of them, so that a bad key is found whatever the
/// shard) and keeps the points of `shard`.
///
/// Fails when the base scene does not load, a mission name is unknown, or some grid point's
/// override is not an override of this scene (unknown key, value that is not TOML, a path
/// through a non-table). A value the scene rejects at a point (out of range, wrong type) makes
/// that point's scene an `Err` with the reason: its runs become `error` rows.
pub fn plan(spec: &SweepSpec, shard: Option<Shard>) -> Result<Plan, SweepError> {
    let base = Scene::load(&spec.scene, &spec.set)?;
    let base = keep_missions(base, &spec.missions, &spec.scene)?;
    let random = spec
        .random
        .as_deref()
        .map(|text| {
            scene::random::RandomSpec::from_toml_str(text).map_err(|e| SweepError::BadArg {
                flag: "--random-spec",
                arg: text.lines().next().unwrap_or_default().to_string(),
                why: e.to_string(),
            })
        })
        .transpose()?;
    let grid = spec.grid()?;
    let keys: Vec<&str> = grid.params.iter().map(|p| p.key.as_str()).collect();
    let mut fatal: Vec<String> = Vec::new();
    let mut points = Vec::new();
    for index in 0..grid.len() {
        let mut overrides = spec.set.clone();
        overrides.extend(grid.overrides(index));
        let scene = match load_point(&spec.scene, &overrides, &keys) {
            Ok(scene) => {
                keep_missions(scene, &spec.missions, &spec.scene).map_err(|e| e.to_string())
            }
            Err(PointError::Fatal(lines)) => {
                for line in lines {
                    if !fatal.contains(&line) {
                        fatal.push(line);
                    }
                }
                continue;
            }
            Err(PointError::Invalid(reason)) => Err(reason),
        };
        if shard.is_none_or(|s| s.contains(index)) {
            points.push(PlannedPoint {
                index,
                values: grid.values(index),
                scene,
            });
        }
    }
    if !fatal.is_empty() {
        return Err(SweepError::Grid { lines: fatal });
    }
    Ok(Plan {
        spec: spec.clone(),
        grid,
        shard,
        points,
        base,
        random,
    })
}

/// Why one grid point's scene did not load.
pub(crate) enum PointError {
    /// Not an override of this scene: the sweep cannot run (lines to print).
    Fatal(Vec<String>),
    /// The scene rejects the value here: the point's runs are errors (one-line reason).
    Invalid(String),
}

/// Loads the scene with `overrides`; `keys` are the swept keys, named `--param` in messages.
pub(crate) fn load_point(
    scene: &std::path::Path,
    overrides: &[String],
    keys: &[&str],
) -> Result<ValidScene, PointError> {
    match Scene::load(scene, overrides) {
        Ok(scene) => Ok(scene),
        Err(SceneError::Problems { file, problems }) => {
            let fatal: Vec<&Problem> = problems.iter().filter(|p| is_fatal(p)).collect();
            if fatal.is_empty() {
                Err(PointError::Invalid(
                    problems
                        .iter()
                        .map(|p| name_params(&p.to_string(), keys))
                        .collect::<Vec<_>>()
                        .join("; "),
                ))
            } else {
                Err(PointError::Fatal(
                    fatal
                        .iter()
                        .map(|p| format!("{}: {}", file.display(), fatal_line(p, keys)))
                        .collect(),
                ))
            }
        }
        Err(other) => Err(PointError::Fatal(other.lines())),
    }
}

/// A problem that says the override itself is wrong, not the value it gives.
fn is_fatal(problem: &Problem) -> bool {
    problem.message.starts_with("unknown key") || problem.message.starts_with("in `--set ")
}

/// A fatal problem's line. An unknown key is the same at every grid point: its line names the
/// `--param` without the value, so that it is printed once.
fn fatal_line(problem: &Problem, keys: &[&str]) -> String {
    if problem.message.starts_with("unknown key") {
        let message = match problem.message.rfind(" (from `--set ") {
            Some(at) => problem.message.get(..at).unwrap_or(&problem.message),
            None => &problem.message,
        };
        match keys.iter().find(|k| problem.path == **k) {
            Some(key) => format!("{}: {message} (from `--param {key}=...`)", problem.path),
            None => format!("{}: {message}", problem.path),
        }
    } else {
        name_params(&problem.to_string(), keys)
    }
}

/// The scene crate names every override `--set`; a swept key came from `--param`.
fn name_params(line: &str, keys: &[&str]) -> String {
    let mut out = line.to_string();
    for key in keys {
        for (from, to) in [
            (format!("`--set {key}="), format!("`--param {key}=")),
            (format!("`--set {key} ="), format!("`--param {key} =")),
        ] {
            out = out.replace(&from, &to);
        }
    }
    out
}

/// `scene` with only the missions named in `keep` (all of them when `keep` is empty),
/// validated again.
fn keep_missions(
    scene: ValidScene,
    keep: &[String],
    path: &std::path::Path,
) -> Result<ValidScene, SweepError> {
    if keep.is_empty() {
        return Ok(scene);
    }
    for name in keep {
        if !scene.missions.iter().any(|m| &m.name == name) {
            return Err(SweepError::UnknownMission {
                scene: path.display().to_string(),
                name: name.clone(),
                known: scene
                    .missions
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
    }
    let mut scene = scene.into_scene();
    scene.missions.retain(|m| keep.contains(&m.name));
    Ok(scene.validated()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_scene() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml")
    }

    fn spec(params: &[&str]) -> SweepSpec {
        SweepSpec {
            scene: default_scene(),
            set: Vec::new(),
            missions: vec!["segregation".to_string()],
            params: params
                .iter()
                .map(|p| Param::parse(p).expect("a valid --param"))
                .collect(),
            seeds: 2,
            random: None,
        }
    }

    #[test]
    fn plan_loads_every_point_and_keeps_the_shard() {
        let plan = plan(
            &spec(&["gripper.force_n=1,2,3", "gripper.pad_friction=0.5,0.8"]),
            Some(Shard { index: 2, count: 2 }),
        )
        .expect("plans");
        assert_eq!(plan.grid.len(), 6);
        let indices: Vec<usize> = plan.points.iter().map(|p| p.index).collect();
        assert_eq!(indices, [1, 3, 5]);
        assert_eq!(plan.points[0].values, ["1", "0.8"]);
        let scene = plan.points[0].scene.as_ref().expect("valid");
        assert_eq!(scene.gripper.force_n, 1.0);
        assert_eq!(scene.gripper.pad_friction, 0.8);
        assert_eq!(scene.missions.len(), 1);
        assert_eq!(plan.runs(), 6);
        assert!(plan.seeds_are_identical());
    }

    #[test]
    fn an_invalid_value_is_a_point_error_an_unknown_key_stops_the_sweep() {
        let plan = plan(&spec(&["physics.dt_s=0.004,0.5"]), None).expect("plans");
        assert!(plan.points[0].scene.is_ok());
        let reason = plan.points[1].scene.as_ref().expect_err("invalid");
        assert!(reason.contains("physics.dt_s"), "{reason}");
        assert!(reason.contains("--param physics.dt_s=0.5"), "{reason}");

        let err = super::plan(&spec(&["gripper.forse_n=1,2"]), None).err();
        let lines = err.map(|e| e.lines()).unwrap_or_default();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].contains("gripper.forse_n: unknown key"),
            "{lines:?}"
        );
        assert!(lines[0].contains("--param"), "{lines:?}");

        let err = super::plan(&spec(&["gripper.force_n=1,strong"]), None).err();
        let lines = err.map(|e| e.lines()).unwrap_or_default();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].contains("not a TOML value"), "{lines:?}");
    }

    #[test]
    fn an_unknown_mission_stops_the_sweep() {
        let mut s = spec(&["gripper.force_n=1"]);
        s.missions = vec!["juggling".to_string()];
        let err = plan(&s, None)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(err.contains("no mission named `juggling`"), "{err}");
        assert!(err.contains("segregation, stacking"), "{err}");
    }
}
