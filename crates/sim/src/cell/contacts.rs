//! Contact observations, fresh from the last step's solver: each pad's normal and friction
//! force, every touching pair, every contact force on the robot, and robot parts on a table.

use nalgebra::{Point3, Vector3};
use rapier3d::prelude::*;

use super::{Cell, MM_PER_M};
use crate::convert::{iso_from_pose, na_from_vector};

/// A robot part (link or pad) in contact with a table or the floor.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotTableContact {
    /// The robot body's display name (`link wrist_3_link`).
    pub body: String,
    /// The table's name (`floor` for the floor), with the depth of the contact and where the
    /// body is: `front (depth 1.2 mm, body at (0.400, 0.000, 0.800))`.
    pub table: String,
}

/// Two of the robot's own links with contact points between them in the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct SelfContact {
    /// The first link (URDF name, after fixed links were merged).
    pub a: String,
    /// The second link.
    pub b: String,
    /// The solver's contact points between them (speculative ones included: rapier makes
    /// them for colliders within its prediction distance, before they touch).
    pub points: usize,
    /// The sum of their normal impulses over dt, N (0 while they only approach).
    pub force_n: f64,
    /// Their colliders' distance now, m (0 when they overlap).
    pub distance_m: f64,
}

impl Cell {
    /// Every pair of the robot's own links with contact points in the last step, touching or
    /// not yet ([`SelfContact`]): what the self-contacts cost the solver, and a check that an
    /// ordinary run keeps the arm off itself.
    pub fn self_contacts(&self) -> Vec<SelfContact> {
        let dt = self.dt_s();
        let part = |c: ColliderHandle| self.robot_parts.iter().find(|p| p.collider == c);
        let mut out = Vec::new();
        for pair in self.world.narrow_phase.contact_pairs() {
            let (Some(a), Some(b)) = (part(pair.collider1), part(pair.collider2)) else {
                continue;
            };
            let points: usize = pair
                .manifolds()
                .iter()
                .map(|m| m.data.solver_contacts.len())
                .sum();
            if points == 0 {
                continue;
            }
            out.push(SelfContact {
                a: a.link.clone(),
                b: b.link.clone(),
                points,
                force_n: f64::from(pair.total_impulse_magnitude()) / dt,
                distance_m: self.pair_distance_m(pair),
            });
        }
        out
    }

    /// Normal contact force between the pads and the cubes, per finger, N (the solver's
    /// contact impulses divided by dt): left, right for the RG2.
    pub fn pad_forces_n(&self) -> Vec<f64> {
        self.pad_contacts().iter().map(|p| p.normal_n).collect()
    }

    /// Each finger's contact forces on the cubes in the last step: the normal force (the sum
    /// of its contact points' normal impulses over dt) and the friction force (the magnitude
    /// of the sum, per contact manifold, of the points' tangent impulses over dt; the points of
    /// one manifold share its tangent basis).
    pub fn pad_contacts(&self) -> Vec<control::PadContact> {
        let dt = self.dt_s();
        self.gripper
            .fingers
            .iter()
            .map(|finger| {
                let mut normal = 0.0f64;
                let mut friction = 0.0f64;
                let mut cubes = Vec::new();
                for cube in &self.cubes {
                    let mut touched = false;
                    for pad in &finger.colliders {
                        let Some(pair) = self.world.narrow_phase.contact_pair(*pad, cube.collider)
                        else {
                            continue;
                        };
                        for manifold in pair.solver_manifolds() {
                            let mut t = [0.0f64; 2];
                            for point in &manifold.points {
                                normal += f64::from(point.data.impulse) / dt;
                                t[0] += f64::from(point.data.tangent_impulse[0]);
                                t[1] += f64::from(point.data.tangent_impulse[1]);
                                touched |= point.data.impulse > 0.0;
                            }
                            friction += t[0].hypot(t[1]) / dt;
                        }
                    }
                    if touched {
                        cubes.push(cube.name.clone());
                    }
                }
                control::PadContact {
                    finger: finger.link.clone(),
                    normal_n: normal,
                    friction_n: friction,
                    cubes,
                }
            })
            .collect()
    }

    /// Names of cubes that touch a pad now.
    pub fn cubes_touching_pads(&self) -> Vec<&str> {
        self.cubes
            .iter()
            .filter(|c| {
                self.gripper.pad_colliders.iter().any(|pad| {
                    self.world
                        .narrow_phase
                        .contact_pair(*pad, c.collider)
                        .is_some_and(|p| p.has_any_active_contact())
                })
            })
            .map(|c| c.name.as_str())
            .collect()
    }

    /// Every pair of bodies touching now: the solver applied a normal force between them in
    /// the last step (fresh every step, unlike the narrow phase's recycled contact points,
    /// whose distances can be 5 cm stale). Pairs of two fixed bodies (the robot's base on its
    /// table) are left out; a robot link comes first in its pair.
    pub fn contacts(&self) -> Vec<control::Contact> {
        let dt = self.dt_s();
        let mut out = Vec::new();
        for pair in self.world.narrow_phase.contact_pairs() {
            let impulse = pair.total_impulse_magnitude();
            if impulse <= 0.0 {
                continue;
            }
            let body_of = |c: ColliderHandle| self.world.colliders.get(c).and_then(|c| c.parent());
            let (Some(b1), Some(b2)) = (body_of(pair.collider1), body_of(pair.collider2)) else {
                continue;
            };
            let dynamic =
                |b: RigidBodyHandle| self.world.bodies.get(b).is_some_and(|b| b.is_dynamic());
            if !dynamic(b1) && !dynamic(b2) {
                continue;
            }
            let (Some(a), Some(b)) = (self.body_ref(b1), self.body_ref(b2)) else {
                continue;
            };
            let (a, b) = if matches!(b, control::BodyRef::Link { .. })
                && !matches!(a, control::BodyRef::Link { .. })
            {
                (b, a)
            } else {
                (a, b)
            };
            out.push(control::Contact {
                a,
                b,
                force_n: f64::from(impulse) / dt,
                distance_m: self.pair_distance_m(pair),
            });
        }
        out
    }

    /// The distance between a pair's colliders now, m (0 when they overlap or one is gone).
    fn pair_distance_m(&self, pair: &ContactPair) -> f64 {
        match (
            self.world.colliders.get(pair.collider1),
            self.world.colliders.get(pair.collider2),
        ) {
            (Some(c1), Some(c2)) => rapier3d::parry::query::distance(
                c1.position(),
                c1.shape(),
                c2.position(),
                c2.shape(),
            )
            .map_or(0.0, |d| f64::from(d.distance)),
            _ => 0.0,
        }
    }

    /// The [`control::BodyRef`] of a body, from its display name.
    fn body_ref(&self, body: RigidBodyHandle) -> Option<control::BodyRef> {
        let name = self.body_names.get(&body)?;
        Some(if let Some(link) = name.strip_prefix("link ") {
            control::BodyRef::Link {
                link: link.to_string(),
                finger: self.gripper.fingers.iter().any(|f| f.link == link),
            }
        } else if let Some(cube) = name.strip_prefix("cube ") {
            control::BodyRef::Cube(cube.to_string())
        } else if let Some(table) = name.strip_prefix("table ") {
            control::BodyRef::Table(table.to_string())
        } else {
            control::BodyRef::Floor
        })
    }

    /// Every contact force on the robot's links and fingers in the last step, in the world:
    /// each contact point's normal impulse along the manifold's normal and its friction
    /// impulse in the manifold's tangent basis, over dt. The basis is the one rapier's solver
    /// builds from the normal for a multibody contact (the robot is one): the orthonormal
    /// vector of Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017), and the
    /// cross product, so the step's total friction impulse, which rapier keeps in those
    /// coordinates, is turned back into a world vector exactly.
    pub fn robot_contact_forces(&self) -> Vec<control::ContactForce> {
        let dt = self.dt_s();
        let mut out = Vec::new();
        let part = |c: ColliderHandle| self.robot_parts.iter().find(|p| p.collider == c);
        for pair in self.world.narrow_phase.contact_pairs() {
            if pair.total_impulse_magnitude() <= 0.0 {
                continue;
            }
            // The robot's side: +1 when it is collider1 (the impulses are on body 1), -1 when
            // it is collider2.
            let (robot, robot_collider, sign) = match (part(pair.collider1), part(pair.collider2)) {
                (Some(p), None) => (p, pair.collider1, 1.0),
                (None, Some(p)) => (p, pair.collider2, -1.0),
                _ => continue,
            };
            let Some(collider) = self.world.colliders.get(robot_collider) else {
                continue;
            };
            let world_from_collider = iso_from_pose(collider.position());
            for manifold in pair.solver_manifolds() {
                let normal = na_from_vector(manifold.data.normal);
                let force_dir1 = -normal;
                let tangent1 = orthonormal_vector(&force_dir1);
                let tangent2 = force_dir1.cross(&tangent1);
                for point in &manifold.points {
                    let n = f64::from(point.data.impulse);
                    let t = point.data.tangent_impulse;
                    let friction = tangent1 * f64::from(t[0]) + tangent2 * f64::from(t[1]);
                    // On body 1: -normal * n (pushed away from body 2) and the friction.
                    let on_body1 = -normal * n + friction;
                    let force = on_body1 * sign / dt;
                    if force.norm() == 0.0 {
                        continue;
                    }
                    let local = if sign > 0.0 {
                        point.local_p1
                    } else {
                        point.local_p2
                    };
                    let p = world_from_collider * Point3::from(na_from_vector(local));
                    out.push(control::ContactForce {
                        link: robot.link.clone(),
                        finger: robot.pad,
                        frame: robot.frame,
                        point_m: [p.x, p.y, p.z],
                        force_n: [force.x, force.y, force.z],
                    });
                }
            }
        }
        out
    }

    /// Robot parts (links, pads) in contact with a table or the floor now. The base link
    /// resting on its table does not count.
    pub fn robot_table_contacts(&self) -> Vec<RobotTableContact> {
        let mut out = Vec::new();
        let robot_colliders = self.robot_colliders.iter();
        for robot in robot_colliders.chain(&self.gripper.pad_colliders) {
            let Some(collider) = self.world.colliders.get(*robot) else {
                continue;
            };
            let Some(parent) = collider.parent() else {
                continue;
            };
            if self
                .world
                .bodies
                .get(parent)
                .is_some_and(|b| !b.is_dynamic())
            {
                continue;
            }
            for fixture in &self.fixtures {
                let Some(pair) = self
                    .world
                    .narrow_phase
                    .contact_pair(*robot, fixture.collider)
                else {
                    continue;
                };
                if let Some((_, contact)) = pair.find_deepest_contact()
                    && contact.dist <= 0.0
                {
                    let body = self.body_names.get(&parent).cloned().unwrap_or_default();
                    let at = self.body_pose(parent).translation.vector;
                    out.push(RobotTableContact {
                        body,
                        table: format!(
                            "{} (depth {:.1} mm, body at ({:.3}, {:.3}, {:.3}))",
                            fixture.name,
                            -f64::from(contact.dist) * MM_PER_M,
                            at.x,
                            at.y,
                            at.z
                        ),
                    });
                }
            }
        }
        out
    }
}

/// A unit vector orthogonal to the unit vector `n`: Duff et al., "Building an Orthonormal
/// Basis, Revisited" (JCGT 6(1), 2017), the construction rapier uses for contact tangents.
fn orthonormal_vector(n: &Vector3<f64>) -> Vector3<f64> {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    Vector3::new(b, sign + n.y * n.y * a, -n.y)
}
