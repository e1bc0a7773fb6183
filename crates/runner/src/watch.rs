//! The watch: after every step, what the run checks for failures (contacts, joint torques,
//! following errors, the held and the released cube, the cubes nobody handles) and the grasp
//! figures it measures.
//!
//! The watch is the judge's eye, not the controller's: it reads ground truth from the plant
//! (where every cube is, which bodies touch), compares like with like (a held cube's true
//! pose in the hand against its true pose when the grip was made), and never feeds what it
//! sees back into the controller. Perception noise can therefore not fake a slip.

use std::collections::{BTreeMap, BTreeSet};

use control::{BodyRef, Contact, Joints, PadContact, Plant};
use kinematics::UrModel;
use nalgebra::{Isometry3, Vector3};
use scene::Scene;

use crate::failure::FailureKind;
use crate::plan::Phase;
use crate::report::{GraspReport, short_number};

/// A held cube that moved more than this relative to the TCP has slipped, m.
pub const SLIP_THRESHOLD_M: f64 = 0.005;
/// A held cube farther than this from where it was grasped has been dropped, m.
pub const DROP_THRESHOLD_M: f64 = 0.03;
/// A released cube that ends up lower than its release by more than the release height,
/// the place gap and this has fallen farther than it was released above its support, m.
pub const RELEASE_FALL_TOLERANCE_M: f64 = 0.005;
/// A robot contact counts as a touch (a collision when it is not allowed) when a fresh
/// geometric query puts the two bodies this close: the solver also pushes on pairs a few
/// millimetres apart (speculative contacts, stale contact points), which are not touches, m.
pub const TOUCH_DISTANCE_M: f64 = 0.001;
/// The held cube's measured acceleration is its centre's position differenced twice over
/// this many steps (at 120 Hz, 25 ms): one step's second difference of a body in contact is
/// dominated by the solver's micrometre corrections (1 um / dt^2 is 0.14 m/s^2), which are
/// not a load the pads carry for long.
pub const ACCEL_WINDOW_STEPS: usize = 3;
/// Friction utilisation is measured only while a pad presses with at least this fraction of
/// the commanded grip force (the ratio means nothing while the contact builds up).
const UTILISATION_MIN_LOAD: f64 = 0.1;

/// A failure the watch found: what, which cube, and the sentence.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Finding {
    pub kind: FailureKind,
    pub cube: Option<String>,
    pub detail: String,
}

/// The cube in the hand, and the figures of its grasp so far.
#[derive(Debug, Clone)]
pub(crate) struct Held {
    pub cube: String,
    /// Its true pose in the TCP frame when the grip was made.
    pub tcp_from_cube: Isometry3<f64>,
    /// The bodies it touched when the grip was made (its support: the lift starts there).
    pub resting_on: BTreeSet<BodyRef>,
    /// Its mass as the scene gives it (the payload the arm's model expects).
    pub mass_kg: f64,
    pub grasp: GraspReport,
    /// Its centre's last positions in the world (ground truth), newest last, for the
    /// measured acceleration: `2 ACCEL_WINDOW_STEPS + 1` at most.
    pub recent_m: Vec<Vector3<f64>>,
}

/// A cube just released, watched until it rests.
#[derive(Debug, Clone)]
pub(crate) struct Released {
    pub cube: String,
    /// Its centre's height at the release, m.
    pub release_z_m: f64,
    /// How far it should fall: the release height and the place gap, m.
    pub expected_fall_m: f64,
    pub reported: bool,
}

/// The watch's state during a mission.
pub(crate) struct Watch {
    pub pad_friction: f64,
    pub force_n: f64,
    pub disturb_tolerance_m: f64,
    pub torque_bound_nm: Joints,
    pub following_error_rad: f64,
    pub following_error_time_s: f64,
    pub gravity: Vector3<f64>,
    /// The cube of the current task (the fingers may touch it).
    pub task_cube: Option<String>,
    pub phase: Option<Phase>,
    pub held: Option<Held>,
    pub released: Option<Released>,
    /// Where the cubes nobody handles were when the task began (the task's cube too, until
    /// the fingers close on it).
    pub watched: BTreeMap<String, Isometry3<f64>>,
    /// What the held cube may touch while it is placed.
    pub place_support: Option<BodyRef>,
    /// How long some joint has been beyond the following error, s.
    pub lagging_s: f64,
    /// Largest torque deviation seen per joint (for the report's figures), N·m.
    pub peak_torque_deviation_nm: Joints,
    pub disturbance: Option<Finding>,
}

impl Watch {
    pub fn new(scene: &Scene) -> Watch {
        Watch {
            pad_friction: scene.gripper.pad_friction,
            force_n: scene.gripper.force_n,
            disturb_tolerance_m: scene.verdict.disturb_tolerance_m,
            torque_bound_nm: scene.robot.protective_stop_torque_nm,
            following_error_rad: scene.robot.following_error_rad,
            following_error_time_s: scene.robot.following_error_time_s,
            gravity: Vector3::from(scene.physics.gravity_m_s2),
            task_cube: None,
            phase: None,
            held: None,
            released: None,
            watched: BTreeMap::new(),
            place_support: None,
            lagging_s: 0.0,
            peak_torque_deviation_nm: [0.0; 6],
            disturbance: None,
        }
    }

    /// Checks contacts: a robot link touching anything, a finger touching anything but the
    /// task's cube, the held cube touching anything but its support (at the lift's start) or
    /// its target (at the place's end).
    pub fn contacts(&self, contacts: &[Contact]) -> Option<Finding> {
        let task_cube = self.task_cube.as_ref().map(|c| BodyRef::Cube(c.clone()));
        for c in contacts.iter().filter(|c| c.distance_m <= TOUCH_DISTANCE_M) {
            match &c.a {
                BodyRef::Link { link, finger } => {
                    let allowed = *finger && task_cube.as_ref() == Some(&c.b);
                    if !allowed {
                        return Some(Finding {
                            kind: FailureKind::Collision,
                            cube: cube_name(&c.b),
                            detail: format!(
                                "{link} touched {} with {:.1} N{}",
                                c.b,
                                c.force_n,
                                self.during()
                            ),
                        });
                    }
                }
                _ => {
                    let Some(held) = &self.held else { continue };
                    let me = BodyRef::Cube(held.cube.clone());
                    let other = if c.a == me {
                        &c.b
                    } else if c.b == me {
                        &c.a
                    } else {
                        continue;
                    };
                    if matches!(other, BodyRef::Link { .. }) {
                        continue;
                    }
                    if !self.may_rest_on(held, other) {
                        return Some(Finding {
                            kind: FailureKind::Collision,
                            cube: Some(held.cube.clone()),
                            detail: format!(
                                "the held cube {} touched {other} with {:.1} N{}",
                                held.cube,
                                c.force_n,
                                self.during()
                            ),
                        });
                    }
                }
            }
        }
        None
    }

    /// Whether the held cube may touch `other` now: its support at the lift's start, its
    /// target at the place's end (and its old support again while it is let go there).
    fn may_rest_on(&self, held: &Held, other: &BodyRef) -> bool {
        match self.phase {
            Some(Phase::Close | Phase::Lift) => held.resting_on.contains(other),
            Some(Phase::Place | Phase::Release) => {
                self.place_support.as_ref() == Some(other)
                    || held.resting_on.contains(other) && self.phase == Some(Phase::Release)
            }
            _ => false,
        }
    }

    /// Whether the held cube stands on what it may rest on (its support at the lift's start,
    /// its target at the place's end), touching it within [`TOUCH_DISTANCE_M`]: then part of
    /// its weight goes into the support, and the pads squeeze it there. Touching anything
    /// else is a collision ([`Self::contacts`]), not a rest.
    pub fn held_cube_supported(&self, contacts: &[Contact]) -> bool {
        let Some(held) = &self.held else { return false };
        let me = BodyRef::Cube(held.cube.clone());
        contacts
            .iter()
            .filter(|c| c.distance_m <= TOUCH_DISTANCE_M)
            .any(|c| {
                let other = if c.a == me {
                    &c.b
                } else if c.b == me {
                    &c.a
                } else {
                    return false;
                };
                !matches!(other, BodyRef::Link { .. }) && self.may_rest_on(held, other)
            })
    }

    fn during(&self) -> String {
        self.phase
            .map(|p| format!(" during the {}", p.as_str()))
            .unwrap_or_default()
    }

    /// The torque the contacts exert on each joint, N·m: joint `i + 1` turns about z of DH
    /// frame `i` through its origin, and feels every force on a part beyond it.
    pub fn contact_torques_nm(
        model: &UrModel,
        world_from_base: &Isometry3<f64>,
        q: &Joints,
        forces: &[control::ContactForce],
    ) -> Joints {
        let frames = model.base_from_dh_frames(q);
        std::array::from_fn(|i| {
            let f = world_from_base * frames[i];
            let axis = f.rotation * Vector3::z();
            forces
                .iter()
                .filter(|c| c.frame > i)
                .map(|c| {
                    let lever = Vector3::from(c.point_m) - f.translation.vector;
                    axis.cross(&lever).dot(&Vector3::from(c.force_n))
                })
                .sum()
        })
    }

    /// The torque the arm's model expects the payload to exert on each joint: the held cube's
    /// weight at its centre (the links' own weight is compensated; nothing else should touch
    /// the robot), N·m.
    pub fn payload_torques_nm(
        &self,
        model: &UrModel,
        world_from_base: &Isometry3<f64>,
        q: &Joints,
        world_from_cube: Option<&Isometry3<f64>>,
    ) -> Joints {
        let (Some(held), Some(cube)) = (&self.held, world_from_cube) else {
            return [0.0; 6];
        };
        Self::load_torques_nm(
            model,
            world_from_base,
            q,
            &cube.translation.vector,
            &(self.gravity * held.mass_kg),
        )
    }

    /// The torque a force `force_n` (world frame) at `point_m`, carried by the last link,
    /// exerts on each joint, N·m: a payload's weight.
    pub fn load_torques_nm(
        model: &UrModel,
        world_from_base: &Isometry3<f64>,
        q: &Joints,
        point_m: &Vector3<f64>,
        force_n: &Vector3<f64>,
    ) -> Joints {
        let force = control::ContactForce {
            link: String::new(),
            finger: false,
            frame: 6,
            point_m: (*point_m).into(),
            force_n: (*force_n).into(),
        };
        Self::contact_torques_nm(model, world_from_base, q, &[force])
    }

    /// Checks the torques the contacts exert on the joints against the model's: the
    /// protective stop. `supported`: the held cube stands on its support
    /// ([`Self::held_cube_supported`]).
    ///
    /// While it stands there, the model cannot tell how much of its weight the support takes
    /// (at the lift's start, the place's end), so a deviation of up to the payload's own
    /// torque is the payload, and the bound widens by it. Carried free, the pads take all of
    /// it and the bound is `robot.protective_stop_torque_nm` alone: a widened bound would let
    /// a 2 kg cube carried at arm's length press on an obstacle with 12 N·m more at the
    /// shoulder before the arm stopped.
    pub fn torques(
        &mut self,
        felt: &Joints,
        modelled: &Joints,
        supported: bool,
    ) -> Option<Finding> {
        for i in 0..6 {
            let deviation = (felt[i] - modelled[i]).abs();
            let share = if supported { modelled[i].abs() } else { 0.0 };
            let bound = self.torque_bound_nm[i] + share;
            self.peak_torque_deviation_nm[i] = self.peak_torque_deviation_nm[i].max(deviation);
            if deviation > bound {
                return Some(Finding {
                    kind: FailureKind::ProtectiveStop,
                    cube: self.held.as_ref().map(|h| h.cube.clone()),
                    detail: format!(
                        "{} felt {:+.1} N·m from contacts where the model expects {:+.1} N·m (bound {:.1} N·m){}",
                        control::JOINT_NAMES[i],
                        felt[i],
                        modelled[i],
                        bound,
                        self.during()
                    ),
                });
            }
        }
        None
    }

    /// Checks the following error: every joint within the bound of where it is commanded,
    /// or not for longer than the bound's time.
    pub fn following(&mut self, desired: &Joints, measured: &Joints, dt_s: f64) -> Option<Finding> {
        let worst = (0..6)
            .map(|i| (i, (desired[i] - measured[i]).abs()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        if worst.1 > self.following_error_rad {
            self.lagging_s += dt_s;
        } else {
            self.lagging_s = 0.0;
        }
        if self.lagging_s > self.following_error_time_s {
            return Some(Finding {
                kind: FailureKind::Blocked,
                cube: self.held.as_ref().map(|h| h.cube.clone()),
                detail: format!(
                    "{} stayed {:.1} deg from its command for {:.2} s{}",
                    control::JOINT_NAMES[worst.0],
                    worst.1.to_degrees(),
                    self.lagging_s,
                    self.during()
                ),
            });
        }
        None
    }

    /// Checks the held cube against where it was in the hand, and updates the grasp figures.
    pub fn held_cube<P: Plant>(
        &mut self,
        plant: &P,
        world_from_tcp: &Isometry3<f64>,
    ) -> Option<Finding> {
        let pads = plant.pad_contacts();
        let held = self.held.as_mut()?;
        let world_from_cube = plant.cube_pose(&held.cube)?;
        let tcp_from_cube = world_from_tcp.inverse() * world_from_cube;
        let moved =
            (tcp_from_cube.translation.vector - held.tcp_from_cube.translation.vector).norm();
        let turned = held
            .tcp_from_cube
            .rotation
            .angle_to(&tcp_from_cube.rotation);
        held.grasp.in_hand_slip_m = held.grasp.in_hand_slip_m.max(moved);
        measure_accel(held, world_from_cube.translation.vector, plant.dt_s());
        held.grasp.in_hand_at_release_m = tcp_from_cube.translation.vector.into();
        held.grasp.in_hand_rotation_deg = held.grasp.in_hand_rotation_deg.max(turned.to_degrees());
        update_utilisation(
            &mut held.grasp,
            &pads,
            &held.cube,
            self.pad_friction,
            self.force_n,
        );
        let touching = pads.iter().any(|p| p.cubes.contains(&held.cube));
        if moved > DROP_THRESHOLD_M || (moved > SLIP_THRESHOLD_M && !touching) {
            return Some(Finding {
                kind: FailureKind::Drop,
                cube: Some(held.cube.clone()),
                detail: format!(
                    "the cube left the hand: it is {:.1} mm from where the grip held it",
                    moved * 1e3
                ),
            });
        }
        if moved > SLIP_THRESHOLD_M {
            return Some(Finding {
                kind: FailureKind::Slip,
                cube: Some(held.cube.clone()),
                detail: format!(
                    "the cube moved {:.1} mm in the hand (grip {} N, pad friction {}, Coulomb's bound {:.2} N)",
                    moved * 1e3,
                    short_number(self.force_n),
                    short_number(self.pad_friction),
                    held.grasp.coulomb_bound_n
                ),
            });
        }
        None
    }

    /// Checks the released cube: it must not fall farther than it was released above its
    /// support.
    pub fn released_cube<P: Plant>(&mut self, plant: &P) -> Option<Finding> {
        let r = self.released.as_mut()?;
        if r.reported {
            return None;
        }
        let z = plant.cube_pose(&r.cube)?.translation.z;
        let fell = r.release_z_m - z;
        if fell > r.expected_fall_m + RELEASE_FALL_TOLERANCE_M {
            r.reported = true;
            return Some(Finding {
                kind: FailureKind::Drop,
                cube: Some(r.cube.clone()),
                detail: format!(
                    "it fell {:.1} mm after the release, {:.1} mm expected",
                    fell * 1e3,
                    r.expected_fall_m * 1e3
                ),
            });
        }
        None
    }

    /// Checks the cubes nobody handles; the first that moved is kept for the task's end.
    pub fn disturbances<P: Plant>(&mut self, plant: &P) {
        if self.disturbance.is_some() {
            return;
        }
        for (name, start) in &self.watched {
            let Some(now) = plant.cube_pose(name) else {
                continue;
            };
            let moved = (now.translation.vector - start.translation.vector).norm();
            if moved > self.disturb_tolerance_m {
                self.disturbance = Some(Finding {
                    kind: FailureKind::Disturbed,
                    cube: Some(name.clone()),
                    detail: format!(
                        "moved {:.1} mm while it was not handled{}",
                        moved * 1e3,
                        self.during()
                    ),
                });
                return;
            }
        }
    }
}

fn cube_name(body: &BodyRef) -> Option<String> {
    match body {
        BodyRef::Cube(name) => Some(name.clone()),
        _ => None,
    }
}

/// Adds the held cube's centre `p` to its recent positions and raises the peak acceleration
/// by the second difference over [`ACCEL_WINDOW_STEPS`] steps of `dt_s`.
fn measure_accel(held: &mut Held, p: Vector3<f64>, dt_s: f64) {
    let w = ACCEL_WINDOW_STEPS;
    held.recent_m.push(p);
    if held.recent_m.len() > 2 * w + 1 {
        held.recent_m.remove(0);
    }
    if let [first, .., last] = held.recent_m[..]
        && held.recent_m.len() == 2 * w + 1
        && dt_s > 0.0
    {
        let mid = held.recent_m[w];
        let h = w as f64 * dt_s;
        let a = (last - mid * 2.0 + first) / (h * h);
        held.grasp.peak_accel_m_s2 = held.grasp.peak_accel_m_s2.max(a.norm());
    }
}

fn update_utilisation(
    grasp: &mut GraspReport,
    pads: &[PadContact],
    cube: &str,
    mu: f64,
    force_n: f64,
) {
    if grasp.peak_friction_utilisation.len() < pads.len() {
        grasp.peak_friction_utilisation.resize(pads.len(), 0.0);
    }
    for (pad, peak) in pads.iter().zip(grasp.peak_friction_utilisation.iter_mut()) {
        if !pad.cubes.iter().any(|c| c == cube) || pad.normal_n < UTILISATION_MIN_LOAD * force_n {
            continue;
        }
        let capacity = mu * pad.normal_n;
        let u = if capacity > 0.0 {
            pad.friction_n / capacity
        } else {
            f64::INFINITY
        };
        *peak = peak.max(u);
    }
}

#[cfg(test)]
mod tests;
