//! The narrow phase's robot-robot pairs, skipped while they are provably too far apart to make
//! a contact: a pair-filter hook with a bound that follows the links' motion.
//!
//! Why: the robot's checked link pairs (docs/self-collision.md) collide in rapier, and the
//! compact wrist keeps their bounding boxes overlapping nearly always (`wrist_1`-`wrist_3`,
//! `forearm`-`wrist_3`, ...), so rapier computed their contact manifolds (cylinder against
//! cylinder, by GJK) every step: on the default scene about 250,000 of the 350,000 pair updates,
//! and not one of them with a contact. Rapier makes contacts only within its prediction
//! distance, so a pair farther apart than that has none, computed or not; the hook filters such
//! a pair out, which rapier treats as a pair without contacts.
//!
//! The bound is exact in the conservative direction: a collider's points move at most by its
//! translation plus its rotation angle times its reach (its farthest point from its frame's
//! origin), so the distance measured at some step, less both colliders' motion since, is never
//! more than the distance now. While that bound exceeds the prediction distance the pair is
//! filtered without a query; when it does not, the distance is measured again (the same query
//! the watch uses), and the pair goes to rapier when it is within the prediction distance.

use std::collections::HashMap;
use std::sync::Mutex;

use rapier3d::math::Pose;
use rapier3d::prelude::*;

/// A robot-robot pair's distance where it was last measured, and where both colliders were.
#[derive(Clone, Copy)]
struct Measured {
    distance: f32,
    pose1: Pose,
    pose2: Pose,
}

/// The hook's memory of the robot-robot pairs (see the module's doc).
#[derive(Default)]
pub(super) struct SelfPairs {
    /// Per collider pair (as rapier orders them).
    pairs: Mutex<HashMap<(ColliderHandle, ColliderHandle), Measured>>,
    /// rapier's prediction distance, m: a pair farther apart makes no contact.
    pub prediction_m: f32,
}

impl SelfPairs {
    pub fn new(prediction_m: f64) -> Self {
        Self {
            pairs: Mutex::default(),
            prediction_m: prediction_m as f32,
        }
    }

    /// Whether rapier must compute the pair's contacts: false only when the two colliders are
    /// farther apart than the prediction distance.
    pub fn admit(
        &self,
        key: (ColliderHandle, ColliderHandle),
        c1: &Collider,
        c2: &Collider,
    ) -> bool {
        // A poisoned lock only means another hook call panicked; the map is still whole.
        let mut pairs = self.pairs.lock().unwrap_or_else(|e| e.into_inner());
        let (pose1, pose2) = (*c1.position(), *c2.position());
        if let Some(m) = pairs.get(&key) {
            let moved = motion(&m.pose1, &pose1, c1.shape()) + motion(&m.pose2, &pose2, c2.shape());
            if m.distance - moved > self.prediction_m {
                return false;
            }
        }
        // An unsupported shape pair (none of the URDF's primitives) is always computed.
        let distance = rapier3d::parry::query::distance(&pose1, c1.shape(), &pose2, c2.shape())
            .map_or(0.0, |d| d.distance);
        pairs.insert(
            key,
            Measured {
                distance,
                pose1,
                pose2,
            },
        );
        distance <= self.prediction_m
    }
}

/// An upper bound on how far any point of `shape` moved between the collider poses `then` and
/// `now`, m: the translation plus the rotation angle times the shape's reach.
fn motion(then: &Pose, now: &Pose, shape: &dyn Shape) -> f32 {
    let sphere = shape.compute_local_bounding_sphere();
    let reach = sphere.center().length() + sphere.radius();
    let angle = then.rotation.angle_between(now.rotation);
    (now.translation - then.translation).length() + angle * reach
}
