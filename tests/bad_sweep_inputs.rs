//! End-to-end: bad value lists and arguments of the `sweep` binary (issue 8). Each must end
//! with exit code 2 before anything runs, one stderr line naming the flag and argument (or the
//! scene file and key), no panic, and no output written.

use std::path::PathBuf;
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One bad command line and what its one stderr line must contain.
struct Case {
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
    /// clap rejected the command line itself: an `error:` line, then a usage hint.
    usage_error: bool,
}

const fn case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        args,
        needles,
        usage_error: false,
    }
}

const fn usage(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        args,
        needles,
        usage_error: true,
    }
}

fn catalogue() -> Vec<Case> {
    vec![
        // --- --param KEY=VALUES that do not parse ------------------------------------
        case(
            "no-equals",
            &["--param", "gripper.force_n"],
            &["--param gripper.force_n", "expected KEY=VALUES"],
        ),
        case(
            "empty-key",
            &["--param", "=1,2"],
            &["--param =1,2", "the key is empty"],
        ),
        case(
            "no-values",
            &["--param", "gripper.force_n="],
            &["--param gripper.force_n=", "no values"],
        ),
        case(
            "empty-list-item",
            &["--param", "gripper.force_n=1,,2"],
            &[
                "--param gripper.force_n=1,,2",
                "value 2 of the list is empty",
            ],
        ),
        case(
            "unbalanced-bracket",
            &["--param", "cubes.red.position_m=[0.1,0.5,0.725],[0.2"],
            &[
                "--param cubes.red.position_m=",
                "brackets or braces do not match",
            ],
        ),
        case(
            "unclosed-quote",
            &["--param", "robot.flange_link=\"tool0,flange"],
            &["--param robot.flange_link=", "a quote is not closed"],
        ),
        case(
            "range-missing-step",
            &["--param", "gripper.force_n=1:5"],
            &["--param gripper.force_n=1:5", "a range is START:STOP:STEP"],
        ),
        case(
            "range-zero-step",
            &["--param", "gripper.force_n=0:1:0"],
            &["--param gripper.force_n=0:1:0", "must not be 0"],
        ),
        case(
            "range-going-away",
            &["--param", "gripper.force_n=1:0:0.5"],
            &["--param gripper.force_n=1:0:0.5", "is empty"],
        ),
        case(
            "range-too-many-values",
            &["--param", "gripper.force_n=0:1:1e-9"],
            &[
                "--param gripper.force_n=0:1:1e-9",
                "more than the 10000 values",
            ],
        ),
        case(
            "range-not-finite",
            &["--param", "gripper.force_n=0:nan:0.1"],
            &[
                "--param gripper.force_n=0:nan:0.1",
                "`nan` is not a finite number",
            ],
        ),
        case(
            "log-range-from-zero",
            &["--param", "gripper.force_n=log:0:1:5"],
            &[
                "--param gripper.force_n=log:0:1:5",
                "START and STOP above 0",
            ],
        ),
        case(
            "log-range-fractional-count",
            &["--param", "gripper.force_n=log:0.1:1:2.5"],
            &["--param gripper.force_n=log:0.1:1:2.5", "a whole COUNT"],
        ),
        case(
            "log-range-missing-count",
            &["--param", "gripper.force_n=log:1:2"],
            &["--param gripper.force_n=log:1:2", "log:START:STOP:COUNT"],
        ),
        case(
            "repeated-key",
            &[
                "--param",
                "gripper.force_n=1,2",
                "--param",
                "gripper.force_n=3",
            ],
            &["gripper.force_n"],
        ),
        // --- values that are not overrides of the scene -----------------------------------
        case(
            "unknown-key",
            &["--param", "gripper.forse_n=1,2"],
            &["default.toml:", "gripper.forse_n", "unknown key"],
        ),
        case(
            "value-not-toml",
            &["--param", "gripper.force_n=1,strong"],
            &["default.toml:", "gripper.force_n", "is not a TOML value"],
        ),
        case(
            "index-out-of-range",
            &["--param", "missions[9].name=\"a\""],
            &["default.toml:", "missions[9].name", "no [9] to set"],
        ),
        case(
            "unknown-mission",
            &["--param", "gripper.force_n=1", "--mission", "juggling"],
            &["no mission named `juggling`"],
        ),
        case(
            "bad-base-override",
            &[
                "--param",
                "gripper.force_n=1",
                "--set",
                "gripper.speed_m_s=-1",
            ],
            &["default.toml:", "gripper.speed_m_s", "must be positive"],
        ),
        case("nothing-to-sweep", &["--seeds", "3"], &["nothing to sweep"]),
        // --- flags clap refuses -----------------------------------------------------------
        usage(
            "zero-seeds",
            &["--param", "gripper.force_n=1", "--seeds", "0"],
            &["error:", "'0'", "--seeds"],
        ),
        usage(
            "zero-jobs",
            &["--param", "gripper.force_n=1", "--jobs", "0"],
            &["error:", "'0'", "--jobs"],
        ),
        usage(
            "shard-out-of-range",
            &["--param", "gripper.force_n=1", "--shard", "3/2"],
            &["error:", "'3/2'", "--shard"],
        ),
    ]
}

#[test]
fn every_bad_sweep_argument_exits_2_with_one_line_before_anything_runs() {
    let cases = catalogue();
    assert!(cases.len() >= 20, "{} cases", cases.len());
    let dir = std::env::temp_dir().join(format!("bad-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut wrong = Vec::new();
    for case in &cases {
        let out_dir = dir.join(case.name);
        let out = Command::new(env!("CARGO_BIN_EXE_sweep"))
            .current_dir(repo())
            .env_remove("RUST_LOG")
            .args(case.args)
            .arg("--quiet")
            .arg("--out")
            .arg(&out_dir)
            .output()
            .expect("sweep runs");
        let code = out.status.code().unwrap_or(-1);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let lines: Vec<&str> = stderr.lines().collect();
        let mut problems = Vec::new();
        if code != 2 {
            problems.push(format!("exit {code}"));
        }
        if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
            problems.push("panic text".to_string());
        }
        if out_dir.exists() {
            problems.push("it wrote output".to_string());
        }
        let has_all = |l: &&str| case.needles.iter().all(|n| l.contains(n));
        if case.usage_error {
            if !lines.first().is_some_and(has_all) {
                problems.push(format!("the first line lacks {:?}", case.needles));
            }
        } else {
            if lines.len() != 1 {
                problems.push(format!("{} lines", lines.len()));
            }
            if !lines.iter().any(has_all) {
                problems.push(format!("no line has all of {:?}", case.needles));
            }
            if !lines.iter().all(|l| l.starts_with("sweep: ")) {
                problems.push("a line without the program's name".to_string());
            }
        }
        if !problems.is_empty() {
            wrong.push(format!(
                "{}: {}\n    {}",
                case.name,
                problems.join("; "),
                stderr.trim_end().replace('\n', "\n    ")
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        wrong.is_empty(),
        "{} of {} cases are wrong:\n{}",
        wrong.len(),
        cases.len(),
        wrong.join("\n")
    );
}
