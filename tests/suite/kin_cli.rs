//! End-to-end tests of the `kin` binary: FK golden values, IK round trips, the three pose
//! forms, each joint vector listed once at singularities, the URDF chain against the DH model
//! (the official UR5 URDF in `../shared` and the project's own), one answer per line with an
//! error line for each bad one, exit codes, and the help text.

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

/// `../shared/<relative>`, or None (with a line saying what is missing and where it comes
/// from) on a checkout without `../shared` beside it; `.ci/run` requires it.
fn shared(relative: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(relative);
    if path.exists() {
        return Some(path);
    }
    eprintln!(
        "skipped: {} is missing: the third-party robot descriptions live in ../shared/third_party beside the checkout (never copied into it)",
        path.display()
    );
    None
}

fn kin(args: &[&str], stdin: &str) -> Output {
    kin_bytes(args, stdin.as_bytes())
}

/// Runs `kin` on raw stdin bytes, written from a thread so that a long input and a long answer
/// cannot block each other on full pipes.
fn kin_bytes(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kin"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("kin starts");
    let mut pipe = child.stdin.take().expect("stdin is piped");
    let input = stdin.to_vec();
    let writer = std::thread::spawn(move || pipe.write_all(&input));
    let out = child.wait_with_output().expect("kin finishes");
    // kin may exit before reading (a bad URDF): then the pipe is closed.
    if let Err(e) = writer.join().expect("the writer thread does not panic") {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    out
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
        assert!(
            ik.get("merged").is_none(),
            "a regular pose is answered as before: {ik}"
        );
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

/// Checks that `answer` is the error line for stdin line `line`, its message containing
/// `message`.
fn assert_error_line(answer: &Value, line: u64, message: &str) {
    let object = answer.as_object().expect("an error line is an object");
    assert_eq!(object.len(), 2, "only line and error: {answer}");
    assert_eq!(answer["line"].as_u64(), Some(line), "{answer}");
    let error = answer["error"].as_str().expect("error is a string");
    assert!(
        error.contains(message),
        "{error:?} should contain {message:?}"
    );
    assert!(
        !error.contains("stdin line"),
        "the number is in \"line\": {error}"
    );
}

#[test]
fn every_line_gets_one_answer_and_bad_lines_exit_2_at_the_end() {
    let good = q_line(&[0.0; 6]);
    let other = q_line(&[0.1, -1.0, 1.0, 0.0, 1.0, 0.0]);
    let fk_of = |line: &str| kin_ok(&["fk"], line).remove(0);
    // (line, expected error message or None for a good line); line numbers count from 1.
    let lines: [(&[u8], Option<&str>); 10] = [
        (good.as_bytes(), None),
        (
            b"{\"q\": [1, 2, 3, 4, 5]}",
            Some("expected 6 joint values, got 5"),
        ),
        (other.as_bytes(), None),
        (b"not json", Some("not valid JSON")),
        (
            b"{\"q\": [0, 0, 0, 0, 0, 1e999]}",
            Some("number out of range"),
        ),
        (
            b"{\"q\": [0, 0, 0, 0, 0, 0], \"p\": 1}",
            Some("unknown field `p`"),
        ),
        (b"{\"q\": [0, 0, \"a\", 0, 0, 0]}", Some("invalid type")),
        (b"[[0, 0, 0, 0, 0, 0]]", Some("expected a JSON object")),
        (b"{\"q\": [0, 0, 0, 0, 0, \xff]}", Some("not valid UTF-8")),
        (other.as_bytes(), None),
    ];
    // A blank line (not answered, but counted) and a CRLF line ending in the middle.
    let mut input = Vec::new();
    for (i, (line, _)) in lines.iter().enumerate() {
        input.extend_from_slice(line);
        input.extend_from_slice(if i == 2 { b"\r\n" } else { b"\n" });
        if i == 0 {
            input.extend_from_slice(b"  \n");
        }
    }
    let out = kin_bytes(&["fk"], &input);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let answers: Vec<Value> = String::from_utf8(out.stdout)
        .expect("stdout is UTF-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("every answer is JSON"))
        .collect();
    assert_eq!(answers.len(), lines.len(), "one answer per non-blank line");
    let mut stderr_lines = stderr.lines();
    for (i, ((line, error), answer)) in lines.iter().zip(&answers).enumerate() {
        // Stdin line numbers: the blank line after the first one counts.
        let number = if i == 0 { 1 } else { i as u64 + 2 };
        match error {
            None => {
                let text = std::str::from_utf8(line).expect("good lines are UTF-8");
                assert_eq!(answer, &fk_of(text), "line {number}");
            }
            Some(message) => {
                assert_error_line(answer, number, message);
                let stderr_line = stderr_lines.next().unwrap_or_default();
                assert!(
                    stderr_line.starts_with(&format!("kin: stdin line {number}: "))
                        && stderr_line.contains(message),
                    "{stderr_line}"
                );
            }
        }
    }
    assert_eq!(stderr_lines.next(), None, "one stderr line per bad line");

    // The same for ik: a bad line in the middle of good ones.
    let ur5 = UrModel::ur5();
    let target = t_line(&ur5.base_from_tool0(&[0.3, -1.1, 1.2, -0.9, 1.3, -0.4]));
    let input = format!("{target}\n{{\"T\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}\n{target}\n");
    let out = kin(&["ik"], &input);
    assert_eq!(out.status.code(), Some(2));
    let answers: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every answer is JSON"))
        .collect();
    assert_eq!(answers.len(), 3);
    assert_eq!(answers[0]["status"], "ok");
    assert_error_line(&answers[1], 2, "\"T\" must be 4 rows of 4 numbers");
    assert_eq!(answers[2], answers[0]);
}

#[test]
fn bad_ik_lines_name_the_problem() {
    let identity = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
    let cases = [
        (
            "{\"T\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}".to_owned(),
            "\"T\" must be 4 rows of 4 numbers",
        ),
        (
            "{\"T\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 2]]}".to_owned(),
            "last row",
        ),
        (
            "{\"T\": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}".to_owned(),
            "not a rotation",
        ),
        (
            "{\"T\": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}".to_owned(),
            "not a rotation",
        ),
        (
            format!("{{\"T\": {identity}, \"q_reference\": [0]}}"),
            "expected 6 q_reference values, got 1",
        ),
        (
            format!("{{\"T\": {identity}, \"rpy\": [0, 0, 0]}}"),
            "more than one pose: \"T\" and \"rpy\"",
        ),
        (
            format!("{{\"T\": {identity}, \"xyz\": [0, 0, 0], \"quat_xyzw\": [0, 0, 0, 1]}}"),
            "more than one pose: \"T\" and \"quat_xyzw\"",
        ),
        (
            "{\"xyz\": [0, 0, 0], \"quat_xyzw\": [0, 0, 0, 1], \"rpy\": [0, 0, 0]}".to_owned(),
            "more than one pose: \"quat_xyzw\" and \"rpy\"",
        ),
        (
            format!("{{\"T\": {identity}, \"xyz\": [0, 0, 0]}}"),
            "\"xyz\" goes with \"quat_xyzw\" or \"rpy\"",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 0.3]}".to_owned(),
            "\"xyz\" needs an orientation",
        ),
        (
            "{\"rpy\": [0, 0, 0]}".to_owned(),
            "\"rpy\" needs a position: \"xyz\"",
        ),
        (
            "{\"quat_xyzw\": [0, 0, 0, 1]}".to_owned(),
            "\"quat_xyzw\" needs a position: \"xyz\"",
        ),
        ("{}".to_owned(), "no pose"),
        (
            "{\"q_reference\": [0, 0, 0, 0, 0, 0]}".to_owned(),
            "no pose",
        ),
        (
            "{\"xyz\": [0.4, 0.2], \"rpy\": [0, 0, 0]}".to_owned(),
            "\"xyz\" must be 3 numbers, got 2",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 0.3], \"rpy\": [0, 0, 0, 0]}".to_owned(),
            "\"rpy\" must be 3 numbers, got 4",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 0.3], \"quat_xyzw\": [0, 0, 1]}".to_owned(),
            "\"quat_xyzw\" must be 4 numbers, got 3",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 0.3], \"quat_xyzw\": [0, 0, 0, 0]}".to_owned(),
            "must be a unit quaternion",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 0.3], \"quat_xyzw\": [0, 0, 0, 1.000002]}".to_owned(),
            "got norm 1.000002",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 1e999], \"rpy\": [0, 0, 0]}".to_owned(),
            "number out of range",
        ),
        (
            "{\"xyz\": [0.4, 0.2, 0.3], \"rpy\": [0, 0, 0], \"frame\": \"base\"}".to_owned(),
            "unknown field `frame`",
        ),
        ("7".to_owned(), "expected an object with \"T\""),
    ];
    for (line, message) in cases {
        let out = kin(&["ik"], &format!("{line}\n"));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{line}: {stderr}");
        assert!(stderr.starts_with("kin: stdin line 1: "), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(stdout.lines().count(), 1, "{line}: {stdout}");
        let answer: Value = serde_json::from_str(stdout.trim()).expect("the error line is JSON");
        assert_error_line(&answer, 1, message);
    }
}

/// The `xyz` + `quat_xyzw` and `xyz` + `rpy` forms of a 4x4 pose, worked out here from the
/// matrix (the rpy by the fixed-axis formulas, independently of `kin`).
fn other_pose_forms(m: &Matrix4<f64>) -> [String; 2] {
    let xyz = [m[(0, 3)], m[(1, 3)], m[(2, 3)]];
    let q = pose(m).rotation;
    let quat = [q.i, q.j, q.k, q.w];
    // R = Rz(y) Ry(p) Rx(r): r20 = -sin p, r21 = cos p sin r, r22 = cos p cos r,
    // r10 = sin y cos p, r00 = cos y cos p.
    let pitch = (-m[(2, 0)]).atan2(m[(0, 0)].hypot(m[(1, 0)]));
    let roll = m[(2, 1)].atan2(m[(2, 2)]);
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    [
        serde_json::json!({ "xyz": xyz, "quat_xyzw": quat }).to_string(),
        serde_json::json!({ "xyz": xyz, "rpy": [roll, pitch, yaw] }).to_string(),
    ]
}

/// Every solution of `a` within `SAME_SOLUTION_TOLERANCE_RAD` of the same-index one of `b`,
/// with the same branches and status.
fn assert_same_ik(a: &Value, b: &Value) {
    assert_eq!(a["status"], b["status"], "{a}\n{b}");
    assert_eq!(a["branches"], b["branches"], "{a}\n{b}");
    assert_eq!(a["degenerate"], b["degenerate"], "{a}\n{b}");
    let (sa, sb) = (&a["solutions"], &b["solutions"]);
    let (sa, sb) = (
        sa.as_array().expect("solutions"),
        sb.as_array().expect("solutions"),
    );
    assert_eq!(sa.len(), sb.len());
    for (x, y) in sa.iter().zip(sb) {
        let (x, y) = (joints(x), joints(y));
        assert!(
            x.iter()
                .zip(&y)
                .all(|(p, q)| kinematics::wrap_to_pi(p - q).abs() < SAME_SOLUTION_TOLERANCE_RAD),
            "{x:?} vs {y:?}"
        );
    }
}

/// The same pose in two forms differs only by the rounding of a quaternion or an rpy
/// conversion; the IK answers then differ by about as much (rad).
const SAME_SOLUTION_TOLERANCE_RAD: f64 = 1e-9;

#[test]
fn quaternion_and_rpy_poses_give_the_same_ik_as_the_matrix() {
    let ur5 = UrModel::ur5();
    let qs = sample_configurations();
    let fk_input: String = qs.iter().map(|q| q_line(q) + "\n").collect();
    let fk_out = kin_ok(&["fk"], &fk_input);
    let mut input = String::new();
    for fk in &fk_out {
        let [quat, rpy] = other_pose_forms(&matrix(fk));
        input += &format!("{fk}\n{quat}\n{rpy}\n");
    }
    let out = kin_ok(&["ik"], &input);
    assert_eq!(out.len(), 3 * qs.len());
    for ((q, fk), answers) in qs.iter().zip(&fk_out).zip(out.chunks(3)) {
        let target = pose(&matrix(fk));
        for answer in answers {
            assert_eq!(answer["status"], "ok", "{answer}");
            assert_same_ik(&answers[0], answer);
            // FK round trip: every solution puts the flange back on the pose, q among them.
            let solutions = answer["solutions"].as_array().expect("solutions");
            for s in solutions {
                let e = pose_error(&ur5.base_from_tool0(&joints(s)), &target);
                assert!(e.position_m < REPRODUCE_TOLERANCE && e.rotation_rad < REPRODUCE_TOLERANCE);
            }
            assert!(
                solutions.iter().any(|s| joints(s)
                    .iter()
                    .zip(q)
                    .all(|(a, b)| kinematics::wrap_to_pi(a - b).abs() < 1e-6)),
                "{q:?} not in {answer}"
            );
        }
    }

    // A hand case of the rpy convention: r = 90 deg about x, then y = 90 deg about z (fixed
    // axes) sends x to y, y to z, z to x.
    #[rustfmt::skip]
    let rz_ry_rx = Matrix4::new(0.0, 0.0, 1.0, 0.4,
                                1.0, 0.0, 0.0, -0.2,
                                0.0, 1.0, 0.0, 0.3,
                                0.0, 0.0, 0.0, 1.0);
    let t = serde_json::json!({ "T": (0..4).map(|r| (0..4).map(|c| rz_ry_rx[(r, c)]).collect::<Vec<_>>()).collect::<Vec<_>>() });
    let rpy = format!("{{\"xyz\": [0.4, -0.2, 0.3], \"rpy\": [{FRAC_PI_2}, 0, {FRAC_PI_2}]}}");
    let out = kin_ok(&["ik"], &format!("{t}\n{rpy}\n"));
    assert!(
        !out[0]["solutions"]
            .as_array()
            .expect("solutions")
            .is_empty(),
        "{}",
        out[0]
    );
    assert_same_ik(&out[0], &out[1]);

    // A quaternion within 1e-6 of unit norm is normalised: the same answer as the unit one.
    let [quat, _] = other_pose_forms(&matrix(&fk_out[0]));
    let mut scaled: Value = serde_json::from_str(&quat).expect("JSON");
    for v in scaled["quat_xyzw"].as_array_mut().expect("quat") {
        *v = Value::from(v.as_f64().expect("number") * (1.0 + 5e-7));
    }
    let out = kin_ok(&["ik"], &format!("{quat}\n{scaled}\n"));
    assert_same_ik(&out[0], &out[1]);
}

/// Two listed solutions are distinct when some joint differs by more than this (rad).
const DISTINCT_TOLERANCE_RAD: f64 = 1e-9;

fn assert_listed_once(answer: &Value, expected_labels: &[String]) {
    let solutions: Vec<Joints> = answer["solutions"]
        .as_array()
        .expect("solutions")
        .iter()
        .map(joints)
        .collect();
    let branches = answer["branches"].as_array().expect("branches");
    assert_eq!(branches.len(), solutions.len(), "{answer}");
    for (i, a) in solutions.iter().enumerate() {
        for b in &solutions[i + 1..] {
            assert!(
                a.iter()
                    .zip(b)
                    .any(|(x, y)| kinematics::wrap_to_pi(x - y).abs() > DISTINCT_TOLERANCE_RAD),
                "listed twice: {a:?} and {b:?}"
            );
        }
    }
    // Every branch the solver found is in exactly one merged entry, the first under its
    // solution's label.
    let merged = answer["merged"]
        .as_array()
        .expect("merged at a singularity");
    assert_eq!(merged.len(), solutions.len(), "{answer}");
    let mut labels: Vec<String> = Vec::new();
    for (entry, label) in merged.iter().zip(branches) {
        let entry_branches = entry["branches"].as_array().expect("merged branches");
        assert_eq!(&entry_branches[0], label, "{answer}");
        // At the wrist singularity the wrist up and down branches give the same joints, so
        // a degenerate solution always stands for two or more branches.
        assert_eq!(entry["degenerate"], entry_branches.len() > 1, "{answer}");
        labels.extend(
            entry_branches
                .iter()
                .map(|b| b.as_str().expect("label").to_owned()),
        );
    }
    let mut sorted = labels.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(
        sorted.len(),
        labels.len(),
        "a branch in two entries: {answer}"
    );
    let mut expected = expected_labels.to_vec();
    expected.sort();
    assert_eq!(sorted, expected, "{answer}");
}

#[test]
fn ik_at_singular_poses_lists_each_joint_vector_once() {
    let ur5 = UrModel::ur5();
    let zero_fk = kin_ok(&["fk"], &q_line(&[0.0; 6]));
    let zero = zero_fk[0].to_string();
    let zero_ref = zero.replace('}', ",\"q_reference\":[0,0,0,0,0,0]}");
    // Wrist singular on the left shoulder only, elbow bent.
    let wrist = t_line(&ur5.base_from_tool0(&[0.2, -1.0, 1.3, -0.7, 0.0, 0.4]));
    let out = kin_ok(&["ik"], &format!("{zero}\n{zero_ref}\n{wrist}\n"));
    let labels = |q: &Joints| -> Vec<String> {
        ur5.ik_tool0(&ur5.base_from_tool0(q), 0.0)
            .iter()
            .map(|s| s.branch.to_string())
            .collect()
    };

    // q = 0: the wrist is singular (sin q5 = 0) and the arm stretched (q3 = 0).
    assert_eq!(out[0]["status"], "degenerate");
    assert_eq!(out[0]["degenerate"], true);
    assert_listed_once(&out[0], &labels(&[0.0; 6]));
    let solutions = out[0]["solutions"].as_array().expect("solutions");
    assert_eq!(solutions.len(), 2, "{}", out[0]);
    assert!(
        joints(&solutions[0]).iter().all(|v| v.abs() < 1e-9),
        "{}",
        out[0]
    );
    assert_eq!(
        out[0]["merged"][0]["branches"].as_array().map(Vec::len),
        Some(4)
    );
    assert_eq!(out[0]["merged"][0]["degenerate"], true);
    // The nearest solution is named by the label it is listed under.
    assert_eq!(
        out[1]["nearest_branch"], out[1]["branches"][0],
        "{}",
        out[1]
    );
    assert_listed_once(&out[1], &labels(&[0.0; 6]));

    // Wrist singular, elbow bent: the left shoulder's wrist up/down pairs merge.
    assert_eq!(out[2]["status"], "degenerate");
    assert_listed_once(&out[2], &labels(&[0.2, -1.0, 1.3, -0.7, 0.0, 0.4]));
    assert_eq!(
        out[2]["solutions"].as_array().map(Vec::len),
        Some(6),
        "{}",
        out[2]
    );
}

#[test]
fn help_documents_q_reference_and_the_input_forms() {
    for args in [&["--help"][..], &["ik", "--help"][..]] {
        let out = kin(args, "");
        assert_eq!(out.status.code(), Some(0));
        let help = String::from_utf8_lossy(&out.stdout);
        for needle in [
            "\"q_reference\": [6 numbers], joint values in rad",
            "theta6 reference (rad) used at the wrist singularity",
            "--q6-reference (default 0 rad)",
            "\"nearest\"",
            "\"quat_xyzw\": [qx, qy, qz, qw]",
            "within 1e-6",
            "\"rpy\": [r, p, y]",
            "R = Rz(y) Ry(p) Rx(r)",
            "{\"line\": N, \"error\": \"...\"}",
            "\"merged\"",
            "Exit codes: 0",
        ] {
            assert!(
                help.contains(needle),
                "kin {args:?} lacks {needle:?}:\n{help}"
            );
        }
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
    let Some(urdf) = shared("third_party/ur5_ros2/ur5.urdf") else {
        return;
    };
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
    let Some(urdf) = shared("third_party/ur5_ros2/ur5.urdf") else {
        return;
    };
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
