//! The cameras and what perception is told to look through: each camera's numbers against
//! their rules, a fixed camera outside every table, and `[perception]`'s source, camera and
//! colour classes.

use super::ranges::Rule::{Between, NonNegativeAtMost, PositiveAtMost, Within};
use super::{rule, unknown};
use crate::keys;
use crate::{Problem, Scene};

/// The largest image side accepted, 4096 pixels.
pub const MAX_RESOLUTION_PX: u32 = 4096;
/// The largest depth noise accepted, 0.1 m.
pub const MAX_DEPTH_NOISE_M: f64 = 0.1;
/// The farthest depth range accepted, 100 m.
pub const MAX_DEPTH_RANGE_M: f64 = 100.0;
/// The highest capture rate accepted, 100 Hz of simulated time.
pub const MAX_CAMERA_RATE_HZ: f64 = 100.0;

/// Every camera, then `[perception]`.
pub(super) fn check(scene: &Scene, out: &mut Vec<Problem>) {
    for (name, camera) in &scene.cameras {
        let path = keys::join("cameras", name);
        let at = |key: &str| keys::join(&path, key);
        if !matches!(camera.mount.as_str(), "fixed" | "wrist") {
            out.push(Problem::new(
                at("mount"),
                format!("must be \"fixed\" or \"wrist\", got {:?}", camera.mount),
            ));
        }
        for (i, px) in camera.resolution_px.iter().enumerate() {
            if *px == 0 || *px > MAX_RESOLUTION_PX {
                out.push(Problem::new(
                    keys::index(&at("resolution_px"), i),
                    format!("must be between 1 and {MAX_RESOLUTION_PX}, got {px}"),
                ));
            }
        }
        rule(out, at("fov_deg"), camera.fov_deg, Between(1.0, 170.0));
        let noise = camera.depth_noise_m;
        rule(
            out,
            at("depth_noise_m"),
            noise,
            NonNegativeAtMost(MAX_DEPTH_NOISE_M),
        );
        let [near, far] = camera.depth_range_m;
        rule(
            out,
            keys::index(&at("depth_range_m"), 0),
            near,
            PositiveAtMost(MAX_DEPTH_RANGE_M),
        );
        rule(
            out,
            keys::index(&at("depth_range_m"), 1),
            far,
            PositiveAtMost(MAX_DEPTH_RANGE_M),
        );
        if near >= far {
            out.push(Problem::new(
                at("depth_range_m"),
                format!("the near limit must be below the far one, got [{near}, {far}]"),
            ));
        }
        rule(
            out,
            at("rate_hz"),
            camera.rate_hz,
            Within(0.0, MAX_CAMERA_RATE_HZ),
        );
        for (i, angle) in camera.rpy_rad.iter().enumerate() {
            if !angle.is_finite() {
                out.push(Problem::new(
                    keys::index(&at("rpy_rad"), i),
                    format!("must be a finite number, got {angle}"),
                ));
            }
        }
        if camera.mount == "fixed" {
            fixed_pose(scene, &path, camera, out);
        }
    }
    perception(scene, out);
    rules(scene, out);
}

/// Every rule names a colour class and a table of the scene.
fn rules(scene: &Scene, out: &mut Vec<Problem>) {
    let classes: Vec<String> = scene.color_classes().into_iter().map(|(n, _)| n).collect();
    for (m, mission) in scene.missions.iter().enumerate() {
        for (r, rule) in mission.rules.iter().enumerate() {
            let path = keys::index(&keys::join(&keys::index("missions", m), "rules"), r);
            if !rule.color.is_empty() && !classes.contains(&rule.color) {
                out.push(Problem::new(
                    keys::join(&path, "color"),
                    unknown("colour class", &rule.color, classes.iter()),
                ));
            }
            if !rule.table.is_empty() && !scene.tables.contains_key(&rule.table) {
                out.push(Problem::new(
                    keys::join(&path, "table"),
                    unknown("table", &rule.table, scene.tables.keys()),
                ));
            }
        }
    }
}

/// A fixed camera stands outside every table and looks somewhere.
fn fixed_pose(scene: &Scene, path: &str, camera: &crate::Camera, out: &mut Vec<Problem>) {
    let [x, y, z] = camera.position_m;
    for (table, t) in &scene.tables {
        let inside = (x - t.center_m[0]).abs() < t.size_m[0] / 2.0
            && (y - t.center_m[1]).abs() < t.size_m[1] / 2.0
            && z < t.top_z_m;
        if inside {
            out.push(Problem::new(
                keys::join(path, "position_m"),
                format!("is inside table {table} (its top is at {} m)", t.top_z_m),
            ));
        }
    }
    let d: f64 = (0..3)
        .map(|i| (camera.look_at_m[i] - camera.position_m[i]).powi(2))
        .sum();
    if d.sqrt() < 1e-3 {
        out.push(Problem::new(
            keys::join(path, "look_at_m"),
            "must be at least 1 mm from position_m",
        ));
    }
}

fn perception(scene: &Scene, out: &mut Vec<Problem>) {
    let p = &scene.perception;
    match p.source.as_str() {
        "truth" => {}
        "camera" => {
            if scene.cameras.is_empty() {
                out.push(Problem::new(
                    "perception.source",
                    "is \"camera\" but the scene has no [cameras.NAME]",
                ));
            } else if p.camera.is_empty() && scene.cameras.len() > 1 {
                out.push(Problem::new(
                    "perception.camera",
                    "the scene has several cameras: name the one perception looks through",
                ));
            }
            if p.position_noise_m > 0.0 || p.yaw_noise_rad > 0.0 {
                out.push(Problem::new(
                    "perception.position_noise_m",
                    "noise on the truth only applies to source = \"truth\"; a camera's noise is its depth_noise_m",
                ));
            }
        }
        other => out.push(Problem::new(
            "perception.source",
            format!("must be \"truth\" or \"camera\", got {other:?}"),
        )),
    }
    if !p.camera.is_empty() && !scene.cameras.contains_key(&p.camera) {
        out.push(Problem::new(
            "perception.camera",
            unknown("camera", &p.camera, scene.cameras.keys()),
        ));
    }
    for (name, rgb) in &p.classes {
        let path = keys::join("perception.classes", name);
        for (i, c) in rgb.iter().enumerate() {
            rule(out, keys::index(&path, i), *c, Within(0.0, 1.0));
        }
    }
}
