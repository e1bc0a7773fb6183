//! Friction materials: what each collider is made of, and the contact-modification hook that
//! gives every pair the scene's coefficient and keeps each pad-cube contact's friction anchor.

use std::collections::HashMap;
use std::sync::Mutex;

use rapier3d::prelude::*;

/// Friction between robot links (other than the pads) and anything else; also the floor's own
/// coefficient (the floor has no scene key).
pub const ROBOT_FRICTION: f64 = 0.5;

/// What a collider is made of; [`Materials::tag`] of it is the collider's user data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Material {
    /// A robot link other than a pad.
    Robot,
    /// A pad link's collider.
    Pad,
    /// The table of this scene index (`scene.tables` order).
    Table(usize),
    /// The floor.
    Floor,
    /// The cube of this scene index.
    Cube(usize),
}

/// Exact pairwise friction, applied by a contact-modification hook.
///
/// rapier combines two colliders' coefficients with one rule per pair; no single rule yields
/// the scene's numbers for every pair. So every cube collider carries `MODIFY_SOLVER_CONTACTS`
/// and the hook writes the coefficient of the pair ([`Materials::friction`]):
///
/// - pad-cube: `gripper.pad_friction`, exactly;
/// - cube-cube: the smaller of the two cubes' `friction`;
/// - cube-table: the smaller of the cube's and the table's `friction` (the same rule as
///   cube-cube: the slipperier surface decides, so a waxed table slides every cube and a
///   rubber one grips none better than the cube allows; the defaults, 0.5 and 0.5, give 0.5);
/// - cube-floor and cube-robot link: the cube's `friction` (neither has a key of its own).
///
/// The pairs without a cube are not hooked: a table collider carries its `friction` with
/// rapier's `Min` combine rule, so a robot link on a table gets the smaller of
/// [`ROBOT_FRICTION`] and the table's, the same rule again.
pub(super) struct Materials {
    /// `gripper.pad_friction`.
    pub pad_friction: f64,
    /// Each cube's `friction`, in scene order.
    pub cube_friction: Vec<f64>,
    /// Each table's `friction`, in scene order.
    pub table_friction: Vec<f64>,
    /// The pad-cube friction anchors (`physics.pad_friction_anchors`), `None` when off.
    pub anchors: Option<PadAnchors>,
    /// The robot-robot pairs the narrow phase may skip (`super::self_pairs`).
    pub self_pairs: super::self_pairs::SelfPairs,
    /// Each table's belt velocity while its belt runs (`super::line`), by table index.
    pub belt_velocity: Vec<Option<Vector>>,
}

/// A pad-cube contact drifts at most this far from its anchor before the anchor lets go, m: a
/// drift past it is a slip, and the contact re-anchors where the cube now is.
///
/// Why 0.5 mm: it is the backstop for a slip the sliding test ([`PAD_ANCHOR_STICK_M`]) misses,
/// such as a twist whose friction sum stays under the cone. A held cube drifts under 1 µm
/// between steps and never comes near it, and it is the in-hand bound the quality suite holds
/// grasps to, so a grasp that drifts this far fails that check anyway.
pub const PAD_ANCHOR_SLIP_M: f32 = 5e-4;

/// A pair whose friction, summed over its contacts in the last substep of the last step, is
/// at least this fraction of mu times their normal force is at the edge of the friction cone.
const SLIDING_FRACTION: f32 = 0.95;

/// A pair at the edge of the cone whose cube has also drifted this far from the anchor is
/// sliding, and the anchor follows the cube (the plastic part of an elasto-plastic friction
/// model): at most this much of a slip is ever pulled back, m.
///
/// Why both conditions: friction at the cone alone is no slip. Two pads can hold a wound-up
/// couple of friction at 95-98 % of mu N while the cube stands still (squeezed on the table
/// in random scene 101, or carried in the body-order test's robot-first order); re-anchoring
/// on that alone let the first turn 0.73° in the hand and gave the second back its 0.4 mm
/// creep. A held cube drifts under 1 µm between steps, a sliding one by its speed times the
/// step (1 mm/s: 8 µm), so 20 µm tells them apart within a few steps of a real slip.
const PAD_ANCHOR_STICK_M: f32 = 2e-5;

/// Static friction with memory for the pad-cube contacts: each pair's anchor is the cube's
/// pose in the pad body's frame where the contact began (or last slipped).
///
/// rapier anchors a contact's friction at its last full narrow-phase update, which for a pair
/// with a contact hook is every step: the solver pulls the cube back to where the step began,
/// never to where the grip began, so the small tangential drift each step leaves (0.37 µm for
/// a held cube, toward the palm whatever the grip, friction, gravity, pad size or servo
/// stiffness) adds up, 0.2-1 mm per carry. The hook asks the solver to close the drift from
/// the anchor instead, through each contact's tangent velocity (rapier's moving-surface term):
/// the pad's surface is treated as moving by minus the drift over one step, so friction pulls
/// the cube back. The friction force stays within mu times the normal force per contact (the
/// solver clamps it), so a grip below Coulomb's bound still slips; and the cube's state is
/// never written.
#[derive(Default)]
pub(super) struct PadAnchors {
    /// Per collider pair (as rapier orders them): the anchor, second body in the first's
    /// frame, and the step it was last seen in contact.
    pairs: Mutex<HashMap<(ColliderHandle, ColliderHandle), (Pose, u64)>>,
    /// The step being taken (set by the cell before each step).
    pub step: u64,
    /// The step's length, s.
    pub dt_s: f32,
}

impl PadAnchors {
    pub fn new(dt_s: f64) -> Self {
        Self {
            pairs: Mutex::default(),
            step: 0,
            dt_s: dt_s as f32,
        }
    }

    /// Sets each solver contact's tangent velocity to bring the cube back to the anchor within
    /// one step; re-anchors a pair that was not in contact in the previous step, that drifted
    /// past [`PAD_ANCHOR_SLIP_M`], or that slides ([`PAD_ANCHOR_STICK_M`]).
    fn hold(
        &self,
        key: (ColliderHandle, ColliderHandle),
        poses: (Pose, Pose),
        rigid: &mut ModifiableManifold<'_>,
    ) {
        // A poisoned lock only means another hook call panicked; the map is still whole.
        let mut pairs = self.pairs.lock().unwrap_or_else(|e| e.into_inner());
        if rigid.solver_contacts.is_empty() {
            pairs.remove(&key);
            return;
        }
        let (pose1, pose2) = poses;
        let relative = pose1.inverse() * pose2;
        let (mut normal_impulse, mut friction_impulse) = (0.0, 0.0);
        for point in &rigid.manifold.points {
            normal_impulse += point.data.warmstart_impulse;
            friction_impulse += point.data.warmstart_tangent_impulse.norm();
        }
        let saturated = normal_impulse > 0.0
            && friction_impulse >= SLIDING_FRACTION * *rigid.friction * normal_impulse;
        let entry = pairs.entry(key).or_insert((relative, self.step));
        let seen_last_step = entry.1 + 1 >= self.step;
        entry.1 = self.step;
        if !seen_last_step {
            entry.0 = relative; // the contact is new again: anchor where it begins
            return;
        }
        let anchor = entry.0;
        let normal = *rigid.normal;
        let mut worst: f32 = 0.0;
        let mut velocities = Vec::with_capacity(rigid.solver_contacts.len());
        for contact in rigid.solver_contacts.iter() {
            // The contact point on the cube's side, and where that material point would be
            // had the cube stayed at its anchor in the pad's frame.
            let point = contact.anchor2;
            let anchored =
                pose1.transform_point(anchor.transform_point(pose2.inverse_transform_point(point)));
            let drift = point - anchored;
            let tangential = drift - normal * drift.dot(normal);
            worst = worst.max(tangential.length());
            velocities.push(-tangential / self.dt_s);
        }
        if worst > PAD_ANCHOR_SLIP_M || (saturated && worst > PAD_ANCHOR_STICK_M) {
            // A slip: let go, and hold from where the cube now is.
            entry.0 = relative;
            return;
        }
        for (contact, v) in rigid.solver_contacts.iter_mut().zip(velocities) {
            contact.tangent_velocity = v;
        }
    }
}

impl Materials {
    const ROBOT: u128 = 0;
    const PAD: u128 = 1;
    const FLOOR: u128 = 2;
    const CUBE0: u128 = 3;
    /// Tables count from here, far above any cube index.
    const TABLE0: u128 = 1 << 64;

    /// The collider user data that marks `m`.
    pub fn tag(m: Material) -> u128 {
        match m {
            Material::Robot => Self::ROBOT,
            Material::Pad => Self::PAD,
            Material::Floor => Self::FLOOR,
            Material::Table(i) => Self::TABLE0 + i as u128,
            Material::Cube(i) => Self::CUBE0 + i as u128,
        }
    }

    fn material(tag: u128) -> Material {
        match tag {
            Self::PAD => Material::Pad,
            Self::FLOOR => Material::Floor,
            t if t >= Self::TABLE0 => Material::Table((t - Self::TABLE0) as usize),
            t if t >= Self::CUBE0 => Material::Cube((t - Self::CUBE0) as usize),
            _ => Material::Robot,
        }
    }

    /// The friction coefficient of the pair `a`-`b` (the rules in [`Materials`]).
    pub fn friction(&self, a: Material, b: Material) -> f64 {
        use Material::*;
        match (a, b) {
            (Cube(i), Cube(j)) => self.cube_friction[i].min(self.cube_friction[j]),
            (Cube(_), Pad) | (Pad, Cube(_)) => self.pad_friction,
            (Cube(i), Table(t)) | (Table(t), Cube(i)) => {
                self.cube_friction[i].min(self.table_friction[t])
            }
            (Cube(i), _) | (_, Cube(i)) => self.cube_friction[i],
            (Table(t), _) | (_, Table(t)) => ROBOT_FRICTION.min(self.table_friction[t]),
            _ => ROBOT_FRICTION,
        }
    }
}

impl PhysicsHooks for Materials {
    /// Every robot collider carries `FILTER_CONTACT_PAIRS`: a pair of two robot colliders
    /// farther apart than the prediction distance is left out (`super::self_pairs`), every
    /// other pair gets rapier's default flags, as it would without the hook.
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        let c1 = &context.colliders[context.collider1];
        let c2 = &context.colliders[context.collider2];
        let robot =
            |c: &Collider| matches!(Self::material(c.user_data), Material::Robot | Material::Pad);
        if !(robot(c1) && robot(c2)) {
            return Some(SolverFlags::default());
        }
        self.self_pairs
            .admit((context.collider1, context.collider2), c1, c2)
            .then(SolverFlags::default)
    }

    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let a = Self::material(context.colliders[context.collider1].user_data);
        let b = Self::material(context.colliders[context.collider2].user_data);
        let mu = self.friction(a, b) as f32;
        let pad_cube = matches!(
            (a, b),
            (Material::Pad, Material::Cube(_)) | (Material::Cube(_), Material::Pad)
        );
        let poses = match (context.rigid_body1, context.rigid_body2) {
            (Some(b1), Some(b2)) => Some((
                *context.bodies[b1].position(),
                *context.bodies[b2].position(),
            )),
            _ => None,
        };
        let key = (context.collider1, context.collider2);
        // A running belt under a cube: its surface moves (the cube is body 2 of the pair's
        // relative velocity when the belt is body 1).
        let belt = match (a, b) {
            (Material::Table(t), Material::Cube(_)) => self.belt_velocity[t],
            (Material::Cube(_), Material::Table(t)) => self.belt_velocity[t].map(|v| -v),
            _ => None,
        };
        if let Some(rigid) = context.rigid_mut() {
            *rigid.friction = mu;
            if let Some(v) = belt {
                for contact in rigid.solver_contacts.iter_mut() {
                    contact.tangent_velocity = v;
                }
            }
            if let (true, Some(anchors), Some(poses)) = (pad_cube, &self.anchors, poses) {
                anchors.hold(key, poses, rigid);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn materials() -> Materials {
        Materials {
            pad_friction: 0.8,
            cube_friction: vec![0.5, 0.3],
            table_friction: vec![0.5, 0.1, 0.9],
            anchors: None,
            self_pairs: super::super::self_pairs::SelfPairs::new(0.01),
            belt_velocity: vec![None; 3],
        }
    }

    #[test]
    fn each_pair_gets_the_documented_coefficient() {
        use Material::*;
        let m = materials();
        // Both orders give the same coefficient.
        for (a, b, mu) in [
            (Cube(0), Pad, 0.8),
            (Cube(0), Cube(1), 0.3),
            (Cube(0), Table(0), 0.5),
            (Cube(0), Table(1), 0.1), // the slipperier table decides
            (Cube(1), Table(2), 0.3), // the slipperier cube decides
            (Cube(1), Floor, 0.3),
            (Cube(1), Robot, 0.3),
            (Table(1), Robot, 0.1),
            (Table(2), Robot, ROBOT_FRICTION),
            (Floor, Robot, ROBOT_FRICTION),
        ] {
            assert_eq!(m.friction(a, b), mu, "{a:?}-{b:?}");
            assert_eq!(m.friction(b, a), mu, "{b:?}-{a:?}");
        }
    }

    #[test]
    fn tags_name_their_material_back() {
        for m in [
            Material::Robot,
            Material::Pad,
            Material::Floor,
            Material::Table(0),
            Material::Table(7),
            Material::Cube(0),
            Material::Cube(12),
        ] {
            assert_eq!(Materials::material(Materials::tag(m)), m);
        }
    }
}
