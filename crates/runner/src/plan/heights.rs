//! Carry heights: how high the TCP travels between the pick and the place.
//!
//! The first height is local: above what lies under and along the route (the arc about the
//! base from the cube to the target, the way the pan turns, and the straight line between
//! them), each within [`ROUTE_MARGIN_M`] of it, by the carry clearance plus what hangs below
//! the TCP. A pillar across the cell does not lift a transfer that passes nowhere near it.
//! Then the global height of the seed's planner (above everything in the cell) and it raised,
//! for the templates; last the lowest height a task can carry at (the approach height above
//! both ends), for the search to route around what the local height would clear. The
//! collision check, not this estimate, is the judge of every height.

use control::BodyRef;
use nalgebra::{Vector2, Vector3};

use super::Planner;
use crate::clearance::World;

/// Raised heights tried above the global one when nothing is clear there, m.
const CARRY_RAISES_M: [f64; 2] = [0.1, 0.2];
/// How far from the route (horizontally) a thing counts as under it, m: the hand's reach
/// around the TCP (an RG2 with a cube: about 0.1 m) and some room.
pub(super) const ROUTE_MARGIN_M: f64 = 0.15;
/// Points along each route curve at which the margin is measured.
const ROUTE_SAMPLES: usize = 48;
/// Heights closer than this are one, m.
const SAME_HEIGHT_M: f64 = 1e-3;

/// One carry height to try, and whether the search pass tries it too.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Height {
    pub z: f64,
    pub search: bool,
}

/// A thing's footprint and top, for the height estimate.
struct Footprint {
    center: Vector2<f64>,
    half: Vector2<f64>,
    top_z: f64,
}

impl Footprint {
    /// Horizontal distance from `p` to the footprint (0 inside).
    fn distance(&self, p: &Vector2<f64>) -> f64 {
        let d = (p - self.center).abs() - self.half;
        d.sup(&Vector2::zeros()).norm()
    }
}

impl Planner<'_> {
    fn footprints(&self, world: &World, cube: &str) -> Vec<Footprint> {
        world
            .obstacles
            .iter()
            .filter_map(|o| {
                let c = o.world_from_obstacle.translation.vector.xy();
                match &o.body {
                    BodyRef::Cube(name) if name != cube => {
                        let s = self.scene.cubes.get(name)?.size_m;
                        // Any yaw: the half diagonal.
                        let r = s * std::f64::consts::FRAC_1_SQRT_2;
                        Some(Footprint {
                            center: c,
                            half: Vector2::new(r, r),
                            top_z: o.world_from_obstacle.translation.z + s / 2.0,
                        })
                    }
                    BodyRef::Table(name) => {
                        let t = self.scene.tables.get(name)?;
                        Some(Footprint {
                            center: Vector2::new(t.center_m[0], t.center_m[1]),
                            half: Vector2::new(t.size_m[0] / 2.0, t.size_m[1] / 2.0),
                            top_z: t.top_z_m,
                        })
                    }
                    _ => None,
                }
            })
            .collect()
    }

    /// Points of the route from `a` to `b` (horizontal): the arc about the base the shorter
    /// way, its radius going linearly from one end's to the other's, and the straight line.
    fn route_points(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Vec<Vector2<f64>> {
        let base = self.world_from_base.translation.vector.xy();
        let (ra, rb) = (a.xy() - base, b.xy() - base);
        let (aa, ab) = (ra.y.atan2(ra.x), rb.y.atan2(rb.x));
        let turn = super::wrap(ab - aa);
        let mut out = Vec::with_capacity(2 * ROUTE_SAMPLES + 2);
        for k in 0..=ROUTE_SAMPLES {
            let s = k as f64 / ROUTE_SAMPLES as f64;
            let r = ra.norm() + (rb.norm() - ra.norm()) * s;
            let angle = aa + turn * s;
            out.push(base + r * Vector2::new(angle.cos(), angle.sin()));
            out.push(a.xy() + (b.xy() - a.xy()) * s);
        }
        out
    }

    /// The local carry height for moving `cube` from `a` to `b` (world positions of the cube
    /// and the target): above both by the approach height, and above every cube top and
    /// table top within [`ROUTE_MARGIN_M`] of the route by the carry clearance plus what
    /// hangs below the TCP.
    fn local_carry_z(&self, world: &World, cube: &str, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        let points = self.route_points(a, b);
        let tallest = self
            .footprints(world, cube)
            .iter()
            .filter(|f| points.iter().any(|p| f.distance(p) <= ROUTE_MARGIN_M))
            .map(|f| f.top_z)
            .fold(0.0, f64::max);
        self.above(a.z, b.z).max(self.over(cube, tallest))
    }

    /// The lowest carry height: the approach height above both ends.
    fn above(&self, a_z: f64, b_z: f64) -> f64 {
        a_z.max(b_z) + self.scene.motion.approach_height_m
    }

    /// The TCP height that carries `cube` over a top at `top_z` by the carry clearance.
    fn over(&self, cube: &str, top_z: f64) -> f64 {
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        top_z + self.scene.motion.carry_clearance_m + size / 2.0
    }

    /// The carry heights to try, in order: the local height (search pass too), the global
    /// one above everything in the cell and it raised by [`CARRY_RAISES_M`], and the lowest
    /// (search pass too). Duplicates are dropped.
    pub(super) fn carry_heights(
        &self,
        world: &World,
        cube: &str,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
    ) -> Vec<Height> {
        let local = self.local_carry_z(world, cube, a, b);
        let tallest = self
            .footprints(world, cube)
            .iter()
            .map(|f| f.top_z)
            .fold(0.0, f64::max);
        let global = self.above(a.z, b.z).max(self.over(cube, tallest));
        let lowest = self.above(a.z, b.z);
        let mut out: Vec<Height> = Vec::new();
        let mut push = |z: f64, search: bool| {
            if let Some(h) = out.iter_mut().find(|h| (h.z - z).abs() < SAME_HEIGHT_M) {
                h.search |= search;
            } else {
                out.push(Height { z, search });
            }
        };
        push(local, true);
        push(global, false);
        for raise in CARRY_RAISES_M {
            push(global + raise, false);
        }
        push(lowest, true);
        out
    }
}
