//! The inspection line in the world: belts that move what lies on them by friction, and
//! feeders that let their pieces in.
//!
//! - A running belt's contacts with cubes carry the belt's velocity as their tangent velocity
//!   (rapier's moving-surface term, set by `friction::Materials`' hook): friction, within mu
//!   times the normal force, drags a cube along until it moves with the belt. A cube is never
//!   written. A stopped belt is a table. Rapier does not wake a sleeping body for a moving
//!   surface, so while a belt runs, each cube touching it is woken before the step (waking
//!   changes no state but the sleep flag).
//! - A feeder's pieces are in the world from the start but disabled: no contacts, no solve, not
//!   rendered, no pose reported. A piece is enabled where it was built, at rest on the belt at
//!   the feeder's spot, at its due time or, if a piece still sits within its edge (plus
//!   [`CLEAR_MARGIN_M`]) of the spot, once that spot is clear.

use rapier3d::prelude::*;
use scene::Scene;

use super::Cell;

/// The gap a feeder wants between the spot and any piece before it sends the next, m.
pub const CLEAR_MARGIN_M: f64 = 0.01;

/// A belt: its table's material index, its collider and its velocity while it runs.
#[derive(Debug, Clone)]
pub(super) struct Belt {
    pub name: String,
    /// The index of its table in `scene.tables` (the material index).
    pub table: usize,
    pub collider: ColliderHandle,
    pub velocity: Vector,
    pub running: bool,
}

/// A feeder while it runs: its pieces (index into the cell's cubes, due time), the next to
/// send, and its spot.
#[derive(Debug, Clone)]
struct FeederRun {
    pieces: Vec<(usize, f64)>,
    next: usize,
    spot: [f64; 2],
    clear_m: f64,
}

/// The belts and feeders of a cell.
#[derive(Debug, Clone, Default)]
pub(super) struct Line {
    pub belts: Vec<Belt>,
    feeders: Vec<FeederRun>,
}

impl Line {
    /// The line of `scene`, its bodies found by name: `fixture` gives a table's collider,
    /// `cube` a cube's index among the cell's cubes. Every belt starts stopped.
    pub fn new(
        scene: &Scene,
        fixture: impl Fn(&str) -> Option<ColliderHandle>,
        cube: impl Fn(&str) -> Option<usize>,
    ) -> Self {
        let mut belts = Vec::new();
        for (name, conveyor) in &scene.conveyors {
            let table = scene.tables.keys().position(|t| t == name);
            if let (Some(table), Some(collider)) = (table, fixture(name)) {
                let [dx, dy] = conveyor.unit_direction();
                let v = conveyor.speed_m_s;
                belts.push(Belt {
                    name: name.clone(),
                    table,
                    collider,
                    velocity: Vector::new((dx * v) as f32, (dy * v) as f32, 0.0),
                    running: false,
                });
            }
        }
        let mut feeders = Vec::new();
        for (name, feeder) in &scene.feeders {
            let Some(conveyor) = scene.conveyors.get(&feeder.conveyor) else {
                continue;
            };
            let pieces: Vec<(usize, f64)> = scene
                .pieces
                .iter()
                .filter(|p| p.feeder == *name)
                .filter_map(|p| Some((cube(&p.name)?, p.due_s)))
                .collect();
            let edge = feeder.size_m.max(feeder.defective_size_m);
            feeders.push(FeederRun {
                pieces,
                next: 0,
                spot: conveyor.point_at(feeder.at_m),
                clear_m: edge + CLEAR_MARGIN_M,
            });
        }
        Self { belts, feeders }
    }

    /// Each table's belt velocity while it runs (`None`: a table, or a stopped belt), by
    /// material index, for the contact hook.
    pub fn table_velocities(&self, tables: usize) -> Vec<Option<Vector>> {
        let mut out = vec![None; tables];
        for belt in self.belts.iter().filter(|b| b.running) {
            out[belt.table] = Some(belt.velocity);
        }
        out
    }
}

impl Cell {
    /// Starts (`running`) or stops the conveyor `name`; false if the scene has none of that
    /// name.
    pub fn set_conveyor(&mut self, name: &str, running: bool) -> bool {
        let Some(belt) = self.line.belts.iter_mut().find(|b| b.name == name) else {
            return false;
        };
        belt.running = running;
        let tables = self.materials.table_friction.len();
        self.materials.belt_velocity = self.line.table_velocities(tables);
        true
    }

    /// Whether the conveyor `name` runs; `None` if there is none of that name.
    pub fn conveyor_running(&self, name: &str) -> Option<bool> {
        self.line
            .belts
            .iter()
            .find(|b| b.name == name)
            .map(|b| b.running)
    }

    /// Whether cube `index` (of the cell's cubes) is in the world: a cube of the scene, or a
    /// piece its feeder has sent.
    pub(super) fn cube_present(&self, index: usize) -> bool {
        self.cubes
            .get(index)
            .and_then(|c| self.world.bodies.get(c.body))
            .is_some_and(|b| b.is_enabled())
    }

    /// Before a step: the load of each running belt kept awake, and each feeder's next piece
    /// let in once it is due and its spot is clear.
    pub(super) fn run_line(&mut self) {
        for belt in self.line.belts.iter().filter(|b| b.running) {
            let np = &self.world.narrow_phase;
            let touching: Vec<ColliderHandle> = np
                .contact_pairs_with(belt.collider)
                .filter(|p| p.has_any_active_contact())
                .map(|p| {
                    if p.collider1 == belt.collider {
                        p.collider2
                    } else {
                        p.collider1
                    }
                })
                .collect();
            for collider in touching {
                let parent = self.world.colliders.get(collider).and_then(|c| c.parent());
                if let Some(body) = parent.and_then(|h| self.world.bodies.get_mut(h)) {
                    if body.is_dynamic() && body.is_sleeping() {
                        body.wake_up(true);
                    }
                }
            }
        }
        let now = self.time_s();
        for f in 0..self.line.feeders.len() {
            let feeder = &self.line.feeders[f];
            let Some(&(index, due_s)) = feeder.pieces.get(feeder.next) else {
                continue;
            };
            if now + 1e-9 < due_s || !self.spot_clear(feeder.spot, feeder.clear_m) {
                continue;
            }
            let body = self.cubes[index].body;
            if let Some(b) = self.world.bodies.get_mut(body) {
                b.set_enabled(true);
                b.wake_up(true);
            }
            self.line.feeders[f].next += 1;
        }
    }

    /// No cube in the world has its centre within `clear_m` of `spot` (horizontally).
    fn spot_clear(&self, spot: [f64; 2], clear_m: f64) -> bool {
        (0..self.cubes.len())
            .filter(|&i| self.cube_present(i))
            .all(|i| {
                let p = self.body_pose(self.cubes[i].body).translation.vector;
                (p.x - spot[0]).hypot(p.y - spot[1]) >= clear_m
            })
    }
}
