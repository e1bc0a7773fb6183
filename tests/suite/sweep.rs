//! End-to-end: the `sweep` binary on short sweeps of the default scene's segregation mission.
//! A 3-point force sweep (0.3 N slips, 1.6 N and 20 N hold), run once with `--jobs 2`, is the
//! reference that `--jobs 1` and two merged shards must reproduce byte for byte (but for the
//! wall-time column); bad arguments must stop with exit 2 before anything runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const FORCES: &str = "gripper.force_n=0.3,1.6,20";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join(format!("sweep-test-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn sweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sweep"))
        .current_dir(repo())
        .args(args)
        .output()
        .expect("sweep runs")
}

fn code(out: &Output) -> i32 {
    out.status.code().unwrap_or(-1)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs the force sweep into `dir` with `extra` arguments and checks it exits 0.
fn force_sweep(dir: &Path, extra: &[&str]) {
    let dir_text = dir.to_string_lossy();
    let mut args = vec![
        "--param",
        FORCES,
        "--mission",
        "segregation",
        "--quiet",
        "--out",
        &dir_text,
    ];
    args.extend_from_slice(extra);
    let out = sweep(&args);
    assert_eq!(code(&out), 0, "sweep {args:?}: {}", stderr(&out));
}

/// The reference: the force sweep with `--jobs 2`.
fn reference() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("reference");
        force_sweep(&dir, &["--jobs", "2"]);
        dir
    })
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `runs.csv` without its last column (`wall_time_s`, the only one that may differ).
fn runs_without_wall_time(dir: &Path) -> String {
    read(&dir.join("runs.csv"))
        .lines()
        .map(|line| line.rsplit_once(',').map_or(line, |(rest, _)| rest))
        .collect::<Vec<_>>()
        .join("\n")
}

fn assert_same_outputs(a: &Path, b: &Path) {
    assert_eq!(runs_without_wall_time(a), runs_without_wall_time(b));
    for file in ["summary.csv", "sweep.json", "success.svg"] {
        assert_eq!(read(&a.join(file)), read(&b.join(file)), "{file} differs");
    }
    let png = |d: &Path| std::fs::read(d.join("success.png")).expect("a PNG");
    assert_eq!(png(a), png(b), "success.png differs");
}

/// The summary's (force, runs, passes, success rate) per point.
fn summary(dir: &Path) -> Vec<(String, String, String, String)> {
    read(&dir.join("summary.csv"))
        .lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            (f[1].into(), f[2].into(), f[3].into(), f[6].into())
        })
        .collect()
}

#[test]
fn force_sweep_fails_below_coulombs_bound_and_holds_above() {
    let dir = reference();
    let s = summary(dir);
    let expected = [("0.3", "0.0000"), ("1.6", "1.0000"), ("20", "1.0000")];
    assert_eq!(s.len(), 3, "{s:?}");
    for ((force, runs, _, rate), (want_force, want_rate)) in s.iter().zip(expected) {
        assert_eq!(
            (force.as_str(), runs.as_str(), rate.as_str()),
            (want_force, "1", want_rate)
        );
    }
    let runs = read(&dir.join("runs.csv"));
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 4, "{runs}");
    assert!(lines[0].starts_with("point,gripper.force_n,seed,verdict,failures,"));
    assert!(lines[1].starts_with("0,0.3,0,fail,slip"), "{}", lines[1]);
    assert!(lines[3].starts_with("2,20,0,pass,"), "{}", lines[3]);
    let svg = read(&dir.join("success.svg"));
    for label in [
        "gripper.force_n (log scale)",
        "success rate (Wilson 95% interval)",
    ] {
        assert!(svg.contains(label), "the SVG has no `{label}`");
    }
    let png = std::fs::read(dir.join("success.png")).expect("a PNG");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
}

#[test]
fn one_job_gives_the_same_outputs_as_two() {
    let dir = scratch("jobs1");
    force_sweep(&dir, &["--jobs", "1"]);
    assert_same_outputs(reference(), &dir);
}

#[test]
fn two_shards_merged_give_the_same_outputs_as_one_run() {
    let one = scratch("shard1");
    let two = scratch("shard2");
    force_sweep(&one, &["--shard", "1/2", "--jobs", "1"]);
    force_sweep(&two, &["--shard", "2/2", "--jobs", "1"]);
    let shard_points = |d: &Path| -> Vec<String> {
        read(&d.join("runs.csv"))
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap_or("").to_string())
            .collect()
    };
    assert_eq!(shard_points(&one), ["0", "2"]);
    assert_eq!(shard_points(&two), ["1"]);

    let merged = scratch("merged");
    let merged_text = merged.to_string_lossy();
    // Given in reverse order: merge puts the rows back in grid order.
    let out = sweep(&[
        "merge",
        &two.to_string_lossy(),
        &one.to_string_lossy(),
        "--out",
        &merged_text,
        "--quiet",
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_same_outputs(reference(), &merged);

    // A missing shard is refused.
    let out = sweep(&["merge", &one.to_string_lossy(), "--out", &merged_text]);
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("missing shards 2/2"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bad_arguments_stop_before_anything_runs() {
    let cases: [(&[&str], &str); 5] = [
        (
            &["--param", "gripper.force_n=1:"],
            "sweep: --param gripper.force_n=1:: a range is",
        ),
        (
            &["--param", "gripper.forse_n=1,2"],
            "gripper.forse_n: unknown key",
        ),
        (
            &["--param", "gripper.force_n=1,strong"],
            "is not a TOML value",
        ),
        (
            &["--param", "gripper.force_n=1", "--mission", "juggling"],
            "no mission named `juggling`",
        ),
        (&["--seeds", "3"], "nothing to sweep"),
    ];
    for (args, message) in cases {
        let out = sweep(args);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
    }
}

#[test]
fn an_invalid_point_is_an_error_row_and_identical_seeds_are_warned_about() {
    let dir = scratch("invalid");
    let dir_text = dir.to_string_lossy();
    let out = sweep(&[
        "--param",
        "physics.dt_s=0.5",
        "--seeds",
        "2",
        "--out",
        &dir_text,
        "--quiet",
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("no [perturb]"), "{}", stderr(&out));
    let runs = read(&dir.join("runs.csv"));
    let rows: Vec<&str> = runs.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{runs}");
    for row in rows {
        assert!(row.starts_with("0,0.5,"), "{row}");
        assert!(row.contains(",error,"), "{row}");
        assert!(row.contains("physics.dt_s"), "{row}");
    }
    assert!(read(&dir.join("summary.csv")).contains(",2,0,0,2,0.0000,"));
}

#[test]
fn a_threshold_range_that_does_not_bracket_says_so() {
    let dir = scratch("threshold");
    let out = sweep(&[
        "--find-threshold",
        "gripper.force_n=0.2:0.3",
        "--mission",
        "segregation",
        "--out",
        &dir.to_string_lossy(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(code(&out), 1, "{stdout} {}", stderr(&out));
    assert!(
        stdout.contains("gripper.force_n = 0.3 (HI) does not pass"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&read(&dir.join("threshold.json"))).expect("JSON");
    assert_eq!(json["results"][0]["status"], "hi_fails");
    assert_eq!(
        json["results"][0]["probes"].as_array().map(Vec::len),
        Some(1)
    );
}

/// The bar: the smallest grip that carries the cube lies within 25 % of Coulomb's
/// bound `m g / (2 mu)`, and not below it (a weaker grip must slip).
#[test]
fn the_threshold_search_lands_within_25_percent_of_coulombs_bound() {
    let scene = scene::Scene::load(&repo().join("scenes/default.toml"), &[]).expect("scene");
    let red = &scene.cubes["red"];
    let g = -scene.physics.gravity_m_s2[2];
    let bound = red.mass_kg * g / (2.0 * scene.gripper.pad_friction);
    let dir = scratch("coulomb");
    let out = sweep(&[
        "--find-threshold",
        "gripper.force_n=0.3:1.6",
        "--probes",
        "6",
        "--mission",
        "segregation",
        "--quiet",
        "--out",
        &dir.to_string_lossy(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&read(&dir.join("threshold.json"))).expect("JSON");
    let result = &json["results"][0];
    assert_eq!(result["status"], "found", "{result}");
    let threshold = result["threshold"].as_f64().expect("a threshold");
    let failing = result["largest_failing"].as_f64().expect("a failing probe");
    assert!(
        threshold >= bound && threshold <= 1.25 * bound,
        "threshold {threshold:.3} N, Coulomb's bound {bound:.3} N"
    );
    assert!(failing < threshold, "{result}");
}

/// The fields of `summary.csv`'s rows, by column name.
fn summary_by_name(dir: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let text = read(&dir.join("summary.csv"));
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

/// Without `[perturb]` the seeds of a point are one run repeated: the interval is that of one
/// run (not of two independent ones), `summary.csv` says so, and merged shards agree.
#[test]
fn identical_seeds_are_one_distinct_run_sharded_or_not() {
    let whole = scratch("distinct");
    let whole_text = whole.to_string_lossy();
    let args = [
        "--param",
        "gripper.force_n=0.3,20",
        "--seeds",
        "2",
        "--mission",
        "segregation",
        "--jobs",
        "2",
    ];
    let mut full = args.to_vec();
    full.extend(["--out", &whole_text]);
    let out = sweep(&full);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.lines().next().is_some_and(|h| h.contains("distinct")),
        "{table}"
    );
    assert!(table.contains("counts distinct runs"), "{table}");
    let rows = summary_by_name(&whole);
    assert_eq!(rows.len(), 2);
    let field = |row: usize, name: &str| rows[row].get(name).cloned().unwrap_or_default();
    for (row, low, high) in [(0, "0.0000", "0.7935"), (1, "0.2065", "1.0000")] {
        assert_eq!(
            (field(row, "runs"), field(row, "distinct_runs")),
            ("2".to_string(), "1".to_string())
        );
        assert_eq!(
            (field(row, "wilson_low"), field(row, "wilson_high")),
            (low.to_string(), high.to_string()),
            "the interval of one run"
        );
    }
    assert!(
        read(&whole.join("success.svg")).contains("2 seeds per point, 1 distinct run"),
        "the plot's title"
    );

    let mut merged_from = Vec::new();
    for shard in ["1/2", "2/2"] {
        let dir = scratch(&format!("distinct-shard-{}", &shard[..1]));
        let dir_text = dir.to_string_lossy().into_owned();
        let mut sharded = args.to_vec();
        sharded.extend(["--shard", shard, "--quiet", "--out", &dir_text]);
        let out = sweep(&sharded);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        merged_from.push(dir_text);
    }
    let merged = scratch("distinct-merged");
    let merged_text = merged.to_string_lossy();
    let mut merge = vec!["merge", "--quiet", "--out", &merged_text];
    merge.extend(merged_from.iter().map(String::as_str));
    let out = sweep(&merge);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_same_outputs(&whole, &merged);
}

/// The sweep plot labels every value of its axis and round values between them, not only
/// its ends (`src/sweep/plot.rs` tests 1, 2, 3, 12 and many points).
#[test]
fn the_sweep_plot_labels_every_value_and_round_values_between() {
    let svg = read(&reference().join("success.svg"));
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| {
            t.split_once('>')?
                .1
                .split_once("</text>")
                .map(|(b, _)| b.trim())
        })
        .collect();
    // The reference is 0.3, 1.6 and 20 N on a log axis: each value, and 1-2-5 values between.
    for label in ["0.3", "1.6", "20", "1", "5", "10"] {
        assert!(texts.contains(&label), "no x tick {label}: {texts:?}");
    }
}

/// The grid of the kill test: 2 forces x 3 perturbed seeds of the segregation mission, one
/// job, so that runs finish one at a time.
const KILL_ARGS: [&str; 11] = [
    "--param",
    "gripper.force_n=1.6,20",
    "--seeds",
    "3",
    "--perturb-position-m",
    "0.005",
    "--mission",
    "segregation",
    "--jobs",
    "1",
    "--quiet",
];

/// The data rows of `dir`'s `runs.csv` (0 while it has none, or does not exist).
fn rows_written(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("runs.csv"))
        .map_or(0, |t| t.matches('\n').count().saturating_sub(1))
}

/// When to kill the sweep: after `rows` finished runs and `delay_ms` more, drawn from a fixed
/// seed (a moment inside a run or between two, the same every time the test runs).
fn kill_moment(seed: u64) -> (usize, u64) {
    let mut x = seed;
    let mut next = || {
        // SplitMix64.
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    (1 + (next() % 3) as usize, next() % 400)
}

/// The files of `dir`, by name.
fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("a directory")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    names
}

/// Issue 23: a sweep stopped with SIGTERM keeps the runs it finished, says it is partial and
/// exits 143; `--resume` runs only the rest, and the files are those of a sweep never stopped.
#[test]
fn a_sweep_stopped_by_sigterm_resumes_to_the_uninterrupted_outputs() {
    let whole = scratch("kill-whole");
    let stopped = scratch("kill-stopped");
    let with_out = |dir: &Path| -> Vec<String> {
        let mut args: Vec<String> = KILL_ARGS.iter().map(|a| a.to_string()).collect();
        args.extend(["--out".to_string(), dir.to_string_lossy().into_owned()]);
        args
    };
    let whole_args = with_out(&whole);
    let uninterrupted = std::thread::spawn(move || {
        let args: Vec<&str> = whole_args.iter().map(String::as_str).collect();
        let out = sweep(&args);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
    });
    let (rows, delay_ms) = kill_moment(23);
    let mut child = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .current_dir(repo())
        .args(with_out(&stopped))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("sweep starts");
    while rows_written(&stopped) < rows {
        assert!(
            child.try_wait().ok().flatten().is_none(),
            "the sweep ended before {rows} runs were written"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(delay_ms));
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let out = child.wait_with_output().expect("the sweep ends");
    let err = stderr(&out);
    assert_eq!(code(&out), 143, "{err}");
    assert!(err.contains("stopped by SIGTERM: partial sweep"), "{err}");
    let done = rows_written(&stopped);
    assert!(
        (rows..6).contains(&done),
        "{done} runs written, killed after {rows}"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&stopped.join("sweep.json"))).expect("JSON");
    assert_eq!(manifest["partial"]["status"], "stopped by SIGTERM");
    assert_eq!(manifest["partial"]["runs_done"], done);
    assert_eq!(manifest["partial"]["runs"], 6);
    let summarized: usize = summary(&stopped)
        .iter()
        .map(|(_, runs, _, _)| runs.parse::<usize>().expect("a count"))
        .sum();
    assert_eq!(summarized, done, "the partial summary counts the runs done");

    let args = with_out(&stopped);
    let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
    args.push("--resume");
    let out = sweep(&args);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    uninterrupted.join().expect("the uninterrupted sweep");
    assert_same_outputs(&whole, &stopped);
    assert_eq!(file_names(&whole), file_names(&stopped));
}

/// `--resume` refuses a directory started with another grid, seed count or overrides, with
/// one line, and leaves it as it was; with the same sweep it runs nothing more.
#[test]
fn resume_refuses_a_changed_sweep_and_adds_nothing_to_a_complete_one() {
    let dir = scratch("resume-refused");
    let dir_text = dir.to_string_lossy().into_owned();
    // Invalid points: error rows, written without simulating anything.
    let base = [
        "--param",
        "physics.dt_s=0.5,0.6",
        "--quiet",
        "--out",
        &dir_text,
    ];
    let out = sweep(&base);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let before: Vec<(String, Vec<u8>)> = file_names(&dir)
        .into_iter()
        .map(|f| (f.clone(), std::fs::read(dir.join(&f)).expect("a file")))
        .collect();
    let changed: [(&[&str], &str); 3] = [
        (
            &["--param", "physics.dt_s=0.5,0.7"],
            "the grid differs: the sweep was started with --param physics.dt_s=0.5,0.6, this \
             one has --param physics.dt_s=0.5,0.7",
        ),
        (
            &[
                "--param",
                "physics.dt_s=0.5,0.6",
                "--seeds",
                "2",
                "--perturb-position-m",
                "0.005",
            ],
            "the seed count differs",
        ),
        (
            &[
                "--param",
                "physics.dt_s=0.5,0.6",
                "--set",
                "gripper.force_n=3",
            ],
            "the scene's overrides differ",
        ),
    ];
    for (args, message) in changed {
        let mut args = args.to_vec();
        args.extend(["--resume", "--quiet", "--out", &dir_text]);
        let out = sweep(&args);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        let file = dir.join("sweep.json");
        let want = format!("sweep: {}: cannot resume: {message}", file.display());
        assert!(err.starts_with(&want), "{args:?}: {err}");
    }
    let mut same = base.to_vec();
    same.push("--resume");
    let out = sweep(&same);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    // Nothing to run: every file is as it was, wall times included (read back and rewritten).
    for (file, bytes) in &before {
        let now = std::fs::read(dir.join(file)).expect("a file");
        assert_eq!(&now, bytes, "{file} changed");
    }
    assert_eq!(file_names(&dir).len(), before.len());
}
