//! Robustness (issue 8): with the cubes' start poses perturbed by ±2 cm and ±15 deg, the
//! default mission passes. Five seeds here (the suite must stay fast); the README's
//! "Your own scenes" section gives the sweep that runs more.

use std::path::{Path, PathBuf};
use std::process::Command;

use scene::Scene;
use serde_json::Value;

/// The perturbation: ±2 cm in x and y, ±15 deg (0.2618 rad) of yaw.
const PERTURB: [&str; 4] = [
    "--set",
    "perturb.position_m=0.02",
    "--set",
    "perturb.yaw_rad=0.2618",
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(seed: u64, report: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(PERTURB)
        .arg("--seed")
        .arg(seed.to_string())
        .arg("--report")
        .arg(report)
        .arg("--quiet")
        .output()
        .expect("mission runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_default_mission_passes_from_perturbed_starts() {
    let dir = std::env::temp_dir().join(format!("robustness-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let nominal = Scene::load(&repo().join("scenes/default.toml"), &[]).expect("scene");
    let mut failed = Vec::new();
    for seed in 0..5 {
        let report_path = dir.join(format!("seed-{seed}.json"));
        let (code, stderr) = run(seed, &report_path);
        let report: Value = std::fs::read_to_string(&report_path)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or(Value::Null);
        if code != 0 {
            let failures: Vec<&Value> = report["missions"]
                .as_array()
                .into_iter()
                .flatten()
                .flat_map(|m| m["failures"].as_array().into_iter().flatten())
                .collect();
            failed.push(format!("seed {seed}: exit {code}: {failures:?} {stderr}"));
            continue;
        }
        // The start really was perturbed, within the bounds.
        let resolved = report["scene"].as_str().expect("the resolved scene");
        // Its paths are relative to the scene file's folder (scenes/).
        let start = Scene::from_toml_str(resolved, &repo().join("scenes/resolved.toml"), &[])
            .expect("the resolved scene loads");
        for (name, cube) in &start.cubes {
            let home = &nominal.cubes[name];
            let dx = cube.position_m[0] - home.position_m[0];
            let dy = cube.position_m[1] - home.position_m[1];
            let dyaw = cube.yaw_rad - home.yaw_rad;
            assert!(
                dx != 0.0 && dy != 0.0 && dyaw != 0.0,
                "seed {seed}: {name} moved"
            );
            assert!(dx.abs() <= 0.02 && dy.abs() <= 0.02 && dyaw.abs() <= 0.2618);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
