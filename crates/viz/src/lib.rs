//! The recording of a run and its two readers, and what every chart of the project shares.
//!
//! - [`record`]: the recording format (JSON Lines, `docs/recording.md`) and the
//!   [`record::Recorder`], a `cellrun::Observer` sampling the cell at a fixed rate of simulated
//!   time, with every camera capture's colour image;
//! - [`replay`]: a recording as one self-contained HTML page that replays it in 3D (the
//!   renderer in this crate's `assets/replay/`), the latest capture beside the 3D view;
//! - [`plots`]: a recording as plotters charts (joints, TCP path, gripper, cube heights, slip);
//! - [`captures`]: every camera capture of a run written as PNGs (`--camera-images`);
//! - [`chart`]: what every chart shares, used by [`plots`] and by the sweep's success plot:
//!   the font lookup, a figure rendered as PNG or SVG, the PNG encoding, the text handling,
//!   round ticks and staggered labels, the palette, titles, legends and ranges.
//!
//! It reads the cell through `sim`'s observations and snapshot only, and never names rapier.

pub mod captures;
pub mod chart;
mod data_uri;
pub mod plots;
pub mod record;
pub mod replay;

use std::path::PathBuf;

/// Why the plots could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No usable TrueType font.
    #[error(
        "no TrueType font for the plots' text: set UR5CELL_FONT=FILE.ttf or install one (Debian: fonts-dejavu-core)"
    )]
    NoFont,
    /// `UR5CELL_FONT` is set but names a file that is missing, unreadable or not a font.
    #[error("UR5CELL_FONT={}: {reason}", path.display())]
    FontVariable {
        /// The file the variable names.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The recording has no frame.
    #[error("the recording is empty: nothing to plot")]
    Empty,
    /// Writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// plotters or the PNG encoder failed.
    #[error("{}: {message}", path.display())]
    Draw {
        /// The plot's file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}
