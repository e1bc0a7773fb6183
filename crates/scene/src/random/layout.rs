//! What a draw works on: the work tables and their free spots ([`Cell`]), and where every
//! cube rests as the drawn mission runs ([`Piles`]).

use super::fingers::Fingers;
use super::rng::SplitMix64;
use super::{MAX_SPOT_TRIES, RandomSpec};
use crate::Table;

/// A table cubes may start on and be placed on.
#[derive(Debug, Clone, Copy)]
pub(super) struct WorkTable<'a> {
    /// Its name in the scene.
    pub name: &'a str,
    /// Its geometry.
    pub table: &'a Table,
}

/// A point on a work table's top: which table, and the offset from its centre.
#[derive(Debug, Clone, Copy)]
pub(super) struct Spot<'a> {
    /// The table.
    pub table: WorkTable<'a>,
    /// Offset of the point from the table's centre (a task's `at_m`).
    pub at_m: [f64; 2],
}

impl Spot<'_> {
    /// The point in world x, y.
    pub fn world_m(&self) -> [f64; 2] {
        let [cx, cy] = self.table.table.center_m;
        [cx + self.at_m[0], cy + self.at_m[1]]
    }
}

/// Horizontal distance between two points (`sqrt` is correctly rounded: the same everywhere).
pub(super) fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

/// The fixed part of every draw: the work tables and the rules a spot must satisfy.
#[derive(Debug)]
pub(super) struct Cell<'a> {
    /// The work tables, in the order they are drawn from.
    pub tables: Vec<WorkTable<'a>>,
    /// World x, y of the robot base's axis.
    pub axis_m: [f64; 2],
    /// The spec's spot rules (radius, spacing, table margin).
    pub spec: &'a RandomSpec,
    /// The `wide` preset's finger rule, with every table the fingers could meet.
    pub fingers: Option<Fingers<'a>>,
}

impl<'a> Cell<'a> {
    /// A spot drawn uniformly among those where a footprint reaching `reach` from its centre
    /// along both table axes stays `table_margin_m` inside the top, whose distance from the
    /// base axis is within `radius_m`, and which is `spacing_m` from every point of
    /// `in_use`, and which `accept` accepts (the finger rule). Each try draws a table, then a
    /// point on it; `None` after [`MAX_SPOT_TRIES`] tries.
    pub fn draw_spot(
        &self,
        rng: &mut SplitMix64,
        reach: f64,
        in_use: &[[f64; 2]],
        accept: impl Fn(&Spot<'a>) -> bool,
    ) -> Option<Spot<'a>> {
        let [r_min, r_max] = self.spec.radius_m;
        for _ in 0..MAX_SPOT_TRIES {
            let table = *rng.choose(&self.tables)?;
            let free = table
                .table
                .size_m
                .map(|size| size / 2.0 - self.spec.table_margin_m - reach);
            if free.iter().any(|f| *f < 0.0) {
                continue; // the footprint does not fit on this table
            }
            let at_m = free.map(|f| rng.uniform([-f, f]));
            let spot = Spot { table, at_m };
            let xy = spot.world_m();
            let r = distance(xy, self.axis_m);
            if r < r_min || r > r_max {
                continue;
            }
            if in_use
                .iter()
                .any(|u| distance(*u, xy) < self.spec.spacing_m)
            {
                continue;
            }
            if !accept(&spot) {
                continue;
            }
            return Some(spot);
        }
        None
    }
}

/// Where a cube rests.
#[derive(Debug, Clone, Copy)]
pub(super) enum Rest<'a> {
    /// On a work table, at a spot.
    Table(Spot<'a>),
    /// On the cube with this index.
    OnCube(usize),
}

impl Rest<'_> {
    /// Whether this is on cube `i`.
    pub fn is_on(&self, i: usize) -> bool {
        matches!(self, Rest::OnCube(j) if *j == i)
    }
}

/// Where every cube (by index) rests at one moment of the mission. A cube on a table is
/// the bottom of a pile; the cubes on it, each on the one below, make the pile.
#[derive(Debug, Clone)]
pub(super) struct Piles<'a> {
    rest: Vec<Rest<'a>>,
}

impl<'a> Piles<'a> {
    /// Every cube on the table at its start spot.
    pub fn new(starts: impl IntoIterator<Item = Spot<'a>>) -> Self {
        Self {
            rest: starts.into_iter().map(Rest::Table).collect(),
        }
    }

    /// How many cubes there are.
    pub fn len(&self) -> usize {
        self.rest.len()
    }

    /// Moves cube `i` to rest at `rest`.
    pub fn put(&mut self, i: usize, rest: Rest<'a>) {
        if let Some(slot) = self.rest.get_mut(i) {
            *slot = rest;
        }
    }

    /// Whether nothing rests on cube `i`.
    pub fn is_clear(&self, i: usize) -> bool {
        !self
            .rest
            .iter()
            .any(|r| matches!(r, Rest::OnCube(j) if *j == i))
    }

    /// The cubes from cube `i` down to its pile's bottom, `i` first. (At most one per cube:
    /// the walk stops even if the state were cyclic, which the draws never make it.)
    fn down_from(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(Some(i), |at| match self.rest.get(*at) {
            Some(Rest::OnCube(below)) => Some(*below),
            _ => None,
        })
        .take(self.rest.len())
    }

    /// Where cube `i` rests.
    pub fn rest(&self, i: usize) -> Option<Rest<'a>> {
        self.rest.get(i).copied()
    }

    /// The bottom cube of cube `i`'s pile (`i` itself if it is on a table).
    pub fn bottom(&self, i: usize) -> usize {
        self.down_from(i).last().unwrap_or(i)
    }

    /// The height of cube `i` in its pile, in cubes (1 on the table).
    pub fn height(&self, i: usize) -> usize {
        self.down_from(i).count()
    }

    /// The spots of every pile but the one of cube `alone` if it is alone on the table
    /// (a clear cube on the table is its own pile: picking it frees its spot).
    pub fn spots_in_use_without(&self, alone: usize) -> Vec<[f64; 2]> {
        self.rest
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != alone || !self.is_clear(alone))
            .filter_map(|(_, r)| match r {
                Rest::Table(spot) => Some(spot.world_m()),
                Rest::OnCube(_) => None,
            })
            .collect()
    }
}
