//! `ur5cell._native`: the Python binding of the cell, a thin layer that converts and calls.
//!
//! Scenes are loaded by `scene` (a path, or a TOML string), runs are `cellrun::run_scene`
//! (the report is the JSON `mission --report` writes, serialised by the same code), sweeps are
//! the `sweep` crate's plan and run, and the step-wise episode is `runner::Episode` built by
//! `cellrun::start_episode`. Errors carry the command line's lines (`ur5cell::error_lines`):
//! a missing file is `FileNotFoundError`, a bad scene, key, value or argument `ValueError`, a
//! simulation that failed `RuntimeError`. The GIL is released while anything simulates. The
//! pure-Python package (`python/ur5cell`) wraps these in dicts, DataFrames and the Gymnasium
//! environment; it holds no logic of the cell either.

mod episode;

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use scene::{Scene, SceneError, ValidScene};

/// The origin named in messages about a scene given as a TOML string (relative paths in it
/// are relative to the working directory).
pub const SCENE_STRING_ORIGIN: &str = "<scene>";

/// The Python exception for an error, with the lines the command line prints for it.
fn to_py(err: anyhow::Error) -> PyErr {
    let message = ur5cell::error_lines(&err).join("\n");
    let missing = err.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<SceneError>(),
            Some(SceneError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound
        ) || cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::NotFound)
    });
    let failed_run = err.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<cellrun::RunError>(),
            Some(cellrun::RunError::Mission {
                source: runner::MissionError::Plant(_),
                ..
            })
        ) || matches!(
            cause.downcast_ref::<runner::MissionError>(),
            Some(runner::MissionError::Plant(_))
        )
    });
    if missing {
        PyFileNotFoundError::new_err(message)
    } else if failed_run {
        PyRuntimeError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

/// A scene argument: a TOML string when it is not a file and looks like TOML (a line break or
/// an `=`), else the path of a scene file. The scene and the path messages name.
pub(crate) fn load_scene(
    scene: &str,
    overrides: &[String],
) -> anyhow::Result<(ValidScene, PathBuf)> {
    let path = Path::new(scene);
    if !path.exists() && (scene.contains('\n') || scene.contains('=')) {
        let origin = PathBuf::from(SCENE_STRING_ORIGIN);
        Ok((Scene::from_toml_str(scene, &origin, overrides)?, origin))
    } else {
        Ok((Scene::load(path, overrides)?, path.to_path_buf()))
    }
}

/// A text argument that is a file's path or the text itself (a random-scene spec).
fn text_or_file(text: &str) -> anyhow::Result<String> {
    let path = Path::new(text);
    if !text.contains('\n') && !text.contains('=') && !text.trim().is_empty() {
        return std::fs::read_to_string(path)
            .map_err(|e| anyhow::Error::new(e).context(format!("reading {}", path.display())));
    }
    Ok(text.to_string())
}

/// Runs the scene's missions (only `missions` when given) with `seed`, as `mission --report`
/// does: the report as its JSON text.
#[pyfunction]
#[pyo3(signature = (scene, overrides, seed, missions=None))]
fn run_json(
    py: Python<'_>,
    scene: &str,
    overrides: Vec<String>,
    seed: u64,
    missions: Option<Vec<String>>,
) -> PyResult<String> {
    py.detach(|| -> anyhow::Result<String> {
        let (mut valid, path) = load_scene(scene, &overrides)?;
        if let Some(names) = missions.filter(|m| !m.is_empty()) {
            valid = ur5cell::keep_missions(valid, &path, &names)?;
        }
        let report = cellrun::run_scene(&valid, seed)?;
        Ok(serde_json::to_string(&report)?)
    })
    .map_err(to_py)
}

/// A random feasible scene generated from `seed` in the cell of `base` (its tables, robot,
/// gripper and physics), with the spec's distribution (TOML text or a file; `None`: the
/// default), as TOML with absolute file paths, which `run` takes.
#[pyfunction]
#[pyo3(signature = (seed, spec, base))]
fn random_scene(py: Python<'_>, seed: u64, spec: Option<&str>, base: &str) -> PyResult<String> {
    py.detach(|| -> anyhow::Result<String> {
        let (base, _) = match std::fs::canonicalize(base) {
            // A file: loaded by its absolute path, so the URDF paths written are absolute.
            Ok(absolute) => load_scene(&absolute.to_string_lossy(), &[])?,
            Err(_) => load_scene(base, &[])?,
        };
        let spec = match spec {
            Some(text) => {
                let text = text_or_file(text)?;
                scene::random::RandomSpec::from_toml_str(&text)?
            }
            None => scene::random::RandomSpec::default(),
        };
        let generated = scene::random::generate(&base, &spec, seed)
            .map_err(|e| anyhow::Error::new(e).context(format!("random_scene(seed={seed})")))?;
        Ok(generated.to_toml_string())
    })
    .map_err(to_py)
}

/// One sweep parameter: its key, and either its values as TOML literals or, when `grammar`,
/// one string in the command line's `--param KEY=VALUES` grammar.
type ParamArg = (String, Vec<String>, bool);

/// Runs a sweep as the `sweep` binary does (the same plan and runs, no files written): the
/// columns of `runs.csv` and one row per run in grid order, as JSON.
#[pyfunction]
#[pyo3(signature = (scene, set, missions, params, seeds, random, jobs))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one per sweep flag.
fn sweep_json(
    py: Python<'_>,
    scene: &str,
    set: Vec<String>,
    missions: Vec<String>,
    params: Vec<ParamArg>,
    seeds: u64,
    random: Option<String>,
    jobs: Option<usize>,
) -> PyResult<String> {
    py.detach(|| -> anyhow::Result<String> {
        let mut grid = Vec::new();
        for (key, values, grammar) in params {
            grid.push(if grammar {
                sweep::Param::parse(&format!("{key}={}", values.concat()))?
            } else {
                sweep::Param { key, values }
            });
        }
        let random = random.map(|text| text_or_file(&text)).transpose()?;
        let spec = sweep::SweepSpec {
            scene: PathBuf::from(scene),
            set,
            missions,
            params: grid,
            seeds,
            random,
        };
        let plan = sweep::plan(&spec, None).map_err(sweep_error)?;
        let jobs =
            jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let rows = sweep::run_plan(&plan, jobs.max(1), &|_| {}).map_err(sweep_error)?;
        let csv = sweep::runs_csv(&plan.grid.params, &rows).map_err(sweep_error)?;
        let columns = sweep::parse_csv(&csv)
            .map_err(anyhow::Error::msg)?
            .into_iter()
            .next()
            .unwrap_or_default();
        let rows: Vec<Vec<serde_json::Value>> = rows.iter().map(row_values).collect();
        Ok(serde_json::json!({ "columns": columns, "rows": rows }).to_string())
    })
    .map_err(to_py)
}

/// A sweep error with the lines the `sweep` binary prints.
fn sweep_error(e: sweep::SweepError) -> anyhow::Error {
    match e {
        sweep::SweepError::Scene(scene) => anyhow::Error::new(scene),
        sweep::SweepError::Io { path, source } => {
            anyhow::Error::new(source).context(path.display().to_string())
        }
        other => anyhow::Error::msg(other.lines().join("\n")),
    }
}

/// One run's values in `runs.csv`'s column order, numbers as numbers, a missing figure null.
fn row_values(r: &sweep::RunRow) -> Vec<serde_json::Value> {
    use serde_json::Value;
    let number = |x: Option<f64>| x.map_or(Value::Null, |x| serde_json::json!(x));
    let mut out = vec![serde_json::json!(r.point)];
    out.extend(r.values.iter().map(|v| match v.parse::<f64>() {
        Ok(x) if x.is_finite() => serde_json::json!(x),
        _ => Value::String(v.clone()),
    }));
    out.extend([
        serde_json::json!(r.seed),
        Value::String(r.outcome.as_str().to_string()),
        Value::String(r.failures.join(" ")),
        number(r.worst_xy_error_mm),
        number(r.worst_z_error_mm),
        number(r.sim_time_s),
        r.steps.map_or(Value::Null, |s| serde_json::json!(s)),
        Value::String(r.state_hash.clone()),
        Value::String(r.detail.clone()),
        serde_json::json!(r.wall_time_s),
    ]);
    out
}

/// The package version and the git commit the cell was built from (`mission --version`).
#[pyfunction]
fn version() -> &'static str {
    ur5cell::VERSION
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_json, m)?)?;
    m.add_function(wrap_pyfunction!(random_scene, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_json, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_class::<episode::PyEpisode>()?;
    m.add("SCENE_STRING_ORIGIN", SCENE_STRING_ORIGIN)?;
    Ok(())
}
