//! The perception plot: each task's perception error (the cube as the camera saw it at the
//! look its task was planned from, against the truth), position and yaw, one bar per task.
//! Written only for a run with the camera in the loop.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{PALETTE, err, titled};
use crate::record::{Event, Recording};

/// One task's figures: its label, and the errors (`None`: the cube was not seen).
pub(super) struct Row {
    label: String,
    position_mm: Option<f64>,
    yaw_deg: Option<f64>,
}

/// A panel: its title, its unit and the figure it shows of each row.
type Series = (&'static str, &'static str, fn(&Row) -> Option<f64>);

/// Every task's perception, in recording order.
pub(super) fn rows(recording: &Recording) -> Vec<Row> {
    recording
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Perception {
                mission,
                task,
                cube,
                position_error_mm,
                yaw_error_deg,
                ..
            } => Some(Row {
                label: format!("m{} t{task} {cube}", mission + 1),
                position_mm: *position_error_mm,
                yaw_deg: *yaw_error_deg,
            }),
            _ => None,
        })
        .collect()
}

/// Two panels: the position error (mm) and the yaw error (deg) of each task's cube; a task
/// whose cube was not seen has no bar and is labelled so.
pub(super) fn draw_perception<DB: DrawingBackend>(
    recording: &Recording,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let rows = rows(recording);
    let body = titled(
        area,
        "Perception: each task's cube as the camera saw it, against the truth",
    )?;
    let panels = body.split_evenly((2, 1));
    let series: [Series; 2] = [
        ("position error", "[mm]", |r| r.position_mm),
        ("yaw error (modulo a quarter turn)", "[deg]", |r| r.yaw_deg),
    ];
    for (panel, (name, unit, value)) in panels.iter().zip(series) {
        let top = rows
            .iter()
            .filter_map(value)
            .fold(0.0_f64, f64::max)
            .max(1e-3)
            * 1.15;
        let n = rows.len().max(1);
        let mut chart = ChartBuilder::on(panel)
            .caption(name, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(60)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n as f64, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_max_light_lines(1)
            .x_desc("each task, in run order (mission, task, cube)")
            .y_desc(unit)
            .draw()
            .map_err(err)?;
        for (i, row) in rows.iter().enumerate() {
            let x = i as f64;
            chart
                .draw_series([Text::new(
                    row.label.clone(),
                    (x + 0.2, top * 0.97),
                    ("sans-serif", 13).into_font(),
                )])
                .map_err(err)?;
            match value(row) {
                Some(v) => {
                    chart
                        .draw_series([Rectangle::new(
                            [(x + 0.2, 0.0), (x + 0.8, v)],
                            PALETTE[0].filled(),
                        )])
                        .map_err(err)?;
                }
                None => {
                    chart
                        .draw_series([Text::new(
                            "not seen",
                            (x + 0.2, top * 0.05),
                            ("sans-serif", 14).into_font().color(&RED),
                        )])
                        .map_err(err)?;
                }
            }
        }
    }
    Ok(())
}
