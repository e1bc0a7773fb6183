//! End-to-end: `mission --record/--replay/--plots` on short runs of the default scene, and
//! the replay page in a real browser. Headless Chromium (Debian's `chromium`, or `$CHROMIUM`)
//! loads the page with `#selftest`: the page renders a frame, checks that it is not empty,
//! moves the slider, checks that the cubes moved on screen, counts the failure markers and
//! collects every error and `console.error`, checks the capture panel (hidden without
//! captures; with them, the latest capture at or before the time), then writes its verdict
//! into `<pre id="selftest">`, which `--dump-dom` prints. Screenshots are checked here as well.
//!
//! Without Chromium these tests fail, on purpose: `.ci/run` installs it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde_json::Value;

/// The recording's rate, Hz of simulated time.
const RATE_HZ: f64 = 30.0;
/// Chromium gets this long per page, wall-clock.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(120);
/// The first frame of the screenshot: at least this fraction of pixels differ from the
/// page background (the floor alone covers more).
const MIN_DRAWN_FRACTION: f64 = 0.2;
/// The slider moved the carried cube across the screen by at least this much, CSS px.
const MIN_CUBE_MOTION_PX: f64 = 20.0;
/// The camera scene's first mission looks at least this often: before it plans, and before
/// each of its three tasks.
const MIN_CAMERA_CAPTURES: usize = 4;
/// The capture panel's image, in a 1000 px wide window: at least this fraction of its pixels
/// differ from the page background.
const MIN_CAPTURE_DRAWN_FRACTION: f64 = 0.5;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("replay-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// What one `mission` run wrote.
struct Outputs {
    dir: PathBuf,
    code: i32,
    stderr: String,
}

impl Outputs {
    fn replay(&self) -> PathBuf {
        self.dir.join("replay.html")
    }
    fn record(&self) -> PathBuf {
        self.dir.join("run.jsonl")
    }
    fn plots(&self) -> PathBuf {
        self.dir.join("plots")
    }
}

fn run_mission(name: &str, args: &[&str]) -> Outputs {
    let dir = out_dir(name);
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(args)
        .arg("--quiet")
        .arg("--replay")
        .arg(dir.join("replay.html"))
        .arg("--record")
        .arg(dir.join("run.jsonl"))
        .arg("--plots")
        .arg(dir.join("plots"))
        .output()
        .expect("mission runs");
    Outputs {
        dir,
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The first mission of the default scene (three cubes moved, passes).
fn passing_run() -> &'static Outputs {
    static RUN: OnceLock<Outputs> = OnceLock::new();
    RUN.get_or_init(|| {
        let run = run_mission("pass", &["--mission", "segregation"]);
        assert_eq!(run.code, 0, "mission failed: {}", run.stderr);
        run
    })
}

/// One task with a grip below Coulomb's limit: the cube slips on the lift.
fn slipping_run() -> &'static Outputs {
    static RUN: OnceLock<Outputs> = OnceLock::new();
    RUN.get_or_init(|| {
        let run = run_mission(
            "slip",
            &[
                "--set",
                "gripper.force_n=0.3",
                "--set",
                r#"missions=[{name="one", tasks=[{cube="red", table="left"}]}]"#,
            ],
        );
        assert_eq!(run.code, 1, "the slip run must fail: {}", run.stderr);
        run
    })
}

fn chromium_program() -> String {
    std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".to_string())
}

/// Runs headless Chromium on `page` (with `fragment`) plus `extra` arguments and returns its
/// stdout; panics with a clear message when Chromium is missing or hangs.
fn chromium(page: &Path, fragment: &str, extra: &[String], name: &str) -> String {
    let dir = out_dir(&format!("chromium-{name}"));
    let profile = dir.join("profile");
    let stdout_path = dir.join("stdout");
    let stderr_path = dir.join("stderr");
    let url = format!("file://{}#{fragment}", page.display());
    let program = chromium_program();
    let spawned = Command::new(&program)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--enable-logging=stderr",
            "--window-size=1000,700",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout_path).expect("stdout file"))
        .stderr(std::fs::File::create(&stderr_path).expect("stderr file"))
        .spawn();
    let mut child = match spawned {
        Ok(child) => child,
        Err(e) => panic!(
            "cannot start `{program}` ({e}): the replay test needs headless Chromium. Install \
             Debian's `chromium` package (`.ci/run` does: apt-get install chromium) or set \
             CHROMIUM=/path/to/chromium"
        ),
    };
    let deadline = Instant::now() + BROWSER_TIMEOUT;
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for chromium") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish {url} in {BROWSER_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = std::fs::read_to_string(&stdout_path).unwrap_or_default();
    let stderr = std::fs::read_to_string(&stderr_path).unwrap_or_default();
    assert!(
        status.success(),
        "chromium failed on {url}: {status}\n{stderr}"
    );
    // Console messages of the page, as Chromium logs them: none may be an uncaught error.
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(
        !console.iter().any(|l| l.contains("Uncaught")),
        "the page threw: {console:#?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    stdout
}

/// The page's self-test verdict (the text of `<pre id="selftest">`).
fn selftest(page: &Path, name: &str) -> String {
    let dom = chromium(page, "selftest", &["--dump-dom".to_string()], name);
    // The verdict is the last element of the body.
    let start = dom.rfind(r#"<pre id="selftest">"#).unwrap_or_else(|| {
        panic!(
            "no self-test verdict in the page (did its script run?): {}",
            &dom[dom.len().saturating_sub(2000)..]
        )
    });
    let rest = &dom[start + r#"<pre id="selftest">"#.len()..];
    let end = rest.find("</pre>").expect("the verdict ends");
    rest[..end]
        .replace("&gt;", ">")
        .replace("&lt;", "<")
        .replace("&amp;", "&")
}

fn note(verdict: &str, key: &str) -> Option<String> {
    let first = verdict.lines().next()?;
    first
        .split_whitespace()
        .find_map(|w| w.strip_prefix(&format!("{key}=")).map(str::to_string))
}

#[test]
fn the_replay_renders_and_its_slider_moves_the_cubes_in_headless_chromium() {
    let run = passing_run();
    let html = std::fs::read_to_string(run.replay()).expect("the replay was written");
    for external in ["src=", "href=", "http://", "https://", "@import"] {
        assert!(!html.contains(external), "the page refers to {external}");
    }
    let verdict = selftest(&run.replay(), "pass");
    assert!(verdict.starts_with("PASS"), "self-test: {verdict}");
    assert_eq!(
        note(&verdict, "captures").as_deref(),
        Some("0"),
        "{verdict}"
    );
    let moved = note(&verdict, "moved").expect("a moved= note");
    let px: f64 = moved
        .rsplit(':')
        .next()
        .and_then(|s| s.trim_end_matches("px").parse().ok())
        .unwrap_or_else(|| panic!("moved={moved}"));
    assert!(
        px >= MIN_CUBE_MOTION_PX,
        "the cubes moved only {px} px: {verdict}"
    );
}

/// The first mission of the camera scene (the cubes found from pixels, passes).
fn camera_run() -> &'static Outputs {
    static RUN: OnceLock<Outputs> = OnceLock::new();
    RUN.get_or_init(|| {
        let run = run_mission(
            "camera",
            &["--scene", "scenes/camera.toml", "--mission", "segregation"],
        );
        assert_eq!(run.code, 0, "mission failed: {}", run.stderr);
        run
    })
}

/// A screenshot of a page: its width in pixels, channels per pixel and the pixels, row by
/// row from the top.
struct Shot {
    width: usize,
    channels: usize,
    pixels: Vec<u8>,
}

impl Shot {
    /// `page` opened paused at `t_s`.
    fn take(page: &Path, t_s: f64, name: &str) -> Self {
        let dir = out_dir(name);
        let shot = dir.join("shot.png");
        chromium(
            page,
            &format!("t={t_s}"),
            &[format!("--screenshot={}", shot.display())],
            name,
        );
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(&shot).expect("the screenshot was written"),
        ));
        let mut reader = decoder.read_info().expect("a PNG");
        let mut pixels = vec![0; reader.output_buffer_size().expect("a size")];
        let info = reader.next_frame(&mut pixels).expect("a frame");
        pixels.truncate(info.buffer_size());
        let _ = std::fs::remove_dir_all(&dir);
        Self {
            width: info.width as usize,
            channels: info.color_type.samples(),
            pixels,
        }
    }

    /// The fraction of the pixels in columns `x0..x1` and rows `y0..y1` that differ from the
    /// page background, rgb(238, 241, 245).
    fn drawn_fraction(&self, [x0, x1]: [usize; 2], [y0, y1]: [usize; 2]) -> f64 {
        let rows = self.pixels.chunks(self.width * self.channels);
        let mut total = 0u32;
        let mut drawn = 0u32;
        for row in rows.skip(y0).take(y1.saturating_sub(y0)) {
            for p in row
                .chunks(self.channels)
                .skip(x0)
                .take(x1.saturating_sub(x0))
            {
                let d = |i: usize, v: i32| (i32::from(p[i]) - v).abs();
                total += 1;
                if d(0, 238) + d(1, 241) + d(2, 245) > 12 {
                    drawn += 1;
                }
            }
        }
        f64::from(drawn) / f64::from(total.max(1))
    }
}

#[test]
fn a_screenshot_of_the_replay_is_not_empty() {
    let run = passing_run();
    let shot = Shot::take(&run.replay(), 7.0, "shot");
    let drawn = shot.drawn_fraction([0, usize::MAX], [0, usize::MAX]);
    assert!(
        drawn > MIN_DRAWN_FRACTION,
        "only {:.1}% of the screenshot is drawn",
        100.0 * drawn
    );
}

#[test]
fn the_replay_of_a_camera_scene_shows_its_latest_capture_beside_the_view() {
    let run = camera_run();
    let captures: Vec<Value> = events(&run.record())
        .into_iter()
        .filter(|e| e["type"] == "capture")
        .collect();
    assert!(
        captures.len() >= MIN_CAMERA_CAPTURES,
        "{} captures",
        captures.len()
    );
    for c in &captures {
        assert_eq!(c["camera"], "top", "{}", c["t_s"]);
        let uri = c["rgb_png"].as_str().expect("an image");
        assert!(
            uri.starts_with("data:image/png;base64,iVBORw0KGgo"),
            "a PNG"
        );
    }
    let verdict = selftest(&run.replay(), "camera");
    assert!(verdict.starts_with("PASS"), "self-test: {verdict}");
    assert_eq!(
        note(&verdict, "captures"),
        Some(captures.len().to_string()),
        "{verdict}"
    );
    // The panel's image, top right of the 1000 x 700 window: the capture, drawn.
    let shot = Shot::take(&run.replay(), 1.0, "camera-shot");
    let drawn = shot.drawn_fraction([700, 980], [20, 200]);
    assert!(
        drawn > MIN_CAPTURE_DRAWN_FRACTION,
        "the capture panel is {:.1}% drawn",
        100.0 * drawn
    );
}

#[test]
fn failures_are_marked_on_the_timeline() {
    let run = slipping_run();
    let verdict = selftest(&run.replay(), "slip");
    assert!(verdict.starts_with("PASS"), "self-test: {verdict}");
    let markers: usize = note(&verdict, "failures")
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    let failures = events(&run.record())
        .iter()
        .filter(|e| e["type"] == "failure")
        .count();
    assert!(failures >= 1, "the slip run recorded no failure");
    assert_eq!(markers, failures, "{verdict}");
    let html = std::fs::read_to_string(run.replay()).expect("the replay was written");
    assert!(html.contains(r#""kind":"slip""#));
}

fn lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .expect("the recording was written")
        .lines()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l).unwrap_or_else(|e| panic!("line {}: {e}: {l}", i + 1))
        })
        .collect()
}

fn events(path: &Path) -> Vec<Value> {
    lines(path)
        .into_iter()
        .filter(|v| !matches!(v["type"].as_str(), Some("header" | "frame")))
        .collect()
}

#[test]
fn the_recording_is_a_header_then_frames_at_30_hz_then_events() {
    let run = passing_run();
    let all = lines(&run.record());
    assert_eq!(all[0]["type"], "header");
    let header = &all[0];
    assert_eq!(header["format"], "ur5cell-recording");
    assert_eq!(header["rate_hz"], RATE_HZ);
    let kinds: Vec<&str> = all
        .iter()
        .map(|v| v["type"].as_str().unwrap_or("?"))
        .collect();
    let first_event = kinds.iter().position(|k| *k != "header" && *k != "frame");
    let first_event = first_event.expect("events follow the frames");
    assert!(kinds[1..first_event].iter().all(|k| *k == "frame"));
    assert!(
        kinds[first_event..]
            .iter()
            .all(|k| *k != "frame" && *k != "header")
    );

    let bodies = header["bodies"].as_array().expect("bodies");
    for name in ["floor", "table front", "cube red", "link wrist_1_link"] {
        assert!(bodies.iter().any(|b| b["name"] == name), "no body {name}");
    }
    let shapes = header["shapes"].as_array().expect("shapes");
    for kind in ["cuboid", "cylinder"] {
        assert!(shapes.iter().any(|s| s["kind"] == kind), "no {kind}");
    }
    let cubes = header["cubes"].as_array().expect("cubes");
    assert_eq!(cubes.len(), 3);

    // Frames: every 1/30 s of simulated time, with the whole state.
    let frames = &all[1..first_event];
    let t: Vec<f64> = frames
        .iter()
        .map(|f| f["t_s"].as_f64().expect("t_s"))
        .collect();
    for pair in t.windows(2) {
        let dt = pair[1] - pair[0];
        assert!(
            (dt - 1.0 / RATE_HZ).abs() < 0.005,
            "frames {pair:?} are {dt} s apart"
        );
    }
    let last = frames.last().expect("frames");
    assert_eq!(last["q_rad"].as_array().map(Vec::len), Some(6));
    assert_eq!(last["q_target_rad"].as_array().map(Vec::len), Some(6));
    assert_eq!(last["tcp"].as_array().map(Vec::len), Some(7));
    assert_eq!(last["poses"].as_array().map(Vec::len), Some(bodies.len()));
    // The red cube's pose in the last frame: on the left table (x = -0.5).
    let red = cubes.iter().find(|c| c["name"] == "red").expect("red");
    let body = red["body"].as_u64().expect("a body index") as usize;
    let red_x = last["poses"][body][0].as_f64().expect("red moves");
    assert!((red_x + 0.5).abs() < 0.01, "red ends at x = {red_x}");

    // Events: the mission, every phase of the three tasks and the mission's settle, in
    // time order.
    let events = &all[first_event..];
    assert!(
        events
            .iter()
            .any(|e| e["type"] == "mission" && e["verdict"] == "pass")
    );
    for (phase, count) in [
        ("approach", 3),
        ("descend", 3),
        ("close", 3),
        ("lift", 3),
        ("carry", 3),
        ("place", 3),
        ("release", 3),
        ("retreat", 3),
        ("settle", 1),
    ] {
        let n = events
            .iter()
            .filter(|e| e["type"] == "phase" && e["phase"] == phase)
            .count();
        assert_eq!(n, count, "phase {phase}");
    }
    let times: Vec<f64> = events
        .iter()
        .map(|e| e["t_s"].as_f64().expect("t_s"))
        .collect();
    assert!(
        times.windows(2).all(|w| w[0] <= w[1]),
        "events out of order"
    );
}

#[test]
fn plots_are_written_as_png_and_svg() {
    let run = passing_run();
    for name in ["joints", "tcp_path", "gripper", "cube_heights"] {
        let png = std::fs::read(run.plots().join(format!("{name}.png"))).expect("a PNG");
        assert!(
            png.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{name}.png is not a PNG"
        );
        let svg = std::fs::read_to_string(run.plots().join(format!("{name}.svg"))).expect("an SVG");
        assert!(
            svg.contains("<svg") && svg.contains("<polyline"),
            "{name}.svg"
        );
    }
}

#[test]
fn an_unknown_mission_name_cannot_run() {
    let out = Command::new(env!("CARGO_BIN_EXE_mission"))
        .current_dir(repo())
        .args(["--mission", "nope", "--quiet"])
        .output()
        .expect("mission runs");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--mission nope: no such mission (the scene has: segregation, stacking)"),
        "{stderr}"
    );
}
