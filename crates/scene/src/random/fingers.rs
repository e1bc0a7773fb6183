//! The `wide` preset's crowding rule: spots closer than any-yaw spacing allows, as long as
//! the open gripper's two fingers fit on at least one of the cube's two face pairs.
//!
//! A finger is a rectangle in plan, `finger_m` = [thickness t, width b]: for a grasp along
//! unit vector u at cube centre p, with the gripper open to w, the two fingers are centred at
//! p ± (w/2 + t/2) u, half extents t/2 along u and b/2 across it. A face pair is free when
//! both fingers, grown by [`FINGER_GAP_M`] on every side, touch no neighbouring pile (its
//! circumscribed circle, as its top's yaw may be any) and no other table or obstacle (its
//! footprint: anything beside the table may stand above its top). The gripper's body above
//! the fingers (36 x 75 mm on the RG2) lies within the fingers' span along u and within the
//! cube's own footprint across it, so with spots at least one cube diagonal apart it meets
//! nothing the fingers do not.
//!
//! A cube whose yaw is known (a start cube not yet moved) needs one of its two face pairs
//! free. A cube placed by a task ends at a yaw the planner's grasp decides, so it needs,
//! for every yaw, one of the two perpendicular pairs free: checked at [`YAW_STEPS`] yaws over
//! a quarter turn, with the gap widened by how far a finger corner moves between two of them.

use super::math;
use crate::Table;

/// Clearance between a finger and anything beside it: 5 mm, the verdict's placement
/// tolerance, so that a neighbour placed within tolerance still leaves the finger room.
pub const FINGER_GAP_M: f64 = 0.005;

/// Yaws checked over a quarter turn for a cube whose yaw is not known: every 5 degrees.
pub const YAW_STEPS: usize = 18;

/// One pile as the rule sees it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pile<'a> {
    /// World x, y of its spot.
    pub xy: [f64; 2],
    /// The circumscribed radius of its largest cube.
    pub radius_m: f64,
    /// Its top cube's yaw, if known.
    pub yaw: Option<f64>,
    /// The table it stands on.
    pub table: &'a str,
}

/// The fingers and everything beside the work tables they could meet.
#[derive(Debug, Clone)]
pub(super) struct Fingers<'a> {
    /// Finger centre's distance from the cube's centre along the grasp: w/2 + t/2.
    pub offset_m: f64,
    /// Half extents of a finger, [along the grasp, across], grown by the gap.
    pub half_m: [f64; 2],
    /// Every table (work tables, the robot's, obstacles), by name.
    pub blockers: Vec<(&'a str, &'a Table)>,
}

impl<'a> Fingers<'a> {
    /// The rule for a gripper open to `open_width_m` with fingers `finger_m`.
    pub fn new(open_width_m: f64, finger_m: [f64; 2], blockers: Vec<(&'a str, &'a Table)>) -> Self {
        Self {
            offset_m: open_width_m / 2.0 + finger_m[0] / 2.0,
            half_m: [
                finger_m[0] / 2.0 + FINGER_GAP_M,
                finger_m[1] / 2.0 + FINGER_GAP_M,
            ],
            blockers,
        }
    }

    /// The farthest a finger's corner reaches from the cube's centre.
    fn corner_m(&self) -> f64 {
        let along = self.offset_m + self.half_m[0];
        (along * along + self.half_m[1] * self.half_m[1]).sqrt()
    }

    /// Whether `pile` keeps a free face pair with `others` beside it.
    pub fn free(&self, pile: &Pile<'_>, others: &[Pile<'_>]) -> bool {
        let near: Vec<&Pile<'_>> = others
            .iter()
            .filter(|o| distance(o.xy, pile.xy) < self.corner_m() + o.radius_m + 0.01)
            .collect();
        match pile.yaw {
            Some(yaw) => {
                self.pair_free(pile, yaw, 0.0, &near)
                    || self.pair_free(pile, yaw + std::f64::consts::FRAC_PI_2, 0.0, &near)
            }
            None => {
                let step = std::f64::consts::FRAC_PI_2 / YAW_STEPS as f64;
                let slack = self.corner_m() * step / 2.0;
                (0..YAW_STEPS).all(|k| {
                    let yaw = step * k as f64;
                    self.pair_free(pile, yaw, slack, &near)
                        || self.pair_free(pile, yaw + std::f64::consts::FRAC_PI_2, slack, &near)
                })
            }
        }
    }

    /// Whether adding `new` leaves every pile, `new` and each of `others`, a free pair.
    pub fn all_free(&self, new: &Pile<'_>, others: &[Pile<'_>]) -> bool {
        if !self.free(new, others) {
            return false;
        }
        others.iter().enumerate().all(|(i, pile)| {
            let mut rest: Vec<Pile<'_>> = others
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, p)| *p)
                .collect();
            rest.push(*new);
            distance(pile.xy, new.xy) > self.corner_m() + new.radius_m + 0.01
                || self.free(pile, &rest)
        })
    }

    /// Whether both fingers of the grasp along `yaw` at `pile`, grown by `slack`, clear the
    /// piles `near` and every table but the pile's own.
    fn pair_free(&self, pile: &Pile<'_>, yaw: f64, slack: f64, near: &[&Pile<'_>]) -> bool {
        let (sin, cos) = math::sin_cos(yaw);
        let (u, v) = ([cos, sin], [-sin, cos]);
        let half = [self.half_m[0] + slack, self.half_m[1] + slack];
        [-1.0, 1.0].into_iter().all(|side: f64| {
            let c = [
                pile.xy[0] + side * self.offset_m * u[0],
                pile.xy[1] + side * self.offset_m * u[1],
            ];
            let finger = Finger { c, u, v, half };
            near.iter().all(|o| !finger.meets_circle(o.xy, o.radius_m))
                && self
                    .blockers
                    .iter()
                    .filter(|(name, _)| *name != pile.table)
                    .all(|(_, t)| !finger.meets_table(t))
        })
    }
}

/// A finger's grown rectangle: centre, unit axes, half extents along them.
struct Finger {
    c: [f64; 2],
    u: [f64; 2],
    v: [f64; 2],
    half: [f64; 2],
}

/// Horizontal distance between two points (as `layout`'s; kept here so the rule needs no
/// sibling but `math`).
fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl Finger {
    /// Whether the rectangle and the disc of `radius` about `p` overlap.
    fn meets_circle(&self, p: [f64; 2], radius: f64) -> bool {
        let d = [p[0] - self.c[0], p[1] - self.c[1]];
        let a = (dot(d, self.u).abs() - self.half[0]).max(0.0);
        let b = (dot(d, self.v).abs() - self.half[1]).max(0.0);
        a * a + b * b < radius * radius
    }

    /// Whether the rectangle and the table's (axis-aligned) footprint overlap (separating
    /// axes: the world's two and the finger's two).
    fn meets_table(&self, t: &Table) -> bool {
        let d = [t.center_m[0] - self.c[0], t.center_m[1] - self.c[1]];
        let th = [t.size_m[0] / 2.0, t.size_m[1] / 2.0];
        let finger_along = |axis: [f64; 2]| {
            self.half[0] * dot(self.u, axis).abs() + self.half[1] * dot(self.v, axis).abs()
        };
        let table_along = |axis: [f64; 2]| th[0] * axis[0].abs() + th[1] * axis[1].abs();
        [[1.0, 0.0], [0.0, 1.0], self.u, self.v]
            .into_iter()
            .all(|axis| dot(d, axis).abs() < finger_along(axis) + table_along(axis))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(center_m: [f64; 2], size_m: [f64; 2]) -> Table {
        Table {
            center_m,
            size_m,
            ..Table::default()
        }
    }

    #[test]
    fn a_neighbour_across_one_face_pair_leaves_the_other() {
        let own = table([0.0, 0.0], [1.0, 1.0]);
        let fingers = Fingers::new(0.08, [0.016, 0.020], vec![("own", &own)]);
        let pile = |x: f64, yaw| Pile {
            xy: [x, 0.0],
            radius_m: 0.06 * std::f64::consts::FRAC_1_SQRT_2,
            yaw,
            table: "own",
        };
        // 9 cm apart along x: the x pair is blocked (fingers reach 56 mm + 5 mm), y is free.
        let others = [pile(0.09, Some(0.0))];
        assert!(!fingers.pair_free(&pile(0.0, Some(0.0)), 0.0, 0.0, &[&others[0]]));
        assert!(fingers.free(&pile(0.0, Some(0.0)), &others));
        assert!(fingers.free(&pile(0.0, None), &others));
        // Neighbours on both sides along x and along y: no pair is free.
        let ring = [
            pile(0.09, None),
            Pile {
                xy: [0.0, 0.09],
                ..pile(0.0, None)
            },
        ];
        assert!(!fingers.free(&pile(0.0, Some(0.0)), &ring));
        // A wall (another table) beside the cube blocks the fingers that face it.
        let wall = table([0.07, 0.0], [0.04, 0.3]);
        let fingers = Fingers::new(0.08, [0.016, 0.020], vec![("own", &own), ("wall", &wall)]);
        assert!(!fingers.pair_free(&pile(0.0, Some(0.0)), 0.0, 0.0, &[]));
        assert!(fingers.free(&pile(0.0, Some(0.0)), &[]));
        assert!(!fingers.free(&pile(0.0, Some(0.0)), &[ring[1]]));
    }
}
