//! How a surface looks: its albedo (the scene's colour) lit by one directional light, Lambert
//! shading plus an ambient term, so the faces of a cube differ. The renderer and the
//! perception share these numbers, as a calibrated camera system knows its lighting.

use std::collections::BTreeMap;

/// The direction toward the light, world frame (unnormalised): high above, a little to +x
/// and +y, so a cube's top, its +x, +y, -x and -y faces all differ.
pub const TOWARD_LIGHT: [f64; 3] = [0.35, 0.25, 1.0];

/// The share of the albedo a face turned away from the light still shows.
pub const AMBIENT: f64 = 0.3;

/// The colour of a surface of `albedo_rgb` (each in [0, 1]) with outward normal `normal`
/// (world frame, unit), 8 bits per channel.
pub fn shade(albedo_rgb: [f64; 3], normal: [f64; 3]) -> [u8; 3] {
    let k = shade_factor(normal) * 255.0;
    // A float-to-integer `as` saturates: below 0 gives 0, above 255 gives 255.
    albedo_rgb.map(|a| (a * k + 0.5) as u8)
}

/// How bright a surface with outward `normal` is, as a share of its albedo:
/// `AMBIENT + (1 - AMBIENT) max(0, n . l)`.
pub fn shade_factor(normal: [f64; 3]) -> f64 {
    let [lx, ly, lz] = TOWARD_LIGHT;
    // |TOWARD_LIGHT|, written out so the renderer's hot loop has no square root.
    const NORM: f64 = 1.088_577_052_853_862_4;
    let cos = (normal[0] * lx + normal[1] * ly + normal[2] * lz) / NORM;
    AMBIENT + (1.0 - AMBIENT) * cos.max(0.0)
}

/// The colour of a table top (fixed).
pub const TABLE_RGB: [f64; 3] = [0.68, 0.63, 0.56];
/// The colour of the floor.
pub const FLOOR_RGB: [f64; 3] = [0.86, 0.86, 0.84];
/// The colour of the robot's links (UR light grey-blue).
pub const ROBOT_RGB: [f64; 3] = [0.72, 0.77, 0.84];
/// The colour of the finger pads.
pub const PAD_RGB: [f64; 3] = [0.18, 0.18, 0.20];

/// The albedo of every body a camera may see.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    /// Each cube's colour, by name (the scene's `color_rgb`).
    pub cubes: BTreeMap<String, [f64; 3]>,
    /// The tables.
    pub table_rgb: [f64; 3],
    /// The floor.
    pub floor_rgb: [f64; 3],
    /// The robot's links.
    pub robot_rgb: [f64; 3],
    /// The finger pads.
    pub pad_rgb: [f64; 3],
}

impl Palette {
    /// The cubes' colours with the fixed colours of everything else.
    pub fn new(cubes: BTreeMap<String, [f64; 3]>) -> Self {
        Self {
            cubes,
            table_rgb: TABLE_RGB,
            floor_rgb: FLOOR_RGB,
            robot_rgb: ROBOT_RGB,
            pad_rgb: PAD_RGB,
        }
    }

    /// The colours that are not cubes: what segmentation sorts pixels away into.
    pub fn background(&self) -> [[f64; 3]; 4] {
        [self.table_rgb, self.floor_rgb, self.robot_rgb, self.pad_rgb]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_faces_of_a_cube_differ() {
        let faces = [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
        ];
        let shades: Vec<f64> = faces.iter().map(|n| shade_factor(*n)).collect();
        for (a, x) in shades.iter().enumerate() {
            for y in &shades[a + 1..] {
                assert!(
                    (x - y).abs() > 0.01 || (*x - AMBIENT).abs() < 1e-12,
                    "{shades:?}"
                );
            }
        }
        assert!(shades[0] > 0.9);
        let [x, y, z] = TOWARD_LIGHT;
        assert!(((x * x + y * y + z * z).sqrt() - 1.088_577_052_853_862_4).abs() < 1e-15);
        assert_eq!(shade([1.0, 0.0, 0.5], [0.0, 0.0, -1.0]), [77, 0, 38]);
    }
}
