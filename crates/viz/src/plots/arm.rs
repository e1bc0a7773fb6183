//! The arm's plots: the joints (commanded and measured, the tracking error) and the TCP's
//! path over the tables.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{
    Chart, FONT, PALETTE, draw_legend, err, legend_line, palette, range, rgb, titled,
};
use crate::record::{Frame, Geometry, Recording};

use super::time::{Marks, time_chart};

/// The arm's joints: commanded (dashed) over measured, one panel each, and the tracking error.
pub(super) fn draw_joints<DB: DrawingBackend>(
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
pub(super) fn draw_tcp_path<DB: DrawingBackend>(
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
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
    }
    Ok(())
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
