//! Many checks of short paths in one world for one robot: a search's edges. The pairs are
//! listed once rather than once per edge, and what an edge's check found at its first
//! configuration is kept for the next edges from there (a search grows its trees from
//! configurations it has checked, and shortcuts between them).

use std::collections::HashMap;
use std::rc::Rc;

use control::Joints;
use nalgebra::Isometry3;

use super::{Allowed, Blocked, Carried, Checker, Clear, Pair, Reach, RobotGeometry};

/// What a check found at the first configuration of its path, by the configuration's bits.
#[derive(Default)]
pub(super) struct Starts(HashMap<[u64; 6], Rc<Start>>);

/// One first configuration: its displacement bounds, frames and every pair's measurement.
pub(super) struct Start {
    pub reach: Reach,
    pub world_from_frames: [Isometry3<f64>; 7],
    pub bounds: Vec<f64>,
}

fn bits(q: &Joints) -> [u64; 6] {
    q.map(f64::to_bits)
}

impl Starts {
    pub fn get(&self, q: &Joints) -> Option<&Rc<Start>> {
        self.0.get(&bits(q))
    }

    pub fn insert(
        &mut self,
        q: &Joints,
        reach: Reach,
        world_from_frames: [Isometry3<f64>; 7],
        pairs: &[Pair<'_>],
    ) {
        let bounds = pairs.iter().map(|p| p.bound_m).collect();
        self.0.insert(
            bits(q),
            Rc::new(Start {
                reach,
                world_from_frames,
                bounds,
            }),
        );
    }
}

/// Checks paths for one robot carrying one thing in one world, with one clearance: each
/// with the same outcome as [`Checker::check`].
pub(crate) struct Edges<'a, 'r> {
    checker: Checker<'a>,
    robot: &'r RobotGeometry,
    carried: Option<&'r Carried>,
    clearance_m: f64,
    pairs: Vec<Pair<'r>>,
    starts: Starts,
}

impl<'a> Checker<'a> {
    /// The checker of paths for `robot` carrying `carried`, keeping every pair not in
    /// `allowed` at least `clearance_m` apart.
    pub fn edges<'r>(
        self,
        robot: &'r RobotGeometry,
        carried: Option<&'r Carried>,
        allowed: &Allowed,
        clearance_m: f64,
    ) -> Edges<'a, 'r> {
        let pairs = self.pairs(robot, carried, allowed);
        Edges {
            checker: self,
            robot,
            carried,
            clearance_m,
            pairs,
            starts: Starts::default(),
        }
    }
}

impl Edges<'_, '_> {
    /// Checks the joint-space polyline `path`, as [`Checker::check`] does.
    pub fn check(&mut self, path: &[Joints]) -> Result<Clear, Blocked> {
        let mut pairs = self.pairs.clone();
        self.checker.sweep(
            path,
            self.robot,
            self.carried,
            &mut pairs,
            self.clearance_m,
            Some(&mut self.starts),
        )
    }
}
