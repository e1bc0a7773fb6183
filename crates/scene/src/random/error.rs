//! [`RandomError`]: why a random scene could not be made. Each variant is one kind of problem
//! and names the key (`random.radius_m`, `gripper.open_width_m`) that would fix it.

use crate::SceneError;

/// Why [`super::generate`] or [`super::RandomSpec::from_toml_str`] failed.
///
/// The scene crate's own failures stay [`SceneError`]s (wrapped here); these are about the
/// distribution: a spec that makes no sense, a cell it does not fit, or a draw that found no
/// room in its bounded number of tries.
#[derive(Debug, thiserror::Error)]
pub enum RandomError {
    /// The spec text is not valid TOML.
    #[error("random: {line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column (in characters) of the offending text.
        column: usize,
        /// The parser's description, on one line.
        message: String,
    },
    /// A key the spec does not have (`random.cube`).
    #[error("{path}: unknown key ({hint})")]
    UnknownKey {
        /// The key's path, `random.KEY`.
        path: String,
        /// The nearest known key, or the list of known keys.
        hint: String,
    },
    /// A value of the wrong type or shape (`random.cubes = 3`).
    #[error("{path}: {message}")]
    InvalidValue {
        /// The key's path, `random.KEY`.
        path: String,
        /// What the deserializer said.
        message: String,
    },
    /// A `[lo, hi]` range with `lo > hi`.
    #[error("{path}: {range} is not an increasing range")]
    NotIncreasing {
        /// The field's path, `random.radius_m`.
        path: String,
        /// The range as written, `[0.8, 0.3]`.
        range: String,
    },
    /// A number outside what its field allows.
    #[error("{path}: {message}")]
    OutOfRange {
        /// The field's (or element's) path, `random.stack_probability`, `random.cubes[0]`.
        path: String,
        /// What is allowed and what was given, `must be between 0.0 and 1.0, got 1.5`.
        message: String,
    },
    /// `random.tables` names a table the base scene does not have.
    #[error("{path}: unknown table {name:?} (the base scene has: {known})")]
    UnknownTable {
        /// The element's path, `random.tables[1]`.
        path: String,
        /// The name given.
        name: String,
        /// The base scene's tables, comma-separated.
        known: String,
    },
    /// `random.tables` lists a table twice (it would be drawn twice as often).
    #[error("{path}: table {name:?} is listed twice")]
    DuplicateTable {
        /// The second occurrence's path, `random.tables[2]`.
        path: String,
        /// The table's name.
        name: String,
    },
    /// `random.tables` is empty and the base scene has no table besides the robot's.
    #[error(
        "random.tables: the base scene has no table besides the one the robot stands on \
         ({robot_table}); name the work tables explicitly"
    )]
    NoWorkTable {
        /// The table under the robot base.
        robot_table: String,
    },
    /// The open gripper is not [`super::FINGER_CLEARANCE_M`] wider than the largest cube.
    #[error(
        "gripper.open_width_m: {open_width_m} m is not at least {clearance_m} m wider than the \
         largest cube edge (random.edge_m[1] = {edge_m} m)"
    )]
    GripperTooNarrow {
        /// The base scene's `gripper.open_width_m`.
        open_width_m: f64,
        /// The spec's largest edge, `random.edge_m[1]`.
        edge_m: f64,
        /// The clearance required, [`super::FINGER_CLEARANCE_M`].
        clearance_m: f64,
    },
    /// The grip a drawn cube needs exceeds [`crate::MAX_GRIP_FORCE_N`] (and re-drawing the
    /// masses did not help, or even the lightest allowed cube needs it).
    #[error(
        "gripper.pad_friction: a {mass_kg} kg cube needs a grip of {needed_n} N \
         (random.force_margin x m (|g| + random.lift_accel_m_s2) / (2 x pad_friction)), above \
         the {max_n} N limit; raise gripper.pad_friction or lower random.mass_kg"
    )]
    GripTooWeak {
        /// The cube mass that needs it.
        mass_kg: f64,
        /// The grip force it needs.
        needed_n: f64,
        /// [`crate::MAX_GRIP_FORCE_N`].
        max_n: f64,
    },
    /// No layout was found in [`super::MAX_SCENE_ATTEMPTS`] whole-scene draws: the work
    /// tables are too crowded for the spec.
    #[error(
        "random: no layout found in {attempts} draws of the whole scene (seed {seed}): the work \
         tables have too little room for random.cubes at random.spacing_m within \
         random.radius_m and random.table_margin_m"
    )]
    Crowded {
        /// How many whole-scene draws were tried.
        attempts: usize,
        /// The seed.
        seed: u64,
    },
    /// The base scene's cell (everything but its cubes and missions) does not validate.
    #[error("the base scene's cell is invalid:\n{0}")]
    InvalidBase(#[source] SceneError),
    /// The generated scene does not validate: a bug in this generator.
    #[error("the random scene for seed {seed} does not validate (a generator bug):\n{source}")]
    Generated {
        /// The seed.
        seed: u64,
        /// What validation said.
        source: SceneError,
    },
}
