//! `mission --camera-images DIR`: every capture of a run written as PNGs while it runs (the
//! colour as 8-bit RGB, the depth as 16-bit millimetres, and for the camera perception looks
//! through the segmentation by colour class), and what the captures cost.
//!
//! [`CaptureWriter`] is a `cellrun::Observer` that passes every call on to another observer
//! (a recorder, or none), so the images and a recording come from the same run.

use std::path::{Path, PathBuf};

use cellrun::Observer;
use scene::Scene;
use sim::Cell;
use vision::{Capture, ColorClass, Palette};

/// Writes each capture into a folder, and times them.
pub struct CaptureWriter<'a> {
    dir: PathBuf,
    inner: &'a mut dyn Observer,
    /// The camera perception looks through, and its colour classes (none: truth).
    perception: Option<(String, Vec<ColorClass>)>,
    mission: String,
    count: usize,
    wall_s: Vec<f64>,
    written: usize,
    error: Option<String>,
}

impl<'a> CaptureWriter<'a> {
    /// A writer into `dir` (which must exist) for a run of `scene`, passing every call on to
    /// `inner`.
    pub fn new(dir: &Path, scene: &Scene, inner: &'a mut dyn Observer) -> Self {
        let perception = scene.perception.uses_camera().then(|| {
            let camera = if scene.perception.camera.is_empty() {
                scene.cameras.keys().next().cloned().unwrap_or_default()
            } else {
                scene.perception.camera.clone()
            };
            (camera, runner::classes_of(scene))
        });
        Self {
            dir: dir.to_path_buf(),
            inner,
            perception,
            mission: String::new(),
            count: 0,
            wall_s: Vec::new(),
            written: 0,
            error: None,
        }
    }

    /// The captures' rendering times, s, in capture order.
    pub fn wall_s(&self) -> &[f64] {
        &self.wall_s
    }

    /// The files written, or the first error writing one.
    pub fn finish(&self) -> Result<usize, String> {
        match &self.error {
            Some(e) => Err(e.clone()),
            None => Ok(self.written),
        }
    }

    fn write(&mut self, capture: &Capture) -> Result<(), String> {
        let stem = format!(
            "{}_{:04}_{}_t{:07.2}s",
            file_safe(&self.mission),
            self.count,
            file_safe(&capture.camera),
            capture.time_s
        );
        let mut files = vec![
            ("rgb", capture.frame.rgb_png()),
            ("depth", capture.frame.depth_png()),
        ];
        if let Some((camera, classes)) = &self.perception {
            if *camera == capture.camera {
                let background = Palette::new(Default::default()).background();
                let found = vision::detect(capture, classes, &background);
                let mut labels = capture.frame.clone();
                labels.rgb = vision::segment::labels_rgb(&found.labels, classes);
                files.push(("segments", labels.rgb_png()));
            }
        }
        for (what, bytes) in files {
            let path = self.dir.join(format!("{stem}_{what}.png"));
            let bytes = bytes.map_err(|e| format!("{}: {e}", path.display()))?;
            std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
            self.written += 1;
        }
        Ok(())
    }
}

/// `name` with anything but letters, digits, `-` and `_` replaced by `_`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Observer for CaptureWriter<'_> {
    fn mission_start(&mut self, mission: &str, cell: &Cell) {
        self.mission = mission.to_string();
        self.inner.mission_start(mission, cell);
    }
    fn stepped(&mut self, cell: &Cell) {
        self.inner.stepped(cell);
    }
    fn phase(&mut self, task: usize, phase: &str) {
        self.inner.phase(task, phase);
    }
    fn captured(&mut self, capture: &Capture, wall_s: f64) {
        self.wall_s.push(wall_s);
        if self.error.is_none() {
            if let Err(e) = self.write(capture) {
                self.error = Some(e);
            }
        }
        self.count += 1;
        self.inner.captured(capture, wall_s);
    }
}
