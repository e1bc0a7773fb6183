//! The crate graph is what ARCHITECTURE.md says, as rust-analyzer's tidy test holds its own:
//! every crate has a row in the rules table and a section; dependencies point to lower layers
//! only; only the crates the table allows depend on or name rapier3d, rapier3d-urdf, parry3d
//! and urdf-rs. Change the table and the code together.

mod features;
mod tidy;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The simulator's crates: (the dependency's name in Cargo.toml, its path in Rust source).
const RESTRICTED: [(&str, &str); 4] = [
    ("rapier3d", "rapier3d::"),
    ("rapier3d-urdf", "rapier3d_urdf::"),
    ("parry3d", "parry3d::"),
    ("urdf-rs", "urdf_rs::"),
];

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

struct Row {
    layer: u32,
    may_name: Vec<String>,
}

/// The rules table of ARCHITECTURE.md: crate -> layer and the restricted crates it may name.
fn rules(text: &str) -> BTreeMap<String, Row> {
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with("Rules"))
        .expect("ARCHITECTURE.md has a `## Rules` section");
    let mut rows = BTreeMap::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        assert_eq!(cells.len(), 3, "a rules row has three cells: {line}");
        let name = cells[0].trim_matches('`').to_string();
        let layer = cells[1]
            .parse()
            .unwrap_or_else(|_| panic!("layer of {name}: {line}"));
        let may_name = cells[2]
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        rows.insert(name, Row { layer, may_name });
    }
    rows
}

struct Crate {
    name: String,
    dir: PathBuf,
    manifest: toml::Table,
}

/// The root package and every crate under `crates/`.
fn crates() -> Vec<Crate> {
    let mut dirs = vec![repo().to_path_buf()];
    let mut members: Vec<PathBuf> = std::fs::read_dir(repo().join("crates"))
        .expect("crates/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    members.sort();
    dirs.extend(members);
    dirs.into_iter()
        .map(|dir| {
            let text = std::fs::read_to_string(dir.join("Cargo.toml")).expect("Cargo.toml");
            let manifest: toml::Table = text.parse().expect("Cargo.toml is TOML");
            let name = manifest["package"]["name"]
                .as_str()
                .expect("package.name")
                .to_string();
            Crate {
                name,
                dir,
                manifest,
            }
        })
        .collect()
}

fn deps<'a>(manifest: &'a toml::Table, table: &str) -> Vec<&'a str> {
    manifest
        .get(table)
        .and_then(|t| t.as_table())
        .map(|t| t.keys().map(String::as_str).collect())
        .unwrap_or_default()
}

/// Every `.rs` file under `dir`, skipping `target/` and nested crates.
fn sources(dir: &Path, root: bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        let name = e.file_name();
        if path.is_dir() {
            if root
                && (name == "target" || name == "crates" || name.to_string_lossy().starts_with('.'))
            {
                continue;
            }
            sources(&path, false, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_crate_is_in_architecture_md() {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let rules = rules(&text);
    for c in crates() {
        assert!(
            rules.contains_key(&c.name),
            "ARCHITECTURE.md's rules table has no row for `{}`",
            c.name
        );
        let heading = if c.dir == repo() {
            format!("## Root package `{}`", c.name)
        } else {
            format!("## `crates/{}`", c.name)
        };
        assert!(
            text.contains(&heading),
            "ARCHITECTURE.md has no section `{heading}`"
        );
    }
    let names: Vec<String> = crates().into_iter().map(|c| c.name).collect();
    for name in rules.keys() {
        assert!(
            names.contains(name),
            "ARCHITECTURE.md's rules name `{name}`, which is not a crate"
        );
    }
}

#[test]
fn dependencies_point_to_lower_layers() {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let rules = rules(&text);
    let all = crates();
    let workspace: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
    let mut wrong = Vec::new();
    for c in &all {
        let Some(row) = rules.get(&c.name) else {
            continue;
        };
        for dep in deps(&c.manifest, "dependencies") {
            if !workspace.contains(&dep) {
                continue;
            }
            let lower = rules.get(dep).is_some_and(|d| d.layer < row.layer);
            if !lower {
                wrong.push(format!("{} (layer {}) depends on {dep}", c.name, row.layer));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "dependencies that do not point down: {wrong:?}"
    );
}

#[test]
fn only_the_allowed_crates_name_the_simulator() {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let rules = rules(&text);
    let mut wrong = Vec::new();
    for c in crates() {
        let Some(row) = rules.get(&c.name) else {
            continue;
        };
        let allowed = |dep: &str| row.may_name.iter().any(|m| m == dep);
        for table in ["dependencies", "dev-dependencies", "build-dependencies"] {
            for dep in deps(&c.manifest, table) {
                if RESTRICTED.iter().any(|(r, _)| *r == dep) && !allowed(dep) {
                    wrong.push(format!("{} has {dep} in [{table}]", c.name));
                }
            }
        }
        let mut files = Vec::new();
        sources(&c.dir, c.dir == repo(), &mut files);
        assert!(!files.is_empty(), "no sources found for {}", c.name);
        // This file names them to look for them (`file!()`, wherever the test lives).
        for file in files.into_iter().filter(|f| !f.ends_with(file!())) {
            let source = std::fs::read_to_string(&file).unwrap_or_default();
            for (dep, path) in RESTRICTED {
                let named = source.lines().any(|l| {
                    let code = l.split("//").next().unwrap_or_default();
                    code.contains(path)
                        || code
                            .trim_start()
                            .starts_with(&format!("use {}", path.trim_end_matches(':')))
                });
                if named && !allowed(dep) {
                    wrong.push(format!("{} names {dep} in {}", c.name, file.display()));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{wrong:?}");
}

/// The checks above can fail: a table that puts `control` above `runner`, or lets nobody name
/// rapier, is caught.
#[test]
fn the_rules_catch_a_violation() {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let swapped = text.replace("| `control` | 1 |", "| `control` | 2 |");
    let rules = rules(&swapped);
    assert_eq!(rules["control"].layer, 2);
    assert!(
        rules["runner"].layer <= rules["control"].layer,
        "runner -> control would point up"
    );
    let none = text.replace("| rapier3d, rapier3d-urdf, parry3d, urdf-rs |", "| |");
    assert!(rules_of(&none, "sim").is_empty());
}

/// Whether Rust `source` names the crate whose paths start with `path` (`parry3d::`), outside
/// comments.
fn names(source: &str, path: &str) -> bool {
    let bare = path.trim_end_matches(':');
    source.lines().any(|l| {
        let code = l.split("//").next().unwrap_or_default();
        code.contains(path)
            || code.trim_start().starts_with(&format!("use {bare}"))
            || code.contains(&format!("extern crate {bare}"))
    })
}

#[test]
fn naming_is_found_in_code_not_in_comments() {
    assert!(names("use parry3d::shape::Ball;", "parry3d::"));
    assert!(names(
        "let b = parry3d::shape::Ball::new(1.0);",
        "parry3d::"
    ));
    assert!(names("use parry3d as p;", "parry3d::"));
    assert!(!names("/// the parry3d:: query, wrapped", "parry3d::"));
    assert!(!names("let x = 1; // rapier3d::RigidBody", "rapier3d::"));
}

fn rules_of(text: &str, name: &str) -> Vec<String> {
    rules(text)
        .remove(name)
        .map(|r| r.may_name)
        .unwrap_or_default()
}
