//! [`RandomSpec`]: the parameters of the random-scene distribution, their defaults, their
//! checks and their TOML form (`[random]`). Why each default is what it is: the module doc
//! of [`crate::random`].

use serde::{Deserialize, Serialize};

use super::{MAX_CUBES, MAX_TASKS, RandomError};
use crate::read::{closest, number};
use crate::validate::{self, Rule};
use crate::{MAX_GRIP_FORCE_N, Problem, keys};

/// The parameters of the distribution. [`Default`] is the broad distribution of the module
/// doc; every field has a default, so a TOML table may set any subset of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomSpec {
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
}

impl Default for RandomSpec {
    fn default() -> Self {
        Self {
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
        }
    }
}

/// The spec's keys, in declaration order (a unit test keeps it equal to the struct's).
const KEYS: [&str; 14] = [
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
    let out_of_range = |i: usize, value: usize, rule: String| RandomError::OutOfRange {
        path: keys::index(&path(key), i),
        message: format!("{rule}, got {value}"),
    };
    if range[0] < 1 {
        return Err(out_of_range(0, range[0], "must be at least 1".to_string()));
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
        check(path("table_margin_m"), margin, NonNegative)
    }

    /// Reads a spec from TOML text holding the keys of a `[random]` table (`cubes = [2, 4]`,
    /// `spacing_m = 0.15`, ...; a missing key takes its default) and validates it.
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
        let spec: RandomSpec =
            root.try_into()
                .map_err(|e: toml::de::Error| RandomError::InvalidValue {
                    path: "random".to_string(),
                    message: e.message().replace('\n', " "),
                })?;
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
