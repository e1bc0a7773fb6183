//! `success.svg` and `success.png`: the success rate against the first parameter, one line per
//! combination of the other parameters, each with its Wilson 95% band (plotters).
//!
//! The x axis is the first parameter's value when every value is a number (in log scale when
//! they are all positive and span a factor of 20 or more), else its values in sweep order. With
//! at most 12 distinct values the ticks are at the values themselves.
//!
//! Text: the SVG's labels are `<text>` elements laid out with a fixed estimate of the glyph
//! width, so the SVG is the same on every machine whatever fonts it has. The PNG's text is
//! rasterised with a TrueType font found at run time (`$UR5CELL_FONT`, else DejaVu Sans,
//! Liberation Sans, FreeSans or Noto Sans in the usual places, else any `.ttf` under
//! `/usr/share/fonts`); with none, the PNG is drawn without text and a warning says so.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

use super::output::{Manifest, PointSummary};

/// The SVG plot's file name.
pub const PLOT_SVG_FILE: &str = "success.svg";
/// The PNG plot's file name.
pub const PLOT_PNG_FILE: &str = "success.png";
/// Plot size, pixels.
const SIZE: (u32, u32) = (900, 560);
/// With at most this many distinct x values, ticks are at the values.
const MAX_VALUE_TICKS: usize = 12;
/// Values spanning at least this factor (all positive) get a log axis.
const LOG_AXIS_RATIO: f64 = 20.0;
/// The font family every label uses.
const FAMILY: &str = crate::plots::FONT;
/// Line colours, in group order (then repeated).
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draws the SVG plot.
pub fn plot_svg(manifest: &Manifest, summaries: &[PointSummary]) -> Result<String, String> {
    let mut svg = String::new();
    {
        let backend = TextBackend {
            inner: SVGBackend::with_string(&mut svg, SIZE),
            text: Text::Estimate,
        };
        let root = backend.into_drawing_area();
        draw(&root, manifest, summaries)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// Draws the PNG plot; the warnings say when it has no text (no font found).
pub fn plot_png(
    manifest: &Manifest,
    summaries: &[PointSummary],
) -> Result<(Vec<u8>, Vec<String>), String> {
    let mut warnings = Vec::new();
    let text = match crate::plots::register_font() {
        Ok(_) => Text::Font,
        Err(crate::plots::PlotError::NoFont) => {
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
    let (w, h) = SIZE;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let backend = TextBackend {
            inner: BitMapBackend::with_buffer(&mut rgb, SIZE),
            text,
        };
        let root = backend.into_drawing_area();
        draw(&root, manifest, summaries)?;
        root.present().map_err(|e| e.to_string())?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(png_bytes)
}

/// How a [`TextBackend`] handles text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Text {
    /// Lay out and draw with the registered font.
    Font,
    /// Lay out with a fixed estimate, draw with the inner backend (SVG writes `<text>`).
    Estimate,
    /// Lay out with a fixed estimate, draw nothing (a bitmap without a font).
    Skip,
}

/// A backend that forwards everything to `inner` but text, which it lays out and draws as
/// [`Text`] says.
struct TextBackend<B> {
    inner: B,
    text: Text,
}

/// The box of `text` at `size` px, from a fixed glyph-width estimate.
fn estimated_size(text: &str, size: f64) -> (u32, u32) {
    let em = size / 1.24;
    let width = 0.56 * em * text.chars().count() as f64;
    (width.round().max(0.0) as u32, em.round().max(0.0) as u32)
}

impl<B: DrawingBackend> DrawingBackend for TextBackend<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        match self.text {
            Text::Skip => Ok(()),
            Text::Font | Text::Estimate => self.inner.draw_text(text, style, pos),
        }
    }
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        match self.text {
            Text::Font => self.inner.estimate_text_size(text, style),
            Text::Estimate | Text::Skip => Ok(estimated_size(text, style.size())),
        }
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }
}

/// How the first parameter's values map to x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Linear,
    Log,
    /// The values in sweep order, at 0, 1, 2, ...
    Categories,
}

/// The plot's data: the x axis and one series per combination of the other parameters.
struct Layout {
    axis: Axis,
    x_range: Range<f64>,
    ticks: Vec<(f64, String)>,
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
    let axis = match &numbers {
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
    };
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
    let ticks = if distinct.len() <= MAX_VALUE_TICKS {
        distinct
    } else {
        match axis {
            Axis::Categories => {
                let every = first.len().div_ceil(MAX_VALUE_TICKS);
                distinct.into_iter().step_by(every.max(1)).collect()
            }
            Axis::Linear => nice_ticks(lo, hi)
                .into_iter()
                .map(|t| (t, super::values::format_number(t)))
                .collect(),
            Axis::Log => log_ticks(lo, hi),
        }
    };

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
    Layout {
        axis,
        x_range,
        ticks,
        series,
    }
}

/// About 8 ticks at 1, 2 or 5 times a power of ten.
fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return vec![lo];
    }
    let raw = span / 8.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// Ticks at 1, 2 and 5 times the powers of ten between 10^lo and 10^hi (x = log10 value),
/// or only at the powers of ten when that is too many.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let decades = (lo.floor() as i32)..=(hi.ceil() as i32);
    let at = |mantissas: &[f64]| -> Vec<(f64, String)> {
        decades
            .clone()
            .flat_map(|d| mantissas.iter().map(move |m| m * 10f64.powi(d)))
            .map(|v| (v.log10(), super::values::format_number(v)))
            .filter(|(x, _)| *x >= lo - 1e-9 && *x <= hi + 1e-9)
            .collect()
    };
    let fine = at(&[1.0, 2.0, 5.0]);
    if fine.len() <= MAX_VALUE_TICKS {
        fine
    } else {
        at(&[1.0])
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    manifest: &Manifest,
    summaries: &[PointSummary],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let data = layout(manifest, summaries);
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
    let title = format!(
        "success rate vs {key} ({scene}{missions}, {} seed{} per point)",
        spec.seeds,
        if spec.seeds == 1 { "" } else { "s" }
    );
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
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FAMILY, 20))
        .margin(15)
        .margin_right(15 + legend_width)
        .x_label_area_size(50)
        .y_label_area_size(60)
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

    let grid_colour = RGBColor(220, 220, 220);
    let tick_style = TextStyle::from((FAMILY, 14).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (x, label) in &data.ticks {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*x, -0.02), (*x, 1.02)],
                grid_colour,
            )))
            .map_err(err)?;
        let (px, py) = chart.backend_coord(&(*x, -0.02));
        root.draw(&PathElement::new(vec![(px, py), (px, py + 5)], BLACK))
            .map_err(err)?;
        root.draw_text(label, &tick_style, (px, py + 8))
            .map_err(err)?;
    }

    for (i, Series { points, .. }) in data.series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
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

    if data.series.len() > 1 {
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let x0 = xs.end + 15;
        for (i, Series { label, .. }) in data.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let y = ys.start + 10 + 22 * i as i32;
            root.draw(&Rectangle::new(
                [(x0, y - 5), (x0 + 20, y + 5)],
                colour.filled(),
            ))
            .map_err(err)?;
            root.draw_text(label, &legend_style, (x0 + 28, y))
                .map_err(err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{Outcome, RunRow};
    use crate::sweep::{Param, SweepSpec, summarize};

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

    #[test]
    fn many_values_get_round_ticks() {
        assert_eq!(
            nice_ticks(0.5, 40.0),
            [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
        );
        let t: Vec<String> = log_ticks(-1.0, 2.0).into_iter().map(|t| t.1).collect();
        assert_eq!(
            t,
            ["0.1", "0.2", "0.5", "1", "2", "5", "10", "20", "50", "100"]
        );
    }
}
