//! The charts' font: one lookup per process, registered with plotters as [`FONT`].
//!
//! Text needs a TrueType font, looked for at run time: `$UR5CELL_FONT` (alone: a bad one is an
//! error), else the usual DejaVu / Liberation paths, then any `.ttf` under `/usr/share/fonts`
//! (Debian: `fonts-dejavu-core`).

use std::path::PathBuf;
use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::PlotError;
/// The font family the charts use; [`register_font`] registers it.
pub const FONT: &str = "sans-serif";
/// Well-known font files tried before searching `/usr/share/fonts`.
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];
/// The environment variable that names the charts' font file.
pub const FONT_VARIABLE: &str = "UR5CELL_FONT";

/// What the font lookup found, once per process.
#[derive(Debug, Clone)]
enum FontLookup {
    /// Registered from this file.
    Found(PathBuf),
    /// [`FONT_VARIABLE`] names a file that cannot be used (why).
    BadVariable(PathBuf, String),
    /// No usable font anywhere.
    None,
}

/// Registers a TrueType font as [`FONT`] for plotters (once per process); required before
/// drawing any text, SVG included. Returns the font file used.
///
/// `$UR5CELL_FONT`, when set and not empty, is the only file tried: one that is missing,
/// unreadable or not a font is [`PlotError::FontVariable`], never a silent fallback. Else
/// the [`FONT_CANDIDATES`], then any `.ttf` under `/usr/share/fonts`; none is
/// [`PlotError::NoFont`].
pub fn register_font() -> Result<PathBuf, PlotError> {
    static LOOKUP: OnceLock<FontLookup> = OnceLock::new();
    match LOOKUP.get_or_init(find_and_register_font) {
        FontLookup::Found(path) => Ok(path.clone()),
        FontLookup::BadVariable(path, reason) => Err(PlotError::FontVariable {
            path: path.clone(),
            reason: reason.clone(),
        }),
        FontLookup::None => Err(PlotError::NoFont),
    }
}

/// Registers `bytes` as [`FONT`]; whether plotters could read them as a font.
fn register_font_bytes(bytes: Vec<u8>) -> bool {
    // plotters keeps fonts for the whole process: leaking one file is intended.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
}

fn find_and_register_font() -> FontLookup {
    if let Some(path) = std::env::var_os(FONT_VARIABLE).filter(|v| !v.is_empty()) {
        let path = PathBuf::from(path);
        return match std::fs::read(&path).map(register_font_bytes) {
            Err(e) => FontLookup::BadVariable(path, format!("cannot read the font file: {e}")),
            Ok(true) => FontLookup::Found(path),
            Ok(false) => {
                FontLookup::BadVariable(path, "not a TrueType or OpenType font".to_string())
            }
        };
    }
    for path in font_files() {
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        if register_font_bytes(bytes) {
            return FontLookup::Found(path);
        }
    }
    FontLookup::None
}

fn font_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = FONT_CANDIDATES.iter().map(PathBuf::from).collect();
    let mut stack = vec![PathBuf::from("/usr/share/fonts")];
    let mut found = Vec::new();
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("ttf"))
            {
                found.push(path);
            }
        }
    }
    found.sort();
    files.extend(found);
    files
}
