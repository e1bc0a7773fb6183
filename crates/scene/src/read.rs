//! From a parsed (and overridden) TOML table to a [`Scene`], collecting every type error,
//! missing key and unknown key with its path instead of stopping at the first.
//!
//! Where a value is wrong the scene gets a placeholder (the default, or zero for a required
//! key) and the item is marked in [`Broken`], so that the semantic checks skip it rather than
//! report follow-on noise.
//!
//! The flat sections (`[physics]`, `[robot]`, ..., `[cubes.NAME]`) read themselves: their
//! `read` is written by `section!` (`section.rs`) from the one declaration of each field. This
//! module has the structure around them (which sections, the named tables, the missions and
//! their tasks) and what every reader uses: `Fields` and `FromToml`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use toml::{Table as TomlTable, Value};

use crate::keys;
use crate::{
    Camera, Conveyor, Cube, Feeder, Gripper, Inspect, Limits, Mission, Motion, Perception, Perturb,
    Physics, Place, Problem, Robot, Rule, Scene, Table, Task, VerdictRules,
};

/// A scene read from TOML, and which of its parts could not be read.
pub(crate) struct Parsed {
    pub scene: Scene,
    pub broken: Broken,
}

/// Parts of the scene whose reading reported a problem.
#[derive(Debug, Default)]
pub(crate) struct Broken {
    /// `[robot]` (or its absence).
    pub robot: bool,
    /// `[gripper]` (or its absence).
    pub gripper: bool,
    /// Table names.
    pub tables: BTreeSet<String>,
    /// Cube names.
    pub cubes: BTreeSet<String>,
    /// (mission index, task index).
    pub tasks: BTreeSet<(usize, usize)>,
}

/// Reads the whole scene from `root`.
pub(crate) fn scene(root: &TomlTable, out: &mut Vec<Problem>) -> Parsed {
    let mut broken = Broken::default();
    let mut top = Fields::new(String::new(), Some(root));

    let physics = top
        .section("physics", false, out)
        .map(|f| Physics::read(f, out))
        .unwrap_or_default();

    let before = out.len();
    let robot = top
        .section("robot", true, out)
        .map(|f| Robot::read(f, out))
        .unwrap_or_default();
    broken.robot = out.len() > before;

    let before = out.len();
    let gripper = top
        .section("gripper", true, out)
        .map(|f| Gripper::read(f, out))
        .unwrap_or_default();
    broken.gripper = out.len() > before;

    let motion = top
        .section("motion", false, out)
        .map(|f| Motion::read(f, out))
        .unwrap_or_default();
    let limits = top
        .section("limits", false, out)
        .map(|f| Limits::read(f, out))
        .unwrap_or_default();
    let verdict = top
        .section("verdict", false, out)
        .map(|f| VerdictRules::read(f, out))
        .unwrap_or_default();
    let perception = top
        .section("perception", false, out)
        .map(|f| Perception::read(f, out))
        .unwrap_or_default();
    let perturb = top
        .section("perturb", false, out)
        .map(|f| Perturb::read(f, out))
        .unwrap_or_default();

    let mut cameras = BTreeMap::new();
    for (name, f) in top.optional_map("cameras", out) {
        cameras.insert(name, Camera::read(f, out));
    }

    let mut tables = BTreeMap::new();
    for (name, f) in top.map("tables", out) {
        let before = out.len();
        tables.insert(name.clone(), Table::read(f, out));
        if out.len() > before {
            broken.tables.insert(name);
        }
    }

    let (conveyors, feeders) = line_sections(&mut top, &mut tables, out);

    // A line's feeders may be all the cubes a scene has.
    let cube_map = if feeders.is_empty() || top.has("cubes") {
        top.map("cubes", out)
    } else {
        top.optional_map("cubes", out)
    };
    let mut cubes = BTreeMap::new();
    for (name, f) in cube_map {
        let before = out.len();
        let cube = Cube::read(f, &name, out);
        cubes.insert(name.clone(), cube);
        if out.len() > before {
            broken.cubes.insert(name);
        }
    }

    let missions = top
        .array_of_tables("missions", true, out)
        .into_iter()
        .enumerate()
        .map(|(m, f)| mission(f, m, &mut broken, out))
        .collect();

    top.finish(out);

    let mut parsed = Parsed {
        scene: Scene {
            physics,
            robot,
            gripper,
            motion,
            limits,
            verdict,
            perception,
            perturb,
            cameras,
            tables,
            cubes,
            conveyors,
            feeders,
            pieces: Vec::new(),
            missions,
            source: None,
        },
        broken,
    };
    parsed.scene.pieces = crate::line::pieces(&parsed.scene);
    parsed
}

/// `[conveyors.NAME]` (each also put in `tables`, under its name) and `[feeders.NAME]`.
fn line_sections(
    top: &mut Fields<'_>,
    tables: &mut BTreeMap<String, Table>,
    out: &mut Vec<Problem>,
) -> (BTreeMap<String, Conveyor>, BTreeMap<String, Feeder>) {
    let mut conveyors = BTreeMap::new();
    for (name, f) in top.optional_map("conveyors", out) {
        let conveyor = Conveyor::read(f, out);
        if tables.contains_key(&name) {
            out.push(Problem::new(
                keys::join("conveyors", &name),
                format!(
                    "a table is named {} too: give the conveyor its own name",
                    keys::key(&name)
                ),
            ));
        } else {
            tables.insert(name.clone(), conveyor.table());
        }
        conveyors.insert(name, conveyor);
    }
    let mut feeders = BTreeMap::new();
    for (name, f) in top.optional_map("feeders", out) {
        feeders.insert(name, Feeder::read(f, out));
    }
    (conveyors, feeders)
}

fn mission(mut f: Fields<'_>, m: usize, broken: &mut Broken, out: &mut Vec<Problem>) -> Mission {
    let name = f.required::<String>("name", out).unwrap_or_default();
    let given = ["tasks", "rules", "inspect"].map(|k| f.has(k));
    let by_rules = !given[0] && (given[1] || given[2]);
    if given.iter().filter(|g| **g).count() > 1 {
        let message = if given[2] {
            "has more than one of `tasks`, `rules` and `inspect`: give one"
        } else {
            "has both `tasks` and `rules`: give one"
        };
        out.push(Problem::new(f.path.clone(), message));
    }
    let inspect = if given[2] {
        f.section("inspect", true, out).map(|i| inspect(i, out))
    } else {
        f.known.push("inspect");
        None
    };
    let rules = if f.has("rules") {
        f.array_of_tables("rules", true, out)
            .into_iter()
            .map(|rule_fields| rule(rule_fields, out))
            .collect()
    } else {
        f.known.push("rules");
        Vec::new()
    };
    let tasks = f
        .array_of_tables("tasks", !by_rules, out)
        .into_iter()
        .enumerate()
        .map(|(t, task_fields)| {
            let before = out.len();
            let task = task(task_fields, out);
            if out.len() > before {
                broken.tasks.insert((m, t));
            }
            task
        })
        .collect();
    f.finish(out);
    Mission {
        name,
        tasks,
        rules,
        inspect,
    }
}

fn inspect(mut f: Fields<'_>, out: &mut Vec<Problem>) -> Inspect {
    let feeder = f.required::<String>("feeder", out).unwrap_or_default();
    let good_table = f.required::<String>("good_table", out).unwrap_or_default();
    let defective_table = f
        .required::<String>("defective_table", out)
        .unwrap_or_default();
    let pick_zone_m = f.or("pick_zone_m", Inspect::DEFAULT_PICK_ZONE_M, out);
    let look_period_s = f.or("look_period_s", Inspect::DEFAULT_LOOK_PERIOD_S, out);
    let good_stack = f.or("good_stack", false, out);
    f.finish(out);
    Inspect {
        feeder,
        good_table,
        defective_table,
        pick_zone_m,
        look_period_s,
        good_stack,
    }
}

fn rule(mut f: Fields<'_>, out: &mut Vec<Problem>) -> Rule {
    let color = f.required::<String>("color", out).unwrap_or_default();
    let table = f.required::<String>("table", out).unwrap_or_default();
    let stack = f.or("stack", false, out);
    f.finish(out);
    Rule {
        color,
        table,
        stack,
    }
}

fn task(mut f: Fields<'_>, out: &mut Vec<Problem>) -> Task {
    let cube = f.required::<String>("cube", out).unwrap_or_default();
    let table = f.opt::<String>("table", out);
    let on = f.opt::<String>("on", out);
    let at_m = f.opt::<[f64; 2]>("at_m", out);
    let release_height_m = f.or("release_height_m", 0.0, out);
    let offset_m = f.or("offset_m", [0.0, 0.0], out);
    let table_given = f.has("table");
    let on_given = f.has("on");
    let place = match (table, on) {
        (Some(table), None) if !on_given => Place::Table {
            table,
            at_m: at_m.unwrap_or([0.0, 0.0]),
        },
        (None, Some(on)) if !table_given => {
            if f.has("at_m") {
                out.push(Problem::new(
                    f.key_path("at_m"),
                    "only allowed with `table`; to offset a release on a cube use `offset_m`",
                ));
            }
            Place::OnCube { on }
        }
        _ => {
            if table_given && on_given {
                out.push(Problem::new(
                    f.path.clone(),
                    "has both `table` and `on`: give exactly one",
                ));
            } else if !table_given && !on_given {
                out.push(Problem::new(
                    f.path.clone(),
                    "needs a place: `table = \"NAME\"` or `on = \"CUBE\"`",
                ));
            }
            // Otherwise the one given had the wrong type, already reported.
            Place::OnCube { on: String::new() }
        }
    };
    f.finish(out);
    Task {
        cube,
        place,
        release_height_m,
        offset_m,
    }
}

/// A value that can be read from TOML, reporting what is wrong at `path`.
pub(crate) trait FromToml: Sized {
    /// `Some` if `value` is acceptable; else a problem is pushed and `None` returned.
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self>;
}

impl FromToml for f64 {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        match value {
            Value::Float(x) if x.is_finite() => Some(*x),
            Value::Float(x) => {
                out.push(Problem::new(
                    path,
                    format!("must be a finite number, got {}", number(*x)),
                ));
                None
            }
            // TOML integers are exact up to 2^53 as f64; beyond that a scene has other problems.
            Value::Integer(i) => Some(*i as f64),
            other => {
                out.push(Problem::new(
                    path,
                    format!("expected a number, got {}", describe(other)),
                ));
                None
            }
        }
    }
}

impl FromToml for i64 {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        match value {
            Value::Integer(i) => Some(*i),
            other => {
                out.push(Problem::new(
                    path,
                    format!("expected an integer, got {}", describe(other)),
                ));
                None
            }
        }
    }
}

impl FromToml for bool {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        match value {
            Value::Boolean(b) => Some(*b),
            other => {
                out.push(Problem::new(
                    path,
                    format!("expected true or false, got {}", describe(other)),
                ));
                None
            }
        }
    }
}

impl FromToml for String {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        match value {
            Value::String(s) if s.is_empty() => {
                out.push(Problem::new(path, "must not be empty"));
                None
            }
            Value::String(s) => Some(s.clone()),
            other => {
                out.push(Problem::new(
                    path,
                    format!("expected a string, got {}", describe(other)),
                ));
                None
            }
        }
    }
}

impl FromToml for Vec<String> {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        let Value::Array(items) = value else {
            out.push(Problem::new(
                path,
                format!("expected an array of strings, got {}", describe(value)),
            ));
            return None;
        };
        let mut result = Vec::with_capacity(items.len());
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            match String::from_toml(item, &keys::index(path, i), out) {
                Some(s) => result.push(s),
                None => ok = false,
            }
        }
        ok.then_some(result)
    }
}

impl<const N: usize> FromToml for [u32; N] {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        let Value::Array(items) = value else {
            out.push(Problem::new(
                path,
                format!("expected an array of {N} integers, got {}", describe(value)),
            ));
            return None;
        };
        if items.len() != N {
            out.push(Problem::new(
                path,
                format!("expected {N} integers, got {}", items.len()),
            ));
            return None;
        }
        let mut result = [0; N];
        let mut ok = true;
        for (i, (slot, item)) in result.iter_mut().zip(items).enumerate() {
            let item_path = keys::index(path, i);
            match i64::from_toml(item, &item_path, out).map(u32::try_from) {
                Some(Ok(n)) => *slot = n,
                Some(Err(_)) => {
                    out.push(Problem::new(item_path, "must not be negative or huge"));
                    ok = false;
                }
                None => ok = false,
            }
        }
        ok.then_some(result)
    }
}

impl FromToml for BTreeMap<String, [f64; 3]> {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        let Value::Table(table) = value else {
            out.push(Problem::new(
                path,
                format!(
                    "expected a table of NAME = [r, g, b], got {}",
                    describe(value)
                ),
            ));
            return None;
        };
        let mut result = BTreeMap::new();
        let mut ok = true;
        for (name, item) in table {
            match <[f64; 3]>::from_toml(item, &keys::join(path, name), out) {
                Some(rgb) => {
                    result.insert(name.clone(), rgb);
                }
                None => ok = false,
            }
        }
        ok.then_some(result)
    }
}

impl FromToml for PathBuf {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        String::from_toml(value, path, out).map(PathBuf::from)
    }
}

impl<const N: usize> FromToml for [f64; N] {
    fn from_toml(value: &Value, path: &str, out: &mut Vec<Problem>) -> Option<Self> {
        let Value::Array(items) = value else {
            out.push(Problem::new(
                path,
                format!("expected an array of {N} numbers, got {}", describe(value)),
            ));
            return None;
        };
        if items.len() != N {
            out.push(Problem::new(
                path,
                format!("expected {N} numbers, got {}", items.len()),
            ));
            return None;
        }
        let mut result = [0.0; N];
        let mut ok = true;
        for (i, (slot, item)) in result.iter_mut().zip(items).enumerate() {
            match f64::from_toml(item, &keys::index(path, i), out) {
                Some(x) => *slot = x,
                None => ok = false,
            }
        }
        ok.then_some(result)
    }
}

/// `x` as TOML spells it (`nan`, `inf`, `-inf`, `-0.05`, `1e300`).
pub(crate) fn number(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{x:?}")
    }
}

/// A short description of a value for "expected X, got Y".
fn describe(value: &Value) -> String {
    match value {
        Value::String(s) => {
            let shown: String = s.chars().take(40).collect();
            let more = if s.chars().count() > 40 { "..." } else { "" };
            format!("a string {:?}", shown + more)
        }
        Value::Integer(i) => format!("the integer {i}"),
        Value::Float(x) => format!("the number {}", number(*x)),
        Value::Boolean(b) => format!("the boolean {b}"),
        Value::Datetime(_) => "a date-time".to_string(),
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Table(_) => "a table".to_string(),
    }
}

/// The keys of one TOML table being read: remembers which keys the schema asked for, so that
/// [`Fields::finish`] can report the rest as unknown.
pub(crate) struct Fields<'t> {
    path: String,
    table: Option<&'t TomlTable>,
    known: Vec<&'static str>,
}

impl<'t> Fields<'t> {
    /// The table at `path`; `None` stands for an absent optional section (everything default).
    fn new(path: String, table: Option<&'t TomlTable>) -> Self {
        Self {
            path,
            table,
            known: Vec::new(),
        }
    }

    fn key_path(&self, key: &str) -> String {
        keys::join(&self.path, key)
    }

    fn has(&self, key: &str) -> bool {
        self.table.is_some_and(|t| t.contains_key(key))
    }

    /// The raw value of `key`, marking `key` as part of the schema.
    fn raw(&mut self, key: &'static str) -> Option<&'t Value> {
        self.known.push(key);
        self.table.and_then(|t| t.get(key))
    }

    /// The raw value, reporting `missing key` if `required` and absent.
    fn value(
        &mut self,
        key: &'static str,
        required: bool,
        out: &mut Vec<Problem>,
    ) -> Option<&'t Value> {
        let value = self.raw(key);
        if value.is_none() && required {
            out.push(Problem::new(self.key_path(key), "missing key"));
        }
        value
    }

    /// An optional value: `None` if absent or wrong (a problem is then pushed).
    pub(crate) fn opt<T: FromToml>(
        &mut self,
        key: &'static str,
        out: &mut Vec<Problem>,
    ) -> Option<T> {
        let value = self.raw(key)?;
        T::from_toml(value, &self.key_path(key), out)
    }

    /// An optional value, `default` if absent or wrong.
    fn or<T: FromToml>(&mut self, key: &'static str, default: T, out: &mut Vec<Problem>) -> T {
        self.opt(key, out).unwrap_or(default)
    }

    /// A required value: `None` (with a problem pushed) if absent or wrong.
    pub(crate) fn required<T: FromToml>(
        &mut self,
        key: &'static str,
        out: &mut Vec<Problem>,
    ) -> Option<T> {
        let value = self.value(key, true, out)?;
        T::from_toml(value, &self.key_path(key), out)
    }

    /// An integer in `min..=max`: `None` if absent or wrong (a problem is then pushed).
    pub(crate) fn ranged<T: TryFrom<i64>>(
        &mut self,
        key: &'static str,
        min: i64,
        max: i64,
        out: &mut Vec<Problem>,
    ) -> Option<T> {
        let n = self.opt::<i64>(key, out)?;
        if (min..=max).contains(&n) {
            T::try_from(n).ok()
        } else {
            out.push(Problem::new(
                self.key_path(key),
                format!("must be between {min} and {max}, got {n}"),
            ));
            None
        }
    }

    /// A sub-table. Absent: `None` with a problem if `required`, else an empty section.
    fn section(
        &mut self,
        key: &'static str,
        required: bool,
        out: &mut Vec<Problem>,
    ) -> Option<Fields<'t>> {
        let path = self.key_path(key);
        match self.value(key, required, out) {
            None if required => None,
            None => Some(Fields::new(path, None)),
            Some(Value::Table(t)) => Some(Fields::new(path, Some(t))),
            Some(other) => {
                out.push(Problem::new(
                    path,
                    format!("expected a table, got {}", describe(other)),
                ));
                None
            }
        }
    }

    /// An optional table of named tables (`[cameras.top]`, ...), in name order; absent: none.
    fn optional_map(
        &mut self,
        key: &'static str,
        out: &mut Vec<Problem>,
    ) -> Vec<(String, Fields<'t>)> {
        if self.has(key) {
            self.map_at(key, false, out)
        } else {
            self.known.push(key);
            Vec::new()
        }
    }

    /// A required table of named tables (`[cubes.red]`, `[cubes.blue]`, ...), in name order.
    fn map(&mut self, key: &'static str, out: &mut Vec<Problem>) -> Vec<(String, Fields<'t>)> {
        self.map_at(key, true, out)
    }

    /// A table of named tables, at least one entry.
    fn map_at(
        &mut self,
        key: &'static str,
        required: bool,
        out: &mut Vec<Problem>,
    ) -> Vec<(String, Fields<'t>)> {
        let Some(section) = self.section(key, required, out) else {
            return Vec::new();
        };
        let Some(table) = section.table else {
            return Vec::new();
        };
        if table.is_empty() {
            out.push(Problem::new(
                section.path.clone(),
                "must list at least one entry",
            ));
        }
        let mut items = Vec::new();
        for (name, value) in table {
            let path = keys::join(&section.path, name);
            if name.is_empty() {
                out.push(Problem::new(path.clone(), "a name must not be empty"));
            }
            match value {
                Value::Table(t) => items.push((name.clone(), Fields::new(path, Some(t)))),
                other => out.push(Problem::new(
                    path,
                    format!("expected a table, got {}", describe(other)),
                )),
            }
        }
        items
    }

    /// An array of tables (`[[missions]]`, `tasks = [{...}]`), each element's path `key[i]`.
    fn array_of_tables(
        &mut self,
        key: &'static str,
        required: bool,
        out: &mut Vec<Problem>,
    ) -> Vec<Fields<'t>> {
        let path = self.key_path(key);
        let Some(value) = self.value(key, required, out) else {
            return Vec::new();
        };
        let Value::Array(items) = value else {
            out.push(Problem::new(
                path,
                format!("expected an array of tables, got {}", describe(value)),
            ));
            return Vec::new();
        };
        if items.is_empty() {
            out.push(Problem::new(path.clone(), "must list at least one entry"));
        }
        let mut fields = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let item_path = keys::index(&path, i);
            match item {
                Value::Table(t) => fields.push(Fields::new(item_path, Some(t))),
                other => out.push(Problem::new(
                    item_path,
                    format!("expected a table, got {}", describe(other)),
                )),
            }
        }
        fields
    }

    /// Reports every key of the table that the schema did not ask for.
    pub(crate) fn finish(self, out: &mut Vec<Problem>) {
        let Some(table) = self.table else {
            return;
        };
        for key in table.keys() {
            if self.known.iter().any(|k| k == key) {
                continue;
            }
            let message = match closest(key, &self.known) {
                Some(near) => format!("unknown key (did you mean `{near}`?)"),
                None => format!("unknown key (expected one of: {})", self.known.join(", ")),
            };
            out.push(Problem::new(keys::join(&self.path, key), message));
        }
    }
}

/// The known key `key` is most likely a typo of: one it is the start of (a forgotten unit
/// suffix: `force` for `force_n`), else the nearest by edit distance if close enough.
pub(crate) fn closest<'k>(key: &str, known: &[&'k str]) -> Option<&'k str> {
    if key.chars().count() >= 3 {
        if let Some(k) = known.iter().find(|k| k.starts_with(key)) {
            return Some(k);
        }
    }
    let limit = (key.chars().count() / 3).clamp(1, 3);
    known
        .iter()
        .map(|k| (strsim::osa_distance(key, k), *k))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, k)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_only_near_keys() {
        let known = ["mass_kg", "size_m", "friction"];
        assert_eq!(closest("mass", &known), Some("mass_kg"));
        assert_eq!(closest("ma", &known), None);
        assert_eq!(closest("mass_g", &known), Some("mass_kg"));
        assert_eq!(closest("frction", &known), Some("friction"));
        assert_eq!(closest("colour", &known), None);
        // A swap of neighbours is one edit (optimal string alignment), as a typo is.
        assert_eq!(closest("tabel", &["table", "tables"]), Some("table"));
    }

    #[test]
    fn numbers_print_as_toml_spells_them() {
        assert_eq!(number(f64::NAN), "nan");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
        assert_eq!(number(-0.05), "-0.05");
        assert_eq!(number(20.0), "20.0");
    }
}
