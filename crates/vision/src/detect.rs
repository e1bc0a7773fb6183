//! Cubes found in a capture: segmentation by colour, then a fit per region.

use nalgebra::Isometry3;

use crate::fit::{CubeFit, FitFailure, fit_cube};
use crate::frame::Capture;
use crate::segment::{ColorClass, classify, regions};

/// The fewest pixels a region must have to be looked at as a cube.
pub const MIN_REGION_PIXELS: usize = 12;

/// A cube found in a capture.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The name of its colour class.
    pub class: String,
    /// Its centre and yaw, world frame (yaw in [-45, 45) degrees).
    pub world_from_cube: Isometry3<f64>,
    /// Its edge length, m.
    pub size_m: f64,
    /// The region's pixels.
    pub pixels: usize,
    /// The fit's figures.
    pub fit: CubeFit,
}

/// A region of a class's colour that gave no cube, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejected {
    /// The class.
    pub class: String,
    /// The region's pixels.
    pub pixels: usize,
    /// Why.
    pub why: FitFailure,
}

/// Everything found in one capture.
#[derive(Debug, Clone, PartialEq)]
pub struct Detections {
    /// The cubes, in scan order of their regions.
    pub found: Vec<Detection>,
    /// The regions big enough to look at that gave no cube.
    pub rejected: Vec<Rejected>,
    /// The label image (0: no class, k + 1: class k), for pictures.
    pub labels: Vec<u16>,
}

/// Finds the cubes of `classes` in `capture`; `background` are the albedos of everything else
/// (tables, floor, robot), which compete for the pixels.
pub fn detect(capture: &Capture, classes: &[ColorClass], background: &[[f64; 3]]) -> Detections {
    let frame = &capture.frame;
    let labels = classify(frame, classes, background);
    let mut found = Vec::new();
    let mut rejected = Vec::new();
    for region in regions(&labels, frame.width_px, frame.height_px) {
        if region.pixels.len() < MIN_REGION_PIXELS {
            continue;
        }
        let class = &classes[region.class];
        match fit_cube(&capture.view, frame, &region.pixels, class.rgb) {
            Ok(fit) => found.push(Detection {
                class: class.name.clone(),
                world_from_cube: fit.world_from_cube,
                size_m: fit.size_m,
                pixels: region.pixels.len(),
                fit,
            }),
            Err(why) => rejected.push(Rejected {
                class: class.name.clone(),
                pixels: region.pixels.len(),
                why,
            }),
        }
    }
    Detections {
        found,
        rejected,
        labels,
    }
}
