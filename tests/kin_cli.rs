//! End-to-end tests of the `kin` binary: FK golden values, IK round trips, the URDF chain
//! against the DH model (the official UR5 URDF in `../shared` and the project's own), and the
//! exit code and message for bad input.

use std::f64::consts::FRAC_PI_2;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use kinematics::{Joints, UrModel, base_link_from_base, pose_error};
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion};
use serde_json::Value;

/// FK printed by `kin` against the same FK computed in-process: only the JSON round trip
/// (exact for f64) and the frame conversion separate them.
const SAME_FK_TOLERANCE: f64 = 1e-12;
/// Hand-computed golden flange positions (m) and rotation elements.
const GOLDEN_TOLERANCE: f64 = 1e-12;
/// A URDF chain against the DH model (m and rad): the official UR5 URDF carries calibration
/// artefacts (1e-11 m offsets, 1.570796327 for pi/2) worth a few 1e-10.
const URDF_VS_DH_TOLERANCE: f64 = 1e-9;
/// IK solutions must reproduce the pose to this (m and rad).
const REPRODUCE_TOLERANCE: f64 = 1e-9;

fn shared(relative: &str) -> PathBuf {
    // CI clones the repository elsewhere with a copy of shared/ beside it.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(relative)
}

fn kin(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kin"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("kin starts");
    let written = child
        .stdin
        .take()
        .expect("stdin is piped")
        .write_all(stdin.as_bytes());
    // kin may exit before reading (a bad URDF, a bad line): then the pipe is closed.
    if let Err(e) = written {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    child.wait_with_output().expect("kin finishes")
}

/// Runs `kin`, requires exit 0 and no stderr, and parses every stdout line.
fn kin_ok(args: &[&str], stdin: &str) -> Vec<Value> {
    let out = kin(args, stdin);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "kin {args:?} failed: {stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    String::from_utf8(out.stdout)
        .expect("stdout is UTF-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("stdout lines are JSON"))
        .collect()
}

fn q_line(q: &Joints) -> String {
    serde_json::json!({ "q": q }).to_string()
}

fn t_line(pose: &Isometry3<f64>) -> String {
    let m = pose.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| m[(r, c)]).collect())
        .collect();
    serde_json::json!({ "T": rows }).to_string()
}

fn matrix(value: &Value) -> Matrix4<f64> {
    let rows = value["T"].as_array().expect("T is an array");
    assert_eq!(rows.len(), 4);
    Matrix4::from_fn(|r, c| rows[r][c].as_f64().expect("T holds numbers"))
}

fn pose(m: &Matrix4<f64>) -> Isometry3<f64> {
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

fn joints(value: &Value) -> Joints {
    let a = value.as_array().expect("joints are an array");
    assert_eq!(a.len(), 6);
    std::array::from_fn(|i| a[i].as_f64().expect("joints are numbers"))
}

/// A fixed spread of configurations (no RNG needed), some beyond +-pi.
fn sample_configurations() -> Vec<Joints> {
    (0..40)
        .map(|k| std::array::from_fn(|i| (f64::from(k * 7 + i as i32 * 13) * 0.7361).sin() * 6.0))
        .collect()
}

#[test]
fn fk_golden_values_of_the_seed_report() {
    let ninety = [FRAC_PI_2, 0.0, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0];
    let input = format!("{}\n{}\n", q_line(&[0.0; 6]), q_line(&ninety));
    let out = kin_ok(&["fk"], &input);
    assert_eq!(out.len(), 2);
    #[rustfmt::skip]
    let expected = [
        // q = 0: arm along -x of the DH base, tool z along -y (robot-facts.md 1.1).
        Matrix4::new(1.0, 0.0, 0.0, -0.81725,
                     0.0, 0.0, -1.0, -0.19145,
                     0.0, 1.0, 0.0, -0.005491,
                     0.0, 0.0, 0.0, 1.0),
        // q = [90, 0, 90, 0, 90, 0] deg: flange at (d4, a2 + d5, d1 + a3 - d6), tool down.
        Matrix4::new(1.0, 0.0, 0.0, 0.10915,
                     0.0, -1.0, 0.0, -0.33035,
                     0.0, 0.0, -1.0, -0.385391,
                     0.0, 0.0, 0.0, 1.0),
    ];
    for (value, expected) in out.iter().zip(expected) {
        let got = matrix(value);
        assert!((got - expected).abs().max() < GOLDEN_TOLERANCE, "{got}");
    }
}

#[test]
fn fk_robot_option_selects_the_parameters() {
    let out = kin_ok(&["--robot", "ur10", "fk"], &q_line(&[0.0; 6]));
    let t = matrix(&out[0]);
    assert!((t[(0, 3)] + 0.612 + 0.5723).abs() < GOLDEN_TOLERANCE);
    // The option also works after the subcommand.
    let after = kin_ok(&["fk", "--robot", "ur10"], &q_line(&[0.0; 6]));
    assert_eq!(after, out);
}

#[test]
fn ik_round_trip_finds_q_and_every_solution_reproduces_the_pose() {
    let ur5 = UrModel::ur5();
    let qs = sample_configurations();
    let fk_input: String = qs.iter().map(|q| q_line(q) + "\n").collect();
    let fk_out = kin_ok(&["fk"], &fk_input);
    assert_eq!(fk_out.len(), qs.len());
    let ik_input: String = fk_out.iter().map(|v| v.to_string() + "\n").collect();
    let ik_out = kin_ok(&["ik"], &ik_input);
    assert_eq!(ik_out.len(), qs.len());
    for ((q, fk), ik) in qs.iter().zip(&fk_out).zip(&ik_out) {
        let target = pose(&matrix(fk));
        assert!(pose_error(&target, &ur5.base_from_tool0(q)).position_m < SAME_FK_TOLERANCE);
        assert_eq!(ik["status"], "ok", "{ik}");
        assert_eq!(ik["degenerate"], false);
        let solutions = ik["solutions"].as_array().expect("solutions");
        let branches = ik["branches"].as_array().expect("branches");
        assert_eq!(solutions.len(), branches.len());
        assert!(!solutions.is_empty());
        let mut found = false;
        for s in solutions {
            let s = joints(s);
            assert!(
                s.iter()
                    .all(|v| *v > -std::f64::consts::PI && *v <= std::f64::consts::PI)
            );
            let e = pose_error(&ur5.base_from_tool0(&s), &target);
            assert!(e.position_m < REPRODUCE_TOLERANCE && e.rotation_rad < REPRODUCE_TOLERANCE);
            found |= s
                .iter()
                .zip(q)
                .all(|(a, b)| kinematics::wrap_to_pi(a - b).abs() < 1e-6);
        }
        assert!(found, "{q:?} not in {ik}");
        for b in branches {
            let b = b.as_str().expect("branch label");
            assert_eq!(b.split('/').count(), 3, "{b}");
        }
    }
}

#[test]
fn ik_with_a_reference_reports_the_nearest_solution() {
    let ur5 = UrModel::ur5();
    let q = [3.5, -1.2, 1.4, -1.8, -1.5, 5.0];
    let target = ur5.base_from_tool0(&q);
    let line = t_line(&target).replace('}', &format!(",\"q_reference\":{:?}}}", q));
    let out = kin_ok(&["ik"], &line);
    let nearest = joints(&out[0]["nearest"]);
    for i in 0..6 {
        assert!((nearest[i] - q[i]).abs() < 1e-9, "{nearest:?}");
    }
    assert!(out[0]["nearest_branch"].is_string());
}

#[test]
fn ik_reports_unreachable_and_degenerate_poses() {
    let ur5 = UrModel::ur5();
    let far = Isometry3::translation(2.0, 0.0, 0.3);
    let singular = ur5.base_from_tool0(&[0.2, -1.0, 1.3, -0.7, 0.0, 0.4]);
    let input = format!("{}\n\n   \n{}\n", t_line(&far), t_line(&singular));
    let out = kin_ok(&["ik", "--q6-reference", "0.4"], &input);
    assert_eq!(out.len(), 2, "blank lines are skipped");
    assert_eq!(out[0]["status"], "unreachable");
    assert_eq!(out[0]["reason_code"], "beyond_reach");
    assert!(
        out[0]["reason"]
            .as_str()
            .is_some_and(|r| r.contains("reach"))
    );
    assert_eq!(out[0]["solutions"], Value::Array(vec![]));
    assert_eq!(out[1]["status"], "degenerate");
    assert_eq!(out[1]["degenerate"], true);
    assert!(out[1].get("reason").is_none());
    let first = joints(&out[1]["solutions"][0]);
    assert!((first[5] - 0.4).abs() < 1e-12, "{first:?}");
}

#[test]
fn malformed_lines_stop_with_exit_2_and_the_line_number() {
    let good = q_line(&[0.0; 6]);
    let cases = [
        (
            format!("{good}\n{good}\n{{\"q\": [1, 2, 3, 4, 5]}}\n{good}\n"),
            "stdin line 3: expected 6 joint values, got 5",
            2,
        ),
        (format!("{good}\nnot json\n"), "stdin line 2: ", 1),
        (
            "{\"q\": [0, 0, 0, 0, 0, 1e999]}\n".to_owned(),
            "stdin line 1: ",
            0,
        ),
        (
            "{\"p\": [0, 0, 0, 0, 0, 0]}\n".to_owned(),
            "stdin line 1: ",
            0,
        ),
        (
            "{\"q\": [0, 0, \"a\", 0, 0, 0]}\n".to_owned(),
            "stdin line 1: ",
            0,
        ),
    ];
    for (input, message, answered) in cases {
        let out = kin(&["fk"], &input);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{input}: {stderr}");
        assert!(
            stderr.starts_with("kin: ") && stderr.contains(message),
            "{stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).lines().count(),
            answered
        );
    }

    let bad_ik = [
        "{\"T\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}",
        "{\"T\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 2]]}",
        "{\"T\": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}",
        "{\"T\": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}",
        "{\"T\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], \"q_reference\": [0]}",
    ];
    for line in bad_ik {
        let out = kin(&["ik"], &format!("{line}\n"));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{line}: {stderr}");
        assert!(stderr.starts_with("kin: stdin line 1: "), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

fn urdf_fk_matches_dh(urdf: &Path, base: &str, base_from_dh_base: Isometry3<f64>) {
    let ur5 = UrModel::ur5();
    let qs = sample_configurations();
    let input: String = qs.iter().map(|q| q_line(q) + "\n").collect();
    let path = urdf.to_str().expect("UTF-8 path");
    let out = kin_ok(
        &["fk", "--urdf", path, "--base", base, "--tip", "tool0"],
        &input,
    );
    assert_eq!(out.len(), qs.len());
    for (q, value) in qs.iter().zip(&out) {
        let got = matrix(value);
        let expected = (base_from_dh_base * ur5.base_from_tool0(q)).to_homogeneous();
        assert!(
            (got - expected).abs().max() < URDF_VS_DH_TOLERANCE,
            "{}: q = {q:?}\n{got}{expected}",
            urdf.display()
        );
    }
}

#[test]
fn official_ur5_urdf_base_to_tool0_equals_the_dh_fk() {
    let urdf = shared("third_party/ur5_ros2/ur5.urdf");
    assert!(urdf.is_file(), "{} is missing", urdf.display());
    urdf_fk_matches_dh(&urdf, "base", Isometry3::identity());
    // base_link is base turned by pi about z.
    urdf_fk_matches_dh(&urdf, "base_link", base_link_from_base());
    // And `kin fk` itself prints the same as the URDF, line for line.
    let input: String = sample_configurations()
        .iter()
        .map(|q| q_line(q) + "\n")
        .collect();
    let dh = kin_ok(&["fk"], &input);
    let path = urdf.to_str().expect("UTF-8 path");
    let from_urdf = kin_ok(
        &["fk", "--urdf", path, "--base", "base", "--tip", "tool0"],
        &input,
    );
    for (a, b) in dh.iter().zip(&from_urdf) {
        assert!((matrix(a) - matrix(b)).abs().max() < URDF_VS_DH_TOLERANCE);
    }
}

#[test]
fn project_ur5_urdf_base_to_tool0_equals_the_dh_fk() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/ur5/ur5.urdf");
    urdf_fk_matches_dh(&urdf, "base", Isometry3::identity());
    urdf_fk_matches_dh(&urdf, "base_link", base_link_from_base());
}

#[test]
fn urdf_problems_are_one_line_and_exit_2() {
    let urdf = shared("third_party/ur5_ros2/ur5.urdf");
    let path = urdf.to_str().expect("UTF-8 path");
    let cases: [(Vec<&str>, &str); 3] = [
        (
            vec!["fk", "--urdf", "/nonexistent/robot.urdf"],
            "/nonexistent/robot.urdf",
        ),
        (
            vec!["fk", "--urdf", path, "--tip", "no_such_link"],
            "unknown link 'no_such_link'",
        ),
        (
            vec!["fk", "--urdf", path, "--base", "base", "--tip", "base_link"],
            "stdin line 1: expected 0 joint values, got 6",
        ),
    ];
    for (args, message) in cases {
        let out = kin(&args, &q_line(&[0.0; 6]));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(message), "{stderr}");
    }
    // Usage errors are clap's, also exit 2.
    let out = kin(&["--robot", "ur7", "fk"], "");
    assert_eq!(out.status.code(), Some(2));
    let out = kin(&["fk", "--base", "base"], "");
    assert_eq!(out.status.code(), Some(2), "--base needs --urdf");
}

#[test]
fn fk_output_feeds_ik_unchanged_for_other_models() {
    for robot in ["ur3", "ur10", "ur3e", "ur5e", "ur10e"] {
        let model = UrModel::by_name(robot).expect("known model");
        let q = [0.3, -1.1, 1.2, -0.9, 1.3, -0.4];
        let fk = kin_ok(&["--robot", robot, "fk"], &q_line(&q));
        let target = pose(&matrix(&fk[0]));
        assert!(pose_error(&target, &model.base_from_tool0(&q)).position_m < SAME_FK_TOLERANCE);
        let ik = kin_ok(&["--robot", robot, "ik"], &(fk[0].to_string() + "\n"));
        let n = ik[0]["solutions"].as_array().map_or(0, Vec::len);
        assert!(n >= 2, "{robot}: {}", ik[0]);
    }
}
