//! End-to-end: the camera in the loop (issue 25). `scenes/camera.toml` runs from pixels
//! alone and its report says how well the camera saw; `--camera-images` writes PNGs of the
//! declared size whose depth is the geometry's; the same seed gives the same report; a scene
//! without a camera reports no perception.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The perception's bounds per task in `scenes/camera.toml` (its median goal is 1 mm and 1
/// degree; a single task may be worse).
const MAX_POSITION_ERROR_MM: f64 = 2.0;
const MAX_YAW_ERROR_DEG: f64 = 2.0;
const MAX_SIZE_ERROR_MM: f64 = 2.0;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("camera-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

/// Runs `mission` with `args` and a report in `dir`: exit code, report text, stderr.
fn mission(dir: &Path, tag: &str, args: &[&str]) -> (i32, String, String) {
    let report = dir.join(format!("{tag}.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(args)
        .arg("--report")
        .arg(&report)
        .output()
        .expect("mission runs");
    (
        out.status.code().unwrap_or(-1),
        std::fs::read_to_string(&report).unwrap_or_default(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tasks(report: &Value) -> Vec<&Value> {
    report["missions"]
        .as_array()
        .expect("missions")
        .iter()
        .flat_map(|m| m["tasks"].as_array().expect("tasks"))
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number, got {v}"))
}

#[test]
fn the_camera_scene_passes_from_pixels_alone_and_reports_what_the_camera_saw() {
    let dir = scratch("scene");
    for seed in ["0", "3"] {
        let args = ["--scene", "scenes/camera.toml", "--seed", seed, "--quiet"];
        let (code, text, stderr) = mission(&dir, &format!("seed{seed}"), &args);
        assert_eq!(code, 0, "seed {seed}: {stderr}");
        let report: Value = serde_json::from_str(&text).expect("a JSON report");
        let all = tasks(&report);
        assert_eq!(all.len(), 6);
        for task in all {
            let p = &task["perception"];
            assert_eq!(p["camera"], "top", "{task}");
            assert_eq!(p["seen"], true, "{task}");
            assert!(f(&p["position_error_mm"]) < MAX_POSITION_ERROR_MM, "{p}");
            assert!(f(&p["yaw_error_deg"]) < MAX_YAW_ERROR_DEG, "{p}");
            assert!(f(&p["size_error_mm"]) < MAX_SIZE_ERROR_MM, "{p}");
            // The perceived pose is the camera's, not the truth copied.
            assert_ne!(p["perceived_m"], p["true_m"], "{p}");
        }
    }
}

#[test]
fn a_mission_by_rule_sorts_what_the_camera_finds_and_stacks_one_colour() {
    // A second red cube: both go to the left table as a stack, green to the right table.
    let dir = scratch("rules");
    let args = [
        "--scene",
        "scenes/camera.toml",
        "--set",
        "cubes.red2.position_m=[0.1, 0.37, 0.725]",
        "--set",
        "missions=[{ name = \"sort\", rules = [{ color = \"red\", table = \"left\", stack = true }, { color = \"green\", table = \"right\" }] }]",
        "--quiet",
    ];
    let (code, text, stderr) = mission(&dir, "rules", &args);
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&text).expect("a JSON report");
    let all = tasks(&report);
    let cubes: Vec<&str> = all
        .iter()
        .map(|t| t["cube"].as_str().expect("a cube"))
        .collect();
    assert_eq!(cubes, ["red1", "red2", "green_small"]);
    let scene = scene::Scene::load(&repo().join("scenes/camera.toml"), &[]).expect("the scene");
    let final_of = |name: &str| -> [f64; 3] {
        let cube = report["missions"][0]["cubes"]
            .as_array()
            .expect("cubes")
            .iter()
            .find(|c| c["name"] == name)
            .expect("the cube is judged");
        let a = cube["final_m"].as_array().expect("final_m");
        [f(&a[0]), f(&a[1]), f(&a[2])]
    };
    let left = &scene.tables["left"];
    let [x1, y1, z1] = final_of("red1");
    let [x2, y2, z2] = final_of("red2");
    assert!((x1 - left.center_m[0]).abs() < left.size_m[0] / 2.0);
    assert!((y1 - left.center_m[1]).abs() < left.size_m[1] / 2.0);
    // red2 on red1: one cube's size higher, within the placement tolerance in xy.
    assert!((x2 - x1).hypot(y2 - y1) < 0.005, "{x1} {y1} / {x2} {y2}");
    assert!((z2 - z1 - scene.cubes["red1"].size_m).abs() < 0.003);
    let right = &scene.tables["right"];
    let [x3, y3, _] = final_of("green_small");
    assert!((x3 - right.center_m[0]).abs() < right.size_m[0] / 2.0);
    assert!((y3 - right.center_m[1]).abs() < right.size_m[1] / 2.0);
    // The blue cube has no rule: it stays where it was.
    assert_eq!(
        report["missions"][0]["cubes"]
            .as_array()
            .expect("cubes")
            .len(),
        4
    );
}

#[test]
fn a_cube_found_only_once_another_is_moved_off_it_is_sorted_in_the_next_round() {
    // blue starts on red1: the first look finds blue and green_small but not red1 (its top is
    // hidden); the look after those two tasks finds red1, and a second round sorts it.
    let dir = scratch("rounds");
    let args = [
        "--scene",
        "scenes/camera.toml",
        "--set",
        "cubes.blue.position_m=[-0.10, 0.50, 0.775]",
        "--set",
        "missions=[{ name = \"sort\", rules = [{ color = \"red\", table = \"left\" }, { color = \"green\", table = \"right\" }, { color = \"blue\", table = \"right\" }] }]",
        "--quiet",
    ];
    let (code, text, stderr) = mission(&dir, "rounds", &args);
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&text).expect("a JSON report");
    let cubes: Vec<&str> = tasks(&report)
        .iter()
        .map(|t| t["cube"].as_str().expect("a cube"))
        .collect();
    // The rules' order is red, green, blue: red1 is last only because it was found last.
    assert_eq!(cubes, ["green_small", "blue", "red1"]);
    let red1 = tasks(&report)[2];
    assert_eq!(red1["perception"]["seen"], true, "{red1}");
    let scene = scene::Scene::load(&repo().join("scenes/camera.toml"), &[]).expect("the scene");
    let left = &scene.tables["left"];
    let cube = report["missions"][0]["cubes"]
        .as_array()
        .expect("cubes")
        .iter()
        .find(|c| c["name"] == "red1")
        .expect("red1 is judged");
    let at = cube["final_m"].as_array().expect("final_m");
    assert!(
        (f(&at[0]) - left.center_m[0]).abs() < left.size_m[0] / 2.0,
        "{cube}"
    );
    assert!(
        (f(&at[1]) - left.center_m[1]).abs() < left.size_m[1] / 2.0,
        "{cube}"
    );
}

#[test]
fn a_cube_of_a_rules_colour_the_camera_never_finds_fails_the_mission_as_not_seen() {
    // red2 stands on a table behind the robot, out of the camera's view: the rules sort what
    // the camera finds, and the report says which cube it never saw.
    let dir = scratch("never");
    let args = [
        "--scene",
        "scenes/camera.toml",
        "--set",
        "tables.back={center_m=[0.0,-0.55], top_z_m=0.7, size_m=[0.4,0.3]}",
        "--set",
        "cubes.red2={position_m=[0.0,-0.55,0.725], size_m=0.05, mass_kg=0.1}",
        "--set",
        "missions=[{ name = \"sort\", rules = [{ color = \"red\", table = \"left\" }, { color = \"green\", table = \"right\" }] }]",
        "--quiet",
    ];
    let (code, text, stderr) = mission(&dir, "never", &args);
    assert_eq!(code, 1, "{stderr}");
    let report: Value = serde_json::from_str(&text).expect("a JSON report");
    let cubes: Vec<&str> = tasks(&report)
        .iter()
        .map(|t| t["cube"].as_str().expect("a cube"))
        .collect();
    assert_eq!(cubes, ["red1", "green_small"]);
    let failures = report["missions"][0]["failures"]
        .as_array()
        .expect("failures");
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert_eq!(failures[0]["kind"], "not_seen");
    assert_eq!(failures[0]["cube"], "red2");
}

#[test]
fn the_same_camera_scene_and_seed_give_the_same_report() {
    let dir = scratch("determinism");
    let args = ["--scene", "scenes/camera.toml", "--seed", "5", "--quiet"];
    let strip = |text: &str| -> Value {
        let mut v: Value = serde_json::from_str(text).expect("a JSON report");
        for key in ["wall_time_s", "real_time_factor"] {
            v[key] = Value::Null;
        }
        for m in v["missions"].as_array_mut().expect("missions") {
            for t in m["tasks"].as_array_mut().expect("tasks") {
                if let Some(plan) = t.get_mut("plan").and_then(|p| p.as_object_mut()) {
                    plan.remove("wall_time_s");
                    plan.remove("queries");
                }
            }
        }
        v
    };
    let (a, first, _) = mission(&dir, "a", &args);
    let (b, second, _) = mission(&dir, "b", &args);
    assert_eq!((a, b), (0, 0));
    assert_eq!(strip(&first), strip(&second));
}

#[test]
fn a_scene_without_a_camera_reports_no_perception() {
    let dir = scratch("truth");
    let (code, text, stderr) = mission(&dir, "default", &["--mission", "segregation", "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        !text.contains("\"perception\""),
        "a truth run reports no perception"
    );
    assert!(
        !text.contains("cameras"),
        "the resolved scene has no cameras"
    );
}

/// Decodes a PNG: width, height, colour type, bit depth and the bytes.
fn decode(path: &Path) -> (u32, u32, png::ColorType, png::BitDepth, Vec<u8>) {
    let file = std::fs::File::open(path).expect("a PNG file");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    buf.truncate(info.buffer_size());
    (
        info.width,
        info.height,
        info.color_type,
        info.bit_depth,
        buf,
    )
}

#[test]
fn camera_images_are_pngs_of_the_declared_size_with_the_geometrys_depth() {
    // A camera 1 m straight above the empty left table's centre, capturing at 1 Hz while the
    // default scene's segregation runs on the truth.
    let dir = scratch("images");
    let images = dir.join("images");
    let images_arg = images.display().to_string();
    let args = [
        "--mission",
        "segregation",
        "--set",
        "cameras.down.position_m=[-0.5, 0.0, 1.7]",
        "--set",
        "cameras.down.look_at_m=[-0.5, 0.0, 0.0]",
        "--set",
        "cameras.down.resolution_px=[160, 120]",
        "--set",
        "cameras.down.depth_noise_m=0.0",
        "--set",
        "cameras.down.rate_hz=1.0",
        "--camera-images",
        &images_arg,
        "--quiet",
    ];
    let (code, text, stderr) = mission(&dir, "images", &args);
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&text).expect("a JSON report");
    let mut rgb: Vec<PathBuf> = std::fs::read_dir(&images)
        .expect("the images folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with("_rgb.png"))
        .collect();
    rgb.sort();
    // One capture per simulated second, from the first step.
    let expected = f(&report["sim_time_s"]).floor() as usize;
    assert!(
        rgb.len().abs_diff(expected) <= 1,
        "{} captures in {expected} s",
        rgb.len()
    );
    let first = &rgb[0];
    let (w, h, color, depth, pixels) = decode(first);
    assert_eq!(
        (w, h, color, depth),
        (160, 120, png::ColorType::Rgb, png::BitDepth::Eight)
    );
    // The table top straight below is lit from above: brighter than any of its sides.
    let centre = ((60 * 160 + 80) * 3) as usize;
    let top = scene::Scene::load(&repo().join("scenes/default.toml"), &[])
        .expect("the default scene")
        .tables["left"]
        .top_z_m;
    assert!(pixels[centre] > 150, "{:?}", &pixels[centre..centre + 3]);
    let depth_path = PathBuf::from(first.to_string_lossy().replace("_rgb.png", "_depth.png"));
    let (dw, dh, dcolor, dbits, depth_bytes) = decode(&depth_path);
    assert_eq!(
        (dw, dh, dcolor, dbits),
        (160, 120, png::ColorType::Grayscale, png::BitDepth::Sixteen)
    );
    let at = |i: usize, j: usize| {
        let k = 2 * (j * 160 + i);
        u16::from_be_bytes([depth_bytes[k], depth_bytes[k + 1]])
    };
    // Depth is z in the optical frame: the whole table top reads the camera's height above it.
    let expected_mm = ((1.7 - top) * 1000.0).round() as u16;
    for (i, j) in [(80, 60), (70, 55), (90, 66)] {
        assert_eq!(at(i, j), expected_mm, "pixel ({i}, {j})");
    }
}
