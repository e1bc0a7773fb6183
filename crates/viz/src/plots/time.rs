//! What every time plot has: the time axis, the task, mission and failure marks, and the
//! failures' labels laid out in rows above the plot.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::chart::{Chart, FONT, err};
use crate::record::{Event, Frame, Recording};

/// The instants marked on every time plot, s.
pub(super) struct Marks {
    tasks: Vec<f64>,
    missions: Vec<f64>,
    /// Each failure's time and kind, in time order.
    failures: Vec<(f64, String)>,
}

impl Marks {
    pub(super) fn of(recording: &Recording) -> Self {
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
                Event::Plan { .. } | Event::Capture { .. } | Event::Perception { .. } => {}
            }
        }
        marks
    }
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
pub(super) fn time_chart<'a, DB: DrawingBackend>(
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
}
