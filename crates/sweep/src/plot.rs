//! `success.svg` and `success.png`: the success rate against the first parameter, one line per
//! combination of the other parameters, each with its Wilson 95% band (plotters).
//!
//! The x axis is the first parameter's value when every value is a number (in log scale when
//! they are all positive and span a factor of 20 or more), else its values in sweep order. With
//! at most 12 distinct values every value is a tick (with a grid line; labels that would run
//! into each other are staggered over up to 3 rows), and round values between them (1, 2, 5
//! times a power of ten) are lighter ticks where their labels fit; with more, the ticks are at
//! round values only.
//!
//! Text: the SVG's labels are `<text>` elements laid out with a fixed estimate of the glyph
//! width, so the SVG is the same on every machine whatever fonts it has. The PNG's text is
//! rasterised with the TrueType font `viz::chart::register_font` finds at run time
//! (`$UR5CELL_FONT`, else the usual places, else any `.ttf` under `/usr/share/fonts`); with
//! none, the PNG is drawn without text and a warning says so. A set `UR5CELL_FONT` that
//! cannot be used is an error, not a fallback. The PNG encoding and the colours are
//! `viz::chart`'s too.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use viz::chart::ticks::{label_rows, log_ticks, nice_ticks};
use viz::chart::{Chart, FONT, Figure, Text, err, palette, render_png, render_svg};

use crate::summary::{Manifest, PointSummary};

/// The SVG plot's file name.
pub const PLOT_SVG_FILE: &str = "success.svg";
/// The PNG plot's file name.
pub const PLOT_PNG_FILE: &str = "success.png";
/// Plot size, pixels.
const SIZE: (u32, u32) = (900, 560);
/// With at most this many distinct x values, ticks are at the values.
const MAX_VALUE_TICKS: usize = 12;
/// Rows of tick labels at most (staggered when labels would touch): enough for every value.
const MAX_TICK_ROWS: usize = MAX_VALUE_TICKS;
/// A value's tick label longer than this is rounded (to as few significant digits, at least
/// [`MIN_TICK_DIGITS`], as keep the values' labels apart).
const LONG_TICK_LABEL: usize = 8;
/// Significant digits of a rounded tick label, at least.
const MIN_TICK_DIGITS: usize = 4;
/// Space between two tick labels of a row, px.
const TICK_GAP_PX: i32 = 6;
/// Height of a row of tick labels, px.
const TICK_ROW_PX: i32 = 16;
/// Plot margin, px.
const MARGIN_PX: i32 = 15;
/// Width of the y label area, px.
const Y_LABEL_AREA_PX: i32 = 60;
/// Height of the x label area with one row of tick labels, px.
const X_LABEL_AREA_PX: i32 = 50;
/// Values spanning at least this factor (all positive) get a log axis.
const LOG_AXIS_RATIO: f64 = 20.0;
/// The font family every label uses.
const FAMILY: &str = FONT;
/// The [`viz::chart::PALETTE`] colours of the series, in group order (then repeated): red
/// second, so that two series are blue and red.
const SERIES_COLOURS: [usize; 6] = [0, 3, 2, 1, 4, 5];

/// The colour of series `i`.
fn series_colour(i: usize) -> RGBColor {
    palette(SERIES_COLOURS[i % SERIES_COLOURS.len()])
}

/// The success plot of a sweep, as a [`Figure`].
struct SuccessPlot<'a> {
    manifest: &'a Manifest,
    summaries: &'a [PointSummary],
}

impl Figure for SuccessPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(area, self.manifest, self.summaries)
    }
}

/// Draws the SVG plot.
pub fn plot_svg(manifest: &Manifest, summaries: &[PointSummary]) -> Result<String, String> {
    let plot = SuccessPlot {
        manifest,
        summaries,
    };
    render_svg(&plot, SIZE, Text::Estimate)
}

/// Draws the PNG plot; the warnings say when it has no text (no font found).
pub fn plot_png(
    manifest: &Manifest,
    summaries: &[PointSummary],
) -> Result<(Vec<u8>, Vec<String>), String> {
    let mut warnings = Vec::new();
    let text = match viz::chart::register_font() {
        Ok(_) => Text::Font,
        Err(viz::PlotError::NoFont) => {
            warnings.push(format!(
                "no TrueType font for {PLOT_PNG_FILE}'s text, drawn without it: set UR5CELL_FONT=FILE.ttf \
                 or install one (Debian: fonts-dejavu-core)"
            ));
            Text::Skip
        }
        Err(e) => return Err(e.to_string()),
    };
    Ok((png_with(text, manifest, summaries)?, warnings))
}

/// Draws the PNG plot with text handled as `text` says.
fn png_with(
    text: Text,
    manifest: &Manifest,
    summaries: &[PointSummary],
) -> Result<Vec<u8>, String> {
    let plot = SuccessPlot {
        manifest,
        summaries,
    };
    render_png(&plot, SIZE, text)
}

/// How the first parameter's values map to x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Linear,
    Log,
    /// The values in sweep order, at 0, 1, 2, ...
    Categories,
}

/// An x tick: where, its label, and whether it is a major one (a grid line and a label that is
/// always drawn) or a lighter one between them (labelled only where the label fits).
#[derive(Debug, Clone, PartialEq)]
struct Tick {
    x: f64,
    label: String,
    major: bool,
}

/// The plot's data: the x axis and one series per combination of the other parameters.
struct Layout {
    axis: Axis,
    x_range: Range<f64>,
    /// Major ticks first, each kind in x order.
    ticks: Vec<Tick>,
    series: Vec<Series>,
}

/// One line of the plot: the other parameters' values and the points in x order.
struct Series {
    label: String,
    /// (x, success rate, Wilson low, Wilson high).
    points: Vec<(f64, f64, f64, f64)>,
}

fn layout(manifest: &Manifest, summaries: &[PointSummary]) -> Layout {
    let params = &manifest.spec.params;
    let first: Vec<String> = params
        .first()
        .map(|p| p.values.clone())
        .unwrap_or_else(|| vec!["scene".to_string()]);
    let numbers: Option<Vec<f64>> = first
        .iter()
        .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect();
    let axis = axis_of(numbers.as_deref());
    let x_of = |i: usize| -> f64 {
        match (&numbers, axis) {
            (Some(xs), Axis::Log) => xs.get(i).map_or(0.0, |x| x.log10()),
            (Some(xs), Axis::Linear) => xs.get(i).copied().unwrap_or(0.0),
            _ => i as f64,
        }
    };
    let xs: Vec<f64> = (0..first.len()).map(x_of).collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 0.0)
    };
    let pad = match axis {
        Axis::Categories => 0.5,
        _ if hi > lo => 0.05 * (hi - lo),
        Axis::Log => 0.3,
        Axis::Linear => (0.5 * lo.abs()).max(0.5),
    };
    let x_range = (lo - pad)..(hi + pad);

    let mut distinct: Vec<(f64, String)> = Vec::new();
    for (x, v) in xs.iter().zip(&first) {
        if !distinct.iter().any(|(d, _)| d == x) {
            distinct.push((*x, v.clone()));
        }
    }
    if let Some(numbers) = &numbers {
        shorten_labels(&mut distinct, numbers, &first);
    }
    let ticks = ticks(axis, &x_range, lo..hi, distinct, first.len());
    let series = series(manifest, summaries, &first, &x_of);
    Layout {
        axis,
        x_range,
        ticks,
        series,
    }
}

/// A log axis when the values (all positive) span a factor of [`LOG_AXIS_RATIO`] or more, a
/// linear one for other numbers, categories when a value is not a number.
fn axis_of(numbers: Option<&[f64]>) -> Axis {
    match numbers {
        Some(xs) if !xs.is_empty() => {
            let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo > 0.0 && hi / lo >= LOG_AXIS_RATIO {
                Axis::Log
            } else {
                Axis::Linear
            }
        }
        _ => Axis::Categories,
    }
}

/// Round values (1, 2, 5 times a power of ten) between `lo` and `hi` on `axis`, labelled.
fn round_ticks(axis: Axis, lo: f64, hi: f64) -> Vec<(f64, String)> {
    match axis {
        Axis::Categories => Vec::new(),
        Axis::Linear => nice_ticks(lo, hi)
            .into_iter()
            .map(|t| (t, super::values::format_number(t)))
            .collect(),
        Axis::Log => log_ticks(lo, hi, MAX_VALUE_TICKS, &super::values::format_number),
    }
}

/// The x ticks, majors first, each kind in x order: `distinct` is (x, label) of each distinct
/// value of the first parameter, `values` the count of its values, `span` the values' range
/// and `x_range` the axis'.
fn ticks(
    axis: Axis,
    x_range: &Range<f64>,
    span: Range<f64>,
    distinct: Vec<(f64, String)>,
    values: usize,
) -> Vec<Tick> {
    let major = |(x, label): (f64, String)| Tick {
        x,
        label,
        major: true,
    };
    let mut ticks: Vec<Tick> = if distinct.len() <= MAX_VALUE_TICKS {
        // Every value, and the round values in the whole visible range between them.
        let round = round_ticks(axis, x_range.start, x_range.end);
        let close = 1e-9 * (x_range.end - x_range.start).abs().max(1e-300);
        let minor: Vec<Tick> = round
            .into_iter()
            .filter(|(x, _)| distinct.iter().all(|(d, _)| (d - x).abs() > close))
            .map(|(x, label)| Tick {
                x,
                label,
                major: false,
            })
            .collect();
        distinct.into_iter().map(major).chain(minor).collect()
    } else if axis == Axis::Categories {
        let every = values.div_ceil(MAX_VALUE_TICKS);
        distinct
            .into_iter()
            .step_by(every.max(1))
            .map(major)
            .collect()
    } else {
        let round = round_ticks(axis, span.start, span.end);
        // The first and last values too, as lighter ticks where their labels fit.
        let ends = [distinct.first(), distinct.last()]
            .into_iter()
            .flatten()
            .filter(|(x, _)| round.iter().all(|(r, _)| r != x))
            .map(|(x, label)| Tick {
                x: *x,
                label: label.clone(),
                major: false,
            })
            .collect::<Vec<_>>();
        round.into_iter().map(major).chain(ends).collect()
    };
    ticks.sort_by(|a, b| b.major.cmp(&a.major).then(a.x.total_cmp(&b.x)));
    ticks
}

/// One series per combination of the other parameters' values, its points in x order
/// (`first`: the first parameter's values; `x_of`: the x of its value `i`).
fn series(
    manifest: &Manifest,
    summaries: &[PointSummary],
    first: &[String],
    x_of: &dyn Fn(usize) -> f64,
) -> Vec<Series> {
    let params = &manifest.spec.params;
    let mut series: Vec<Series> = Vec::new();
    let digit_of_first = |values: &[String]| -> usize {
        values
            .first()
            .and_then(|v| first.iter().position(|f| f == v))
            .unwrap_or(0)
    };
    for s in summaries {
        let label = params
            .iter()
            .zip(&s.values)
            .skip(1)
            .map(|(p, v)| format!("{} = {v}", p.key))
            .collect::<Vec<_>>()
            .join(", ");
        let x = x_of(digit_of_first(&s.values));
        let point = (x, s.success_rate(), s.interval.0, s.interval.1);
        match series.iter_mut().find(|s| s.label == label) {
            Some(line) => line.points.push(point),
            None => series.push(Series {
                label,
                points: vec![point],
            }),
        }
    }
    for Series { points, .. } in &mut series {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    series
}

/// Rounds the long labels of `distinct` ((x, label) of each distinct value; `numbers[i]` is
/// the value of `texts[i]`) to the fewest significant digits (at least [`MIN_TICK_DIGITS`])
/// that still give every distinct value its own label.
fn shorten_labels(distinct: &mut [(f64, String)], numbers: &[f64], texts: &[String]) {
    if distinct
        .iter()
        .all(|(_, l)| l.chars().count() <= LONG_TICK_LABEL)
    {
        return;
    }
    let value_of = |label: &str| {
        texts
            .iter()
            .position(|t| t == label)
            .and_then(|i| numbers.get(i).copied())
    };
    let values: Vec<Option<f64>> = distinct.iter().map(|(_, l)| value_of(l)).collect();
    for digits in MIN_TICK_DIGITS..=12 {
        let labels: Vec<String> = distinct
            .iter()
            .zip(&values)
            .map(|((_, label), value)| match value {
                Some(v) if label.chars().count() > LONG_TICK_LABEL => round_to(*v, digits),
                _ => label.clone(),
            })
            .collect();
        let mut sorted = labels.clone();
        sorted.sort();
        sorted.dedup();
        if sorted.len() == labels.len() {
            for ((_, label), short) in distinct.iter_mut().zip(labels) {
                *label = short;
            }
            return;
        }
    }
}

/// `x` to `digits` significant digits, as [`super::values::format_number`] writes numbers.
fn round_to(x: f64, digits: usize) -> String {
    let rounded = format!("{:.*e}", digits.saturating_sub(1), x)
        .parse::<f64>()
        .unwrap_or(x);
    super::values::format_number(rounded)
}

/// Each tick of `data` as (pixel x, label width, major) on a plot `width` px wide (without
/// the legend), `widths` being the labels' widths.
fn tick_boxes(data: &Layout, width: i32, widths: &[i32]) -> Vec<(i32, i32, bool)> {
    let span = (MARGIN_PX + Y_LABEL_AREA_PX)..(width - MARGIN_PX);
    let (lo, hi) = (data.x_range.start, data.x_range.end);
    let px_of = |x: f64| {
        let f = if hi > lo { (x - lo) / (hi - lo) } else { 0.5 };
        span.start + (f * f64::from(span.end - span.start)).round() as i32
    };
    data.ticks
        .iter()
        .zip(widths)
        .map(|(t, w)| (px_of(t.x), *w, t.major))
        .collect()
}

/// The row of each tick's label, for `ticks` as (pixel x of the tick, label width px, major),
/// the majors first in x order, in up to [`MAX_TICK_ROWS`] rows (`viz::chart::ticks::label_rows`).
fn tick_rows(ticks: &[(i32, i32, bool)]) -> Vec<Option<usize>> {
    label_rows(ticks, MAX_TICK_ROWS, TICK_GAP_PX)
}

/// The plot's title: the swept key, the scene, the missions and the seeds per point.
fn title(manifest: &Manifest, summaries: &[PointSummary]) -> String {
    let spec = &manifest.spec;
    let key = spec.params.first().map_or("scene", |p| p.key.as_str());
    let scene = spec
        .scene
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let missions = if spec.missions.is_empty() {
        String::new()
    } else {
        format!(", {}", spec.missions.join(" + "))
    };
    // Identical seeds (the same state hash) are one run: say so when every point has one.
    let distinct = summaries.iter().map(|s| s.distinct_runs).max().unwrap_or(0);
    let same = summaries.iter().all(|s| s.distinct_runs == distinct);
    let repeats = if spec.seeds > 1 && distinct < spec.seeds as usize {
        format!(
            ", {}{distinct} distinct run{}",
            if same { "" } else { "at most " },
            if distinct == 1 { "" } else { "s" }
        )
    } else {
        String::new()
    };
    format!(
        "success rate vs {key} ({scene}{missions}, {} seed{} per point{repeats})",
        spec.seeds,
        if spec.seeds == 1 { "" } else { "s" }
    )
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    manifest: &Manifest,
    summaries: &[PointSummary],
) -> Result<(), String> {
    let data = layout(manifest, summaries);
    let key = manifest
        .spec
        .params
        .first()
        .map_or("scene", |p| p.key.as_str());
    let title = title(manifest, summaries);
    root.fill(&WHITE).map_err(err)?;
    let legend_style = TextStyle::from((FAMILY, 13).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    // A legend right of the plot when there are several series (labels: the other parameters).
    let mut legend_width = 0;
    if data.series.len() > 1 {
        for Series { label, .. } in &data.series {
            let (w, _) = root.estimate_text_size(label, &legend_style).map_err(err)?;
            legend_width = legend_width.max(w as i32 + 45);
        }
    }
    let tick_style = TextStyle::from((FAMILY, 14).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    // The tick labels' rows, laid out on the x pixels the plot will have.
    let (width, _) = root.dim_in_pixel();
    let mut widths = Vec::with_capacity(data.ticks.len());
    for tick in &data.ticks {
        let (w, _) = root
            .estimate_text_size(&tick.label, &tick_style)
            .map_err(err)?;
        widths.push(w as i32);
    }
    let rows = tick_rows(&tick_boxes(&data, width as i32 - legend_width, &widths));
    let row_count = rows.iter().flatten().max().map_or(1, |r| r + 1);
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FAMILY, 20))
        .margin(MARGIN_PX)
        .margin_right(MARGIN_PX + legend_width)
        .x_label_area_size(X_LABEL_AREA_PX + TICK_ROW_PX * (row_count as i32 - 1))
        .y_label_area_size(Y_LABEL_AREA_PX)
        .build_cartesian_2d(data.x_range.clone(), -0.02f64..1.02f64)
        .map_err(err)?;
    let x_desc = match data.axis {
        Axis::Log => format!("{key} (log scale)"),
        _ => key.to_string(),
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(TRANSPARENT)
        .x_labels(0)
        .y_labels(6)
        .y_label_formatter(&|y| format!("{y:.1}"))
        .x_desc(x_desc)
        .y_desc("success rate (Wilson 95% interval)")
        .axis_desc_style((FAMILY, 16))
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    draw_ticks(root, &mut chart, &data, &rows, &tick_style)?;
    draw_lines(&mut chart, &data)?;
    if data.series.len() > 1 {
        draw_key(root, &chart, &data, &legend_style)?;
    }
    Ok(())
}

/// The x ticks: a grid line per major one, the marks, and the labels in their `rows`.
fn draw_ticks<'a, DB: DrawingBackend + 'a>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart<'a, DB>,
    data: &Layout,
    rows: &[Option<usize>],
    tick_style: &TextStyle<'_>,
) -> Result<(), String> {
    let grid_colour = RGBColor(220, 220, 220);
    let minor_colour = RGBColor(110, 110, 110);
    let minor_style = tick_style.color(&minor_colour);
    for (tick, row) in data.ticks.iter().zip(rows) {
        let (px, py) = chart.backend_coord(&(tick.x, -0.02));
        if tick.major {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(tick.x, -0.02), (tick.x, 1.02)],
                    grid_colour,
                )))
                .map_err(err)?;
        }
        // The mark reaches down to its label's row (a lighter tick's is shorter).
        let (length, colour) = match (tick.major, row) {
            (true, Some(r)) => (5 + TICK_ROW_PX * *r as i32, BLACK),
            (true, None) => (5, BLACK),
            (false, Some(_)) => (3, minor_colour),
            // A lighter tick without room for its label is left out.
            (false, None) => continue,
        };
        root.draw(&PathElement::new(vec![(px, py), (px, py + length)], colour))
            .map_err(err)?;
        if let Some(r) = row {
            let style = if tick.major { tick_style } else { &minor_style };
            root.draw_text(&tick.label, style, (px, py + 8 + TICK_ROW_PX * *r as i32))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// Each series: its Wilson band, its line and its points.
fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    data: &Layout,
) -> Result<(), String> {
    for (i, Series { points, .. }) in data.series.iter().enumerate() {
        let colour = series_colour(i);
        let band: Vec<(f64, f64)> = points
            .iter()
            .map(|p| (p.0, p.3))
            .chain(points.iter().rev().map(|p| (p.0, p.2)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                band,
                colour.mix(0.18).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.0, p.1)),
                Color::stroke_width(&colour, 2),
            ))
            .map_err(err)?;
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.0, p.1), 4, colour.filled())),
            )
            .map_err(err)?;
    }
    Ok(())
}

/// The legend right of the plot: each series' colour and label.
fn draw_key<'a, DB: DrawingBackend + 'a>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'a, DB>,
    data: &Layout,
    legend_style: &TextStyle<'_>,
) -> Result<(), String> {
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let x0 = xs.end + 15;
    for (i, Series { label, .. }) in data.series.iter().enumerate() {
        let colour = series_colour(i);
        let y = ys.start + 10 + 22 * i as i32;
        root.draw(&Rectangle::new(
            [(x0, y - 5), (x0 + 20, y + 5)],
            colour.filled(),
        ))
        .map_err(err)?;
        root.draw_text(label, legend_style, (x0 + 28, y))
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Outcome, Param, RunRow, SweepSpec, summarize};

    fn manifest(params: &[&str]) -> Manifest {
        let spec = SweepSpec {
            scene: "scenes/default.toml".into(),
            set: Vec::new(),
            missions: vec!["segregation".into()],
            params: params
                .iter()
                .map(|p| Param::parse(p).expect("valid"))
                .collect(),
            seeds: 2,
            random: None,
        };
        Manifest::new(&spec, 0, None)
    }

    fn rows(m: &Manifest) -> Vec<RunRow> {
        let grid = m.spec.grid().expect("grid");
        (0..grid.len())
            .flat_map(|p| {
                let values = grid.values(p);
                (0..2).map(move |seed| RunRow {
                    point: p,
                    values: values.clone(),
                    seed,
                    outcome: if (p + seed as usize) % 3 == 0 {
                        Outcome::Fail
                    } else {
                        Outcome::Pass
                    },
                    failures: Vec::new(),
                    detail: String::new(),
                    worst_xy_error_mm: None,
                    worst_z_error_mm: None,
                    sim_time_s: None,
                    steps: None,
                    state_hash: String::new(),
                    wall_time_s: 0.0,
                })
            })
            .collect()
    }

    #[test]
    fn the_svg_has_its_labels_and_is_deterministic() {
        let m = manifest(&["gripper.force_n=0.2,0.4,0.8,1.6,3.2,20"]);
        let s = summarize(&rows(&m));
        let svg = plot_svg(&m, &s).expect("draws");
        assert!(svg.starts_with("<svg"), "{}", &svg[..100.min(svg.len())]);
        for text in [
            "gripper.force_n (log scale)",
            "success rate (Wilson 95% interval)",
            "\n0.2\n",
            "\n20\n",
            "\n1.0\n",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert_eq!(plot_svg(&m, &s).expect("draws"), svg);
    }

    #[test]
    fn several_parameters_give_a_legend_and_categories_plot_too() {
        let m = manifest(&["robot.flange_link=\"a\",\"b\"", "gripper.force_n=1,2"]);
        let s = summarize(&rows(&m));
        let svg = plot_svg(&m, &s).expect("draws");
        assert!(svg.contains("gripper.force_n = 1"));
        assert!(svg.contains("gripper.force_n = 2"));
        assert!(svg.contains("&quot;a&quot;") || svg.contains("\"a\""));
        let (png, _) = plot_png(&m, &s).expect("draws");
        assert!(png.starts_with(b"\x89PNG"));
        // Without a font the PNG is drawn without text, not refused.
        let bare = png_with(Text::Skip, &m, &s).expect("draws");
        assert!(bare.starts_with(b"\x89PNG"));
    }

    /// The tick labels of `param`'s plot, as the SVG lays them out: (label, major, row), and
    /// a check that no two labels of a row touch.
    fn ticks_of(param: &str) -> Vec<(String, bool, Option<usize>)> {
        let m = manifest(&[param]);
        let data = layout(&m, &summarize(&rows(&m)));
        let widths: Vec<i32> = data
            .ticks
            .iter()
            .map(|t| viz::chart::estimated_size(&t.label, 14.0).0 as i32)
            .collect();
        let boxes = tick_boxes(&data, SIZE.0 as i32, &widths);
        let placed = tick_rows(&boxes);
        for (i, (a, ra)) in boxes.iter().zip(&placed).enumerate() {
            for (b, rb) in boxes.iter().zip(&placed).skip(i + 1) {
                if ra.is_some() && ra == rb {
                    let (l, r) = if a.0 <= b.0 { (a, b) } else { (b, a) };
                    assert!(
                        l.0 + l.1 - l.1 / 2 < r.0 - r.1 / 2,
                        "{param}: labels at {} and {} px touch",
                        l.0,
                        r.0
                    );
                }
            }
        }
        data.ticks
            .iter()
            .zip(placed)
            .map(|(t, row)| (t.label.clone(), t.major, row))
            .collect()
    }

    fn labelled(ticks: &[(String, bool, Option<usize>)]) -> Vec<&str> {
        ticks
            .iter()
            .filter(|t| t.2.is_some())
            .map(|t| t.0.as_str())
            .collect()
    }

    #[test]
    fn every_value_is_a_labelled_tick_and_round_ones_fill_the_axis() {
        for (param, values, between) in [
            ("gripper.force_n=20", &["20"][..], &["15", "25"][..]),
            (
                "gripper.force_n=1,2",
                &["1", "2"],
                &["1.2", "1.4", "1.6", "1.8"],
            ),
            (
                "gripper.force_n=0.3,20",
                &["0.3", "20"],
                &["1", "2", "5", "10"],
            ),
            (
                "gripper.force_n=1,1.5,2",
                &["1", "1.5", "2"],
                &["1.2", "1.8"],
            ),
            (
                "gripper.force_n=log:0.1:100:7",
                &["0.1", "0.3162", "1", "3.162", "10", "31.62", "100"],
                &["2", "20"],
            ),
            (
                "gripper.force_n=0.5:6:0.5",
                &[
                    "0.5", "1", "1.5", "2", "2.5", "3", "3.5", "4", "4.5", "5", "5.5", "6",
                ],
                &[],
            ),
            (
                "gripper.force_n=1,1.01,1.02,1.03,5",
                &["1", "1.01", "1.02", "1.03", "5"],
                &["2", "3", "4"],
            ),
        ] {
            let ticks = ticks_of(param);
            let majors: Vec<&str> = ticks.iter().filter(|t| t.1).map(|t| t.0.as_str()).collect();
            assert_eq!(majors, values, "{param}: {ticks:?}");
            let shown = labelled(&ticks);
            for v in values.iter().chain(between) {
                assert!(shown.contains(v), "{param}: no label {v} in {ticks:?}");
            }
        }
        // Values too close for one row are staggered over as many as they need.
        let rows: Vec<Option<usize>> = ticks_of("gripper.force_n=1,1.01,1.02,1.03,5")
            .iter()
            .filter(|t| t.1)
            .map(|t| t.2)
            .collect();
        assert_eq!(rows, [Some(0), Some(1), Some(2), Some(3), Some(0)]);
    }

    #[test]
    fn many_values_get_round_ticks_and_their_ends() {
        let ticks = ticks_of("gripper.force_n=1:40:1");
        let shown = labelled(&ticks);
        for v in ["1", "2", "5", "10", "20", "40"] {
            assert!(shown.contains(&v), "no label {v} in {ticks:?}");
        }
        assert!(ticks.len() < 12, "{ticks:?}");
    }

    #[test]
    fn a_two_point_svg_labels_the_axis_between_its_ends() {
        let m = manifest(&["gripper.force_n=1,2"]);
        let svg = plot_svg(&m, &summarize(&rows(&m))).expect("draws");
        for label in ["\n1\n", "\n1.2\n", "\n1.4\n", "\n1.6\n", "\n1.8\n", "\n2\n"] {
            assert!(svg.contains(label), "no x tick {label:?}");
        }
    }
}
