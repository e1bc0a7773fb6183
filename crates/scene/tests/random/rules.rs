//! Every rule of the `scene::random` module doc, re-checked on a generated scene with this
//! test's own bookkeeping: the cell, the start layout, the mission replayed task by task, the
//! grip and the budgets.

use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::FRAC_1_SQRT_2;

use scene::random::{
    OBSTACLE_GAP_M, PILLAR_DISTANCE_M, Preset, RandomSpec, TABLE_GAP_M, WALL_GAP_MAX_M,
};
use scene::{MAX_GRIP_FORCE_N, MAX_TIMEOUT_S, Mission, Place, Scene, Table, Task};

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
    /// `wide`: the cell built.
    pub work_tables: usize,
    pub pillars: usize,
    pub walls: usize,
    /// Tasks the given order could not do when their turn came: the target spot held a
    /// cube a later task moves, or the cube carried one.
    pub reorder_occupied: usize,
    pub reorder_covered: usize,
    /// Pairs of start spots closer than the `seed_cell` spacing (0.12 m).
    pub crowded_starts: usize,
    /// Picks whose finger room was re-checked (`wide`: cubes still at their start).
    pub first_picks: usize,
}

/// Why a task cannot be done when its turn comes.
enum Blocked {
    /// The cube carries this cube.
    Covered(String),
    /// The target spot is too close to this cube's pile.
    Occupied(String),
    /// Anything else: a broken rule.
    Broken(String),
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
        work: match spec.preset {
            Preset::SeedCell => base
                .tables
                .iter()
                .filter(|(name, _)| name.as_str() != "center")
                .collect(),
            Preset::Wide => scene
                .tables
                .iter()
                .filter(|(name, _)| name.starts_with("work"))
                .collect(),
        },
        axis: [base.robot.base_position_m[0], base.robot.base_position_m[1]],
    };
    let mut seen = Seen {
        cube_count: scene.cubes.len(),
        force_n: scene.gripper.force_n,
        ..Seen::default()
    };
    rules.cell(&mut seen)?;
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

    /// The cell is the base's (`wide`: its robot table, and a cell by the wide rules); the
    /// cubes are `c1`.. with distinct colours.
    fn cell(&self, seen: &mut Seen) -> Result<(), String> {
        let (base, scene) = (self.base, self.scene);
        let same_tables = match self.spec.preset {
            Preset::SeedCell => scene.tables == base.tables,
            Preset::Wide => {
                self.wide_cell(seen)?;
                scene.tables.get("center") == base.tables.get("center")
            }
        };
        if !same_tables || scene.robot != base.robot || scene.physics != base.physics {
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
            self.clear_of_obstacles(xy, edge * FRAC_1_SQRT_2)?;
            for (other, o) in &rest {
                let Rest::Table { xy: oxy } = o else { continue };
                if distance(xy, *oxy) < spec.spacing_m - GEOMETRY_TOLERANCE_M {
                    return Err(format!("{name} is too close to {other}"));
                }
                if distance(xy, *oxy) < 0.12 {
                    seen.crowded_starts += 1;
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

    /// The one mission, replayed: every task moves a clear cube to a valid place, in the
    /// given order except where a task's turn comes while its cube carries another or its
    /// target holds one, and a later task moves that one (then the first such later task
    /// that can be done goes first; without `reorder_probability` never). The mission and
    /// the heaviest cube moved, kg.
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
        let mut remaining: Vec<(usize, &Task)> = mission.tasks.iter().enumerate().collect();
        while let Some(&(t, first)) = remaining.first() {
            let chosen = match self.task(t, first, rest, &mut Seen::default()) {
                Ok(_) => 0,
                Err(Blocked::Broken(e)) => return Err(e),
                Err(Blocked::Covered(by) | Blocked::Occupied(by))
                    if self.spec.reorder_probability == 0.0 =>
                {
                    return Err(format!("task {t} is blocked by {by} with no reordering"));
                }
                Err(blocked) => {
                    let (Blocked::Covered(by) | Blocked::Occupied(by) | Blocked::Broken(by)) =
                        &blocked;
                    // A later task must move the blocking cube, and some later task be
                    // possible now.
                    if !remaining.iter().skip(1).any(|(_, task)| &task.cube == by) {
                        return Err(format!(
                            "task {t} is blocked by {by}, which no later task moves"
                        ));
                    }
                    let later = remaining.iter().enumerate().skip(1).find(|(_, (u, task))| {
                        self.task(*u, task, rest, &mut Seen::default()).is_ok()
                    });
                    let Some((pos, _)) = later else {
                        return Err(format!("task {t} is blocked by {by} and no order works"));
                    };
                    match blocked {
                        Blocked::Covered(_) => seen.reorder_covered += 1,
                        _ => seen.reorder_occupied += 1,
                    }
                    pos
                }
            };
            let (t, task) = remaining.remove(chosen);
            let cube = scene
                .cubes
                .get(&task.cube)
                .ok_or(format!("task {t}: unknown cube"))?;
            let unmoved = matches!(rest.get(&task.cube), Some(Rest::Table { xy })
                if *xy == [cube.position_m[0], cube.position_m[1]]);
            if self.spec.preset == Preset::Wide && unmoved {
                if !self.a_face_pair_is_free(&task.cube, rest) {
                    return Err(format!(
                        "task {t}: no face pair of {} is free for the fingers",
                        task.cube
                    ));
                }
                seen.first_picks += 1;
            }
            heaviest_moved = heaviest_moved.max(cube.mass_kg);
            let new_rest = self.task(t, task, rest, seen).map_err(|b| match b {
                Blocked::Covered(s) | Blocked::Occupied(s) | Blocked::Broken(s) => s,
            })?;
            rest.insert(task.cube.clone(), new_rest);
            for name in scene.cubes.keys() {
                seen.tallest = seen.tallest.max(height(rest, name));
            }
        }
        Ok((mission, heaviest_moved))
    }

    /// Whether task `t` can be done now, and where its cube then rests.
    fn task(
        &self,
        t: usize,
        task: &Task,
        rest: &BTreeMap<String, Rest>,
        seen: &mut Seen,
    ) -> Result<Rest, Blocked> {
        let cube = self
            .scene
            .cubes
            .get(&task.cube)
            .ok_or(Blocked::Broken(format!("task {t}: unknown cube")))?;
        if let Some((on_it, _)) = rest
            .iter()
            .find(|(_, r)| **r == Rest::On(task.cube.clone()))
        {
            return Err(Blocked::Covered(on_it.clone()));
        }
        if task.release_height_m != 0.0 || task.offset_m != [0.0, 0.0] {
            return Err(Blocked::Broken(format!(
                "task {t} has a release height or offset"
            )));
        }
        match &task.place {
            Place::Table { table, at_m } => {
                self.table_place(t, task, cube.size_m, table, *at_m, rest, seen)
            }
            Place::OnCube { on } => self
                .cube_place(t, task, on, rest, seen)
                .map_err(Blocked::Broken),
        }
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
    ) -> Result<Rest, Blocked> {
        let spec = self.spec;
        let t_ = self.work.get(table).ok_or(Blocked::Broken(format!(
            "task {t}: {table} is not a work table"
        )))?;
        let reach = size_m * FRAC_1_SQRT_2;
        if (0..2).any(|i| {
            at_m[i].abs() + reach > t_.size_m[i] / 2.0 - spec.table_margin_m + GEOMETRY_TOLERANCE_M
        }) {
            return Err(Blocked::Broken(format!(
                "task {t}: {at_m:?} is off {table} with the margin"
            )));
        }
        let xy = [t_.center_m[0] + at_m[0], t_.center_m[1] + at_m[1]];
        if !self.in_band(xy) {
            return Err(Blocked::Broken(format!(
                "task {t}: {xy:?} is outside the radius band"
            )));
        }
        self.clear_of_obstacles(xy, reach)
            .map_err(Blocked::Broken)?;
        for (other, r) in rest {
            let Rest::Table { xy: oxy } = r else { continue };
            // The picked cube's own spot is free: it is clear, so alone there.
            if other == &task.cube {
                continue;
            }
            if distance(xy, *oxy) < spec.spacing_m - GEOMETRY_TOLERANCE_M {
                // The cube on top of that pile is the one a later task must move.
                let mut top = other.clone();
                while let Some((above, _)) = rest.iter().find(|(_, r)| **r == Rest::On(top.clone()))
                {
                    top = above.clone();
                }
                return Err(Blocked::Occupied(top));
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
        if spec.force_margin < 1.1 || (spec.preset == Preset::Wide && spec.mass_kg[1] > 2.0) {
            return Err(format!(
                "margin {} or masses {:?}",
                spec.force_margin, spec.mass_kg
            ));
        }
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

    /// A cube's footprint (the disc of `radius` about `xy`) stands clear of every pillar
    /// and wall.
    fn clear_of_obstacles(&self, xy: [f64; 2], radius: f64) -> Result<(), String> {
        for (name, o) in self.obstacles() {
            let dx = ((xy[0] - o.center_m[0]).abs() - o.size_m[0] / 2.0).max(0.0);
            let dy = ((xy[1] - o.center_m[1]).abs() - o.size_m[1] / 2.0).max(0.0);
            if dx.hypot(dy) < radius {
                return Err(format!("a spot at {xy:?} reaches into {name}"));
            }
        }
        Ok(())
    }

    /// The pillars and walls.
    fn obstacles(&self) -> impl Iterator<Item = (&String, &Table)> {
        self.scene
            .tables
            .iter()
            .filter(|(name, _)| name.starts_with("pillar") || name.starts_with("wall"))
    }

    /// The `wide` cell: the robot's table, then work tables, pillars and walls by the rules.
    fn wide_cell(&self, seen: &mut Seen) -> Result<(), String> {
        let spec = self.spec;
        let within = |x: f64, [lo, hi]: [f64; 2]| x >= lo - 1e-12 && x <= hi + 1e-12;
        let named = |prefix: &str| -> Vec<(&String, &Table)> {
            let mut v: Vec<(&String, &Table)> = self
                .scene
                .tables
                .iter()
                .filter(|(n, _)| n.starts_with(prefix))
                .collect();
            v.sort_by_key(|(n, _)| n[prefix.len()..].parse::<usize>().unwrap_or(0));
            v
        };
        let (work, pillars, walls) = (named("work"), named("pillar"), named("wall"));
        if 1 + work.len() + pillars.len() + walls.len() != self.scene.tables.len() {
            return Err(format!("tables {:?}", self.scene.tables.keys()));
        }
        seen.work_tables = work.len();
        seen.pillars = pillars.len();
        seen.walls = walls.len();
        let count_in = |n: usize, [lo, hi]: [usize; 2]| (lo..=hi).contains(&n);
        if !count_in(work.len(), spec.work_tables)
            || !count_in(pillars.len(), spec.pillars)
            || !count_in(walls.len(), spec.walls)
        {
            return Err(format!(
                "{} tables, {} pillars, {} walls",
                work.len(),
                pillars.len(),
                walls.len()
            ));
        }
        let robot = self.base.tables.get("center").ok_or("no robot table")?;
        let gap = |a: &Table, b: &Table| {
            (0..2)
                .map(|i| (a.center_m[i] - b.center_m[i]).abs() - (a.size_m[i] + b.size_m[i]) / 2.0)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        for (i, (name, t)) in work.iter().enumerate() {
            let r = distance(t.center_m, self.axis);
            if !within(r, spec.table_distance_m)
                || !within(t.top_z_m, spec.table_top_m)
                || !t.size_m.iter().all(|s| within(*s, spec.table_size_m))
            {
                return Err(format!("{name}: {t:?} at {r} m"));
            }
            let too_near = std::iter::once(robot)
                .chain(work.iter().take(i).map(|(_, w)| *w))
                .any(|o| gap(t, o) < TABLE_GAP_M - 1e-12);
            if too_near {
                return Err(format!("{name} is within {TABLE_GAP_M} m of another table"));
            }
        }
        for (name, p) in &pillars {
            let r = distance(p.center_m, self.axis);
            if p.size_m[0] != p.size_m[1]
                || !within(p.size_m[0], spec.pillar_size_m)
                || !within(p.top_z_m, spec.pillar_top_m)
                || !within(r, PILLAR_DISTANCE_M)
            {
                return Err(format!("{name}: {p:?} at {r} m"));
            }
        }
        for (name, w) in &walls {
            let (thick, long) = (w.size_m[0].min(w.size_m[1]), w.size_m[0].max(w.size_m[1]));
            // It stands beside some work table: near its edge, rising above its top.
            let beside = work.iter().any(|(_, t)| {
                gap(w, t) <= WALL_GAP_MAX_M + 1e-12
                    && within(w.top_z_m - t.top_z_m, spec.wall_rise_m)
            });
            if !within(thick, spec.wall_thickness_m) || !within(long, spec.wall_length_m) || !beside
            {
                return Err(format!(
                    "{name}: {w:?} is beside no work table by the rules"
                ));
            }
        }
        for (name, o) in pillars.iter().chain(&walls) {
            let near = self
                .scene
                .tables
                .iter()
                .filter(|(n, _)| n != name)
                .find(|(_, t)| gap(o, t) < OBSTACLE_GAP_M - 1e-12);
            if let Some((other, _)) = near {
                return Err(format!("{name} is within {OBSTACLE_GAP_M} m of {other}"));
            }
        }
        Ok(())
    }

    /// Whether the fingers, open at `gripper.open_width_m`, fit on one of the two face pairs
    /// of start cube `name` (its own yaw), clear by 5 mm of every other pile's circumscribed
    /// circle and every table but its own.
    fn a_face_pair_is_free(&self, name: &str, rest: &BTreeMap<String, Rest>) -> bool {
        let scene = self.scene;
        let Some(cube) = scene.cubes.get(name) else {
            return false;
        };
        let p = [cube.position_m[0], cube.position_m[1]];
        let [thick, width] = self.spec.finger_m;
        let (gap, offset) = (0.005, scene.gripper.open_width_m / 2.0 + thick / 2.0);
        let half = [thick / 2.0 + gap, width / 2.0 + gap];
        // Every other pile: its spot and its largest cube's circumscribed radius.
        let piles: Vec<([f64; 2], f64)> = rest
            .iter()
            .filter(|(n, _)| n.as_str() != name)
            .filter_map(|(n, r)| match r {
                Rest::Table { xy } => {
                    let radius = scene
                        .cubes
                        .iter()
                        .filter(|(m, _)| bottom(rest, m) == *n)
                        .map(|(_, c)| c.size_m * FRAC_1_SQRT_2)
                        .fold(0.0, f64::max);
                    Some((*xy, radius))
                }
                Rest::On(_) => None,
            })
            .collect();
        let own = self
            .work
            .iter()
            .find(|(_, t)| (0..2).all(|i| (p[i] - t.center_m[i]).abs() <= t.size_m[i] / 2.0));
        let others: Vec<&Table> = scene
            .tables
            .iter()
            .filter(|(n, _)| own.is_none_or(|(o, _)| o != n))
            .map(|(_, t)| t)
            .collect();
        [0.0, std::f64::consts::FRAC_PI_2].iter().any(|turn| {
            let (s, c) = (cube.yaw_rad + turn).sin_cos();
            let (u, v) = ([c, s], [-s, c]);
            [-1.0, 1.0].iter().all(|side| {
                let f = [p[0] + side * offset * u[0], p[1] + side * offset * u[1]];
                // Sampled: the finger's grown rectangle on a 1 mm grid.
                let hits = |inside: &dyn Fn([f64; 2]) -> bool| {
                    let n = |h: f64| (h / 0.001).ceil() as i32;
                    (-n(half[0])..=n(half[0])).any(|i| {
                        (-n(half[1])..=n(half[1])).any(|j| {
                            let (a, b) = (
                                (f64::from(i) * 0.001).clamp(-half[0], half[0]),
                                (f64::from(j) * 0.001).clamp(-half[1], half[1]),
                            );
                            inside([f[0] + a * u[0] + b * v[0], f[1] + a * u[1] + b * v[1]])
                        })
                    })
                };
                !hits(&|q| {
                    piles
                        .iter()
                        .any(|(xy, r)| distance(q, *xy) < *r - GEOMETRY_TOLERANCE_M)
                        || others.iter().any(|t| {
                            (0..2).all(|i| {
                                (q[i] - t.center_m[i]).abs()
                                    < t.size_m[i] / 2.0 - GEOMETRY_TOLERANCE_M
                            })
                        })
                })
            })
        })
    }
}

/// The bottom cube of `name`'s pile.
fn bottom(rest: &BTreeMap<String, Rest>, name: &str) -> String {
    let mut at = name.to_string();
    while let Some(Rest::On(below)) = rest.get(&at) {
        at = below.clone();
    }
    at
}
