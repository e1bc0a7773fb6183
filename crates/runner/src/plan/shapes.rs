//! The fixed joint-move templates: the straight joint-space move, the pan turned first, the
//! pan turned last, and both through a compact posture; the first clear one is the path.

use std::f64::consts::FRAC_PI_2;

use control::{BodyRef, Joints};

use super::Planner;
use crate::clearance::{Blocked, Carried, Clear, RobotGeometry, World};

impl Planner<'_> {
    /// The joint path from `a` to `b` that is clear: straight, pan first, pan last, or through
    /// a compact posture; the straight path's obstruction if none is.
    pub(super) fn joint_path(
        &self,
        world: &World,
        a: &Joints,
        b: &Joints,
        robot: Option<&RobotGeometry>,
        carried: Option<&Carried>,
    ) -> Result<(Vec<Joints>, Option<Clear>), Blocked> {
        let allowed = self.allowed_shoulder();
        let clearance = self.scene.motion.clearance_m;
        let mut pan_first = *a;
        pan_first[0] = b[0];
        let mut pan_last = *b;
        pan_last[0] = a[0];
        // Compact: upper arm up, forearm folded forward and down over the base, wrist as is.
        let compact =
            |q: &Joints| -> Joints { [q[0], -FRAC_PI_2, q[2].signum() * 2.3, q[3], q[4], q[5]] };
        let options: Vec<Vec<Joints>> = vec![
            vec![*a, *b],
            vec![*a, pan_first, *b],
            vec![*a, pan_last, *b],
            vec![*a, compact(a), compact(b), *b],
        ];
        let mut first_block = None;
        for path in options {
            if path.iter().any(|q| !self.model.limits.contains(q)) {
                continue;
            }
            match self.check(world, &path, robot, carried, &allowed, clearance) {
                Ok(clear) => return Ok((dedup(path), clear)),
                Err(blocked) => {
                    first_block.get_or_insert(blocked);
                }
            }
        }
        Err(first_block.unwrap_or(Blocked {
            part: "the arm".into(),
            body: BodyRef::Floor,
            distance_m: 0.0,
            at_fraction: 0.0,
            clear_fraction: 0.0,
        }))
    }
}

fn dedup(path: Vec<Joints>) -> Vec<Joints> {
    let mut out: Vec<Joints> = Vec::with_capacity(path.len());
    for q in path {
        if out
            .last()
            .is_none_or(|p| (0..6).any(|i| (p[i] - q[i]).abs() > 1e-12))
        {
            out.push(q);
        }
    }
    out
}
