//! The missions (`[[missions]]`): tasks, sorting rules or an inspection line, and the
//! colour classes rules and inspections name.

use serde::Serialize;

use crate::{Scene, color_word};

/// `[[missions]]`: a named sequence of tasks, run from the scene's start state; or rules that
/// become tasks once the camera has looked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mission {
    /// Unique, non-empty name; required.
    pub name: String,
    /// The tasks in order; required, at least one, unless the mission has `rules`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub tasks: Vec<Task>,
    /// Sorting rules instead of tasks: each cube found of a rule's colour goes to its table
    /// (a free spot, or a stack). Empty (not written) for a mission of tasks.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rules: Vec<Rule>,
    /// An inspection line instead of tasks: each piece a feeder sends is picked off its belt,
    /// judged from the camera and put where good or defective pieces go. `None` (not
    /// written) otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inspect: Option<Inspect>,
}

/// `inspect = { feeder = "infeed", good_table = "left", defective_table = "right" }`: the
/// seed's inspection line. The controller runs the feeder's belt, stops it when a piece
/// reaches the pick zone (seen by the camera), judges the piece good or defective from its
/// colour class and measured edge (the feeder's `color`, `size_m` and `size_tolerance_m`),
/// and puts it on a free spot of the table for its verdict (or, with `good_stack`, each good
/// piece on the one before).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspect {
    /// The feeder whose pieces are inspected; required.
    pub feeder: String,
    /// Where good pieces go; required, a table (not a conveyor).
    pub good_table: String,
    /// Where defective pieces go; required, a table (not a conveyor).
    pub defective_table: String,
    /// The pick zone's centre, back from the belt's downstream end, m; default 0.15. A piece
    /// is picked once its centre is within [`Inspect::ZONE_HALF_M`] of it.
    pub pick_zone_m: f64,
    /// How often the camera looks while the belt runs, s of simulated time; default 0.25.
    pub look_period_s: f64,
    /// Whether the good pieces are stacked: the first on a free spot of `good_table`, each
    /// next on the one before; default false (a free spot each).
    pub good_stack: bool,
}

impl Inspect {
    /// Half the pick zone's length along the belt, m.
    pub const ZONE_HALF_M: f64 = 0.04;
    /// The default `pick_zone_m`.
    pub const DEFAULT_PICK_ZONE_M: f64 = 0.15;
    /// The default `look_period_s`.
    pub const DEFAULT_LOOK_PERIOD_S: f64 = 0.25;
}

/// One sorting rule: `{ color = "red", table = "left" }`, or with `stack = true`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rule {
    /// A colour class (`perception.classes`, or the cubes' colour classes: [`Scene::color_classes`]).
    pub color: String,
    /// The table the cubes of that colour go to.
    pub table: String,
    /// Whether they are stacked (the first on a free spot, each next on the one before); default
    /// false: each on a free spot of its own.
    pub stack: bool,
}

/// One pick-and-place: `{ cube = "red", table = "left" }` or `{ cube = "blue", on = "red" }`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Task {
    /// The cube to pick; required, must name a cube.
    pub cube: String,
    /// Where to put it: exactly one of `table` (with optional `at_m`) or `on`.
    #[serde(flatten)]
    pub place: Place,
    /// 0 (default): released resting on the target; > 0: the gripper opens this high above the
    /// resting pose (the seed's script dropped from 0.15 m). Must be >= 0.
    pub release_height_m: f64,
    /// Deliberate x, y error of the release point in the world frame; default [0, 0] m
    /// (the stack-offset scene sets it to test what a misplaced cube does).
    pub offset_m: [f64; 2],
}

/// Where a task puts its cube.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Place {
    /// On a table top: `table = "left"`, optionally `at_m = [dx, dy]`.
    Table {
        /// The table's name; must name a table.
        table: String,
        /// Target offset of the cube's centre from the table's centre; default [0, 0] m.
        /// The whole cube must fit on the table top.
        at_m: [f64; 2],
    },
    /// On top of another cube (centred on it, same yaw): `on = "red"`.
    OnCube {
        /// The supporting cube's name; must name a cube other than the task's.
        on: String,
    },
}

impl Scene {
    /// The cube `name`: a cube of the scene's `[cubes]`, or a piece a feeder sends.
    pub fn cube(&self, name: &str) -> Option<&crate::Cube> {
        self.cubes
            .get(name)
            .or_else(|| self.pieces.iter().find(|p| p.name == name).map(|p| &p.cube))
    }

    /// The piece `name` a feeder sends, if it is one.
    pub fn piece(&self, name: &str) -> Option<&crate::Piece> {
        self.pieces.iter().find(|p| p.name == name)
    }

    /// The colour classes perception sorts pixels into, by name: `perception.classes`, or one
    /// per distinct cube `color_rgb` (in cube-name order), named by the first such cube's colour
    /// word (`red1` gives `red`), or by its name when there is none or the word is taken.
    pub fn color_classes(&self) -> Vec<(String, [f64; 3])> {
        if !self.perception.classes.is_empty() {
            return self
                .perception
                .classes
                .iter()
                .map(|(name, rgb)| (name.clone(), *rgb))
                .collect();
        }
        // A feeder's pieces name their classes by their colour words, after the cubes.
        let named = self
            .cubes
            .iter()
            .map(|(name, cube)| (color_word(name).map(str::to_string), name, cube.color_rgb))
            .chain(
                self.pieces
                    .iter()
                    .map(|p| (Some(p.color.clone()), &p.name, p.cube.color_rgb)),
            );
        let mut classes: Vec<(String, [f64; 3])> = Vec::new();
        for (word, name, rgb) in named {
            if classes.iter().any(|(_, c)| *c == rgb) {
                continue;
            }
            let word = word.filter(|w| classes.iter().all(|(n, _)| n != w));
            classes.push((word.unwrap_or_else(|| name.clone()), rgb));
        }
        classes
    }

    /// The class of [`Scene::color_classes`] nearest the colour of cube `name`.
    pub fn class_of_cube(&self, name: &str) -> Option<String> {
        let rgb = self.cube(name)?.color_rgb;
        let d = |c: &[f64; 3]| -> f64 { (0..3).map(|i| (c[i] - rgb[i]).powi(2)).sum() };
        self.color_classes()
            .into_iter()
            .min_by(|a, b| d(&a.1).total_cmp(&d(&b.1)))
            .map(|(name, _)| name)
    }
}
