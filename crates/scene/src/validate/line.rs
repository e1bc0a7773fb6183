//! The inspection line's checks: each conveyor's belt, each feeder against its conveyor and
//! the gripper, and each `inspect` mission against the feeders, the tables and the camera.
//! A conveyor's table keys are checked as a table's are; their problems are named under
//! `conveyors.NAME` ([`rename_conveyor_tables`]).

use super::ranges::Rule::{NonNegative, Positive, PositiveAtMost, Within};
use super::{rule, unknown};
use crate::{Conveyor, Feeder, Problem, Scene, keys, line};

/// The longest accepted `look_period_s`, s.
const MAX_LOOK_PERIOD_S: f64 = 10.0;

/// Every conveyor, feeder and inspection.
pub(super) fn check(scene: &Scene, out: &mut Vec<Problem>) {
    for (name, conveyor) in &scene.conveyors {
        let at = |key: &str| keys::join(&keys::join("conveyors", name), key);
        rule(
            out,
            at("speed_m_s"),
            conveyor.speed_m_s,
            PositiveAtMost(Conveyor::MAX_SPEED_M_S),
        );
        let [x, y] = conveyor.direction_xy;
        if !(x.is_finite() && y.is_finite()) || x.hypot(y) < 1e-9 {
            out.push(Problem::new(
                at("direction_xy"),
                format!("must be a finite, non-zero direction, got [{x}, {y}]"),
            ));
        }
    }
    for (name, feeder) in &scene.feeders {
        feeder_checks(scene, name, feeder, out);
    }
    for (m, mission) in scene.missions.iter().enumerate() {
        if let Some(inspect) = &mission.inspect {
            let path = keys::join(&keys::index("missions", m), "inspect");
            inspect_checks(scene, &path, inspect, out);
        }
    }
}

fn feeder_checks(scene: &Scene, name: &str, feeder: &Feeder, out: &mut Vec<Problem>) {
    let at = |key: &str| keys::join(&keys::join("feeders", name), key);
    rule(out, at("period_s"), feeder.period_s, Positive);
    rule(out, at("start_s"), feeder.start_s, NonNegative);
    rule(out, at("size_m"), feeder.size_m, Positive);
    rule(
        out,
        at("size_tolerance_m"),
        feeder.size_tolerance_m,
        NonNegative,
    );
    rule(
        out,
        at("defective_share"),
        feeder.defective_share,
        Within(0.0, 1.0),
    );
    rule(
        out,
        at("defective_size_m"),
        feeder.defective_size_m,
        NonNegative,
    );
    rule(out, at("mass_kg"), feeder.mass_kg, Positive);
    rule(out, at("friction"), feeder.friction, NonNegative);
    let words = std::iter::once((at("color"), &feeder.color)).chain(
        feeder
            .defective_colors
            .iter()
            .enumerate()
            .map(|(i, c)| (keys::index(&at("defective_colors"), i), c)),
    );
    for (path, word) in words {
        if !line::known_color(scene, word) {
            let known = crate::COLOR_WORDS.iter().map(|(w, _)| w.to_string());
            let known: Vec<String> = known
                .chain(scene.perception.classes.keys().cloned())
                .collect();
            out.push(Problem::new(path, unknown("colour", word, known.iter())));
        }
    }
    let d = feeder.defective_size_m;
    if d > 0.0 && (d - feeder.size_m).abs() <= feeder.size_tolerance_m {
        out.push(Problem::new(
            at("defective_size_m"),
            format!(
                "is within size_tolerance_m of size_m ({} of {}): such a piece is good",
                crate::read::number(feeder.size_tolerance_m),
                crate::read::number(feeder.size_m)
            ),
        ));
    }
    let width = scene.gripper.open_width_m;
    for (key, size) in [("size_m", feeder.size_m), ("defective_size_m", d)] {
        if size >= width {
            out.push(Problem::new(
                at(key),
                format!(
                    "{} m does not fit between the open fingers (gripper.open_width_m = {})",
                    crate::read::number(size),
                    crate::read::number(width)
                ),
            ));
        }
    }
    let Some(conveyor) = scene.conveyors.get(&feeder.conveyor) else {
        if !feeder.conveyor.is_empty() {
            out.push(Problem::new(
                at("conveyor"),
                unknown("conveyor", &feeder.conveyor, scene.conveyors.keys()),
            ));
        }
        return;
    };
    let half = feeder.size_m.max(d) / 2.0;
    let length = conveyor.length_m();
    if !(length.is_finite() && length > 0.0) {
        return; // the conveyor's own size is reported
    }
    if feeder.at_m.is_finite() && (feeder.at_m < half || feeder.at_m > length - half) {
        out.push(Problem::new(
            at("at_m"),
            format!(
                "must leave the piece on the belt: between {} and {} m, got {}",
                crate::read::number(half),
                crate::read::number(length - half),
                crate::read::number(feeder.at_m)
            ),
        ));
    } else {
        rule(out, at("at_m"), feeder.at_m, NonNegative);
    }
}

fn inspect_checks(scene: &Scene, path: &str, inspect: &crate::Inspect, out: &mut Vec<Problem>) {
    let at = |key: &str| keys::join(path, key);
    if !scene.perception.uses_camera() {
        out.push(Problem::new(
            path,
            "an inspection judges pieces from the camera: it needs [perception] source = \"camera\"",
        ));
    }
    for (key, table) in [
        ("good_table", &inspect.good_table),
        ("defective_table", &inspect.defective_table),
    ] {
        if table.is_empty() {
            continue;
        }
        if scene.conveyors.contains_key(table) {
            out.push(Problem::new(
                at(key),
                format!("names conveyor {}: pieces go to a table", keys::key(table)),
            ));
        } else if !scene.tables.contains_key(table) {
            let tables: Vec<&String> = scene
                .tables
                .keys()
                .filter(|t| !scene.conveyors.contains_key(*t))
                .collect();
            out.push(Problem::new(
                at(key),
                unknown("table", table, tables.into_iter()),
            ));
        }
    }
    rule(
        out,
        at("look_period_s"),
        inspect.look_period_s,
        PositiveAtMost(MAX_LOOK_PERIOD_S),
    );
    let Some(feeder) = scene.feeders.get(&inspect.feeder) else {
        if !inspect.feeder.is_empty() {
            out.push(Problem::new(
                at("feeder"),
                unknown("feeder", &inspect.feeder, scene.feeders.keys()),
            ));
        }
        return;
    };
    if let Some(conveyor) = scene.conveyors.get(&feeder.conveyor) {
        let half = crate::Inspect::ZONE_HALF_M;
        let length = conveyor.length_m();
        let z = inspect.pick_zone_m;
        let spot = feeder.at_m;
        let usable = length.is_finite()
            && length > 0.0
            && spot.is_finite()
            && (0.0..=length).contains(&spot);
        if usable && (!z.is_finite() || z < half || z > length - half - feeder.at_m) {
            out.push(Problem::new(
                at("pick_zone_m"),
                format!(
                    "must put the pick zone on the belt, downstream of the feeder: between {} and {} m, got {z}",
                    crate::read::number(half),
                    crate::read::number(length - half - feeder.at_m),
                ),
            ));
        }
    }
}

/// The problems found in a conveyor's table (`tables.NAME...`, where the scene keeps it)
/// renamed to the keys the file has: `conveyors.NAME...`.
pub(super) fn rename_conveyor_tables(scene: &Scene, out: &mut [Problem]) {
    for problem in out {
        for name in scene.conveyors.keys() {
            let table = keys::join("tables", name);
            let rest = problem.path.strip_prefix(&table);
            if let Some(rest) = rest.filter(|r| r.is_empty() || r.starts_with('.')) {
                problem.path = format!("{}{rest}", keys::join("conveyors", name));
            }
        }
    }
}
