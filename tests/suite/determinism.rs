//! Determinism (issue 8): the same scene, seed and binary give a byte-identical report (apart
//! from the wall-time fields) and the same `state_hash`, in one process and across processes;
//! another seed gives another hash.
//!
//! One mission (segregation) with the start perturbation (±2 cm, ±15 deg), so that the
//! seed matters, keeps the test short.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The fields that measure the machine, not the simulation.
const WALL_FIELDS: [&str; 2] = ["wall_time_s", "real_time_factor"];

const PERTURB: [&str; 4] = [
    "--set",
    "perturb.position_m=0.02",
    "--set",
    "perturb.yaw_rad=0.26",
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `scenes/default.toml` with only its first mission, URDF paths absolute, written to `dir`.
fn one_mission_scene(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenes/default.toml")).expect("scene");
    let text = text.replace(
        "\"../assets/",
        &format!("\"{}/", repo().join("assets").display()),
    );
    let first = text.find("[[missions]]").expect("a mission");
    let second = first
        + 1
        + text[first + 1..]
            .find("[[missions]]")
            .expect("two missions");
    let path = dir.join("one-mission.toml");
    std::fs::write(&path, &text[..second]).expect("write scene");
    path
}

/// Runs `mission` on `scene` with `seed`; returns the report file's text.
fn report_text(scene: &Path, seed: u64, dir: &Path, tag: &str) -> String {
    let report = dir.join(format!("report-{tag}.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .arg("--scene")
        .arg(scene)
        .args(PERTURB)
        .arg("--seed")
        .arg(seed.to_string())
        .arg("--report")
        .arg(&report)
        .arg("--quiet")
        .output()
        .expect("mission runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "seed {seed}: {stderr}"
    );
    std::fs::read_to_string(&report).expect("report written")
}

/// The report's text with the wall-time lines removed (the report is pretty-printed JSON, one
/// top-level field per line).
fn without_wall_time(text: &str) -> String {
    text.lines()
        .filter(|line| {
            !WALL_FIELDS
                .iter()
                .any(|f| line.trim_start().starts_with(&format!("\"{f}\":")))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn state_hash(text: &str) -> String {
    let report: Value = serde_json::from_str(text).expect("JSON");
    report["state_hash"]
        .as_str()
        .expect("state_hash")
        .to_string()
}

#[test]
fn the_same_scene_and_seed_give_the_same_report_in_and_across_processes() {
    let dir = std::env::temp_dir().join(format!("determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let scene_path = one_mission_scene(&dir);

    // Across processes: byte for byte, apart from the two wall-time lines.
    let a = report_text(&scene_path, 7, &dir, "a");
    let b = report_text(&scene_path, 7, &dir, "b");
    for field in WALL_FIELDS {
        assert!(
            a.contains(&format!("\"{field}\":")),
            "{field} is in the report"
        );
    }
    assert_eq!(without_wall_time(&a), without_wall_time(&b));
    assert_eq!(state_hash(&a), state_hash(&b));

    // In one process, twice: the same report as the binary's.
    let sets: Vec<String> = PERTURB
        .iter()
        .filter(|a| **a != "--set")
        .map(|s| s.to_string())
        .collect();
    let scene = scene::Scene::load(&scene_path, &sets).expect("scene loads");
    let in_process = || {
        let report = cellrun::run_scene(&scene, 7).expect("the scene runs");
        serde_json::to_string_pretty(&report).expect("serialise") + "\n"
    };
    let (c, d) = (in_process(), in_process());
    assert_eq!(without_wall_time(&c), without_wall_time(&d));
    assert_eq!(without_wall_time(&c), without_wall_time(&a));

    // Another seed: another start, another final state.
    let other = report_text(&scene_path, 8, &dir, "other");
    assert_ne!(state_hash(&other), state_hash(&a));
    let report: Value = serde_json::from_str(&a).expect("JSON");
    assert_eq!(report["seed"], 7);

    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `sweep` over two seeds of `scene` with `jobs` workers; returns `runs.csv`.
fn sweep_runs(scene: &Path, jobs: u32, dir: &Path) -> String {
    let out_dir = dir.join(format!("sweep-jobs-{jobs}"));
    let out = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .current_dir(repo())
        .arg("--scene")
        .arg(scene)
        .args(PERTURB)
        .args(["--param", "gripper.force_n=20", "--seeds", "2"])
        .args(["--jobs", &jobs.to_string(), "--quiet", "--out"])
        .arg(&out_dir)
        .output()
        .expect("sweep runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(out_dir.join("runs.csv")).expect("runs.csv")
}

/// `runs.csv` as (seed, state_hash) per run, and the records without their wall time.
fn hashes_and_rows(csv: &str) -> (Vec<(String, String)>, Vec<Vec<String>>) {
    let records = sweep::parse_csv(csv).expect("runs.csv parses");
    let (header, runs) = records.split_first().expect("a header");
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (seed, hash, wall) = (column("seed"), column("state_hash"), column("wall_time_s"));
    let hashes = runs
        .iter()
        .map(|r| (r[seed].clone(), r[hash].clone()))
        .collect();
    let rows = runs
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.remove(wall);
            r
        })
        .collect();
    (hashes, rows)
}

#[test]
fn a_sweep_hashes_each_run_as_mission_does_whatever_its_job_count() {
    let dir = std::env::temp_dir().join(format!("determinism-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let scene_path = one_mission_scene(&dir);
    let (hashes_1, rows_1) = hashes_and_rows(&sweep_runs(&scene_path, 1, &dir));
    let (hashes_2, rows_2) = hashes_and_rows(&sweep_runs(&scene_path, 2, &dir));
    assert_eq!(rows_1, rows_2, "--jobs 1 and --jobs 2 give the same runs");
    assert_eq!(hashes_1.len(), 2);
    assert_ne!(hashes_1[0].1, hashes_1[1].1, "two seeds, two final states");
    // The sweep's run of seed 1 is the mission binary's run of seed 1.
    let mission = report_text(&scene_path, 1, &dir, "seed-1");
    assert_eq!(hashes_2[1], ("1".to_string(), state_hash(&mission)));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The `quality` suite's `determinism` check reruns the default scene in a second process,
/// `quality --rerun-default-scene`: what that prints is the state hash `mission` gives the
/// default scene, so the check compares the suite's run with a user's rerun.
#[test]
fn the_quality_suites_second_process_hashes_the_default_scene_as_mission_does() {
    let dir = std::env::temp_dir().join(format!("determinism-quality-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let report = dir.join("default.json");
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(["--scene", "scenes/default.toml", "--quiet", "--report"])
        .arg(&report)
        .output()
        .expect("mission runs");
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let hash = state_hash(&std::fs::read_to_string(&report).expect("report written"));
    let out = Command::new(env!("CARGO_BIN_EXE_quality"))
        .arg(quality::determinism::RERUN_FLAG)
        .arg("--root")
        .arg(repo())
        .output()
        .expect("quality runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        quality::determinism::rerun_line(&hash)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reports_that_differ_past_their_wall_time_are_told_apart() {
    let a =
        "{\n  \"state_hash\": \"00aa\",\n  \"wall_time_s\": 1.5,\n  \"real_time_factor\": 9.0\n}";
    let slower = a.replace("1.5", "2.5").replace("9.0", "5.4");
    assert_eq!(without_wall_time(a), without_wall_time(&slower));
    let other = a.replace("00aa", "00ab");
    assert_ne!(without_wall_time(a), without_wall_time(&other));
    assert_ne!(state_hash(a), state_hash(&other));
}
