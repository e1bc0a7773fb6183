//! What every chart of the project shares: the font (one lookup per process), the rendering of
//! a figure as PNG bytes or an SVG string, the PNG encoding, the text handling, round ticks,
//! the palette and the small pieces every chart draws (titles, legends, ranges). `plots` (a
//! recording's charts) and the sweep's success plot both draw with these, so a font, a colour,
//! a tick or the PNG format is decided once.
//!
//! - [`font`]: the TrueType font lookup (`$UR5CELL_FONT`, then the usual paths);
//! - [`png`]: a bitmap as a PNG file;
//! - [`text`]: how a backend lays out and draws text (font, fixed estimate or none);
//! - [`ticks`]: round ticks (linear and log) and staggered tick labels.

pub mod font;
pub mod png;
pub mod text;
pub mod ticks;

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

pub use font::{FONT, FONT_CANDIDATES, FONT_VARIABLE, register_font};
pub use png::encode_png;
pub use text::{Text, TextBackend, estimated_size};

/// The palette, in the order the recording's charts take it (joints, pads, missions): the
/// first six colours of matplotlib's `tab10` (blue, orange, green, red, purple, brown).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Colour `i` of the [`PALETTE`], repeating after the last.
pub fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// An RGB colour with channels in [0, 1] (a scene's `color_rgb`) as plotters' bytes; values
/// outside the range are clamped.
pub fn rgb(c: [f64; 3]) -> RGBColor {
    let byte = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBColor(byte(c[0]), byte(c[1]), byte(c[2]))
}

/// A chart drawn on a 2D cartesian f64 plane.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A figure that draws itself on any plotters backend, for [`render_png`] and [`render_svg`].
pub trait Figure {
    /// Draws the whole figure on `area` (filling its background first).
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// `figure` as a PNG file of `size` px, its text handled as `text` says.
pub fn render_png(figure: &impl Figure, size: (u32, u32), text: Text) -> Result<Vec<u8>, String> {
    let (w, h) = size;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let backend = TextBackend {
            inner: BitMapBackend::with_buffer(&mut rgb, size),
            text,
        };
        let root = backend.into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(err)?;
    }
    encode_png(&rgb, size).map_err(err)
}

/// `figure` as an SVG document of `size` px, its text handled as `text` says.
pub fn render_svg(figure: &impl Figure, size: (u32, u32), text: Text) -> Result<String, String> {
    let mut svg = String::new();
    {
        let backend = TextBackend {
            inner: SVGBackend::with_string(&mut svg, size),
            text,
        };
        let root = backend.into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Any drawing error as the message the charts return.
pub fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws `text` as the plot's title in a 40 px band at the top of `area` and returns the rest.
pub fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (title, body) = area.split_vertically(40);
    title.titled(text, (FONT, 24)).map_err(err)?;
    Ok(body)
}

/// A legend's sample: a 16 px line from `(x, y)` in `style`.
pub fn legend_line(x: i32, y: i32, style: ShapeStyle) -> PathElement<(i32, i32)> {
    PathElement::new(vec![(x, y), (x + 16, y)], style)
}

/// The legend of a chart's labelled series at `position`, its text `size` px, on a light box.
pub fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, size))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(err)
}

/// `[lo, hi]` of `values` with a margin; never empty.
pub fn range(values: impl Iterator<Item = f64>) -> Range<f64> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_clamped_and_the_palette_repeats() {
        assert_eq!(rgb([0.0, 0.5, 2.0]), RGBColor(0, 128, 255));
        assert_eq!(palette(7), PALETTE[1]);
    }
}
