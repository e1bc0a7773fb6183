//! Segmentation by colour: each pixel to the colour class whose albedo, at some brightness
//! the lighting can give, is nearest its colour (the backgrounds compete too); then the
//! connected regions of one class.

use crate::frame::Frame;
use crate::shade::AMBIENT;

/// A colour class: a name and an albedo, RGB in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct ColorClass {
    /// The class's name (`red`).
    pub name: String,
    /// Its albedo.
    pub rgb: [f64; 3],
}

/// The largest distance (RGB in [0, 1]) from a pixel's colour to a class's albedo, at the
/// best brightness, for the pixel to belong to it: 0.08.
pub const MAX_COLOR_RESIDUAL: f64 = 0.08;

/// The label image: 0 for no class, `k + 1` for class `k` of `classes`. A pixel with no depth
/// return is 0.
pub fn classify(frame: &Frame, classes: &[ColorClass], background: &[[f64; 3]]) -> Vec<u16> {
    frame
        .rgb
        .iter()
        .zip(&frame.depth_m)
        .map(|(rgb, depth)| {
            if *depth <= 0.0 {
                return 0;
            }
            let p = rgb.map(|c| f64::from(c) / 255.0);
            let mut best = (f64::INFINITY, 0u16);
            for (k, class) in classes.iter().enumerate() {
                let r = residual(p, class.rgb);
                if r < best.0 {
                    best = (r, k as u16 + 1);
                }
            }
            for albedo in background {
                let r = residual(p, *albedo);
                if r < best.0 {
                    best = (r, 0);
                }
            }
            if best.0 <= MAX_COLOR_RESIDUAL {
                best.1
            } else {
                0
            }
        })
        .collect()
}

/// The distance from `p` to `albedo` scaled by the best brightness in [AMBIENT, 1].
fn residual(p: [f64; 3], albedo: [f64; 3]) -> f64 {
    let aa: f64 = albedo.iter().map(|a| a * a).sum();
    let pa: f64 = p.iter().zip(&albedo).map(|(p, a)| p * a).sum();
    let k = if aa > 1e-9 { pa / aa } else { 1.0 };
    let k = k.clamp(AMBIENT * 0.95, 1.0);
    p.iter()
        .zip(&albedo)
        .map(|(p, a)| (p - k * a).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A connected region of one class (4-neighbours).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The class's index.
    pub class: usize,
    /// Its pixels' indices, in scan order of discovery.
    pub pixels: Vec<usize>,
}

/// The connected regions of every class, in scan order of their first pixel.
pub fn regions(labels: &[u16], width_px: u32, height_px: u32) -> Vec<Region> {
    let (w, h) = (width_px as usize, height_px as usize);
    let mut seen = vec![false; labels.len()];
    let mut out = Vec::new();
    for start in 0..labels.len() {
        if seen[start] || labels[start] == 0 {
            continue;
        }
        let label = labels[start];
        let mut pixels = vec![start];
        seen[start] = true;
        let mut next = 0;
        while next < pixels.len() {
            let p = pixels[next];
            next += 1;
            let (x, y) = (p % w, p / w);
            let neighbours = [
                (x > 0).then(|| p - 1),
                (x + 1 < w).then(|| p + 1),
                (y > 0).then(|| p - w),
                (y + 1 < h).then(|| p + w),
            ];
            for q in neighbours.into_iter().flatten() {
                if !seen[q] && labels[q] == label {
                    seen[q] = true;
                    pixels.push(q);
                }
            }
        }
        out.push(Region {
            class: usize::from(label - 1),
            pixels,
        });
    }
    out
}

/// The label image drawn in the classes' colours (background black), for a picture of the
/// segmentation.
pub fn labels_rgb(labels: &[u16], classes: &[ColorClass]) -> Vec<[u8; 3]> {
    labels
        .iter()
        .map(
            |l| match l.checked_sub(1).and_then(|k| classes.get(usize::from(k))) {
                Some(class) => class.rgb.map(|c| (c * 255.0).round() as u8),
                None => [0, 0, 0],
            },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shade::{TABLE_RGB, shade};

    #[test]
    fn shaded_faces_keep_their_class_and_the_table_is_background() {
        let classes = [
            ColorClass {
                name: "red".into(),
                rgb: [0.85, 0.1, 0.1],
            },
            ColorClass {
                name: "orange".into(),
                rgb: [0.95, 0.5, 0.05],
            },
        ];
        let mut frame = Frame::empty(4, 1);
        frame.rgb[0] = shade(classes[0].rgb, [0.0, 0.0, 1.0]);
        frame.rgb[1] = shade(classes[0].rgb, [-1.0, 0.0, 0.0]);
        frame.rgb[2] = shade(classes[1].rgb, [0.0, 1.0, 0.0]);
        frame.rgb[3] = shade(TABLE_RGB, [0.0, 0.0, 1.0]);
        frame.depth_m = vec![1.0; 4];
        let labels = classify(&frame, &classes, &[TABLE_RGB]);
        assert_eq!(labels, vec![1, 1, 2, 0]);
        let found = regions(&labels, 4, 1);
        assert_eq!(found.len(), 2);
        assert_eq!(found[0].pixels, vec![0, 1]);
    }
}
