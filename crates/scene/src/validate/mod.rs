//! Range checks on every number (`ranges`) and the semantic checks on the cell: the layout
//! (tables, cubes, robot base), the missions' references and the URDF files.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::keys;
use crate::read::{Broken, number};
use crate::{Cube, Place, Problem, Scene, Table};

mod line;
mod ranges;
mod vision;

use ranges::ranges;
pub use ranges::{
    MAX_CONTACT_DAMPING_RATIO, MAX_CONTACT_FREQUENCY_HZ, MAX_DRIVE_INERTIA_KG, MAX_DT_S,
    MAX_GRAVITY_M_S2, MAX_GRIP_FORCE_N, MAX_JOINT_GAIN, MAX_PREDICTION_DISTANCE_M,
    MAX_TCP_OFFSET_M, MAX_TIMEOUT_S, MIN_DT_S,
};
pub(crate) use ranges::{Rule, rule};
pub use vision::{MAX_CAMERA_RATE_HZ, MAX_DEPTH_NOISE_M, MAX_DEPTH_RANGE_M, MAX_RESOLUTION_PX};

/// How far a cube's bottom may be from the table top under it (either way), and the robot
/// base from its table's top: 1 mm.
pub const REST_TOLERANCE_M: f64 = 0.001;

/// Penetration below which two boxes count as touching rather than overlapping: 1 µm.
/// (Cubes placed edge to edge, or tables side by side, touch.)
pub const OVERLAP_EPSILON_M: f64 = 1e-6;

/// All range and semantic checks. Parts listed in `broken` are skipped where their placeholder
/// values would only cause follow-on problems.
pub(crate) fn check(scene: &Scene, broken: &Broken, out: &mut Vec<Problem>) {
    let before = out.len();
    ranges(scene, out);
    vision::check(scene, out);
    line::check(scene, out);
    layout(scene, broken, out);
    missions(scene, broken, out);
    line::rename_conveyor_tables(scene, &mut out[before..]);
}

/// Each URDF named by the scene must be an existing file. A problem of its own, so that a
/// scene can be seen to be otherwise valid before its assets exist.
pub(crate) fn check_files(scene: &Scene, broken: &Broken, out: &mut Vec<Problem>) {
    let files = [
        ("robot.urdf", &scene.robot.urdf, broken.robot),
        ("gripper.urdf", &scene.gripper.urdf, broken.gripper),
    ];
    for (path, file, section_broken) in files {
        if file.as_os_str().is_empty() && section_broken {
            continue; // missing or mistyped, already reported
        }
        if let Some(message) = file_problem(file) {
            out.push(Problem::new(path, message));
        }
    }
}

fn file_problem(file: &Path) -> Option<String> {
    if file.is_file() {
        None
    } else if file.exists() {
        Some(format!("not a file: {}", file.display()))
    } else {
        Some(format!("file not found: {}", file.display()))
    }
}

/// A rectangle in the xy plane: centre, half extents along its own axes, rotation about z.
#[derive(Debug, Clone, Copy)]
struct Footprint {
    center: [f64; 2],
    half: [f64; 2],
    yaw: f64,
}

impl Footprint {
    fn of_table(table: &Table) -> Self {
        Self {
            center: table.center_m,
            half: [table.size_m[0] / 2.0, table.size_m[1] / 2.0],
            yaw: 0.0,
        }
    }

    fn of_cube(cube: &Cube) -> Self {
        Self {
            center: [cube.position_m[0], cube.position_m[1]],
            half: [cube.size_m / 2.0; 2],
            yaw: cube.yaw_rad,
        }
    }

    /// The rectangle's own unit axes in the world.
    fn axes(&self) -> [[f64; 2]; 2] {
        let (s, c) = self.yaw.sin_cos();
        [[c, s], [-s, c]]
    }

    /// Half the rectangle's extent along unit vector `u`.
    fn radius_along(&self, u: [f64; 2]) -> f64 {
        let [a0, a1] = self.axes();
        self.half[0] * dot(a0, u).abs() + self.half[1] * dot(a1, u).abs()
    }

    /// Whether `point` lies within the rectangle grown by `margin` on every side.
    fn contains(&self, point: [f64; 2], margin: f64) -> bool {
        let d = [point[0] - self.center[0], point[1] - self.center[1]];
        let [a0, a1] = self.axes();
        dot(d, a0).abs() <= self.half[0] + margin && dot(d, a1).abs() <= self.half[1] + margin
    }
}

/// A computed length for a message, rounded to the micrometre (0.71, not 0.7099999999999999).
fn metres(x: f64) -> String {
    number((x * 1e6).round() / 1e6)
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// How deep two rectangles overlap (separating-axis test, exact for any yaw): the smallest
/// overlap of their projections; zero or negative means they are apart or only touch.
fn overlap_depth(a: &Footprint, b: &Footprint) -> f64 {
    let d = [b.center[0] - a.center[0], b.center[1] - a.center[1]];
    let [a0, a1] = a.axes();
    let [b0, b1] = b.axes();
    [a0, a1, b0, b1]
        .into_iter()
        .map(|u| a.radius_along(u) + b.radius_along(u) - dot(d, u).abs())
        .fold(f64::INFINITY, f64::min)
}

/// The vertical extent of a cube, bottom to top.
fn cube_z(cube: &Cube) -> (f64, f64) {
    let half = cube.size_m / 2.0;
    (cube.position_m[2] - half, cube.position_m[2] + half)
}

fn layout(scene: &Scene, broken: &Broken, out: &mut Vec<Problem>) {
    let tables: Vec<(&String, &Table)> = scene
        .tables
        .iter()
        .filter(|(name, t)| !broken.tables.contains(*name) && table_has_shape(t))
        .collect();

    // Tables do not overlap each other (they may touch).
    for (i, (name_a, a)) in tables.iter().enumerate() {
        for (name_b, b) in tables.iter().skip(i + 1) {
            let depth = overlap_depth(&Footprint::of_table(a), &Footprint::of_table(b));
            if depth > OVERLAP_EPSILON_M {
                out.push(Problem::new(
                    keys::join("tables", name_a),
                    format!(
                        "overlaps table {} by {} m",
                        keys::key(name_b),
                        metres(depth)
                    ),
                ));
            }
        }
    }

    // The robot stands on a table top.
    if !broken.robot {
        robot_base(scene, &tables, out);
    }

    // Each cube rests on one table top (or on a cube that does) and is inside no table and no
    // other cube.
    let cubes: Vec<(&String, &Cube)> = scene
        .cubes
        .iter()
        .filter(|(name, c)| !broken.cubes.contains(*name) && c.size_m > 0.0)
        .collect();
    for (name, cube) in &cubes {
        cube_on_table(name, cube, &tables, &cubes, out);
    }
    for (i, (name_a, a)) in cubes.iter().enumerate() {
        for (name_b, b) in cubes.iter().skip(i + 1) {
            let xy = overlap_depth(&Footprint::of_cube(a), &Footprint::of_cube(b));
            let (a_bottom, a_top) = cube_z(a);
            let (b_bottom, b_top) = cube_z(b);
            let z = a_top.min(b_top) - a_bottom.max(b_bottom);
            // One resting on the other may sink into it as far as a cube into a table.
            let stacked = (a_bottom - b_top).abs() <= REST_TOLERANCE_M
                || (b_bottom - a_top).abs() <= REST_TOLERANCE_M;
            let limit = if stacked {
                REST_TOLERANCE_M
            } else {
                OVERLAP_EPSILON_M
            };
            if xy > OVERLAP_EPSILON_M && z > limit {
                out.push(Problem::new(
                    keys::join(&keys::join("cubes", name_a), "position_m"),
                    format!(
                        "overlaps cube {} (by {} m in x/y and {} m in z)",
                        keys::key(name_b),
                        metres(xy),
                        metres(z)
                    ),
                ));
            }
        }
    }
}

/// Whether a table's top and size are usable for layout checks (else already reported).
fn table_has_shape(table: &Table) -> bool {
    table.top_z_m > 0.0 && table.size_m.iter().all(|s| *s > 0.0)
}

/// Whether `point` is on `table`'s top: over it, and within [`REST_TOLERANCE_M`] of its height.
fn stands_on(point: [f64; 3], table: &Table) -> bool {
    let [x, y, z] = point;
    Footprint::of_table(table).contains([x, y], 0.0)
        && (z - table.top_z_m).abs() <= REST_TOLERANCE_M
}

/// The table the robot base stands on, as the layout check finds it.
pub(crate) fn robot_table(scene: &Scene) -> Option<&str> {
    let base = scene.robot.base_position_m;
    scene
        .tables
        .iter()
        .find(|(_, t)| stands_on(base, t))
        .map(|(name, _)| name.as_str())
}

fn robot_base(scene: &Scene, tables: &[(&String, &Table)], out: &mut Vec<Problem>) {
    let [x, y, z] = scene.robot.base_position_m;
    if tables.iter().any(|(_, t)| stands_on([x, y, z], t)) {
        return;
    }
    let under: Vec<&(&String, &Table)> = tables
        .iter()
        .filter(|(_, t)| Footprint::of_table(t).contains([x, y], 0.0))
        .collect();
    let message = match under.first() {
        Some((name, t)) => format!(
            "z = {} is not on the top of table {} (top_z_m = {}, tolerance {} m)",
            number(z),
            keys::key(name),
            number(t.top_z_m),
            number(REST_TOLERANCE_M)
        ),
        None => format!(
            "({}, {}) is over no table: the robot must stand on a table top",
            number(x),
            number(y)
        ),
    };
    out.push(Problem::new("robot.base_position_m", message));
}

/// Whether `cube` stands on one of `cubes`: its bottom on that cube's top (within
/// [`REST_TOLERANCE_M`]) and its centre over that top, as a stack starts.
fn on_a_cube(cube: &Cube, cubes: &[(&String, &Cube)]) -> bool {
    let (bottom, _) = cube_z(cube);
    let centre = Footprint::of_cube(cube).center;
    cubes.iter().any(|(_, under)| {
        let (_, top) = cube_z(under);
        (bottom - top).abs() <= REST_TOLERANCE_M && Footprint::of_cube(under).contains(centre, 0.0)
    })
}

fn cube_on_table(
    name: &str,
    cube: &Cube,
    tables: &[(&String, &Table)],
    cubes: &[(&String, &Cube)],
    out: &mut Vec<Problem>,
) {
    let path = keys::join(&keys::join("cubes", name), "position_m");
    let footprint = Footprint::of_cube(cube);
    let (bottom, _) = cube_z(cube);
    let centre = footprint.center;
    let stacked = on_a_cube(cube, cubes);

    // The supporting table: the one under the cube's centre whose top is nearest its bottom.
    let support = tables
        .iter()
        .filter(|(_, t)| Footprint::of_table(t).contains(centre, 0.0))
        .min_by(|(_, a), (_, b)| {
            let da = (bottom - a.top_z_m).abs();
            let db = (bottom - b.top_z_m).abs();
            da.total_cmp(&db)
        });

    match support {
        Some((table_name, table)) => {
            let gap = bottom - table.top_z_m;
            if gap.abs() > REST_TOLERANCE_M && !(stacked && gap > 0.0) {
                let (how, dist) = if gap > 0.0 {
                    ("above", gap)
                } else {
                    ("below", -gap)
                };
                out.push(Problem::new(
                    path.clone(),
                    format!(
                        "the cube's bottom (z = {}) is {} m {how} the top of table {} \
                         (top_z_m = {}): cubes must start resting on a table or on a cube \
                         (tolerance {} m)",
                        metres(bottom),
                        metres(dist),
                        keys::key(table_name),
                        number(table.top_z_m),
                        number(REST_TOLERANCE_M)
                    ),
                ));
            }
        }
        None => out.push(Problem::new(
            path.clone(),
            format!(
                "the cube's centre ({}, {}) is over no table: cubes must start resting on a table",
                metres(centre[0]),
                metres(centre[1])
            ),
        )),
    }

    // Any other table it cuts into (a cube hanging over the edge of a taller neighbour).
    for (table_name, table) in tables {
        if support.is_some_and(|(s, _)| s == table_name) {
            continue;
        }
        let depth = overlap_depth(&footprint, &Footprint::of_table(table));
        if depth > OVERLAP_EPSILON_M && bottom < table.top_z_m - REST_TOLERANCE_M {
            out.push(Problem::new(
                path.clone(),
                format!("the cube is inside table {}", keys::key(table_name)),
            ));
        }
    }
}

fn missions(scene: &Scene, broken: &Broken, out: &mut Vec<Problem>) {
    let mut names: BTreeMap<&str, usize> = BTreeMap::new();
    let mut too_wide: BTreeSet<&str> = BTreeSet::new();
    for (m, mission) in scene.missions.iter().enumerate() {
        let mission_path = keys::index("missions", m);
        if !mission.name.is_empty() {
            if let Some(first) = names.get(mission.name.as_str()) {
                out.push(Problem::new(
                    keys::join(&mission_path, "name"),
                    format!(
                        "duplicate mission name {:?} (also missions[{first}])",
                        mission.name
                    ),
                ));
            } else {
                names.insert(&mission.name, m);
            }
        }
        for (t, task) in mission.tasks.iter().enumerate() {
            if broken.tasks.contains(&(m, t)) {
                continue;
            }
            let path = keys::index(&keys::join(&mission_path, "tasks"), t);
            let cube = scene.cubes.get(&task.cube);
            if cube.is_none() {
                out.push(Problem::new(
                    keys::join(&path, "cube"),
                    unknown("cube", &task.cube, scene.cubes.keys()),
                ));
            }
            match &task.place {
                Place::Table { table, at_m } => match scene.tables.get(table) {
                    None => out.push(Problem::new(
                        keys::join(&path, "table"),
                        unknown("table", table, scene.tables.keys()),
                    )),
                    Some(t) => {
                        let usable =
                            |c: &&Cube| !broken.cubes.contains(&task.cube) && c.size_m > 0.0;
                        if let Some(cube) = cube.filter(usable).filter(|_| table_has_shape(t)) {
                            fits_on_table(&path, &task.cube, cube, table, t, *at_m, out);
                        }
                    }
                },
                Place::OnCube { on } => {
                    if !scene.cubes.contains_key(on) {
                        out.push(Problem::new(
                            keys::join(&path, "on"),
                            unknown("cube", on, scene.cubes.keys()),
                        ));
                    } else if on == &task.cube {
                        out.push(Problem::new(
                            keys::join(&path, "on"),
                            format!("cube {} cannot be placed on itself", keys::key(on)),
                        ));
                    }
                }
            }
            if let Some(cube) = cube {
                let width = scene.gripper.open_width_m;
                if cube.size_m >= width && too_wide.insert(&task.cube) {
                    out.push(Problem::new(
                        keys::join(&keys::join("cubes", &task.cube), "size_m"),
                        format!(
                            "{} m does not fit between the open fingers \
                             (gripper.open_width_m = {}), and a task moves this cube",
                            number(cube.size_m),
                            number(width)
                        ),
                    ));
                }
            }
        }
    }
}

/// The whole cube, centred at `at_m` from the table's centre, fits on the table top
/// (whatever yaw it is placed at).
fn fits_on_table(
    path: &str,
    cube_name: &str,
    cube: &Cube,
    table_name: &str,
    table: &Table,
    at_m: [f64; 2],
    out: &mut Vec<Problem>,
) {
    let reach = cube.size_m * std::f64::consts::FRAC_1_SQRT_2; // circumscribed half-width
    let fits = at_m
        .iter()
        .zip(table.size_m)
        .all(|(a, s)| a.abs() + reach <= s / 2.0 + REST_TOLERANCE_M);
    if !fits {
        out.push(Problem::new(
            keys::join(path, "at_m"),
            format!(
                "[{}, {}] puts cube {} ({} m) partly off table {} ({} x {} m)",
                number(at_m[0]),
                number(at_m[1]),
                keys::key(cube_name),
                number(cube.size_m),
                keys::key(table_name),
                number(table.size_m[0]),
                number(table.size_m[1])
            ),
        ));
    }
}

fn unknown<'a>(what: &str, name: &str, known: impl Iterator<Item = &'a String>) -> String {
    let known: Vec<String> = known.map(|k| keys::key(k)).collect();
    format!(
        "unknown {what} {:?} (the scene has: {})",
        name,
        if known.is_empty() {
            "none".to_string()
        } else {
            known.join(", ")
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_at(x: f64, y: f64, yaw: f64) -> Footprint {
        Footprint {
            center: [x, y],
            half: [0.025, 0.025],
            yaw,
        }
    }

    #[test]
    fn separating_axis_test_handles_yaw() {
        let a = cube_at(0.0, 0.0, 0.0);
        // Side by side, touching: not overlapping.
        assert!(overlap_depth(&a, &cube_at(0.05, 0.0, 0.0)) <= OVERLAP_EPSILON_M);
        // 1 cm apart but one turned 45 deg: its corner reaches 0.0354 m, so they overlap.
        let turned = cube_at(0.055, 0.0, std::f64::consts::FRAC_PI_4);
        assert!(overlap_depth(&a, &turned) > OVERLAP_EPSILON_M);
        // Diagonal neighbours that an axis-aligned bounding-box test would call overlapping.
        let b = cube_at(0.06, 0.06, std::f64::consts::FRAC_PI_4);
        let c = cube_at(0.0, 0.0, std::f64::consts::FRAC_PI_4);
        assert!(overlap_depth(&b, &c) <= OVERLAP_EPSILON_M);
    }

    #[test]
    fn footprint_contains_respects_yaw() {
        let f = Footprint {
            center: [1.0, 0.0],
            half: [0.2, 0.05],
            yaw: std::f64::consts::FRAC_PI_2,
        };
        assert!(f.contains([1.0, 0.19], 0.0));
        assert!(!f.contains([1.19, 0.0], 0.0));
    }
}
