//! One draw of a whole scene in a cell: the cubes' start layout, then the mission, drawn by
//! simulating it (which cube rests where), with its reorder pairs.

use std::collections::BTreeSet;
use std::f64::consts::FRAC_1_SQRT_2;

use super::fingers::Pile;
use super::layout::{Cell, Piles, Rest, Spot};
use super::math;
use super::rng::SplitMix64;

/// One drawn cube.
#[derive(Debug, Clone, Copy)]
pub(super) struct DrawnCube<'a> {
    pub edge_m: f64,
    pub yaw_rad: f64,
    pub mass_kg: f64,
    pub start: Spot<'a>,
}

/// One draw of the whole scene: the cubes and the tasks (cube index, where it goes) in the
/// order the mission gives them.
#[derive(Debug)]
pub(super) struct Draw<'a> {
    pub cubes: Vec<DrawnCube<'a>>,
    pub tasks: Vec<(usize, Rest<'a>)>,
}

/// The mission as it is drawn: where every cube rests and which have been moved.
struct Sim<'c, 'a> {
    cell: &'c Cell<'a>,
    cubes: &'c [DrawnCube<'a>],
    piles: Piles<'a>,
    moved: BTreeSet<usize>,
}

impl<'a> Draw<'a> {
    /// A whole scene, or `None` if some spot was not found in its tries.
    pub fn new(cell: &Cell<'a>, rng: &mut SplitMix64) -> Option<Self> {
        let spec = cell.spec;
        let count = rng.inclusive(spec.cubes);
        let mut cubes: Vec<DrawnCube<'a>> = Vec::with_capacity(count);
        for _ in 0..count {
            let edge_m = rng.uniform(spec.edge_m);
            let yaw_rad = rng.uniform([-spec.yaw_rad, spec.yaw_rad]);
            let mass_kg = rng.log_uniform(spec.mass_kg);
            // The turned square's half extent along the table's (axis-aligned) axes.
            let (sin, cos) = math::sin_cos(yaw_rad);
            let reach = edge_m / 2.0 * (sin.abs() + cos.abs());
            let in_use: Vec<[f64; 2]> = cubes.iter().map(|c| c.start.world_m()).collect();
            let free = |spot: &Spot<'a>| {
                cell.fingers.as_ref().is_none_or(|f| {
                    let others: Vec<Pile<'_>> = cubes.iter().map(start_pile).collect();
                    let new = DrawnCube {
                        edge_m,
                        yaw_rad,
                        mass_kg,
                        start: *spot,
                    };
                    f.all_free(&start_pile(&new), &others)
                })
            };
            let start = cell.draw_spot(rng, reach, &in_use, free)?;
            cubes.push(DrawnCube {
                edge_m,
                yaw_rad,
                mass_kg,
                start,
            });
        }

        let mut sim = Sim {
            cell,
            cubes: &cubes,
            piles: Piles::new(cubes.iter().map(|c| c.start)),
            moved: BTreeSet::new(),
        };
        let count = rng.inclusive(spec.tasks);
        let mut tasks = Vec::with_capacity(count);
        while tasks.len() < count {
            let clear: Vec<usize> = (0..sim.piles.len())
                .filter(|i| sim.piles.is_clear(*i))
                .collect();
            let cube = *rng.choose(&clear)?;
            let before = sim.piles.rest(cube)?;
            let target = sim.target(cube, rng)?;
            sim.put(cube, target);
            tasks.push((cube, target));
            let p = spec.reorder_probability;
            // No draw at all when the chance is 0: the `seed_cell` stream stays as it was.
            if tasks.len() < count && p > 0.0 && rng.chance(p) {
                if let Some((next, rest)) = sim.dependent(cube, before, rng) {
                    sim.put(next, rest);
                    // Given in the order that fails: the dependent task first.
                    let first = tasks.pop()?;
                    tasks.push((next, rest));
                    tasks.push(first);
                }
            }
        }
        Some(Self { cubes, tasks })
    }
}

/// A start cube's pile as the finger rule sees it (its yaw known).
fn start_pile<'a>(c: &DrawnCube<'a>) -> Pile<'a> {
    Pile {
        xy: c.start.world_m(),
        radius_m: c.edge_m * FRAC_1_SQRT_2,
        yaw: Some(c.yaw_rad),
        table: c.start.table.name,
    }
}

impl<'a> Sim<'_, 'a> {
    fn put(&mut self, cube: usize, rest: Rest<'a>) {
        self.piles.put(cube, rest);
        self.moved.insert(cube);
    }

    /// Every pile on a table as the finger rule sees it, cube `without` taken off, and the
    /// index of each one's bottom cube.
    fn views(&self, without: usize) -> Vec<(usize, Pile<'a>)> {
        let n = self.piles.len();
        (0..n)
            .filter_map(|bottom| {
                let Some(Rest::Table(spot)) = self.piles.rest(bottom) else {
                    return None;
                };
                let members: Vec<usize> = (0..n)
                    .filter(|&i| i != without && self.piles.bottom(i) == bottom)
                    .collect();
                let top = *members.iter().find(|&&i| {
                    members
                        .iter()
                        .all(|&j| self.piles.rest(j).is_none_or(|r| !r.is_on(i)))
                })?;
                let radius_m = members
                    .iter()
                    .filter_map(|&i| self.cubes.get(i))
                    .map(|c| c.edge_m * FRAC_1_SQRT_2)
                    .fold(0.0, f64::max);
                let yaw = match self.moved.contains(&top) {
                    true => None,
                    false => self.cubes.get(top).map(|c| c.yaw_rad),
                };
                Some((
                    bottom,
                    Pile {
                        xy: spot.world_m(),
                        radius_m,
                        yaw,
                        table: spot.table.name,
                    },
                ))
            })
            .collect()
    }

    /// Whether cube `cube`, put at `spot` alone (`None`) or on the pile whose bottom is
    /// `on`, leaves every pile a free face pair (always, without the finger rule).
    fn fingers_fit(&self, cube: usize, spot: [f64; 2], table: &'a str, on: Option<usize>) -> bool {
        let Some(fingers) = &self.cell.fingers else {
            return true;
        };
        let edge = self.cubes.get(cube).map_or(0.0, |c| c.edge_m);
        let views = self.views(cube);
        let under = on.and_then(|b| views.iter().find(|(i, _)| *i == b).map(|(_, p)| p.radius_m));
        let new = Pile {
            xy: spot,
            radius_m: (edge * FRAC_1_SQRT_2).max(under.unwrap_or(0.0)),
            yaw: None,
            table,
        };
        let others: Vec<Pile<'a>> = views
            .iter()
            .filter(|(i, _)| Some(*i) != on)
            .map(|(_, p)| *p)
            .collect();
        fingers.all_free(&new, &others)
    }

    /// Where a task takes clear cube `cube`: a stack's top with `stack_probability` (if one
    /// qualifies), else a free table spot.
    fn target(&self, cube: usize, rng: &mut SplitMix64) -> Option<Rest<'a>> {
        let (cell, piles) = (self.cell, &self.piles);
        let spec = cell.spec;
        let edge_m = self.cubes.get(cube)?.edge_m;
        if rng.chance(spec.stack_probability) {
            let tops: Vec<usize> = (0..piles.len())
                .filter(|&j| {
                    // The cube under `cube` is not clear, so no task is a no-op.
                    j != cube
                        && piles.is_clear(j)
                        && piles.height(j) < spec.stack_max
                        && self.stack_fits(cube, j)
                })
                .collect();
            if let Some(&on) = rng.choose(&tops) {
                return Some(Rest::OnCube(on));
            }
        }
        let in_use = piles.spots_in_use_without(cube);
        let reach = edge_m * FRAC_1_SQRT_2;
        let free = |spot: &Spot<'a>| self.fingers_fit(cube, spot.world_m(), spot.table.name, None);
        cell.draw_spot(rng, reach, &in_use, free).map(Rest::Table)
    }

    /// Whether `cube` on top of cube `on` keeps the finger rule (always without it).
    fn stack_fits(&self, cube: usize, on: usize) -> bool {
        if self.cell.fingers.is_none() {
            return true;
        }
        let bottom = self.piles.bottom(on);
        match self.piles.rest(bottom) {
            Some(Rest::Table(spot)) => {
                self.fingers_fit(cube, spot.world_m(), spot.table.name, Some(bottom))
            }
            _ => false,
        }
    }

    /// A task that the one just drawn (cube `moved`, which rested at `before`) makes
    /// possible: the cube it uncovered goes somewhere, or a clear cube goes exactly to the
    /// spot it left. `None` if there is none that keeps every rule.
    fn dependent(
        &self,
        moved: usize,
        before: Rest<'a>,
        rng: &mut SplitMix64,
    ) -> Option<(usize, Rest<'a>)> {
        match before {
            Rest::OnCube(under) => {
                let target = self.target(under, rng)?;
                Some((under, target))
            }
            Rest::Table(spot) => {
                let clear: Vec<usize> = (0..self.piles.len())
                    .filter(|&i| i != moved && self.piles.is_clear(i))
                    .collect();
                let cube = *rng.choose(&clear)?;
                let spec = self.cell.spec;
                let reach = self.cubes.get(cube)?.edge_m * FRAC_1_SQRT_2;
                let size = spot.table.table.size_m;
                let fits = (0..2)
                    .all(|i| spot.at_m[i].abs() + reach <= size[i] / 2.0 - spec.table_margin_m);
                let xy = spot.world_m();
                let spaced = self
                    .piles
                    .spots_in_use_without(cube)
                    .iter()
                    .all(|u| super::layout::distance(*u, xy) >= spec.spacing_m);
                (fits && spaced && self.fingers_fit(cube, xy, spot.table.name, None))
                    .then_some((cube, Rest::Table(spot)))
            }
        }
    }
}
