//! The hand's plots: the gripper (width and pad forces), the cubes' heights and the slip of
//! the held cube with the pads' friction.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{PALETTE, draw_legend, err, legend_line, palette, range, rgb, titled};
use crate::record::{Event, Frame, Header, PoseArray, Recording};

use super::time::{Marks, time_chart};

/// The pad width, and each pad's normal force against the commanded grip.
pub(super) fn draw_gripper<DB: DrawingBackend>(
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
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
    Ok(())
}

/// Every cube's centre height over time.
pub(super) fn draw_cube_heights<DB: DrawingBackend>(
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
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)
}

/// `left pad (rg2_left_finger)` for pad `p`: the finger's link name from the header.
fn pad_label(header: Option<&Header>, p: usize) -> String {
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

/// One grip: its mission, its cube, and the time from the lift to the release, s.
type Grip = (usize, String, f64, f64);

/// The held cube in the pad frame over each grip (from the lift to the release), relative to
/// where the grip made it sit, and each pad's friction against what it could give (mu N).
pub(super) fn draw_slip<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let body = titled(
        area,
        "In the hand: the held cube in the pad frame, and friction against mu N",
    )?;
    let panels = body.split_evenly((2, 1));
    let grips = grips(recording);
    draw_in_hand(recording, marks, &grips, &panels[0])?;
    draw_friction(recording, marks, &grips, &panels[1])
}

/// Each grip, from the phase events: from a `lift` to the next release, settle or approach
/// of the same task (or the recording's end).
fn grips(recording: &Recording) -> Vec<Grip> {
    let mut grips: Vec<Grip> = Vec::new();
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
        let end = recording.frames.last().map_or(from, |f| f.t_s);
        grips.push((m, c, from, end));
    }
    grips
}

/// Per axis of the pad frame, per grip, the held cube's displacement since the grip, mm.
fn in_hand_lines(recording: &Recording, grips: &[Grip]) -> [Vec<Vec<(f64, f64)>>; 3] {
    let header = recording.header.as_ref();
    let body_of =
        |name: &str| header.and_then(|h| h.cubes.iter().find(|c| c.name == name).map(|c| c.body));
    let pose = |a: &PoseArray| {
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(a[0], a[1], a[2]),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                a[6], a[3], a[4], a[5],
            )),
        )
    };
    let mut lines: [Vec<Vec<(f64, f64)>>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (mission, cube, from, to) in grips {
        let Some(body) = body_of(cube) else { continue };
        let mut start: Option<nalgebra::Vector3<f64>> = None;
        let mut segment: [Vec<(f64, f64)>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for f in recording
            .frames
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
    lines
}

/// The held cube's displacement in the pad frame during each grip, one colour per axis.
fn draw_in_hand<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    grips: &[Grip],
    panel: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let lines = in_hand_lines(recording, grips);
    let y = range(
        lines
            .iter()
            .flatten()
            .flatten()
            .map(|(_, v)| *v)
            .chain([0.0, 0.5, -0.5]),
    );
    let mut chart = time_chart(
        panel,
        "the held cube's centre in the pad (TCP) frame, from where the grip made it sit",
        "[mm]",
        &recording.frames,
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
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)
}

/// Each pad's friction and what it could be (mu N), during the grips.
fn draw_friction<DB: DrawingBackend>(
    recording: &Recording,
    marks: &Marks,
    grips: &[Grip],
    panel: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let frames = &recording.frames;
    let header = recording.header.as_ref();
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
        panel,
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
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)
}
