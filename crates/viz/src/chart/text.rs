//! A backend wrapper that decides how text is laid out and drawn: with the registered font,
//! with a fixed glyph-width estimate (an SVG that is the same on every machine whatever fonts
//! it has), or not at all (a bitmap without a font).

use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// How a [`TextBackend`] handles text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Text {
    /// Lay out and draw with the registered font.
    Font,
    /// Lay out with a fixed estimate, draw with the inner backend (SVG writes `<text>`).
    Estimate,
    /// Lay out with a fixed estimate, draw nothing (a bitmap without a font).
    Skip,
}

/// A backend that forwards everything to `inner` but text, which it lays out and draws as
/// [`Text`] says.
pub struct TextBackend<B> {
    /// The backend that draws.
    pub inner: B,
    /// How text is laid out and drawn.
    pub text: Text,
}

/// The box of `text` at `size` px, from a fixed glyph-width estimate.
pub fn estimated_size(text: &str, size: f64) -> (u32, u32) {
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
