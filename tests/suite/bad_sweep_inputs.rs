//! End-to-end: bad value lists and arguments of the `sweep` binary (issue 8). Each must end
//! with exit code 2 before anything runs, one stderr line naming the flag and argument (or the
//! scene file and key), no panic, and no output written (a `--resume` of a directory that
//! holds no sweep, or another one, leaves it as it was).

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
    /// The output directory exists beforehand and holds this file (name, text); it must be
    /// left as it was.
    holds: Option<(&'static str, &'static str)>,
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
        holds: None,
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
        holds: None,
    }
}

/// A `--resume` case whose output directory holds `file` (name, text) beforehand.
const fn holding(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
    file: (&'static str, &'static str),
) -> Case {
    Case {
        name,
        args,
        needles,
        usage_error: false,
        holds: Some(file),
    }
}

/// The manifest of a sweep of `gripper.force_n=1,2`, one seed, on the default scene.
const FORCE_1_2_MANIFEST: &str = r#"{
  "format": 1,
  "spec": {
    "scene": "scenes/default.toml",
    "set": [],
    "missions": [],
    "params": [{"key": "gripper.force_n", "values": ["1", "2"]}],
    "seeds": 1
  },
  "points": 2,
  "shard": null
}
"#;

fn catalogue() -> Vec<Case> {
    let mut cases = param_cases();
    cases.extend(range_cases());
    cases.extend(scene_cases());
    cases.extend(flag_cases());
    cases.extend(resume_cases());
    cases
}

/// `--param KEY=VALUES` lists that do not parse.
fn param_cases() -> Vec<Case> {
    vec![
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
    ]
}

/// `--param` ranges that do not parse, and a key swept twice.
fn range_cases() -> Vec<Case> {
    vec![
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
    ]
}

/// Values that are not overrides of the scene, and a scene that does not load.
fn scene_cases() -> Vec<Case> {
    vec![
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
    ]
}

/// Flags clap refuses.
fn flag_cases() -> Vec<Case> {
    vec![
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
        usage(
            "resume-a-threshold-search",
            &["--find-threshold", "gripper.force_n=1:2", "--resume"],
            &["error:", "--resume", "--find-threshold"],
        ),
    ]
}

/// `--resume` of a directory that holds no sweep, or another one.
fn resume_cases() -> Vec<Case> {
    vec![
        case(
            "resume-no-directory",
            &["--param", "gripper.force_n=1,2", "--resume"],
            &["resume-no-directory: cannot resume: no such directory"],
        ),
        holding(
            "resume-not-a-sweep",
            &["--param", "gripper.force_n=1,2", "--resume"],
            &["resume-not-a-sweep: cannot resume: no sweep.json"],
            ("notes.txt", "not a sweep\n"),
        ),
        holding(
            "resume-another-grid",
            &["--param", "gripper.force_n=1,2,3", "--resume"],
            &[
                "sweep.json: cannot resume: the grid differs",
                "started with --param gripper.force_n=1,2,",
                "this one has --param gripper.force_n=1,2,3",
            ],
            ("sweep.json", FORCE_1_2_MANIFEST),
        ),
        holding(
            "resume-other-seeds",
            &[
                "--param",
                "gripper.force_n=1,2",
                "--seeds",
                "3",
                "--perturb-position-m",
                "0.005",
                "--resume",
            ],
            &[
                "sweep.json: cannot resume: the seed count differs",
                "started with 1 seed,",
                "this one has 3 seeds",
            ],
            ("sweep.json", FORCE_1_2_MANIFEST),
        ),
        holding(
            "resume-other-overrides",
            &[
                "--param",
                "gripper.force_n=1,2",
                "--perturb-position-m",
                "0.005",
                "--resume",
            ],
            &[
                "sweep.json: cannot resume: the scene's overrides differ",
                "this one has --set perturb.position_m=0.005",
            ],
            ("sweep.json", FORCE_1_2_MANIFEST),
        ),
        holding(
            "resume-not-a-manifest",
            &["--param", "gripper.force_n=1,2", "--resume"],
            &["sweep.json: cannot resume: not a sweep manifest"],
            ("sweep.json", "{\"format\": 1}\n"),
        ),
    ]
}

/// `Some` when `dir` holds exactly the file `holds` names, with its text.
fn as_it_was(dir: &std::path::Path, holds: Option<(&str, &str)>) -> Option<()> {
    let (file, text) = holds?;
    let names: Vec<_> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .collect();
    let same = names == [file] && std::fs::read_to_string(dir.join(file)).ok()? == text;
    same.then_some(())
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
        if let Some((file, text)) = case.holds {
            std::fs::create_dir_all(&out_dir).expect("the case's directory");
            std::fs::write(out_dir.join(file), text).expect("the case's file");
        }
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
        if out_dir.exists() && as_it_was(&out_dir, case.holds).is_none() {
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
