//! [`RandomSpec`]: the parameters of the random-scene distribution, their defaults (by
//! [`Preset`]), their checks and their TOML form (`[random]`). Why each default is what it
//! is: the module doc of [`crate::random`].

use serde::{Deserialize, Serialize};

use super::{MAX_CUBES, MAX_TASKS, RandomError};
use crate::read::{closest, number};
use crate::validate::{self, Rule};
use crate::{MAX_GRIP_FORCE_N, Problem, keys};

/// A named starting point for a spec: the defaults that explicit keys then override.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The seed's distribution in the base scene's own cell (its tables), exactly as before
    /// presets existed: the same seed gives the same scene. The default.
    #[default]
    SeedCell,
    /// The generator builds the cell too: 3-5 work tables at any bearing, pillars and low
    /// walls between and beside them, heavier cubes, thinner grip margins, crowded spots and
    /// tasks given in an order that needs reordering ([`RandomSpec::wide`]).
    Wide,
}

/// The parameters of the distribution. [`Default`] is the `seed_cell` preset, the broad
/// distribution of the module doc; [`RandomSpec::wide`] the `wide` one. Every field has a
/// default, so a TOML table may set any subset of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomSpec {
    /// The preset whose defaults the other keys override; default `seed_cell`.
    pub preset: Preset,
    /// Inclusive range of the cube count, drawn uniformly; default [1, 6]. At least 1, at
    /// most [`MAX_CUBES`].
    pub cubes: [usize; 2],
    /// The work tables cubes start on and are placed on; default empty: every table of the
    /// base scene except the one the robot stands on. Each must name a table of the base
    /// scene, once.
    pub tables: Vec<String>,
    /// Smallest centre-to-centre distance between any two spots in use (start spots and
    /// table places); default 0.12 m. At least the largest cube's diagonal,
    /// `edge_m[1]` x sqrt(2), so that no two cubes can touch at any yaw.
    pub spacing_m: f64,
    /// Inclusive range of every spot's horizontal distance from the robot base's axis
    /// (`robot.base_position_m` x, y); default [0.30, 0.74] m. Not negative.
    pub radius_m: [f64; 2],
    /// Start yaws are uniform in ±`yaw_rad`; default pi/4. In [0, pi].
    pub yaw_rad: f64,
    /// The tallest stack a task may build, in cubes; default 4. At least 1 (1: no stacking).
    pub stack_max: usize,
    /// The chance that a task places its cube on another stack's top rather than on a free
    /// table spot (when such a stack exists); default 0.35. In [0, 1].
    pub stack_probability: f64,
    /// Inclusive range of the task count, drawn uniformly; default [1, 8]. At least 1, at
    /// most [`MAX_TASKS`].
    pub tasks: [usize; 2],
    /// Inclusive range of the cube edge, drawn uniformly; default [0.04, 0.06] m. Positive.
    pub edge_m: [f64; 2],
    /// Inclusive range of the cube mass, drawn log-uniformly; default [0.05, 1.0] kg.
    /// Positive.
    pub mass_kg: [f64; 2],
    /// Inclusive range of the grip force, drawn uniformly and then raised to the grip the
    /// heaviest moved cube needs (`force_margin`); default [5, 40] N. In
    /// (0, [`MAX_GRIP_FORCE_N`]].
    pub force_n: [f64; 2],
    /// The grip is at least this multiple of Coulomb's bound for the heaviest moved cube,
    /// m (|g| + `lift_accel_m_s2`) / (2 `gripper.pad_friction`); default 1.5. At least 1.
    pub force_margin: f64,
    /// The lift acceleration in that bound; default 0.5 m/s². Not negative.
    pub lift_accel_m_s2: f64,
    /// How far inside its table top's edge a cube's footprint stays; default 0.01 m. Not
    /// negative.
    pub table_margin_m: f64,
    /// The chance, after each task that moves a cube off a table spot or off another cube,
    /// that the next task depends on it and the two are given in the order that fails
    /// (`seed_cell` 0, `wide` 0.3). In [0, 1].
    pub reorder_probability: f64,
    /// `wide` only: one finger of the open gripper, [thickness along the opening, width
    /// across it]; default [0.016, 0.020] m (the RG2 model's 8 mm pad and 8 mm bar, 20 mm
    /// wide). Positive.
    pub finger_m: [f64; 2],
    /// `wide` only: inclusive range of the work-table count; default [3, 5]. At least 1, at
    /// most [`MAX_WORK_TABLES`].
    pub work_tables: [usize; 2],
    /// `wide` only: a work table's centre's distance from the base axis; default
    /// [0.40, 0.65] m. Not negative.
    pub table_distance_m: [f64; 2],
    /// `wide` only: a work table's top height; default [0.60, 0.80] m. Positive.
    pub table_top_m: [f64; 2],
    /// `wide` only: each side of a work table, drawn separately; default [0.30, 0.60] m.
    /// Positive.
    pub table_size_m: [f64; 2],
    /// `wide` only: inclusive range of the pillar count; default [0, 2]. At most
    /// [`MAX_OBSTACLES`].
    pub pillars: [usize; 2],
    /// `wide` only: a pillar's square side; default [0.08, 0.14] m. Positive.
    pub pillar_size_m: [f64; 2],
    /// `wide` only: a pillar's top height; default [0.90, 1.20] m. Positive.
    pub pillar_top_m: [f64; 2],
    /// `wide` only: inclusive range of the low-wall count; default [0, 2]. At most
    /// [`MAX_OBSTACLES`].
    pub walls: [usize; 2],
    /// `wide` only: a wall's thickness; default [0.04, 0.08] m. Positive.
    pub wall_thickness_m: [f64; 2],
    /// `wide` only: a wall's length; default [0.20, 0.50] m. Positive.
    pub wall_length_m: [f64; 2],
    /// `wide` only: how far a wall's top rises above the top of the table it stands beside;
    /// default [0.03, 0.15] m. Not negative.
    pub wall_rise_m: [f64; 2],
}

/// The most work tables the `wide` preset may build.
pub const MAX_WORK_TABLES: usize = 8;

/// The most pillars, and the most walls, the `wide` preset may build.
pub const MAX_OBSTACLES: usize = 8;

impl Default for RandomSpec {
    fn default() -> Self {
        Self {
            preset: Preset::SeedCell,
            cubes: [1, 6],
            tables: Vec::new(),
            spacing_m: 0.12,
            radius_m: [0.30, 0.74],
            yaw_rad: std::f64::consts::FRAC_PI_4,
            stack_max: 4,
            stack_probability: 0.35,
            tasks: [1, 8],
            edge_m: [0.04, 0.06],
            mass_kg: [0.05, 1.0],
            force_n: [5.0, 40.0],
            force_margin: 1.5,
            lift_accel_m_s2: 0.5,
            table_margin_m: 0.01,
            reorder_probability: 0.0,
            finger_m: [0.016, 0.020],
            work_tables: [3, 5],
            table_distance_m: [0.40, 0.65],
            table_top_m: [0.60, 0.80],
            table_size_m: [0.30, 0.60],
            pillars: [0, 2],
            pillar_size_m: [0.08, 0.14],
            pillar_top_m: [0.90, 1.20],
            walls: [0, 2],
            wall_thickness_m: [0.04, 0.08],
            wall_length_m: [0.20, 0.50],
            wall_rise_m: [0.03, 0.15],
        }
    }
}

impl RandomSpec {
    /// The `wide` preset's defaults: the generator builds the cell (see the module doc of
    /// [`crate::random`]); 2 to 8 cubes of up to 2 kg, 2 to 8 tasks, spots 0.09 m apart
    /// within [0.30, 0.70] m of the base, grips down to 1.1 times Coulomb's bound, and a
    /// reorder chance of 0.3.
    pub fn wide() -> Self {
        Self {
            preset: Preset::Wide,
            cubes: [2, 8],
            tasks: [2, 8],
            spacing_m: 0.09,
            radius_m: [0.30, 0.70],
            mass_kg: [0.05, 2.0],
            force_margin: 1.1,
            reorder_probability: 0.3,
            ..Self::default()
        }
    }

    /// The defaults of `preset`.
    pub fn of_preset(preset: Preset) -> Self {
        match preset {
            Preset::SeedCell => Self::default(),
            Preset::Wide => Self::wide(),
        }
    }
}

/// The spec's keys, in declaration order (a unit test keeps it equal to the struct's).
const KEYS: [&str; 28] = [
    "preset",
    "cubes",
    "tables",
    "spacing_m",
    "radius_m",
    "yaw_rad",
    "stack_max",
    "stack_probability",
    "tasks",
    "edge_m",
    "mass_kg",
    "force_n",
    "force_margin",
    "lift_accel_m_s2",
    "table_margin_m",
    "reorder_probability",
    "finger_m",
    "work_tables",
    "table_distance_m",
    "table_top_m",
    "table_size_m",
    "pillars",
    "pillar_size_m",
    "pillar_top_m",
    "walls",
    "wall_thickness_m",
    "wall_length_m",
    "wall_rise_m",
];

/// The path of a spec field in messages: `random.KEY`.
fn path(key: &str) -> String {
    keys::join("random", key)
}

/// `x` at `path` by the scene's own range rule (the same messages: `must be positive, got
/// -0.05`).
fn check(path: String, x: f64, rule: Rule) -> Result<(), RandomError> {
    let mut problems = Vec::new();
    validate::rule(&mut problems, path, x, rule);
    match problems.pop() {
        Some(Problem { path, message }) => Err(RandomError::OutOfRange { path, message }),
        None => Ok(()),
    }
}

/// Each element of a real range by `rule`, then the order.
fn real_range(key: &str, range: [f64; 2], rule: Rule) -> Result<(), RandomError> {
    for (i, x) in range.into_iter().enumerate() {
        check(keys::index(&path(key), i), x, rule)?;
    }
    increasing(key, range[0] <= range[1], || {
        format!("[{}, {}]", number(range[0]), number(range[1]))
    })
}

/// A count range: ordered, at least 1, at most `max`.
fn count_range(key: &str, range: [usize; 2], max: usize) -> Result<(), RandomError> {
    counts_from(key, range, 1, max)
}

/// A count range: ordered, at least `min`, at most `max`.
fn counts_from(key: &str, range: [usize; 2], min: usize, max: usize) -> Result<(), RandomError> {
    let out_of_range = |i: usize, value: usize, rule: String| RandomError::OutOfRange {
        path: keys::index(&path(key), i),
        message: format!("{rule}, got {value}"),
    };
    if range[0] < min {
        return Err(out_of_range(0, range[0], format!("must be at least {min}")));
    }
    if range[1] > max {
        return Err(out_of_range(1, range[1], format!("must be at most {max}")));
    }
    increasing(key, range[0] <= range[1], || {
        format!("[{}, {}]", range[0], range[1])
    })
}

fn increasing(key: &str, ordered: bool, shown: impl Fn() -> String) -> Result<(), RandomError> {
    if ordered {
        Ok(())
    } else {
        Err(RandomError::NotIncreasing {
            path: path(key),
            range: shown(),
        })
    }
}

impl RandomSpec {
    /// Checks every field on its own (ranges ordered, counts and sizes positive,
    /// probabilities in [0, 1], ...). Returns the first problem, in field order (but
    /// `edge_m` before `spacing_m`, which depends on it), naming its field. What needs the base scene (the table names, the gripper's width and friction)
    /// is checked by [`super::generate`].
    pub fn validate(&self) -> Result<(), RandomError> {
        use Rule::{AtLeast, NonNegative, Positive, PositiveAtMost, Within};
        count_range("cubes", self.cubes, MAX_CUBES)?;
        if self.preset == Preset::Wide && !self.tables.is_empty() {
            return Err(RandomError::InvalidValue {
                path: path("tables"),
                message: "applies to preset \"seed_cell\" only: preset \"wide\" builds its own \
                          work tables"
                    .to_string(),
            });
        }
        for (i, name) in self.tables.iter().enumerate() {
            if self.tables.iter().take(i).any(|n| n == name) {
                return Err(RandomError::DuplicateTable {
                    path: keys::index(&path("tables"), i),
                    name: name.clone(),
                });
            }
        }
        real_range("edge_m", self.edge_m, Positive)?;
        let diagonal = self.edge_m[1] * std::f64::consts::SQRT_2;
        if self.spacing_m < diagonal {
            return Err(RandomError::OutOfRange {
                path: path("spacing_m"),
                message: format!(
                    "must be at least the largest cube's diagonal, random.edge_m[1] x sqrt(2) \
                     = {} m, or two cubes could touch, got {}",
                    number((diagonal * 1e6).ceil() / 1e6),
                    number(self.spacing_m)
                ),
            });
        }
        check(path("spacing_m"), self.spacing_m, Positive)?;
        real_range("radius_m", self.radius_m, NonNegative)?;
        check(
            path("yaw_rad"),
            self.yaw_rad,
            Within(0.0, std::f64::consts::PI),
        )?;
        if self.stack_max < 1 {
            return Err(RandomError::OutOfRange {
                path: path("stack_max"),
                message: format!("must be at least 1, got {}", self.stack_max),
            });
        }
        let p = self.stack_probability;
        check(path("stack_probability"), p, Within(0.0, 1.0))?;
        count_range("tasks", self.tasks, MAX_TASKS)?;
        real_range("mass_kg", self.mass_kg, Positive)?;
        real_range("force_n", self.force_n, PositiveAtMost(MAX_GRIP_FORCE_N))?;
        check(path("force_margin"), self.force_margin, AtLeast(1.0))?;
        let a = self.lift_accel_m_s2;
        check(path("lift_accel_m_s2"), a, NonNegative)?;
        let margin = self.table_margin_m;
        check(path("table_margin_m"), margin, NonNegative)?;
        let p = self.reorder_probability;
        check(path("reorder_probability"), p, Within(0.0, 1.0))?;
        self.validate_cell()
    }

    /// The keys of the `wide` preset's cell (checked whatever the preset).
    fn validate_cell(&self) -> Result<(), RandomError> {
        use Rule::{NonNegative, Positive};
        for (i, x) in self.finger_m.into_iter().enumerate() {
            check(keys::index(&path("finger_m"), i), x, Positive)?;
        }
        count_range("work_tables", self.work_tables, MAX_WORK_TABLES)?;
        real_range("table_distance_m", self.table_distance_m, NonNegative)?;
        real_range("table_top_m", self.table_top_m, Positive)?;
        real_range("table_size_m", self.table_size_m, Positive)?;
        counts_from("pillars", self.pillars, 0, MAX_OBSTACLES)?;
        real_range("pillar_size_m", self.pillar_size_m, Positive)?;
        real_range("pillar_top_m", self.pillar_top_m, Positive)?;
        counts_from("walls", self.walls, 0, MAX_OBSTACLES)?;
        real_range("wall_thickness_m", self.wall_thickness_m, Positive)?;
        real_range("wall_length_m", self.wall_length_m, Positive)?;
        real_range("wall_rise_m", self.wall_rise_m, NonNegative)
    }

    /// Reads a spec from TOML text holding the keys of a `[random]` table (`cubes = [2, 4]`,
    /// `spacing_m = 0.15`, ...; a missing key takes its `preset`'s default) and validates it.
    ///
    /// Messages name the key as `random.KEY`: an unknown key with the nearest known one, a
    /// value of the wrong type with what was expected, then the first range problem.
    pub fn from_toml_str(text: &str) -> Result<RandomSpec, RandomError> {
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| crate::error::line_column(text, span.start));
            RandomError::Syntax {
                line,
                column,
                message: e.message().replace('\n', " "),
            }
        })?;
        // Key by key, so that each problem names its key.
        for (key, value) in &root {
            if !KEYS.contains(&key.as_str()) {
                let hint = match closest(key, &KEYS) {
                    Some(near) => format!("did you mean `{near}`?"),
                    None => format!("expected one of: {}", KEYS.join(", ")),
                };
                return Err(RandomError::UnknownKey {
                    path: path(key),
                    hint,
                });
            }
            let one = toml::Table::from_iter([(key.clone(), value.clone())]);
            if let Err(e) = one.try_into::<RandomSpec>() {
                return Err(RandomError::InvalidValue {
                    path: path(key),
                    message: e.message().replace('\n', " "),
                });
            }
        }
        // The preset's defaults, then every key given.
        let invalid = |e: toml::de::Error| RandomError::InvalidValue {
            path: "random".to_string(),
            message: e.message().replace('\n', " "),
        };
        let preset = match root.get("preset") {
            Some(value) => value.clone().try_into::<Preset>().map_err(invalid)?,
            None => Preset::default(),
        };
        let mut merged = toml::Table::try_from(Self::of_preset(preset)).map_err(|e| {
            RandomError::InvalidValue {
                path: "random".to_string(),
                message: e.to_string(),
            }
        })?;
        merged.extend(root);
        let spec: RandomSpec = merged.try_into().map_err(invalid)?;
        spec.validate()?;
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_the_fields() {
        let table = toml::Table::try_from(RandomSpec::default());
        let mut fields: Vec<String> = table
            .map(|t| t.keys().cloned().collect())
            .unwrap_or_default();
        let mut known: Vec<String> = KEYS.iter().map(|k| k.to_string()).collect();
        fields.sort();
        known.sort();
        assert_eq!(fields, known);
    }
}
