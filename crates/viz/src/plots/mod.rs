//! `mission --plots DIR`: plots of a [`Recording`] with plotters, each as PNG and SVG.
//!
//! - `joints`: every arm joint over time, commanded (dashed) and measured, and the tracking
//!   error `q_target - q`;
//! - `tcp_path`: the TCP's path seen from above (xy) and from the front (xz), with the
//!   tables and the cubes' start positions;
//! - `gripper`: the pad width and the normal force on each pad;
//! - `cube_heights`: every cube's height over time, in its colour;
//! - `perception` (only with the camera in the loop): each task's perception error,
//!   position and yaw, one bar per task.
//!
//! Time plots mark the task starts (grey), mission starts (black) and failures (red) with
//! vertical lines, each failure labelled with its kind at the top of its line. The font, the
//! PNG encoding and the palette are [`crate::chart`]'s.

mod arm;
mod hand;
mod perception;
mod time;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{Figure, Text, render_png, render_svg};
use crate::record::Recording;
use time::Marks;

/// The font and the error, where they were before [`crate::chart`] held them for every chart.
pub use crate::PlotError;
pub use crate::chart::{FONT, FONT_CANDIDATES, FONT_VARIABLE, register_font};

/// Pixel size of each PNG (and SVG).
pub const PLOT_SIZE_PX: (u32, u32) = (1200, 900);

/// Writes every plot of `recording` into `dir` (created if needed) as PNG and SVG, and
/// returns the files written.
pub fn write_plots(recording: &Recording, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if recording.frames.is_empty() {
        return Err(PlotError::Empty);
    }
    register_font()?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let marks = Marks::of(recording);
    let mut written = Vec::new();
    let mut plots = vec![
        Plot::Joints,
        Plot::TcpPath,
        Plot::Gripper,
        Plot::CubeHeights,
        Plot::Slip,
    ];
    if !perception::rows(recording).is_empty() {
        plots.push(Plot::Perception);
    }
    for plot in plots {
        let figure = PlotOf {
            plot,
            recording,
            marks: &marks,
        };
        let png = dir.join(format!("{}.png", plot.name()));
        let bytes =
            render_png(&figure, PLOT_SIZE_PX, Text::Font).map_err(|message| PlotError::Draw {
                path: png.clone(),
                message,
            })?;
        write_file(&png, bytes)?;
        written.push(png);

        let svg = dir.join(format!("{}.svg", plot.name()));
        let text =
            render_svg(&figure, PLOT_SIZE_PX, Text::Font).map_err(|message| PlotError::Draw {
                path: svg.clone(),
                message,
            })?;
        write_file(&svg, text)?;
        written.push(svg);
    }
    Ok(written)
}

fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), PlotError> {
    std::fs::write(path, bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[derive(Clone, Copy)]
enum Plot {
    Joints,
    TcpPath,
    Gripper,
    CubeHeights,
    Slip,
    Perception,
}

/// One plot of one recording, as a [`Figure`].
struct PlotOf<'a> {
    plot: Plot,
    recording: &'a Recording,
    marks: &'a Marks,
}

impl Figure for PlotOf<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        self.plot.draw(self.recording, self.marks, area)
    }
}

impl Plot {
    fn name(self) -> &'static str {
        match self {
            Plot::Joints => "joints",
            Plot::TcpPath => "tcp_path",
            Plot::Gripper => "gripper",
            Plot::CubeHeights => "cube_heights",
            Plot::Slip => "slip",
            Plot::Perception => "perception",
        }
    }

    fn draw<DB: DrawingBackend>(
        self,
        recording: &Recording,
        marks: &Marks,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        area.fill(&WHITE).map_err(crate::chart::err)?;
        match self {
            Plot::Joints => arm::draw_joints(recording, marks, area),
            Plot::TcpPath => arm::draw_tcp_path(recording, marks, area),
            Plot::Gripper => hand::draw_gripper(recording, marks, area),
            Plot::CubeHeights => hand::draw_cube_heights(recording, marks, area),
            Plot::Slip => hand::draw_slip(recording, marks, area),
            Plot::Perception => perception::draw_perception(recording, area),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{Event, Frame};

    fn frame(t_s: f64) -> Frame {
        Frame {
            t_s,
            mission: 0,
            mission_t_s: t_s,
            task: 1,
            phase: "approach".into(),
            q_rad: [0.0; 6],
            q_target_rad: [0.0; 6],
            tcp: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            gripper_width_m: 0.08,
            pad_forces_n: vec![0.0, 0.0],
            pad_friction_n: vec![0.0, 0.0],
            poses: Vec::new(),
            absent: Vec::new(),
        }
    }

    fn failure(t_s: f64, kind: &str) -> Event {
        Event::Failure {
            t_s,
            mission: 0,
            mission_t_s: t_s,
            kind: kind.into(),
            cube: None,
            detail: String::new(),
        }
    }

    #[test]
    fn every_time_plot_labels_its_failures_with_their_kind() {
        // The suite's machines have a font (scripts/test.sh installs one).
        register_font().expect("a TrueType font (Debian: fonts-dejavu-core)");
        let recording = Recording {
            header: None,
            frames: (0..=100).map(|i| f64::from(i) * 0.1).map(frame).collect(),
            events: vec![
                failure(2.0, "slip"),
                failure(2.05, "drop"),
                failure(2.1, "collision"),
                failure(9.9, "misplaced"),
            ],
        };
        let dir = std::env::temp_dir().join(format!("plots-failure-labels-{}", std::process::id()));
        write_plots(&recording, &dir).expect("writes the plots");
        for plot in [Plot::Joints, Plot::Gripper, Plot::CubeHeights, Plot::Slip] {
            let path = dir.join(format!("{}.svg", plot.name()));
            let svg = std::fs::read_to_string(&path).expect("an SVG");
            for kind in ["slip", "drop", "collision", "misplaced"] {
                assert!(
                    svg.contains(&format!(">\n{kind}\n</text>")),
                    "{}: no label {kind}",
                    path.display()
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
