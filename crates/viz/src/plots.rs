//! `mission --plots DIR`: plots of a [`Recording`] with plotters, each as PNG and SVG.
//!
//! - `joints`: every arm joint over time, commanded (dashed) and measured, and the tracking
//!   error `q_target - q`;
//! - `tcp_path`: the TCP's path seen from above (xy) and from the front (xz), with the
//!   tables and the cubes' start positions;
//! - `gripper`: the pad width and the normal force on each pad;
//! - `cube_heights`: every cube's height over time, in its colour.
//!
//! Time plots mark the task starts (grey), mission starts (black) and failures (red) with
//! vertical lines, each failure labelled with its kind at the top of its line. The font, the
//! PNG encoding and the palette are [`crate::chart`]'s.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::chart::{PALETTE, encode_png, palette, rgb};
use crate::record::{Event, Frame, Geometry, Recording};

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
    for plot in [
        Plot::Joints,
        Plot::TcpPath,
        Plot::Gripper,
        Plot::CubeHeights,
        Plot::Slip,
    ] {
        let png = dir.join(format!("{}.png", plot.name()));
        let (w, h) = PLOT_SIZE_PX;
        let mut pixels = vec![0u8; w as usize * h as usize * 3];
        {
            let area = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
            plot.draw(recording, &marks, &area)
                .and_then(|()| area.present().map_err(|e| e.to_string()))
                .map_err(|message| PlotError::Draw {
                    path: png.clone(),
                    message,
                })?;
        }
        write_png(&png, &pixels, (w, h))?;
        written.push(png);

        let svg_path = dir.join(format!("{}.svg", plot.name()));
        let mut svg = String::new();
        {
            let area = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
            plot.draw(recording, &marks, &area)
                .and_then(|()| area.present().map_err(|e| e.to_string()))
                .map_err(|message| PlotError::Draw {
                    path: svg_path.clone(),
                    message,
                })?;
        }
        std::fs::write(&svg_path, svg).map_err(|source| PlotError::Io {
            path: svg_path.clone(),
            source,
        })?;
        written.push(svg_path);
    }
    Ok(written)
}

fn write_png(path: &Path, rgb: &[u8], size: (u32, u32)) -> Result<(), PlotError> {
    let bytes = encode_png(rgb, size).map_err(|e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    std::fs::write(path, bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The instants marked on every time plot, s.
struct Marks {
    tasks: Vec<f64>,
    missions: Vec<f64>,
    /// Each failure's time and kind, in time order.
    failures: Vec<(f64, String)>,
}

impl Marks {
    fn of(recording: &Recording) -> Self {
        let mut marks = Marks {
            tasks: Vec::new(),
            missions: Vec::new(),
            failures: Vec::new(),
        };
        let mut last_task = None;
        for event in &recording.events {
            match event {
                Event::Mission { t_s, .. } => marks.missions.push(*t_s),
                Event::Phase {
                    t_s, mission, task, ..
                } => {
                    if last_task != Some((*mission, *task)) {
                        marks.tasks.push(*t_s);
                    }
                    last_task = Some((*mission, *task));
                }
                Event::Failure { t_s, kind, .. } => marks.failures.push((*t_s, kind.clone())),
                Event::Plan { .. } => {}
            }
        }
        marks
    }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

#[derive(Clone, Copy)]
enum Plot {
    Joints,
    TcpPath,
    Gripper,
    CubeHeights,
    Slip,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws `text` as the plot's title in a 40 px band at the top of `area` and returns the rest.
fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (title, body) = area.split_vertically(40);
    title.titled(text, (FONT, 24)).map_err(err)?;
    Ok(body)
}

/// A legend's sample: a 16 px line from `(x, y)` in `style`.
fn legend_line(x: i32, y: i32, style: ShapeStyle) -> PathElement<(i32, i32)> {
    PathElement::new(vec![(x, y), (x + 16, y)], style)
}

/// `[lo, hi]` of `values` with a margin; never empty.
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let margin = ((hi - lo) * 0.05).max(1e-3);
    lo - margin..hi + margin
}

impl Plot {
    fn name(self) -> &'static str {
        match self {
            Plot::Joints => "joints",
            Plot::TcpPath => "tcp_path",
            Plot::Gripper => "gripper",
            Plot::CubeHeights => "cube_heights",
            Plot::Slip => "slip",
        }
    }

    fn draw<DB: DrawingBackend>(
        self,
        recording: &Recording,
        marks: &Marks,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        area.fill(&WHITE).map_err(err)?;
        match self {
            Plot::Joints => draw_joints(recording, marks, area),
            Plot::TcpPath => draw_tcp_path(recording, marks, area),
            Plot::Gripper => draw_gripper(recording, marks, area),
            Plot::CubeHeights => draw_cube_heights(recording, marks, area),
            Plot::Slip => draw_slip(recording, marks, area),
        }
    }
}

/// The arm's joints: commanded (dashed) over measured, one panel each, and the tracking error.
fn draw_joints<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let frames = &recording.frames;
    let header = recording.header.as_ref();
    let names: Vec<String> = header
        .map(|h| h.arm_joints.clone())
        .unwrap_or_else(|| (1..=6).map(|i| format!("joint {i}")).collect());
    let body = titled(area, "Arm joints: commanded (dashed) and measured")?;
    let panels = body.split_evenly((4, 2));
    for (j, panel) in panels.iter().enumerate().take(6) {
        let y = range(frames.iter().flat_map(|f| [f.q_rad[j], f.q_target_rad[j]]));
        let name = names.get(j).map(String::as_str).unwrap_or("joint");
        let mut chart = time_chart(panel, name, "q [rad]", frames, y, marks)?;
        let color = PALETTE[j];
        chart
            .draw_series(LineSeries::new(
                frames.iter().map(|f| (f.t_s, f.q_rad[j])),
                color.stroke_width(2),
            ))
            .map_err(err)?;
        chart
            .draw_series(DashedLineSeries::new(
                frames.iter().map(|f| (f.t_s, f.q_target_rad[j])),
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
    }
    let y = range(
        frames
            .iter()
            .flat_map(|f| (0..6).map(|j| (f.q_target_rad[j] - f.q_rad[j]) * 1e3)),
    );
    let mut chart = time_chart(
        &panels[6],
        "tracking error q_target - q",
        "[mrad]",
        frames,
        y,
        marks,
    )?;
    for (j, color) in PALETTE.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                frames
                    .iter()
                    .map(|f| (f.t_s, (f.q_target_rad[j] - f.q_rad[j]) * 1e3)),
                color.stroke_width(1),
            ))
            .map_err(err)?;
    }
    legend_panel(&panels[7], &names)?;
    Ok(())
}

/// The TCP's path in a top and a front view, one colour per mission, over the tables.
fn draw_tcp_path<DB: DrawingBackend>(
    recording: &Recording,
    _marks: &Marks,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let frames = &recording.frames;
    let header = recording.header.as_ref();
    let body = titled(area, "TCP path (one colour per mission)")?;
    let (top, side) = body.split_horizontally(600);
    let (xr, yr) = square_ranges(recording, 0, 1);
    // The front view zooms on the heights the TCP visits (unequal scales).
    let zr = range(
        frames
            .iter()
            .map(|f| f.tcp[2])
            .chain(table_boxes(recording).iter().map(|(c, h)| c[2] + h[2])),
    );
    for (panel, (a, b), ranges, caption, y_desc) in [
        (&top, (0, 1), (xr.clone(), yr), "top view", "y [m]"),
        (&side, (0, 2), (xr, zr), "front view (z magnified)", "z [m]"),
    ] {
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, (FONT, 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(ranges.0, ranges.1.clone())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc(y_desc)
            .label_style((FONT, 13))
            .light_line_style(WHITE)
            .draw()
            .map_err(err)?;
        draw_tables(&mut chart, recording, (a, b), ranges.1.start)?;
        // One line per phase: plotters fills a wide line as one polygon, and a
        // path that comes back over itself (down, then up) would cancel out.
        let mut labelled = Vec::new();
        let key = |f: &Frame| (f.mission, f.task, f.phase.clone());
        let mut start = 0;
        while start < frames.len() {
            let mut end = start + 1;
            while end < frames.len() && key(&frames[end]) == key(&frames[start]) {
                end += 1;
            }
            let first = &frames[start];
            // Joined to the previous phase's last point, within a mission.
            let from = match start.checked_sub(1) {
                Some(prev) if frames[prev].mission == first.mission => prev,
                _ => start,
            };
            let points = frames[from..end].iter().map(|f| (f.tcp[a], f.tcp[b]));
            start = end;
            let m = first.mission;
            let color = palette(m);
            let series = chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(err)?;
            if !labelled.contains(&m) {
                labelled.push(m);
                let name = header
                    .and_then(|h| h.missions.get(m))
                    .map(|m| m.name.clone())
                    .unwrap_or_default();
                series
                    .label(name)
                    .legend(move |(x, y)| legend_line(x, y, color.stroke_width(2)));
            }
        }
        draw_legend(&mut chart)?;
    }
    Ok(())
}

/// The pad width, and each pad's normal force against the commanded grip.
fn draw_gripper<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let frames = &recording.frames;
    let header = recording.header.as_ref();
    let body = titled(area, "Gripper: pad width and grip force")?;
    let panels = body.split_evenly((2, 1));
    let y = range(frames.iter().map(|f| f.gripper_width_m * 1e3));
    let mut chart = time_chart(
        &panels[0],
        "width between the pads",
        "[mm]",
        frames,
        y,
        marks,
    )?;
    chart
        .draw_series(LineSeries::new(
            frames.iter().map(|f| (f.t_s, f.gripper_width_m * 1e3)),
            PALETTE[0].stroke_width(2),
        ))
        .map_err(err)?;
    let pads = frames
        .iter()
        .map(|f| f.pad_forces_n.len())
        .max()
        .unwrap_or(0);
    let commanded = header.map(|h| h.grip_force_n);
    let y = range(
        frames
            .iter()
            .flat_map(|f| f.pad_forces_n.iter().copied())
            .chain([0.0])
            .chain(commanded),
    );
    let mut chart = time_chart(
        &panels[1],
        "normal force of each pad on the cubes",
        "[N]",
        frames,
        y,
        marks,
    )?;
    for p in 0..pads {
        let color = palette(p + 1);
        chart
            .draw_series(LineSeries::new(
                frames
                    .iter()
                    .map(|f| (f.t_s, f.pad_forces_n.get(p).copied().unwrap_or(0.0))),
                color.stroke_width(1),
            ))
            .map_err(err)?
            .label(pad_label(header, p))
            .legend(move |(x, y)| legend_line(x, y, color.stroke_width(2)));
    }
    if let Some(force) = commanded {
        let t_end = frames.last().map_or(1.0, |f| f.t_s);
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, force), (t_end, force)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("commanded grip force ({force} N)"))
            .legend(|(x, y)| legend_line(x, y, BLACK.stroke_width(1)));
    }
    draw_legend(&mut chart)?;
    Ok(())
}

/// Every cube's centre height over time.
fn draw_cube_heights<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let frames = &recording.frames;
    let header = recording.header.as_ref();
    let body = titled(area, "Cube heights (centre z)")?;
    let cubes = header.map(|h| h.cubes.clone()).unwrap_or_default();
    let z = |f: &Frame, body: usize| f.poses.get(body).copied().flatten().map(|p| p[2]);
    let y = range(
        cubes
            .iter()
            .flat_map(|c| frames.iter().filter_map(move |f| z(f, c.body))),
    );
    let mut chart = time_chart(&body, "", "z [m]", frames, y, marks)?;
    for cube in &cubes {
        let color = rgb(cube.color_rgb);
        chart
            .draw_series(LineSeries::new(
                frames
                    .iter()
                    .filter_map(|f| Some((f.t_s, z(f, cube.body)?))),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(cube.name.clone())
            .legend(move |(x, y)| legend_line(x, y, color.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// `left pad (rg2_left_finger)` for pad `p`: the finger's link name from the header.
fn pad_label(header: Option<&crate::record::Header>, p: usize) -> String {
    let link = header.and_then(|h| h.fingers.get(p)).cloned();
    let side = match link.as_deref() {
        Some(l) if l.contains("left") => "left pad",
        Some(l) if l.contains("right") => "right pad",
        _ => "pad",
    };
    match link {
        Some(l) => format!("{side} ({l})"),
        None => format!("pad {}", p + 1),
    }
}

/// The held cube in the pad frame over each grip (from the lift to the release), relative to
/// where the grip made it sit, and each pad's friction against what it could give (mu N).
fn draw_slip<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let frames = &recording.frames;
    let header = recording.header.as_ref();
    let body = titled(
        area,
        "In the hand: the held cube in the pad frame, and friction against mu N",
    )?;
    let panels = body.split_evenly((2, 1));
    // Each grip: (mission, task, cube, from, to) from the phase events.
    let mut grips: Vec<(usize, String, f64, f64)> = Vec::new();
    let mut open: Option<(usize, usize, String, f64)> = None;
    for event in &recording.events {
        if let Event::Phase {
            t_s,
            mission,
            task,
            cube,
            phase,
            ..
        } = event
        {
            match phase.as_str() {
                "lift" => open = Some((*mission, *task, cube.clone(), *t_s)),
                "release" | "settle" | "approach" => {
                    if let Some((m, k, c, from)) = open.take()
                        && (m, k) == (*mission, *task)
                    {
                        grips.push((m, c, from, *t_s));
                    }
                }
                _ => {}
            }
        }
    }
    if let Some((m, _, c, from)) = open {
        grips.push((m, c, from, frames.last().map_or(from, |f| f.t_s)));
    }
    let body_of =
        |name: &str| header.and_then(|h| h.cubes.iter().find(|c| c.name == name).map(|c| c.body));
    let pose = |a: &crate::record::PoseArray| {
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(a[0], a[1], a[2]),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                a[6], a[3], a[4], a[5],
            )),
        )
    };
    // Per grip, the cube's displacement in the pad frame since the grip, mm.
    let mut lines: [Vec<Vec<(f64, f64)>>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (mission, cube, from, to) in &grips {
        let Some(body) = body_of(cube) else { continue };
        let mut start: Option<nalgebra::Vector3<f64>> = None;
        let mut segment: [Vec<(f64, f64)>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for f in frames
            .iter()
            .filter(|f| f.mission == *mission && f.t_s >= *from && f.t_s < *to)
        {
            let Some(Some(cube_pose)) = f.poses.get(body) else {
                continue;
            };
            let in_hand = (pose(&f.tcp).inverse() * pose(cube_pose))
                .translation
                .vector;
            let origin = *start.get_or_insert(in_hand);
            let d = (in_hand - origin) * 1e3;
            for axis in 0..3 {
                segment[axis].push((f.t_s, d[axis]));
            }
        }
        for axis in 0..3 {
            lines[axis].push(std::mem::take(&mut segment[axis]));
        }
    }
    let y = range(
        lines
            .iter()
            .flatten()
            .flatten()
            .map(|(_, v)| *v)
            .chain([0.0, 0.5, -0.5]),
    );
    let mut chart = time_chart(
        &panels[0],
        "the held cube's centre in the pad (TCP) frame, from where the grip made it sit",
        "[mm]",
        frames,
        y,
        marks,
    )?;
    for (axis, name) in ["x (along the pads)", "y (closing)", "z (out of the flange)"]
        .iter()
        .enumerate()
    {
        let color = PALETTE[axis];
        for (i, segment) in lines[axis].iter().enumerate() {
            let series = chart
                .draw_series(LineSeries::new(
                    segment.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(err)?;
            if i == 0 {
                series
                    .label(*name)
                    .legend(move |(x, y)| legend_line(x, y, color.stroke_width(2)));
            }
        }
    }
    draw_legend(&mut chart)?;
    // Friction and what it could be, during the grips.
    let mu = header.map_or(0.0, |h| h.pad_friction);
    let pads = frames
        .iter()
        .map(|f| f.pad_forces_n.len())
        .max()
        .unwrap_or(0);
    let in_grip = |t: f64| grips.iter().any(|(_, _, from, to)| t >= *from && t < *to);
    let y = range(
        frames
            .iter()
            .filter(|f| in_grip(f.t_s))
            .flat_map(|f| {
                f.pad_friction_n
                    .iter()
                    .copied()
                    .chain(f.pad_forces_n.iter().map(|n| n * mu))
            })
            .chain([0.0]),
    );
    let mut chart = time_chart(
        &panels[1],
        "each pad's friction |f_t| (dark) and its Coulomb limit mu N (light), during the grips",
        "[N]",
        frames,
        y,
        marks,
    )?;
    for p in 0..pads {
        let color = palette(p + 3);
        let points = |value: &dyn Fn(&Frame) -> f64| -> Vec<(f64, f64)> {
            frames
                .iter()
                .filter(|f| in_grip(f.t_s))
                .map(|f| (f.t_s, value(f)))
                .collect()
        };
        let friction = points(&|f| f.pad_friction_n.get(p).copied().unwrap_or(0.0));
        let limit = points(&|f| f.pad_forces_n.get(p).copied().unwrap_or(0.0) * mu);
        chart
            .draw_series(
                friction
                    .into_iter()
                    .map(|c| Circle::new(c, 1, color.filled())),
            )
            .map_err(err)?
            .label(format!("{} friction", pad_label(header, p)))
            .legend(move |(x, y)| legend_line(x, y, color.stroke_width(2)));
        chart
            .draw_series(
                limit
                    .into_iter()
                    .map(|c| Circle::new(c, 1, color.mix(0.4).filled())),
            )
            .map_err(err)?
            .label(format!("{} mu N", pad_label(header, p)))
            .legend(move |(x, y)| legend_line(x, y, color.mix(0.4).stroke_width(2)));
    }
    draw_legend(&mut chart)
}

/// The legend of a chart's labelled series, top right.
fn draw_legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(err)
}

/// Outer margin of a time chart, px.
const CHART_MARGIN_PX: i32 = 8;
/// Width of a time chart's y label area, px.
const Y_LABEL_AREA_PX: i32 = 60;
/// Font size of the time charts' captions, px.
const CAPTION_PX: u32 = 16;
/// Font size of the failure labels, px.
const FAILURE_LABEL_PX: u32 = 11;
/// Height of one row of failure labels, px.
const FAILURE_ROW_PX: i32 = 13;
/// At most this many rows of failure labels; past that, labels are truncated.
const FAILURE_ROWS: usize = 3;
/// Failures whose lines are this close (px) share one label.
const FAILURE_MERGE_PX: i32 = 2;
/// Horizontal space between a line and its label, and between two labels in a row, px.
const FAILURE_GAP_PX: i32 = 3;

/// A chart of something over the run's time, with the task, mission and failure marks; each
/// failure is labelled with its kind in a strip between the caption and the plot.
fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    y_desc: &str,
    frames: &[Frame],
    y: std::ops::Range<f64>,
    marks: &Marks,
) -> Result<Chart<'a, DB>, String> {
    let t_end = frames.last().map_or(1.0, |f| f.t_s.max(1e-3));
    let label_style = TextStyle::from((FONT, FAILURE_LABEL_PX).into_font())
        .color(&RED)
        .pos(Pos::new(HPos::Left, VPos::Center));
    // Where the plot's x axis will lie in `area`, to lay the labels out before building it.
    let (width, _) = area.dim_in_pixel();
    let span = (CHART_MARGIN_PX + Y_LABEL_AREA_PX)..(width as i32 - CHART_MARGIN_PX);
    let px_of = |t: f64| span.start + ((t / t_end) * f64::from(span.end - span.start)) as i32;
    let text_width = |text: &str| {
        area.estimate_text_size(text, &label_style)
            .map_or(0, |(w, _)| w as i32)
    };
    let lines: Vec<(i32, f64, &str)> = marks
        .failures
        .iter()
        .map(|(t, kind)| (px_of(*t), *t, kind.as_str()))
        .collect();
    let labels = place_failure_labels(&group_failures(&lines), span, &text_width);
    let rows = labels.iter().map(|l| l.row + 1).max().unwrap_or(0);
    let strip = FAILURE_ROW_PX * rows as i32;

    // The caption is drawn here, not by the ChartBuilder, so that the strip goes under it.
    let mut caption_height = 0;
    if !caption.is_empty() {
        let style =
            TextStyle::from((FONT, CAPTION_PX).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
        let (_, text_h) = area.estimate_text_size(caption, &style).map_err(err)?;
        let padding = (text_h / 2).min(5) as i32;
        area.draw_text(
            caption,
            &style,
            (width as i32 / 2, CHART_MARGIN_PX + padding),
        )
        .map_err(err)?;
        caption_height = 2 * padding + text_h as i32;
    }
    let mut chart = ChartBuilder::on(area)
        .margin(CHART_MARGIN_PX)
        .margin_top(CHART_MARGIN_PX + caption_height + strip)
        .x_label_area_size(40)
        .y_label_area_size(Y_LABEL_AREA_PX)
        .build_cartesian_2d(0.0..t_end, y.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .label_style((FONT, 12))
        .light_line_style(WHITE)
        .draw()
        .map_err(err)?;
    let vertical = |t: f64| vec![(t, y.start), (t, y.end)];
    chart
        .draw_series(
            marks
                .tasks
                .iter()
                .map(|t| PathElement::new(vertical(*t), RGBColor(170, 170, 170).stroke_width(1))),
        )
        .map_err(err)?;
    chart
        .draw_series(
            marks
                .missions
                .iter()
                .map(|t| PathElement::new(vertical(*t), BLACK.stroke_width(2))),
        )
        .map_err(err)?;
    chart
        .draw_series(
            marks
                .failures
                .iter()
                .map(|(t, _)| PathElement::new(vertical(*t), RED.stroke_width(2))),
        )
        .map_err(err)?;
    // Each label in its row above the plot, joined to its line by a thin red leader.
    let (base_x, base_y) = area.get_base_pixel();
    let plot_top = chart.plotting_area().get_pixel_range().1.start - base_y;
    let strip_top = plot_top - strip;
    for label in &labels {
        let row_y = strip_top + FAILURE_ROW_PX * label.row as i32 + FAILURE_ROW_PX / 2;
        let x = chart.backend_coord(&(label.t_s, y.end)).0 - base_x;
        let left = label.left + (x - label.x);
        area.draw(&PathElement::new(
            vec![(x, plot_top), (x, row_y)],
            RED.mix(0.6).stroke_width(1),
        ))
        .map_err(err)?;
        if !label.text.is_empty() {
            area.draw_text(&label.text, &label_style, (left, row_y))
                .map_err(err)?;
        }
    }
    Ok(chart)
}

/// One label for the failures whose lines are within [`FAILURE_MERGE_PX`] of each other.
#[derive(Debug, Clone, PartialEq)]
struct FailureGroup {
    /// The first line's x, px.
    x: i32,
    /// The first line's time, s.
    t_s: f64,
    /// The kinds, each once with its count: `slip`, `not_attempted x2`, `slip, drop`.
    text: String,
}

/// The failures' labels: `lines` is (x px, time s, kind) in time order.
fn group_failures(lines: &[(i32, f64, &str)]) -> Vec<FailureGroup> {
    /// A group being built: first x, first time, last x, each kind with its count.
    type Open = (i32, f64, i32, Vec<(String, usize)>);
    let mut groups: Vec<Open> = Vec::new();
    for (x, t_s, kind) in lines {
        match groups.last_mut() {
            Some((_, _, last_x, kinds)) if x - *last_x <= FAILURE_MERGE_PX => {
                *last_x = *x;
                match kinds.iter_mut().find(|(k, _)| k == kind) {
                    Some((_, n)) => *n += 1,
                    None => kinds.push((kind.to_string(), 1)),
                }
            }
            _ => groups.push((*x, *t_s, *x, vec![(kind.to_string(), 1)])),
        }
    }
    groups
        .into_iter()
        .map(|(x, t_s, _, kinds)| {
            let text = kinds
                .iter()
                .map(|(k, n)| {
                    if *n == 1 {
                        k.clone()
                    } else {
                        format!("{k} x{n}")
                    }
                })
                .collect::<Vec<_>>()
                .join(", ");
            FailureGroup { x, t_s, text }
        })
        .collect()
}

/// A failure label laid out above a time plot.
#[derive(Debug, Clone, PartialEq)]
struct FailureLabel {
    /// The x of its line, px (in the chart's area).
    x: i32,
    /// The time of its line, s.
    t_s: f64,
    /// The left end of its text, px.
    left: i32,
    /// Its row, 0 the top one.
    row: usize,
    /// The text, possibly truncated with `…` (empty: no room for any of it).
    text: String,
}

/// Lays out `labels` (in x order) in at most [`FAILURE_ROWS`] rows:
/// each text starts just right of its line (just left of it at the right end of `span`) in
/// the first row where it does not run into the previous label; when no row has room, the
/// previous label of the row with the most room is truncated to make it.
fn place_failure_labels(
    labels: &[FailureGroup],
    span: std::ops::Range<i32>,
    text_width: &dyn Fn(&str) -> i32,
) -> Vec<FailureLabel> {
    let mut placed: Vec<FailureLabel> = Vec::new();
    // Per row: the index in `placed` of its last label.
    let mut last_in_row: Vec<Option<usize>> = vec![None; FAILURE_ROWS];
    let right_end = |l: &FailureLabel| l.left + text_width(&l.text);
    for FailureGroup { x, t_s, text } in labels {
        let width = text_width(text);
        let left = if x + FAILURE_GAP_PX + width <= span.end {
            x + FAILURE_GAP_PX
        } else {
            (x - FAILURE_GAP_PX - width).max(span.start)
        };
        let free = |row: usize| match last_in_row[row] {
            None => true,
            Some(i) => right_end(&placed[i]) + FAILURE_GAP_PX <= left,
        };
        let row = match (0..FAILURE_ROWS).find(|r| free(*r)) {
            Some(row) => row,
            None => {
                // The row whose last label starts first has the most room to give.
                let row = (0..FAILURE_ROWS)
                    .min_by_key(|r| last_in_row[*r].map_or(i32::MIN, |i| placed[i].left))
                    .unwrap_or(0);
                if let Some(i) = last_in_row[row] {
                    let room = left - FAILURE_GAP_PX - placed[i].left;
                    placed[i].text = truncate_to(&placed[i].text, room, text_width);
                }
                row
            }
        };
        last_in_row[row] = Some(placed.len());
        placed.push(FailureLabel {
            x: *x,
            t_s: *t_s,
            left,
            row,
            text: text.clone(),
        });
    }
    placed
}

/// The longest prefix of `text` that fits `room` px with `…` after it (`text` itself when it
/// fits; empty when not even one character does).
fn truncate_to(text: &str, room: i32, text_width: &dyn Fn(&str) -> i32) -> String {
    if text_width(text) <= room {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    (1..chars.len())
        .rev()
        .map(|n| format!("{}…", chars[..n].iter().collect::<String>()))
        .find(|t| text_width(t) <= room)
        .unwrap_or_default()
}

/// The key to the joint plots: the lines and the joints' colours.
fn legend_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    joints: &[String],
) -> Result<(), String> {
    let style = (FONT, 14).into_font();
    let marks: [(&str, ShapeStyle); 5] = [
        ("measured q (solid)", PALETTE[0].stroke_width(2)),
        (
            "commanded q, the motor target (dashed)",
            BLACK.stroke_width(1),
        ),
        ("task start", RGBColor(170, 170, 170).stroke_width(1)),
        ("mission start", BLACK.stroke_width(2)),
        ("failure (its kind above the plot)", RED.stroke_width(2)),
    ];
    let joints = joints
        .iter()
        .zip(PALETTE)
        .map(|(name, color)| (name.as_str(), color.stroke_width(2)));
    let left = marks.into_iter().map(|m| (30, m));
    let right = joints.map(|m| (360, m));
    for (i, (x, (text, line))) in left.chain(right).enumerate() {
        let y = 40 + 26 * (if x == 30 { i } else { i - 5 }) as i32;
        area.draw(&PathElement::new(vec![(x, y), (x + 36, y)], line))
            .map_err(err)?;
        area.draw(&Text::new(text.to_string(), (x + 46, y - 8), style.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// Ranges for a view of world axes `a` (horizontal) and `b` (vertical) with equal scales,
/// covering the TCP path, the tables and the cubes.
fn square_ranges(
    recording: &Recording,
    a: usize,
    b: usize,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let mut pa: Vec<f64> = recording.frames.iter().map(|f| f.tcp[a]).collect();
    let mut pb: Vec<f64> = recording.frames.iter().map(|f| f.tcp[b]).collect();
    for (center, half) in table_boxes(recording) {
        pa.extend([center[a] - half[a], center[a] + half[a]]);
        pb.extend([center[b] - half[b], center[b] + half[b]]);
    }
    let ra = range(pa.into_iter());
    let rb = range(pb.into_iter());
    // Panels are about 600 x 820 px of plot area: widen the narrower range to match.
    let aspect = 0.72;
    let (wa, wb) = (ra.end - ra.start, rb.end - rb.start);
    if wb * aspect < wa {
        let mid = (rb.start + rb.end) / 2.0;
        let half = wa / aspect / 2.0;
        (ra, mid - half..mid + half)
    } else {
        let mid = (ra.start + ra.end) / 2.0;
        let half = wb * aspect / 2.0;
        (mid - half..mid + half, rb)
    }
}

/// Centre and half extents (world axes) of every table's box.
fn table_boxes(recording: &Recording) -> Vec<([f64; 3], [f64; 3])> {
    let Some(header) = &recording.header else {
        return Vec::new();
    };
    header
        .shapes
        .iter()
        .filter(|s| s.name.starts_with("table "))
        .filter_map(|s| {
            let Geometry::Cuboid { half_extents_m } = s.geometry else {
                return None;
            };
            let body = header.bodies.get(s.body)?;
            // Tables are axis-aligned boxes at their body's origin.
            let c = [
                body.pose[0] + s.pose[0],
                body.pose[1] + s.pose[1],
                body.pose[2] + s.pose[2],
            ];
            Some((c, half_extents_m))
        })
        .collect()
}

/// The tables (grey) and the cubes at the start (their colour), seen along the third axis;
/// nothing is drawn below `b_min` on the vertical axis.
fn draw_tables<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    recording: &Recording,
    (a, b): (usize, usize),
    b_min: f64,
) -> Result<(), String> {
    let grey = RGBColor(200, 196, 190);
    chart
        .draw_series(table_boxes(recording).into_iter().map(|(c, h)| {
            Rectangle::new(
                [
                    (c[a] - h[a], (c[b] - h[b]).max(b_min)),
                    (c[a] + h[a], (c[b] + h[b]).max(b_min)),
                ],
                grey.mix(0.5).filled(),
            )
        }))
        .map_err(err)?;
    let Some(header) = &recording.header else {
        return Ok(());
    };
    let Some(first) = recording.frames.first() else {
        return Ok(());
    };
    chart
        .draw_series(header.cubes.iter().filter_map(|cube| {
            let p = first.poses.get(cube.body).copied().flatten()?;
            let h = cube.size_m / 2.0;
            Some(Rectangle::new(
                [(p[a] - h, p[b] - h), (p[a] + h, p[b] + h)],
                rgb(cube.color_rgb).filled(),
            ))
        }))
        .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 6 px per character: a stand-in for a font.
    fn width(text: &str) -> i32 {
        6 * text.chars().count() as i32
    }

    fn group(x: i32, text: &str) -> FailureGroup {
        FailureGroup {
            x,
            t_s: f64::from(x),
            text: text.to_string(),
        }
    }

    /// No two labels of a row overlap, and each starts next to its line.
    fn assert_readable(labels: &[FailureLabel]) {
        for (i, a) in labels.iter().enumerate() {
            assert!(a.row < FAILURE_ROWS, "{a:?}");
            assert!(
                (a.left - a.x).abs() <= FAILURE_GAP_PX + width(&a.text),
                "{a:?} is not at its line"
            );
            for b in &labels[i + 1..] {
                if a.row == b.row {
                    let (first, second) = if a.left <= b.left { (a, b) } else { (b, a) };
                    assert!(
                        first.left + width(&first.text) < second.left,
                        "{first:?} runs into {second:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn failures_at_one_instant_share_a_label_with_counts() {
        let groups = group_failures(&[
            (100, 4.0, "slip"),
            (100, 4.0, "not_attempted"),
            (101, 4.01, "not_attempted"),
            (300, 9.0, "drop"),
        ]);
        assert_eq!(
            groups,
            [
                FailureGroup {
                    x: 100,
                    t_s: 4.0,
                    text: "slip, not_attempted x2".into()
                },
                FailureGroup {
                    x: 300,
                    t_s: 9.0,
                    text: "drop".into()
                },
            ]
        );
    }

    #[test]
    fn labels_far_apart_stay_in_the_top_row_right_of_their_line() {
        let labels =
            place_failure_labels(&[group(100, "slip"), group(400, "drop")], 60..1000, &width);
        assert_eq!(labels.len(), 2);
        assert!(labels.iter().all(|l| l.row == 0 && l.left == l.x + 3));
        assert_eq!(labels[0].text, "slip");
        assert_readable(&labels);
    }

    #[test]
    fn close_labels_are_staggered_then_truncated() {
        let close = [
            group(100, "slip"),
            group(110, "drop"),
            group(120, "collision"),
        ];
        let labels = place_failure_labels(&close, 60..1000, &width);
        let rows: Vec<usize> = labels.iter().map(|l| l.row).collect();
        assert_eq!(rows, [0, 1, 2]);
        assert!(labels.iter().all(|l| l.text == close[l.row].text));
        assert_readable(&labels);

        // A fourth one with every row taken: the row with the most room gives it up.
        let mut crowded = close.to_vec();
        crowded.push(group(125, "topple"));
        let labels = place_failure_labels(&crowded, 60..1000, &width);
        assert_eq!(labels[3].row, 0);
        assert_eq!(labels[3].text, "topple");
        assert!(labels[0].text.ends_with('…'), "{:?}", labels[0]);
        assert!(labels[0].text.starts_with('s'), "{:?}", labels[0]);
        assert_readable(&labels);

        // Many at once never leave the rows or overlap.
        let many: Vec<FailureGroup> = (0..40).map(|i| group(100 + 4 * i, "not_settled")).collect();
        assert_readable(&place_failure_labels(&many, 60..1000, &width));
    }

    #[test]
    fn a_label_at_the_right_end_goes_left_of_its_line() {
        let labels = place_failure_labels(&[group(990, "misplaced")], 60..1000, &width);
        assert_eq!(labels[0].left + width("misplaced") + 3, 990);
    }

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
