//! The reference docs cover what the code has: every scene key (and every key of a random
//! scene's distribution) appears in `docs/scene.md`, every failure kind in `docs/report.md`.

use std::path::Path;

fn doc(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every leaf key of a TOML table, with the section it is in (`physics`, `tables.NAME`,
/// `missions.tasks`).
fn leaves(value: &toml::Value, section: &str, out: &mut Vec<(String, String)>) {
    if let toml::Value::Table(t) = value {
        {
            for (k, v) in t {
                match v {
                    toml::Value::Table(_) => {
                        let next = match section {
                            "tables" | "cubes" | "cameras" => format!("{section}.NAME"),
                            "" => k.clone(),
                            s => format!("{s}.{k}"),
                        };
                        leaves(v, &next, out);
                    }
                    toml::Value::Array(a) if a.iter().all(|x| x.is_table()) && !a.is_empty() => {
                        let next = if section.is_empty() {
                            k.clone()
                        } else {
                            format!("{section}.{k}")
                        };
                        for x in a {
                            leaves(x, &next, out);
                        }
                    }
                    _ => out.push((section.to_string(), k.clone())),
                }
            }
        }
    }
}

#[test]
fn every_scene_key_is_in_docs_scene_md() {
    let scene = scene::Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml"),
        &[],
    )
    .expect("the default scene loads");
    // The camera scene, with every perception key given, has the keys a scene without a
    // camera leaves out.
    let camera = scene::Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/camera.toml"),
        &["perception.classes={ red = [0.85, 0.1, 0.1] }".to_string()],
    )
    .expect("the camera scene loads");
    // The resolved scene has every key with its default; the task keys of both kinds of place.
    let mut text = scene.to_toml_string();
    text.push('\n');
    let camera_text = camera.to_toml_string();
    let camera_value: toml::Table = camera_text.parse().expect("the camera scene is TOML");
    let mut camera_keys = Vec::new();
    leaves(&toml::Value::Table(camera_value), "", &mut camera_keys);
    text.push_str("\n[[extra]]\n");
    let value = toml::Value::Table(
        text.parse::<toml::Table>()
            .expect("the resolved scene is TOML"),
    );
    let mut keys = Vec::new();
    leaves(&value, "", &mut keys);
    let camera_only: Vec<(String, String)> = camera_keys
        .into_iter()
        .filter(|k| !keys.contains(k))
        .collect();
    assert!(
        camera_only.iter().any(|(s, _)| s == "cameras.NAME"),
        "{camera_only:?}"
    );
    keys.extend(camera_only);
    let docs = doc("scene.md");
    let mut missing = Vec::new();
    for (section, key) in &keys {
        if section == "extra" {
            continue;
        }
        if !docs.contains(&format!("`{key}`")) && !docs.contains(&format!("`{section}.{key}`")) {
            missing.push(format!("{section}.{key}"));
        }
    }
    for key in [
        "cube",
        "table",
        "at_m",
        "on",
        "release_height_m",
        "offset_m",
        "name",
        "tasks",
        "rules",
        "color",
        "stack",
    ] {
        if !docs.contains(&format!("`{key}`")) {
            missing.push(format!("missions.tasks.{key}"));
        }
    }
    for section in [
        "physics",
        "robot",
        "gripper",
        "motion",
        "limits",
        "verdict",
        "perception",
        "perturb",
        "tables.NAME",
        "cubes.NAME",
        "cameras.NAME",
    ] {
        if !docs.contains(&format!("[{section}]")) && !docs.contains(&format!("`[{section}]`")) {
            missing.push(format!("section [{section}]"));
        }
    }
    assert!(keys.len() > 40, "only {} keys found", keys.len());
    assert!(missing.is_empty(), "docs/scene.md lacks: {missing:?}");
}

#[test]
fn every_random_spec_key_is_in_docs_scene_md() {
    let spec = scene::random::RandomSpec::default();
    let text = toml::to_string(&spec).expect("a spec is TOML");
    let value = toml::Value::Table(text.parse::<toml::Table>().expect("TOML"));
    let docs = doc("scene.md");
    let table = value.as_table().expect("a table");
    let missing: Vec<&String> = table
        .keys()
        .filter(|k| !docs.contains(&format!("`{k}`")))
        .collect();
    assert!(table.len() >= 10);
    assert!(
        missing.is_empty(),
        "docs/scene.md lacks random keys {missing:?}"
    );
}

#[test]
fn every_failure_kind_is_in_docs_report_md() {
    let docs = doc("report.md");
    let missing: Vec<&str> = runner::FailureKind::ALL
        .iter()
        .map(|k| k.as_str())
        .filter(|k| !docs.contains(&format!("`{k}`")))
        .collect();
    assert!(missing.is_empty(), "docs/report.md lacks {missing:?}");
}

/// A short run of `scenes/FILE` (each mission cut at 2 s) as JSON Lines.
fn short_recording(file: &str, sets: &[&str]) -> String {
    use viz::record::{DEFAULT_RATE_HZ, Recorder};
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(file);
    let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sets.push("limits.mission_timeout_s=2.0".into());
    let scene = scene::Scene::load(&path, &sets).expect("the scene loads");
    let mut recorder = Recorder::new(&scene, 0, DEFAULT_RATE_HZ);
    let report = cellrun::run_scene_observed(&scene, 0, &mut recorder).expect("it runs");
    let recording = recorder.finish(Some(&report));
    let mut bytes = Vec::new();
    recording.write_jsonl(&mut bytes).expect("written");
    String::from_utf8(bytes).expect("UTF-8")
}

/// Every field a recording writes (header, frame, each event type) is named in
/// `docs/recording.md`, in backticks.
#[test]
fn every_recording_field_is_in_docs_recording_md() {
    // A short run that fails (its mission time runs out): frames, phases, a plan and a
    // failure; and one of the camera scene: its captures.
    let one_task = "missions=[{ name = \"m\", tasks = [{ cube = \"red\", table = \"left\" }] }]";
    let text = short_recording("default.toml", &[one_task])
        + &short_recording(
            "camera.toml",
            &["missions=[{ name = \"m\", tasks = [{ cube = \"red1\", table = \"left\" }] }]"],
        );
    let docs = doc("recording.md");
    let mut types = std::collections::BTreeSet::new();
    let mut missing = std::collections::BTreeSet::new();
    for line in text.lines() {
        let value: serde_json::Value = serde_json::from_str(line).expect("JSON");
        let object = value.as_object().expect("an object");
        types.insert(object["type"].as_str().unwrap_or_default().to_string());
        let mut check = |key: &str| {
            if !docs.contains(&format!("`{key}`")) {
                missing.insert(key.to_string());
            }
        };
        for (key, v) in object {
            check(key);
            // One level down: shapes, bodies, cubes, missions, the plan.
            let nested: Vec<&serde_json::Value> = match v {
                serde_json::Value::Array(a) => a.iter().collect(),
                serde_json::Value::Object(_) => vec![v],
                _ => vec![],
            };
            for n in nested {
                if let Some(o) = n.as_object() {
                    o.keys().for_each(|k| check(k));
                }
            }
        }
    }
    for t in [
        "header", "frame", "mission", "phase", "plan", "failure", "capture",
    ] {
        assert!(types.contains(t), "the run wrote no `{t}` line: {types:?}");
    }
    assert!(
        missing.is_empty(),
        "docs/recording.md does not name {missing:?}"
    );
}
