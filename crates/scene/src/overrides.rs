//! `--set key.path=VALUE` overrides, applied to the parsed TOML before it is read, so that an
//! overridden scene is checked exactly like a file.
//!
//! A key that the schema does not know is reported by the reader as `unknown key`, like one in
//! the file; [`annotate`] then says which override it came from.

use std::str::FromStr;

use toml::{Table as TomlTable, Value};

use crate::Problem;
use crate::keys::{self, Segment};

/// An override that was applied: its argument as given and the path it set.
pub(crate) struct Applied {
    arg: String,
    path: String,
}

/// Applies each `KEY=VALUE` in order to `root`. Malformed ones are reported and skipped.
pub(crate) fn apply(
    root: &mut TomlTable,
    overrides: &[String],
    out: &mut Vec<Problem>,
) -> Vec<Applied> {
    let mut applied = Vec::new();
    for arg in overrides {
        match apply_one(root, arg) {
            Ok(path) => applied.push(Applied {
                arg: arg.clone(),
                path,
            }),
            Err(problem) => out.push(problem),
        }
    }
    applied
}

fn apply_one(root: &mut TomlTable, arg: &str) -> Result<String, Problem> {
    let Some((key_text, value_text)) = split_key_value(arg) else {
        return Err(Problem::new(
            arg.trim(),
            format!("in `--set {arg}`: expected KEY=VALUE, e.g. --set gripper.force_n=5"),
        ));
    };
    let segments = keys::parse(key_text).map_err(|why| {
        Problem::new(
            key_text.trim(),
            format!("in `--set {arg}`: not a key path ({why})"),
        )
    })?;
    let path = keys::render(&segments);
    let value = Value::from_str(value_text.trim()).map_err(|e| {
        let why = e.message().replace('\n', " ");
        let hint = if why.contains("quoted") {
            " (in a shell: --set 'robot.flange_link=\"tool0\"')"
        } else {
            ""
        };
        Problem::new(
            path.clone(),
            format!(
                "in `--set {arg}`: `{}` is not a TOML value: {why}{hint}",
                value_text.trim()
            ),
        )
    })?;
    let Some((Segment::Key(first), rest)) = segments.split_first() else {
        return Err(Problem::new(
            path,
            format!("in `--set {arg}`: a key path starts with a key"),
        ));
    };
    // Work on a copy, so that a failed override leaves no half-made tables behind.
    let mut updated = root.clone();
    set_in_table(&mut updated, first, rest, value, "")
        .map_err(|why| Problem::new(path.clone(), format!("in `--set {arg}`: {why}")))?;
    *root = updated;
    Ok(path)
}

/// Splits `KEY=VALUE` at the first `=` outside a quoted key (`cubes."a=b".mass_kg=1`):
/// the syntax of `--set`, shared with every tool that takes `KEY=...` arguments.
pub fn split_key_value(arg: &str) -> Option<(&str, &str)> {
    let mut quoted = false;
    let mut escaped = false;
    for (i, c) in arg.char_indices() {
        match c {
            _ if escaped => escaped = false,
            '\\' if quoted => escaped = true,
            '"' => quoted = !quoted,
            '=' if !quoted => return Some((arg.get(..i)?, arg.get(i + 1..)?)),
            _ => {}
        }
    }
    None
}

/// Sets `table[key]` followed by `rest` to `value`, creating tables on the way.
fn set_in_table(
    table: &mut TomlTable,
    key: &str,
    rest: &[Segment],
    value: Value,
    parent: &str,
) -> Result<(), String> {
    let here = keys::join(parent, key);
    if rest.is_empty() {
        table.insert(key.to_string(), value);
        return Ok(());
    }
    if !table.contains_key(key) {
        if let Some(Segment::Index(i)) = rest.first() {
            return Err(format!(
                "{here} is not in the scene, so there is no [{i}] to set"
            ));
        }
    }
    let slot = table
        .entry(key.to_string())
        .or_insert_with(|| Value::Table(TomlTable::new()));
    set_in_value(slot, rest, value, &here)
}

fn set_in_value(
    slot: &mut Value,
    rest: &[Segment],
    value: Value,
    here: &str,
) -> Result<(), String> {
    let Some((segment, rest)) = rest.split_first() else {
        *slot = value;
        return Ok(());
    };
    match (segment, slot) {
        (Segment::Key(key), Value::Table(table)) => set_in_table(table, key, rest, value, here),
        (Segment::Index(i), Value::Array(items)) => {
            let len = items.len();
            let item = items
                .get_mut(*i)
                .ok_or_else(|| format!("{here} has {len} elements, so there is no [{i}] to set"))?;
            set_in_value(item, rest, value, &keys::index(here, *i))
        }
        (Segment::Key(_), other) => Err(format!("{here} is {}, not a table", kind(other))),
        (Segment::Index(_), other) => Err(format!("{here} is {}, not an array", kind(other))),
    }
}

fn kind(value: &Value) -> &'static str {
    match value {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// Adds "(from `--set ...`)" to every problem at, under or above a path an override set.
pub(crate) fn annotate(applied: &[Applied], problems: &mut [Problem]) {
    for problem in problems.iter_mut() {
        let from: Vec<&str> = applied
            .iter()
            .filter(|a| related(&a.path, &problem.path))
            .map(|a| a.arg.as_str())
            .collect();
        // The last override of a path is the one in force.
        if let Some(arg) = from.last() {
            problem.message = format!("{} (from `--set {arg}`)", problem.message);
        }
    }
}

/// Whether one path is the other or contains it, on segment boundaries.
fn related(a: &str, b: &str) -> bool {
    fn under(long: &str, short: &str) -> bool {
        long.strip_prefix(short)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with('.') || rest.starts_with('['))
    }
    under(a, b) || under(b, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root(text: &str) -> TomlTable {
        text.parse().unwrap_or_default()
    }

    #[test]
    fn sets_and_creates_nested_keys() {
        let mut t = root("[gripper]\nforce_n = 20\n");
        let mut out = Vec::new();
        let args = [
            "gripper.force_n=5".to_string(),
            "verdict.settle_s = 3.5".to_string(),
        ];
        let applied = apply(&mut t, &args, &mut out);
        assert!(out.is_empty(), "{out:?}");
        assert_eq!(applied.len(), 2);
        assert_eq!(t["gripper"]["force_n"].as_integer(), Some(5));
        assert_eq!(t["verdict"]["settle_s"].as_float(), Some(3.5));
    }

    #[test]
    fn indexes_existing_arrays_only() {
        let mut t =
            root("[[missions]]\nname = \"a\"\ntasks = [{ cube = \"red\", on = \"blue\" }]\n");
        let mut out = Vec::new();
        apply(
            &mut t,
            &["missions[0].tasks[0].release_height_m=0.15".to_string()],
            &mut out,
        );
        assert!(out.is_empty(), "{out:?}");
        apply(&mut t, &["missions[3].name=\"x\"".to_string()], &mut out);
        assert_eq!(out.len(), 1);
        assert!(
            out[0].message.contains("has 1 elements"),
            "{}",
            out[0].message
        );
    }

    #[test]
    fn reports_malformed_overrides() {
        let mut t = root("[gripper]\nforce_n = 20\n");
        let mut out = Vec::new();
        let args = [
            "gripper.force_n".to_string(),
            "gripper..force_n=1".to_string(),
            "gripper.force_n=strong".to_string(),
            "gripper.force_n.x=1".to_string(),
        ];
        let applied = apply(&mut t, &args, &mut out);
        assert!(applied.is_empty());
        assert_eq!(out.len(), 4, "{out:?}");
        assert!(out[0].message.contains("expected KEY=VALUE"));
        assert!(out[1].message.contains("not a key path"));
        assert!(out[2].message.contains("not a TOML value"));
        assert!(
            out[3]
                .message
                .contains("gripper.force_n is an integer, not a table")
        );
        for p in &out {
            assert!(p.message.contains("--set "), "{p}");
        }
    }

    #[test]
    fn splits_at_the_first_equals_outside_quotes() {
        assert_eq!(split_key_value("a.b=1"), Some(("a.b", "1")));
        assert_eq!(split_key_value("a=\"x=y\""), Some(("a", "\"x=y\"")));
        assert_eq!(
            split_key_value("cubes.\"a=b\".mass_kg=1"),
            Some(("cubes.\"a=b\".mass_kg", "1"))
        );
        assert_eq!(split_key_value("a.b"), None);
    }

    #[test]
    fn relates_paths_on_segment_boundaries() {
        assert!(related("cubes.red", "cubes.red.size_m"));
        assert!(related("cubes.red.size_m", "cubes.red"));
        assert!(related("missions", "missions[0].name"));
        assert!(!related("cubes.red", "cubes.redder"));
    }
}
