//! Every rule of the `scene::random` module doc, re-checked on a generated scene with this
//! test's own bookkeeping: the cell, the start layout, the mission replayed task by task, the
//! grip and the budgets.

use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::FRAC_1_SQRT_2;

use scene::random::RandomSpec;
use scene::{MAX_GRIP_FORCE_N, MAX_TIMEOUT_S, Mission, Place, Scene, Task};

/// Rounding slack when re-checking the geometry here with the platform's trigonometry.
const GEOMETRY_TOLERANCE_M: f64 = 1e-9;

/// Rounding slack on the re-computed grip.
const FORCE_TOLERANCE_N: f64 = 1e-9;

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// What one scene showed, for the coverage test.
#[derive(Debug, Default)]
pub struct Seen {
    pub cube_count: usize,
    pub task_count: usize,
    /// The tallest pile at any moment of the mission, in cubes.
    pub tallest: usize,
    pub on_cube: usize,
    pub on_table: usize,
    /// Table places within `spacing_m` of the cube's own previous spot (free once picked).
    pub near_own_spot: usize,
    pub start_tables: BTreeSet<String>,
    pub target_tables: BTreeSet<String>,
    pub yaws: Vec<f64>,
    pub edges: Vec<f64>,
    pub masses: Vec<f64>,
    pub force_n: f64,
}

/// Where a cube rests during the replay.
#[derive(Debug, Clone, PartialEq)]
enum Rest {
    Table { xy: [f64; 2] },
    On(String),
}

/// Re-checks every rule of the module doc on `scene`, replaying its mission.
pub fn check_rules(base: &Scene, spec: &RandomSpec, scene: &Scene) -> Result<Seen, String> {
    let rules = Rules {
        base,
        spec,
        scene,
        work: base
            .tables
            .iter()
            .filter(|(name, _)| name.as_str() != "center")
            .collect(),
        axis: [base.robot.base_position_m[0], base.robot.base_position_m[1]],
    };
    let mut seen = Seen {
        cube_count: scene.cubes.len(),
        force_n: scene.gripper.force_n,
        ..Seen::default()
    };
    rules.cell()?;
    let mut rest = rules.start_layout(&mut seen)?;
    let (mission, heaviest_moved) = rules.replay(&mut rest, &mut seen)?;
    rules.grip_and_budgets(mission, heaviest_moved)?;
    Ok(seen)
}

/// One scene checked against its base and its spec.
struct Rules<'a> {
    base: &'a Scene,
    spec: &'a RandomSpec,
    scene: &'a Scene,
    /// The tables cubes may start and end on.
    work: BTreeMap<&'a String, &'a scene::Table>,
    /// The robot's base axis (xy).
    axis: [f64; 2],
}

/// How many cubes high the pile under (and with) `name` is.
fn height(rest: &BTreeMap<String, Rest>, name: &str) -> usize {
    let mut h = 1;
    let mut at = name.to_string();
    while let Some(Rest::On(below)) = rest.get(&at) {
        h += 1;
        at = below.clone();
    }
    h
}

/// Nothing rests on `name`.
fn is_clear(rest: &BTreeMap<String, Rest>, name: &str) -> bool {
    !rest.values().any(|r| *r == Rest::On(name.to_string()))
}

impl Rules<'_> {
    fn in_band(&self, xy: [f64; 2]) -> bool {
        let r = distance(xy, self.axis);
        r >= self.spec.radius_m[0] - GEOMETRY_TOLERANCE_M
            && r <= self.spec.radius_m[1] + GEOMETRY_TOLERANCE_M
    }

    /// The cell is the base's; the cubes are `c1`.. with distinct colours.
    fn cell(&self) -> Result<(), String> {
        let (base, scene) = (self.base, self.scene);
        if scene.tables != base.tables || scene.robot != base.robot || scene.physics != base.physics
        {
            return Err("the cell changed".into());
        }
        let expected: Vec<String> = (1..=scene.cubes.len()).map(|i| format!("c{i}")).collect();
        let names: BTreeSet<&String> = scene.cubes.keys().collect();
        if names != expected.iter().collect() {
            return Err(format!("cube names {names:?}"));
        }
        let colours: BTreeSet<String> = scene
            .cubes
            .values()
            .map(|c| format!("{:?}", c.color_rgb))
            .collect();
        if colours.len() != scene.cubes.len() {
            return Err("two cubes share a colour".into());
        }
        Ok(())
    }

    /// Every cube starts in range, on a work table with the margin, in the radius band and
    /// apart from the others.
    fn start_layout(&self, seen: &mut Seen) -> Result<BTreeMap<String, Rest>, String> {
        let spec = self.spec;
        let mut rest: BTreeMap<String, Rest> = BTreeMap::new();
        for (name, cube) in &self.scene.cubes {
            let xy = [cube.position_m[0], cube.position_m[1]];
            let edge = cube.size_m;
            if !(spec.edge_m[0]..=spec.edge_m[1]).contains(&edge)
                || !(spec.mass_kg[0]..=spec.mass_kg[1]).contains(&cube.mass_kg)
                || cube.yaw_rad.abs() > spec.yaw_rad
                || cube.friction != 0.5
            {
                return Err(format!(
                    "{name}: edge, mass, yaw or friction out of range: {cube:?}"
                ));
            }
            let half = edge / 2.0 * (cube.yaw_rad.cos().abs() + cube.yaw_rad.sin().abs());
            let table = self.work.iter().find(|(_, t)| {
                (0..2).all(|i| {
                    (xy[i] - t.center_m[i]).abs() + half
                        <= t.size_m[i] / 2.0 - spec.table_margin_m + GEOMETRY_TOLERANCE_M
                })
            });
            let Some((table_name, table)) = table else {
                return Err(format!(
                    "{name} at {xy:?} is on no work table with the margin"
                ));
            };
            if (cube.position_m[2] - (table.top_z_m + edge / 2.0)).abs() > 1e-12 {
                return Err(format!("{name} does not rest on {table_name}"));
            }
            if !self.in_band(xy) {
                return Err(format!("{name} at {xy:?} is outside the radius band"));
            }
            for (other, o) in &rest {
                let Rest::Table { xy: oxy } = o else { continue };
                if distance(xy, *oxy) < spec.spacing_m - GEOMETRY_TOLERANCE_M {
                    return Err(format!("{name} is too close to {other}"));
                }
            }
            seen.start_tables.insert((*table_name).clone());
            seen.yaws.push(cube.yaw_rad);
            seen.edges.push(edge);
            seen.masses.push(cube.mass_kg);
            rest.insert(name.clone(), Rest::Table { xy });
        }
        Ok(rest)
    }

    /// The one mission, replayed: every task moves a clear cube to a valid place. The
    /// mission and the heaviest cube moved, kg.
    fn replay(
        &self,
        rest: &mut BTreeMap<String, Rest>,
        seen: &mut Seen,
    ) -> Result<(&Mission, f64), String> {
        let scene = self.scene;
        let [mission] = scene.missions.as_slice() else {
            return Err("not exactly one mission".into());
        };
        if mission.name != "random" {
            return Err(format!("mission {:?}", mission.name));
        }
        seen.task_count = mission.tasks.len();
        if !(self.spec.tasks[0]..=self.spec.tasks[1]).contains(&seen.task_count) {
            return Err(format!("{} tasks", seen.task_count));
        }
        let mut heaviest_moved: f64 = 0.0;
        for (t, task) in mission.tasks.iter().enumerate() {
            let cube = scene
                .cubes
                .get(&task.cube)
                .ok_or(format!("task {t}: unknown cube"))?;
            heaviest_moved = heaviest_moved.max(cube.mass_kg);
            if !is_clear(rest, &task.cube) {
                return Err(format!(
                    "task {t} moves {} from under another cube",
                    task.cube
                ));
            }
            if task.release_height_m != 0.0 || task.offset_m != [0.0, 0.0] {
                return Err(format!("task {t} has a release height or offset"));
            }
            let new_rest = match &task.place {
                Place::Table { table, at_m } => {
                    self.table_place(t, task, cube.size_m, table, *at_m, rest, seen)?
                }
                Place::OnCube { on } => self.cube_place(t, task, on, rest, seen)?,
            };
            rest.insert(task.cube.clone(), new_rest);
            for name in scene.cubes.keys() {
                seen.tallest = seen.tallest.max(height(rest, name));
            }
        }
        Ok((mission, heaviest_moved))
    }

    /// Task `t` puts its cube (edge `size_m`) on work table `table` at `at_m`: on the table
    /// with the margin, in the band, apart from every other pile.
    #[allow(clippy::too_many_arguments)]
    fn table_place(
        &self,
        t: usize,
        task: &Task,
        size_m: f64,
        table: &String,
        at_m: [f64; 2],
        rest: &BTreeMap<String, Rest>,
        seen: &mut Seen,
    ) -> Result<Rest, String> {
        let spec = self.spec;
        let t_ = self
            .work
            .get(table)
            .ok_or(format!("task {t}: {table} is not a work table"))?;
        let reach = size_m * FRAC_1_SQRT_2;
        if (0..2).any(|i| {
            at_m[i].abs() + reach > t_.size_m[i] / 2.0 - spec.table_margin_m + GEOMETRY_TOLERANCE_M
        }) {
            return Err(format!("task {t}: {at_m:?} is off {table} with the margin"));
        }
        let xy = [t_.center_m[0] + at_m[0], t_.center_m[1] + at_m[1]];
        if !self.in_band(xy) {
            return Err(format!("task {t}: {xy:?} is outside the radius band"));
        }
        for (other, r) in rest {
            let Rest::Table { xy: oxy } = r else { continue };
            // The picked cube's own spot is free: it is clear, so alone there.
            if other == &task.cube {
                continue;
            }
            if distance(xy, *oxy) < spec.spacing_m - GEOMETRY_TOLERANCE_M {
                return Err(format!("task {t}: too close to {other}'s pile"));
            }
        }
        if let Some(Rest::Table { xy: old }) = rest.get(&task.cube) {
            if distance(xy, *old) < spec.spacing_m {
                seen.near_own_spot += 1;
            }
        }
        seen.on_table += 1;
        seen.target_tables.insert(table.clone());
        Ok(Rest::Table { xy })
    }

    /// Task `t` stacks its cube on `on`: another cube, a pile's top, not where it already is,
    /// and no pile past `stack_max`.
    fn cube_place(
        &self,
        t: usize,
        task: &Task,
        on: &String,
        rest: &BTreeMap<String, Rest>,
        seen: &mut Seen,
    ) -> Result<Rest, String> {
        if on == &task.cube || !self.scene.cubes.contains_key(on) {
            return Err(format!("task {t}: bad support {on}"));
        }
        if !is_clear(rest, on) {
            return Err(format!("task {t}: {on} is not a pile's top"));
        }
        if rest.get(&task.cube) == Some(&Rest::On(on.clone())) {
            return Err(format!("task {t}: {} is already on {on}", task.cube));
        }
        if height(rest, on) + 1 > self.spec.stack_max {
            return Err(format!("task {t}: the stack on {on} grows past stack_max"));
        }
        seen.on_cube += 1;
        Ok(Rest::On(on.clone()))
    }

    /// The grip carries the heaviest cube moved with the margin and stays in range; the
    /// gripper opens 1 cm wider than any cube; the mission's budget follows its tasks.
    fn grip_and_budgets(&self, mission: &Mission, heaviest_moved: f64) -> Result<(), String> {
        let (base, spec, scene) = (self.base, self.spec, self.scene);
        let g = base.physics.gravity_m_s2;
        let g = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let needed = spec.force_margin * heaviest_moved * (g + spec.lift_accel_m_s2)
            / (2.0 * base.gripper.pad_friction);
        let force = scene.gripper.force_n;
        if force < needed - FORCE_TOLERANCE_N
            || force < spec.force_n[0]
            || force > MAX_GRIP_FORCE_N
            || (force > spec.force_n[1] && force > needed + FORCE_TOLERANCE_N)
        {
            return Err(format!("grip {force} N (needed {needed} N)"));
        }
        let widest = scene.cubes.values().map(|c| c.size_m).fold(0.0, f64::max);
        if scene.gripper.open_width_m < widest + 0.01 {
            return Err("the gripper is not 1 cm wider than a cube".into());
        }
        let budget = (60.0
            + base.verdict.settle_s
            + base.limits.task_timeout_s * mission.tasks.len() as f64)
            .min(MAX_TIMEOUT_S);
        if scene.limits.mission_timeout_s != budget {
            return Err(format!(
                "mission timeout {}",
                scene.limits.mission_timeout_s
            ));
        }
        Ok(())
    }
}
