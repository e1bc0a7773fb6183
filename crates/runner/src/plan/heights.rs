//! Carry heights: how high the TCP travels between the pick and the place, above everything
//! in the cell, and the raised heights tried when nothing is clear at the first.

use control::BodyRef;

use super::Planner;
use crate::clearance::World;

/// Extra carry heights tried when nothing is clear at the first, m.
const CARRY_RAISES_M: [f64; 3] = [0.0, 0.1, 0.2];

impl Planner<'_> {
    /// The carry height for moving `cube` between `a` and `b` (TCP z): above both by the
    /// approach height, and above every cube top and table top in the cell by the carry
    /// clearance plus what hangs below the TCP.
    fn carry_z(&self, world: &World, cube: &str, a_z: f64, b_z: f64) -> f64 {
        let size = self.scene.cubes.get(cube).map_or(0.05, |c| c.size_m);
        let approach = self.scene.motion.approach_height_m;
        let tallest = world
            .obstacles
            .iter()
            .filter_map(|o| match &o.body {
                BodyRef::Cube(name) if name != cube => {
                    let s = self.scene.cubes.get(name)?.size_m;
                    Some(o.world_from_obstacle.translation.z + s / 2.0)
                }
                BodyRef::Table(name) => Some(self.scene.tables.get(name)?.top_z_m),
                _ => None,
            })
            .fold(0.0, f64::max);
        (a_z.max(b_z) + approach).max(tallest + self.scene.motion.carry_clearance_m + size / 2.0)
    }

    /// The carry heights to try, in order: [`Self::carry_z`], then raised by each of
    /// [`CARRY_RAISES_M`].
    pub(super) fn carry_heights(&self, world: &World, cube: &str, a_z: f64, b_z: f64) -> [f64; 3] {
        let carry_z = self.carry_z(world, cube, a_z, b_z);
        CARRY_RAISES_M.map(|raise| carry_z + raise)
    }
}
