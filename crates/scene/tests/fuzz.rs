//! Property tests: whatever the text and the overrides, loading never panics and gives either a
//! scene or an error that says something; a scene that loads survives its own round trip.
//!
//! Inputs: arbitrary bytes; TOML-like noise; `scenes/default.toml` cut short or with noise
//! spliced in; the default scene parsed, one random key deleted or its value replaced by a
//! random TOML value, plus a random `--set` of a random path; the default scene with up to
//! four such mutations at once; and random `--set`s alone. Every error line names the file and
//! is one line; a scene that loads also passes [`Scene::validate`]. The seed is fixed, so a
//! failure reproduces.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use proptest::collection::{btree_map, vec};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::RngSeed;
use scene::{Scene, SceneError};
use toml::Value;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5ce_e5ce),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn origin() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml")
}

fn default_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| std::fs::read_to_string(origin()).unwrap_or_default())
}

fn default_table() -> &'static toml::Table {
    static TABLE: OnceLock<toml::Table> = OnceLock::new();
    TABLE.get_or_init(|| default_text().parse().unwrap_or_default())
}

/// Points both URDFs at the stub, so that a mutated scene can load when the mutation is benign.
fn stub_sets() -> Vec<String> {
    let stub = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/stub.urdf")
        .display()
        .to_string();
    vec![
        format!("robot.urdf={stub:?}"),
        format!("gripper.urdf={stub:?}"),
    ]
}

/// The property every input must satisfy.
fn check(text: &str, overrides: &[String]) -> Result<(), TestCaseError> {
    match Scene::from_toml_str(text, &origin(), overrides) {
        Ok(scene) => {
            prop_assert!(
                scene.validate().is_ok(),
                "loaded but does not validate: {:?}",
                scene.validate()
            );
            let resolved = scene.to_toml_string();
            let again = Scene::from_toml_str(&resolved, &origin(), &[]);
            prop_assert!(
                again.is_ok(),
                "the resolved scene does not load:\n{resolved}\n{again:?}"
            );
            prop_assert_eq!(again.ok(), Some(scene));
        }
        Err(e) => {
            prop_assert!(!e.to_string().trim().is_empty());
            prop_assert!(!e.lines().is_empty());
            let file = origin().display().to_string();
            for line in e.lines() {
                prop_assert!(!line.trim().is_empty());
                prop_assert!(!line.contains('\n') && !line.contains('\r'), "{line:?}");
                prop_assert!(line.starts_with(&file), "{line:?} does not name the file");
            }
            if let SceneError::Problems { problems, .. } = &e {
                prop_assert!(!problems.is_empty());
                for p in problems {
                    prop_assert!(!p.message.is_empty(), "{p:?}");
                }
            }
        }
    }
    Ok(())
}

/// A key path into a TOML value.
#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every path in `table` (tables, arrays and leaves), depth first.
fn paths(table: &toml::Table) -> Vec<Vec<Seg>> {
    fn walk(value: &Value, here: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
        out.push(here.clone());
        match value {
            Value::Table(t) => {
                for (k, v) in t {
                    here.push(Seg::Key(k.clone()));
                    walk(v, here, out);
                    here.pop();
                }
            }
            Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    here.push(Seg::Index(i));
                    walk(v, here, out);
                    here.pop();
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(&Value::Table(table.clone()), &mut Vec::new(), &mut out);
    out.retain(|p| !p.is_empty());
    out
}

fn render_path(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if out.is_empty() => out.push_str(k),
            Seg::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The slot at `path`'s parent, and the last step.
fn parent_mut<'v>(root: &'v mut Value, path: &[Seg]) -> Option<(&'v mut Value, Seg)> {
    let (last, init) = path.split_last()?;
    let mut here = root;
    for seg in init {
        here = match (seg, here) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Seg::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some((here, last.clone()))
}

/// Deletes (`None`) or replaces the value at `path`.
fn mutate(table: &toml::Table, path: &[Seg], new: Option<Value>) -> toml::Table {
    let mut root = Value::Table(table.clone());
    if let Some((parent, last)) = parent_mut(&mut root, path) {
        match (parent, last, new) {
            (Value::Table(t), Seg::Key(k), None) => {
                t.remove(&k);
            }
            (Value::Table(t), Seg::Key(k), Some(v)) => {
                t.insert(k, v);
            }
            (Value::Array(a), Seg::Index(i), None) if i < a.len() => {
                a.remove(i);
            }
            (Value::Array(a), Seg::Index(i), Some(v)) if i < a.len() => a[i] = v,
            _ => {}
        }
    }
    match root {
        Value::Table(t) => t,
        _ => table.clone(),
    }
}

/// A value as TOML text (inline), for `--set`.
fn render_value(value: &Value) -> String {
    match value {
        Value::String(s) => format!("\"{s}\""),
        Value::Integer(i) => i.to_string(),
        Value::Float(x) if x.is_nan() => "nan".to_string(),
        Value::Float(x) if x.is_infinite() => if *x > 0.0 { "inf" } else { "-inf" }.to_string(),
        Value::Float(x) => format!("{x:?}"),
        Value::Boolean(b) => b.to_string(),
        Value::Datetime(d) => d.to_string(),
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(render_value).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", render_value(v)))
                .collect();
            format!("{{{}}}", items.join(", "))
        }
    }
}

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        -2.0..2.0f64,
        any::<f64>(),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(0.725),
        // Beyond, near and below what the simulator's f32 holds.
        Just(1e39),
        Just(-1e30),
        Just(1e-300),
        Just(1e-50),
    ]
}

fn toml_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        any::<i64>().prop_map(Value::Integer),
        (-3i64..3).prop_map(Value::Integer),
        float().prop_map(Value::Float),
        "[a-z_ ]{0,10}".prop_map(Value::String),
        prop_oneof![
            Just("red"),
            Just("blue"),
            Just("left"),
            Just("front"),
            Just("")
        ]
        .prop_map(|s| Value::String(s.to_string())),
        any::<bool>().prop_map(Value::Boolean),
    ];
    leaf.prop_recursive(3, 24, 6, |inner| {
        prop_oneof![
            vec(inner.clone(), 0..7).prop_map(Value::Array),
            vec(float(), 0..7)
                .prop_map(|xs| Value::Array(xs.into_iter().map(Value::Float).collect())),
            btree_map(
                prop_oneof![
                    "[a-z_]{1,8}",
                    Just("cube".to_string()),
                    Just("table".to_string()),
                    Just("on".to_string()),
                    Just("position_m".to_string())
                ],
                inner,
                0..4
            )
            .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

/// A `--set` path: one from the default scene, or made up.
fn set_path() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<Index>().prop_map(|i| {
            let all = paths(default_table());
            if all.is_empty() {
                "gripper.force_n".to_string()
            } else {
                render_path(&all[i.index(all.len())])
            }
        }),
        "[a-z_]{1,8}(\\.[a-z_]{1,8}){0,3}",
        "[a-z_.\\[\\]0-9\" ]{0,16}",
    ]
}

/// A `--set` argument: a path and a value, well formed or not.
fn set_arg() -> impl Strategy<Value = String> {
    prop_oneof![
        (set_path(), toml_value()).prop_map(|(p, v)| format!("{p}={}", render_value(&v))),
        (set_path(), "[\\[\\]{}=.,\"a-z0-9 -]{0,16}").prop_map(|(p, v)| format!("{p}={v}")),
        "[a-z.=\\[\\]0-9\" ]{0,24}",
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in vec(any::<u8>(), 0..600)) {
        check(&String::from_utf8_lossy(&bytes), &[])?;
    }

    #[test]
    fn toml_like_noise_never_panics(text in "([\\[\\]{}=.,\"'#a-z_0-9 +-]|\n){0,300}") {
        check(&text, &[])?;
    }

    #[test]
    fn a_default_scene_cut_short_or_spliced_never_panics(
        at in any::<Index>(),
        noise in "([\\[\\]{}=.,\"#a-z_0-9 -]|\n){0,40}",
        cut in any::<bool>(),
    ) {
        let text = default_text();
        let chars: Vec<char> = text.chars().collect();
        let i = at.index(chars.len() + 1);
        let head: String = chars[..i].iter().collect();
        let tail: String = chars[i..].iter().collect();
        let mutated = if cut { head } else { format!("{head}{noise}{tail}") };
        check(&mutated, &stub_sets())?;
    }

    #[test]
    fn a_mutated_default_scene_never_panics(
        which in any::<Index>(),
        replacement in proptest::option::of(toml_value()),
        set in proptest::option::of(set_arg()),
    ) {
        let base = default_table();
        let all = paths(base);
        prop_assume!(!all.is_empty());
        let path = &all[which.index(all.len())];
        let mutated = mutate(base, path, replacement);
        // A value the TOML writer refuses is not a scene anyone can write; skip it.
        let Ok(text) = toml::to_string(&mutated) else {
            return Ok(());
        };
        let mut sets = stub_sets();
        sets.extend(set);
        check(&text, &sets)?;
    }

    #[test]
    fn a_default_scene_mutated_in_several_places_never_panics(
        edits in vec((any::<Index>(), proptest::option::of(toml_value())), 1..5),
        sets in vec(set_arg(), 0..3),
    ) {
        let mut mutated = default_table().clone();
        for (which, replacement) in edits {
            let all = paths(&mutated);
            if all.is_empty() {
                break;
            }
            let path = all[which.index(all.len())].clone();
            mutated = mutate(&mutated, &path, replacement);
        }
        let Ok(text) = toml::to_string(&mutated) else {
            return Ok(());
        };
        let mut all_sets = stub_sets();
        all_sets.extend(sets);
        check(&text, &all_sets)?;
    }

    #[test]
    fn random_overrides_of_the_default_scene_never_panic(sets in vec(set_arg(), 0..4)) {
        let mut all = stub_sets();
        all.extend(sets);
        check(default_text(), &all)?;
    }
}

#[test]
fn the_default_scene_with_stub_urdfs_passes_the_property() -> Result<(), TestCaseError> {
    // The unmutated base must load, or the mutation tests only ever exercise errors.
    let scene = Scene::from_toml_str(default_text(), &origin(), &stub_sets());
    prop_assert!(scene.is_ok(), "{scene:?}");
    check(default_text(), &stub_sets())
}
