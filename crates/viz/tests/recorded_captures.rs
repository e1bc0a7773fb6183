//! A recording keeps every camera capture's colour image as a PNG data URI, at the capture's
//! time, and the replay page carries the image element that shows them; a scene without a
//! camera records no capture.

use std::path::Path;

use cellrun::Observer;
use sim::Cell;
use viz::record::{DEFAULT_RATE_HZ, Event, Recorder, Recording};

/// Each mission ends after this much simulated time, s: enough for its first looks.
const MISSION_TIMEOUT: &str = "limits.mission_timeout_s=2.0";
/// The data URI's prefix.
const PNG_URI: &str = "data:image/png;base64,";

/// A recorder, and every capture it was shown.
struct Both {
    recorder: Recorder,
    captures: Vec<vision::Capture>,
}

impl Observer for Both {
    fn mission_start(&mut self, mission: &str, cell: &Cell) {
        self.recorder.mission_start(mission, cell);
    }
    fn stepped(&mut self, cell: &Cell) {
        self.recorder.stepped(cell);
    }
    fn phase(&mut self, task: usize, phase: &str) {
        self.recorder.phase(task, phase);
    }
    fn captured(&mut self, capture: &vision::Capture, wall_s: f64) {
        self.captures.push(capture.clone());
        self.recorder.captured(capture, wall_s);
    }
}

/// A short run of `scenes/FILE` (every mission cut at 2 s): its recording and its captures.
fn record(file: &str) -> (Recording, Vec<vision::Capture>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(file);
    let scene = scene::Scene::load(&path, &[MISSION_TIMEOUT.into()]).expect("the scene loads");
    let mut both = Both {
        recorder: Recorder::new(&scene, 0, DEFAULT_RATE_HZ),
        captures: Vec::new(),
    };
    let report = cellrun::run_scene_observed(&scene, 0, &mut both).expect("it runs");
    (both.recorder.finish(Some(&report)), both.captures)
}

/// The camera scene's short run, recorded once for the tests that read it.
fn camera_run() -> &'static (Recording, Vec<vision::Capture>) {
    static RUN: std::sync::OnceLock<(Recording, Vec<vision::Capture>)> = std::sync::OnceLock::new();
    RUN.get_or_init(|| record("camera.toml"))
}

fn jsonl(recording: &Recording) -> String {
    let mut bytes = Vec::new();
    recording.write_jsonl(&mut bytes).expect("written");
    String::from_utf8(bytes).expect("UTF-8")
}

/// Standard base64 with padding, decoded (written here so that the test does not trust the
/// encoder it checks).
fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {}", char::from(c)),
        }
    };
    assert_eq!(text.len() % 4, 0, "base64 comes in groups of 4");
    let mut out = Vec::new();
    for group in text.as_bytes().chunks(4) {
        let data: Vec<u8> = group.iter().copied().filter(|c| *c != b'=').collect();
        let bits =
            data.iter().fold(0u32, |acc, c| (acc << 6) | value(*c)) << (6 * (4 - data.len()));
        let bytes = bits.to_be_bytes();
        out.extend_from_slice(&bytes[1..data.len()]);
    }
    out
}

/// The RGB pixels of a PNG data URI, and its size.
fn decode_png_uri(uri: &str) -> (u32, u32, Vec<u8>) {
    let body = uri.strip_prefix(PNG_URI).expect("a PNG data URI");
    let bytes = base64_decode(body);
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut pixels = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut pixels).expect("a frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    pixels.truncate(info.buffer_size());
    (info.width, info.height, pixels)
}

#[test]
fn a_camera_scene_records_every_capture_and_its_replay_shows_them() {
    let (recording, captures) = camera_run();
    assert!(!captures.is_empty(), "the camera scene looks at its start");
    let starts: Vec<f64> = recording
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Mission { t_s, .. } => Some(*t_s),
            _ => None,
        })
        .collect();
    assert_eq!(starts.len(), 2, "both missions ran");
    let recorded: Vec<&Event> = recording
        .events
        .iter()
        .filter(|e| matches!(e, Event::Capture { .. }))
        .collect();
    assert_eq!(recorded.len(), captures.len(), "every capture, once");
    let mut missions = std::collections::BTreeSet::new();
    for (event, capture) in recorded.iter().zip(captures) {
        let Event::Capture {
            t_s,
            mission,
            mission_t_s,
            camera,
            width_px,
            height_px,
            rgb_png,
        } = event
        else {
            unreachable!("filtered above");
        };
        assert_eq!(camera, "top");
        assert_eq!((*width_px, *height_px), (320, 240));
        assert!((mission_t_s - capture.time_s).abs() < 1e-6);
        assert!((t_s - (starts[*mission] + mission_t_s)).abs() < 1e-6);
        let (w, h, pixels) = decode_png_uri(rgb_png);
        assert_eq!((w, h), (320, 240));
        let truth: Vec<u8> = capture.frame.rgb.iter().flatten().copied().collect();
        assert!(
            pixels == truth,
            "the image is the capture's, pixel for pixel"
        );
        missions.insert(*mission);
    }
    assert_eq!(missions.len(), 2, "captures of both missions");

    let text = jsonl(recording);
    let kinds: Vec<String> = text
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("JSON");
            v["type"].as_str().expect("a type").to_string()
        })
        .collect();
    let n = kinds.iter().filter(|k| *k == "capture").count();
    assert_eq!(n, captures.len());
    let first = kinds
        .iter()
        .position(|k| k == "capture")
        .expect("a capture");
    assert!(
        kinds[first..].iter().all(|k| k != "frame"),
        "captures are events"
    );

    let html = viz::replay::replay_html(recording, "camera").expect("a page");
    assert_eq!(html.matches(r#"<img id="capture""#).count(), 1);
    for event in recorded {
        if let Event::Capture { rgb_png, .. } = event {
            assert!(
                html.contains(rgb_png.as_str()),
                "the page embeds each image"
            );
        }
    }
}

#[test]
fn the_same_seed_records_the_same_captures() {
    let captures = |r: &Recording| -> Vec<String> {
        r.events
            .iter()
            .filter(|e| matches!(e, Event::Capture { .. }))
            .map(|e| serde_json::to_string(e).expect("JSON"))
            .collect()
    };
    let (a, _) = camera_run();
    let (b, _) = record("camera.toml");
    assert!(!captures(a).is_empty());
    assert!(
        captures(a) == captures(&b),
        "the captures differ between runs"
    );
}

#[test]
fn a_scene_without_a_camera_records_no_capture() {
    let (recording, captures) = record("default.toml");
    assert!(captures.is_empty());
    assert!(!recording.frames.is_empty());
    assert!(
        !recording
            .events
            .iter()
            .any(|e| matches!(e, Event::Capture { .. }))
    );
    let text = jsonl(&recording);
    assert!(!text.contains(r#""type":"capture""#));
    assert!(!text.contains(PNG_URI));
    let html = viz::replay::replay_html(&recording, "default").expect("a page");
    // (The renderer names the prefix it accepts; the recording holds no image.)
    assert!(!html.contains(r#""rgb_png":"#), "no image in the page");
}

#[test]
fn a_camera_run_records_each_tasks_perception_and_plots_it() {
    let (recording, _) = camera_run();
    let looks: Vec<&Event> = recording
        .events
        .iter()
        .filter(|e| matches!(e, Event::Perception { .. }))
        .collect();
    assert!(!looks.is_empty(), "no perception event");
    for e in &looks {
        let Event::Perception {
            seen,
            position_error_mm,
            ..
        } = e
        else {
            unreachable!()
        };
        assert!(
            *seen && position_error_mm.is_some_and(|mm| mm < 2.0),
            "{e:?}"
        );
    }
    viz::plots::register_font().expect("a TrueType font (Debian: fonts-dejavu-core)");
    let dir = std::env::temp_dir().join(format!("perception-plot-{}", std::process::id()));
    let written = viz::plots::write_plots(recording, &dir).expect("the plots");
    assert!(written.iter().any(|p| p.ends_with("perception.png")));
    let (plain, _) = record("default.toml");
    let other = dir.join("plain");
    let written = viz::plots::write_plots(&plain, &other).expect("the plots");
    assert!(
        !written.iter().any(|p| p.ends_with("perception.png")),
        "no camera, no plot"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_feeders_pieces_not_sent_yet_are_recorded_absent_and_the_others_never() {
    // The line's first 2 s: at most its first piece is on the belt; the other five are
    // disabled bodies, which the replay must not draw at the feeder's spot.
    let (recording, _) = record("inspection.toml");
    let header = recording.header.as_ref().expect("a header");
    let first = recording.frames.first().expect("frames");
    assert!(first.absent.len() >= 5, "{:?}", first.absent);
    for &body in &first.absent {
        let name = &header.bodies[body].name;
        assert!(name.starts_with("cube infeed_"), "{name} is absent");
    }
    let (camera, _) = camera_run();
    assert!(camera.frames.iter().all(|f| f.absent.is_empty()));
}
