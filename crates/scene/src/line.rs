//! The inspection line (`[conveyors.NAME]`, `[feeders.NAME]`): belts that carry cubes by
//! friction, and the sources that put pieces on them.
//!
//! - A conveyor is a table whose top moves: it has a table's keys, and it is a table of the
//!   scene too (`Scene::tables` holds it under its name, so everything that stands on,
//!   plans around or draws tables sees it), plus the belt's `speed_m_s` and `direction_xy`.
//!   The simulator moves what lies on it by friction only (the contact's tangent velocity);
//!   the controller starts and stops it.
//! - A feeder puts `count` pieces on a conveyor, one every `period_s` from `start_s`, each at
//!   rest on the belt `at_m` from its upstream end, once the spot is clear. The pieces are
//!   drawn here, once, from the feeder's `seed` ([`Piece`], `Scene::pieces`): a share of them
//!   defective, half by colour and half by size where both are declared. The simulator makes
//!   each piece appear at its feed time; the controller knows only how many the feeder sends
//!   and what a good piece is: a piece's colour and size come to it from the camera.
//!
//! Plain numbers: nothing here knows of time stepping or of rapier.

use serde::Serialize;

use crate::rng::SplitMix64;
use crate::{Cube, Table};

section! {
    /// `[conveyors.NAME]`: a belt conveyor, a table whose top moves along `direction_xy`.
    pub struct Conveyor {
        /// World x, y of the belt top's centre; required.
        pub center_m: [f64; 2] = [0.0, 0.0] => required,
        /// Height of the belt's top; default 0.70 m. Must be positive.
        pub top_z_m: f64 = 0.70,
        /// Extent of the top in x and y; default [1.0, 0.2] m. Must be positive.
        pub size_m: [f64; 2] = [1.0, 0.2],
        /// Friction coefficient of the belt; default 0.8 (rubber). Must be >= 0.
        pub friction: f64 = 0.8,
        /// Belt speed while running; default 0.05 m/s. Must be in (0, 1].
        pub speed_m_s: f64 = 0.05,
        /// The world x, y direction the belt carries things; default [1, 0] (+x). Must not be
        /// zero; it is normalised.
        pub direction_xy: [f64; 2] = [1.0, 0.0],
    }
    /// The optional fields at their defaults; `center_m` (required) at the origin.
    impl Default;
}

impl Conveyor {
    /// The belt's fastest accepted speed, m/s.
    pub const MAX_SPEED_M_S: f64 = 1.0;

    /// The belt as a table: the same top, centre, size and friction.
    pub fn table(&self) -> Table {
        Table {
            center_m: self.center_m,
            top_z_m: self.top_z_m,
            size_m: self.size_m,
            friction: self.friction,
        }
    }

    /// The unit direction of travel in x, y ([1, 0] for a zero direction).
    pub fn unit_direction(&self) -> [f64; 2] {
        let [x, y] = self.direction_xy;
        let n = x.hypot(y);
        if n > 0.0 && n.is_finite() {
            [x / n, y / n]
        } else {
            [1.0, 0.0]
        }
    }

    /// The belt's length along its direction of travel, m: from where the centreline enters
    /// the top to where it leaves.
    pub fn length_m(&self) -> f64 {
        let [dx, dy] = self.unit_direction();
        let reach = |half: f64, d: f64| {
            if d.abs() < 1e-12 {
                f64::INFINITY
            } else {
                half / d.abs()
            }
        };
        2.0 * reach(self.size_m[0] / 2.0, dx).min(reach(self.size_m[1] / 2.0, dy))
    }

    /// The world x, y of the point `s` m along the centreline from the upstream end.
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let [dx, dy] = self.unit_direction();
        let from_center = s - self.length_m() / 2.0;
        [
            self.center_m[0] + dx * from_center,
            self.center_m[1] + dy * from_center,
        ]
    }

    /// How far along the centreline from the upstream end the world point `xy` is, m, and how
    /// far to the side of it.
    pub fn along(&self, xy: [f64; 2]) -> (f64, f64) {
        let [dx, dy] = self.unit_direction();
        let (rx, ry) = (xy[0] - self.center_m[0], xy[1] - self.center_m[1]);
        (
            rx * dx + ry * dy + self.length_m() / 2.0,
            (-rx * dy + ry * dx).abs(),
        )
    }
}

section! {
    /// `[feeders.NAME]`: a source of pieces on a conveyor.
    pub struct Feeder {
        /// The conveyor it feeds; required.
        pub conveyor: String = String::new() => required,
        /// How many pieces it sends; default 6. In 1..=200.
        pub count: usize = 6 => ranged(1, 200),
        /// Time between pieces; default 12 s. Must be positive. A piece waits until the drop
        /// spot is clear (a piece still there, the belt stopped), as a feeder's sensor would.
        pub period_s: f64 = 12.0,
        /// When the first piece comes; default 1 s. Must be >= 0.
        pub start_s: f64 = 1.0,
        /// Where a piece is put, along the belt from its upstream end; default 0.05 m. Must
        /// leave the piece on the belt.
        pub at_m: f64 = 0.05,
        /// A good piece's colour: a colour word (`scene::COLOR_WORDS`) or a
        /// `perception.classes` name; default "green".
        pub color: String = "green".to_string(),
        /// A good piece's edge; default 0.05 m. Must be positive.
        pub size_m: f64 = 0.05,
        /// A piece whose edge is off `size_m` by more than this is defective; default
        /// 0.005 m. Must be >= 0.
        pub size_tolerance_m: f64 = 0.005,
        /// The share of defective pieces, in [0, 1]; default 0.34 (rounded to whole pieces).
        pub defective_share: f64 = 0.34,
        /// The colours a piece defective by colour has (cycled); default ["red"]. Empty:
        /// none is defective by colour.
        pub defective_colors: Vec<String> = vec!["red".to_string()],
        /// The edge of a piece defective by size (in the good colour); default 0.04 m. 0:
        /// none is defective by size. Must be outside the tolerance.
        pub defective_size_m: f64 = 0.04,
        /// Every piece's mass; default 0.1 kg. Must be positive.
        pub mass_kg: f64 = 0.1,
        /// Every piece's friction; default 0.5. Must be >= 0.
        pub friction: f64 = 0.5,
        /// The seed of which pieces are defective; default 0.
        pub seed: u64 = 0 => ranged(0, i64::MAX),
    }
    /// The optional fields at their defaults; `conveyor` (required) empty.
    impl Default;
}

/// One piece a feeder sends: drawn from the scene, never from the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Piece {
    /// `FEEDER_NN` (`NN` from 01, in feed order).
    pub name: String,
    /// The feeder's name.
    pub feeder: String,
    /// Its place in the feed order, from 0.
    pub index: usize,
    /// Its colour word (or class name).
    pub color: String,
    /// The piece as a cube: its size, mass, friction and colour, at the drop spot.
    pub cube: Cube,
    /// Why it is defective (`"colour red"`, `"size 0.04 m"`), `None` for a good piece.
    pub defect: Option<String>,
    /// When the feeder is due to send it, s (it may wait for a clear drop spot).
    pub due_s: f64,
}

/// The colour of `word`: a `perception.classes` entry or a colour word.
fn color_rgb(scene: &crate::Scene, word: &str) -> Option<[f64; 3]> {
    scene
        .perception
        .classes
        .get(word)
        .copied()
        .or_else(|| crate::color_of_word(word))
}

/// Whether `word` names a colour `scene` knows.
pub(crate) fn known_color(scene: &crate::Scene, word: &str) -> bool {
    color_rgb(scene, word).is_some()
}

/// The pieces of every feeder of `scene`, feeder by feeder in name order, each in feed order.
pub(crate) fn pieces(scene: &crate::Scene) -> Vec<Piece> {
    let mut out = Vec::new();
    for (name, feeder) in &scene.feeders {
        let Some(conveyor) = scene.conveyors.get(&feeder.conveyor) else {
            continue;
        };
        let defective = defective_indices(feeder);
        let [dx, dy] = conveyor.unit_direction();
        let spot = conveyor.point_at(feeder.at_m);
        for index in 0..feeder.count {
            let nth = defective.iter().position(|&i| i == index);
            let (color, size_m, defect) = match nth {
                None => (feeder.color.clone(), feeder.size_m, None),
                Some(j) => defect_of(feeder, j),
            };
            let cube = Cube {
                position_m: [spot[0], spot[1], conveyor.top_z_m + size_m / 2.0],
                yaw_rad: dy.atan2(dx),
                size_m,
                mass_kg: feeder.mass_kg,
                friction: feeder.friction,
                color_rgb: color_rgb(scene, &color).unwrap_or([0.5, 0.5, 0.5]),
            };
            out.push(Piece {
                name: format!("{name}_{:02}", index + 1),
                feeder: name.clone(),
                index,
                color,
                cube,
                defect,
                due_s: feeder.start_s + index as f64 * feeder.period_s,
            });
        }
    }
    out
}

/// Which pieces (feed order) are defective: `round(count x share)` of them, drawn without
/// replacement from the feeder's seed, in feed order.
fn defective_indices(feeder: &Feeder) -> Vec<usize> {
    let n = feeder.count;
    let k = ((n as f64) * feeder.defective_share.clamp(0.0, 1.0)).round() as usize;
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = SplitMix64::new(feeder.seed);
    for i in (1..n).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let mut chosen: Vec<usize> = order.into_iter().take(k.min(n)).collect();
    chosen.sort_unstable();
    chosen
}

/// The `j`-th defective piece's colour, edge and defect: by colour on even `j` and by size on
/// odd (either alone where only one is declared).
fn defect_of(feeder: &Feeder, j: usize) -> (String, f64, Option<String>) {
    let colors = &feeder.defective_colors;
    let by_size = feeder.defective_size_m > 0.0;
    if !colors.is_empty() && (j % 2 == 0 || !by_size) {
        let color = colors[(j / if by_size { 2 } else { 1 }) % colors.len()].clone();
        let why = format!("colour {color}");
        (color, feeder.size_m, Some(why))
    } else if by_size {
        let size = feeder.defective_size_m;
        (
            feeder.color.clone(),
            size,
            Some(format!("size {} m", crate::read::number(size))),
        )
    } else {
        (feeder.color.clone(), feeder.size_m, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_belt_knows_its_ends() {
        let belt = Conveyor {
            center_m: [0.0, 0.5],
            size_m: [1.0, 0.2],
            ..Conveyor::default()
        };
        assert_eq!(belt.length_m(), 1.0);
        assert_eq!(belt.point_at(0.0), [-0.5, 0.5]);
        assert_eq!(belt.point_at(1.0), [0.5, 0.5]);
        let (s, side) = belt.along([0.25, 0.55]);
        assert!((s - 0.75).abs() < 1e-12 && (side - 0.05).abs() < 1e-12);
        let back = Conveyor {
            direction_xy: [0.0, -2.0],
            size_m: [0.2, 0.8],
            ..belt
        };
        assert_eq!(back.unit_direction(), [0.0, -1.0]);
        assert!((back.length_m() - 0.8).abs() < 1e-12);
        assert_eq!(back.point_at(0.0), [0.0, 0.9]);
    }

    #[test]
    fn the_defective_share_is_whole_pieces_drawn_from_the_seed() {
        let feeder = Feeder {
            conveyor: "belt".into(),
            count: 9,
            defective_share: 1.0 / 3.0,
            ..Feeder::default()
        };
        let picked = defective_indices(&feeder);
        assert_eq!(picked.len(), 3);
        assert_eq!(
            picked,
            defective_indices(&feeder),
            "the same seed, the same pieces"
        );
        let other = defective_indices(&Feeder {
            seed: 7,
            ..feeder.clone()
        });
        assert_eq!(other.len(), 3);
        assert_eq!(defect_of(&feeder, 0).2.as_deref(), Some("colour red"));
        assert_eq!(defect_of(&feeder, 1).2.as_deref(), Some("size 0.04 m"));
        assert_eq!(defect_of(&feeder, 1).1, 0.04);
    }
}
