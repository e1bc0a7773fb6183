//! End-to-end: the command line's behaviour around the runs, for `mission`, `sweep` and
//! `quality`: no colour codes in piped logs, a malformed `RUST_LOG` or `UR5CELL_FONT` stops
//! the program with exit 2 before anything runs, `--version` names the git commit, `--help`
//! lists the exit codes and the environment, `--bench` refuses 0 and the recording flags, and
//! the plots label every failure with its kind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The three binaries whose command line this file tests.
const BINARIES: [(&str, &str); 3] = [
    ("mission", env!("CARGO_BIN_EXE_mission")),
    ("sweep", env!("CARGO_BIN_EXE_sweep")),
    ("quality", env!("CARGO_BIN_EXE_quality")),
];

/// `bin` run from the repository root with `args` and `env` (`None`: removed), and none of
/// the variables under test inherited from the caller.
fn run(bin: &str, args: &[&str], env: &[(&str, Option<&str>)]) -> Output {
    let mut cmd = Command::new(bin);
    cmd.current_dir(repo())
        .env_remove("RUST_LOG")
        .env_remove("NO_COLOR")
        .env_remove("UR5CELL_FONT")
        .args(args);
    for (key, value) in env {
        match value {
            Some(v) => cmd.env(key, v),
            None => cmd.env_remove(key),
        };
    }
    cmd.output().expect("the binary runs")
}

fn code(out: &Output) -> i32 {
    out.status.code().unwrap_or(-1)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A mission run that logs at info and ends within a second: the segregation mission with a
/// 1 s budget (exit 1, `timeout`).
const SHORT_RUN: [&str; 4] = [
    "--mission",
    "segregation",
    "--set",
    "limits.mission_timeout_s=1",
];

#[test]
fn a_piped_log_has_no_colour_codes() {
    for env in [&[][..], &[("NO_COLOR", Some("1"))][..]] {
        let out = run(env!("CARGO_BIN_EXE_mission"), &SHORT_RUN, env);
        let stderr = text(&out.stderr);
        assert_eq!(code(&out), 1, "{stderr}");
        assert!(stderr.contains("INFO"), "no log at info: {stderr}");
        assert!(
            !stderr.contains('\u{1b}'),
            "escape codes in a piped log ({env:?}): {stderr:?}"
        );
    }
    // RUST_LOG still chooses what is logged.
    let out = run(
        env!("CARGO_BIN_EXE_mission"),
        &SHORT_RUN,
        &[("RUST_LOG", Some("error"))],
    );
    assert_eq!(code(&out), 1);
    assert!(!text(&out.stderr).contains("INFO"), "{}", text(&out.stderr));
}

#[test]
fn a_malformed_rust_log_is_exit_2_naming_it_before_anything_runs() {
    for (name, bin) in BINARIES {
        for bad in ["[[[", "info,runner=loud"] {
            let args: &[&str] = match name {
                "mission" => &SHORT_RUN,
                "sweep" => &["--param", "gripper.force_n=1", "--out", "/nonexistent/x"],
                _ => &["--random-scenes", "1"],
            };
            let out = run(bin, args, &[("RUST_LOG", Some(bad))]);
            let stderr = text(&out.stderr);
            assert_eq!(code(&out), 2, "{name} RUST_LOG={bad}: {stderr}");
            assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
            assert!(
                stderr.starts_with(&format!("{name}: RUST_LOG=")) && stderr.contains(bad),
                "{name}: {stderr}"
            );
            assert!(out.stdout.is_empty(), "{name} ran: {}", text(&out.stdout));
        }
    }
}

/// The commit `git` says the checkout is at, if git and the checkout's `.git` are there.
fn git_head() -> Option<String> {
    let out = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(repo())
        .output()
        .ok()?;
    let top = Command::new("git")
        .args(["rev-parse", "--show-toplevel"])
        .current_dir(repo())
        .output()
        .ok()?;
    let top = PathBuf::from(text(&top.stdout).trim());
    let at_root = top.canonicalize().ok() == repo().canonicalize().ok();
    (out.status.success() && at_root).then(|| text(&out.stdout).trim().to_string())
}

#[test]
fn the_version_names_the_commit() {
    let head = git_head();
    for (name, bin) in BINARIES {
        let out = run(bin, &["--version"], &[]);
        assert_eq!(code(&out), 0);
        let line = text(&out.stdout);
        let line = line.trim_end();
        let rest = line
            .strip_prefix(&format!("{name} {} (", env!("CARGO_PKG_VERSION")))
            .and_then(|r| r.strip_suffix(')'))
            .unwrap_or_else(|| panic!("{name} --version: {line:?}"));
        let hash = rest.strip_suffix("-dirty").unwrap_or(rest);
        match &head {
            Some(full) => assert!(
                hash.len() >= 7 && full.starts_with(hash),
                "{name} --version: {line:?}, HEAD is {full}"
            ),
            None => assert_eq!(rest, "unknown", "{name} --version: {line:?}"),
        }
    }
}

#[test]
fn help_lists_the_exit_codes_and_the_environment() {
    for (name, bin) in BINARIES {
        let out = run(bin, &["--help"], &[]);
        assert_eq!(code(&out), 0);
        let help = text(&out.stdout);
        let after = help
            .split_once("Exit codes:")
            .map(|(_, a)| a)
            .unwrap_or_else(|| panic!("{name} --help has no exit codes:\n{help}"));
        for code in ["0  ", "1  ", "2  "] {
            assert!(
                after.lines().any(|l| l.trim_start().starts_with(code)),
                "{name} --help: no exit code {code:?}:\n{help}"
            );
        }
        let mut variables = vec!["RUST_LOG", "NO_COLOR"];
        if name != "quality" {
            variables.push("UR5CELL_FONT");
        }
        let environment = after
            .split_once("Environment:")
            .map(|(_, e)| e)
            .unwrap_or_else(|| panic!("{name} --help has no environment:\n{help}"));
        for variable in variables {
            assert!(
                environment
                    .lines()
                    .any(|l| l.trim_start().starts_with(variable)),
                "{name} --help: no {variable}:\n{help}"
            );
        }
    }
}

#[test]
fn a_bad_ur5cell_font_is_exit_2_naming_it_before_anything_runs() {
    let dir = scratch("font");
    let not_a_font = repo().join("scenes/default.toml");
    let cases = [
        ("/missing.ttf".to_string(), "cannot read the font file"),
        (not_a_font.display().to_string(), "not a TrueType"),
        (dir.display().to_string(), "cannot read the font file"),
    ];
    for (font, why) in &cases {
        let plots = dir.join("plots");
        let plots_text = plots.display().to_string();
        let mut args = SHORT_RUN.to_vec();
        args.extend(["--plots", &plots_text]);
        let out = run(
            env!("CARGO_BIN_EXE_mission"),
            &args,
            &[("UR5CELL_FONT", Some(font))],
        );
        let sweep_out = dir.join("sweep");
        let sweep_text = sweep_out.display().to_string();
        let sweep = run(
            env!("CARGO_BIN_EXE_sweep"),
            &["--param", "gripper.force_n=1", "--out", &sweep_text],
            &[("UR5CELL_FONT", Some(font))],
        );
        for (name, out, output) in [("mission", out, plots), ("sweep", sweep, sweep_out)] {
            let stderr = text(&out.stderr);
            assert_eq!(code(&out), 2, "{name} UR5CELL_FONT={font}: {stderr}");
            assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
            assert!(
                stderr.starts_with(&format!("{name}: UR5CELL_FONT={font}: {why}")),
                "{name} UR5CELL_FONT={font}: {stderr}"
            );
            assert!(out.stdout.is_empty(), "{name} ran: {}", text(&out.stdout));
            assert!(!output.exists(), "{name} wrote {}", output.display());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_refuses_zero_runs_and_the_flags_that_record_or_plan() {
    let bin = env!("CARGO_BIN_EXE_mission");
    let out = run(bin, &["--bench", "0"], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(code(&out), 2, "{stderr}");
    let first = stderr.lines().next().unwrap_or("");
    assert!(
        first.starts_with("error:") && first.contains("'0'") && first.contains("--bench"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
    for (flag, value) in [
        ("--record", Some("x.jsonl")),
        ("--replay", Some("x.html")),
        ("--plots", Some("x")),
        ("--report", Some("x.json")),
        ("--plan", None),
    ] {
        let mut args = vec!["--bench", "1", flag];
        args.extend(value);
        let out = run(bin, &args, &[]);
        let stderr = text(&out.stderr);
        assert_eq!(code(&out), 2, "--bench with {flag}: {stderr}");
        let first = stderr.lines().next().unwrap_or("");
        assert!(
            first.starts_with("error:")
                && first.contains("--bench")
                && first.contains(flag)
                && first.contains("cannot be used with"),
            "--bench with {flag}: {stderr}"
        );
        assert!(out.stdout.is_empty(), "--bench with {flag} ran");
        for file in ["x.jsonl", "x.html", "x", "x.json"] {
            assert!(
                !repo().join(file).exists(),
                "--bench with {flag} wrote {file}"
            );
        }
    }
}

/// The text of every `<text>` element of an SVG.
fn svg_texts(svg: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(svg).unwrap_or_else(|e| panic!("{}: {e}", svg.display()));
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let (_, body) = t.split_once('>')?;
            let (body, _) = body.split_once("</text>")?;
            Some(body.trim().to_string())
        })
        .collect()
}

#[test]
fn the_plots_label_each_failure_with_its_kind() {
    let dir = scratch("labels");
    let plots = dir.join("plots");
    // 0.3 N is below Coulomb's bound: the red cube slips on the first lift, and the
    // mission's other cubes are not attempted.
    let out = run(
        env!("CARGO_BIN_EXE_mission"),
        &[
            "--quiet",
            "--mission",
            "segregation",
            "--set",
            "gripper.force_n=0.3",
            "--plots",
            &plots.display().to_string(),
        ],
        &[],
    );
    assert_eq!(code(&out), 1, "{}", text(&out.stderr));
    for plot in ["cube_heights", "gripper", "joints", "slip"] {
        let texts = svg_texts(&plots.join(format!("{plot}.svg")));
        for kind in ["slip", "not_attempted x2"] {
            assert!(
                texts.iter().any(|t| t == kind),
                "{plot}.svg has no label {kind:?}: {texts:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_report_and_a_saved_scene_name_no_absolute_path() {
    let dir = scratch("relative");
    let saved = dir.join("saved.toml");
    let mut args = vec!["--report", "-", "--save-scene"];
    let saved_arg = saved.display().to_string();
    args.push(&saved_arg);
    args.extend(SHORT_RUN);
    let out = run(BINARIES[0].1, &args, &[]);
    assert_eq!(code(&out), 1, "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("a JSON report");
    let scene = report["scene"].as_str().unwrap_or_default();
    let urdfs: Vec<&str> = scene.lines().filter(|l| l.starts_with("urdf = ")).collect();
    assert_eq!(
        urdfs,
        [
            "urdf = \"../assets/ur5/ur5.urdf\"",
            "urdf = \"../assets/rg2/rg2.urdf\""
        ]
    );
    // The saved scene's paths are relative to its own folder, and it runs from there.
    let saved_text = std::fs::read_to_string(&saved).expect("the saved scene");
    assert!(
        saved_text
            .lines()
            .filter(|l| l.starts_with("urdf = "))
            .all(|l| l.starts_with("urdf = \"..")),
        "{saved_text}"
    );
    let out = run(BINARIES[0].1, &["--scene", &saved_arg, "--plan"], &[]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
}
