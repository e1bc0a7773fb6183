//! The robot's collision shapes, each riding on one kinematic frame.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::shape::Solid;

/// What a robot part is, for the rules of which contacts a motion may make.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartKind {
    /// An arm link or the gripper's body: it must touch nothing.
    Link,
    /// A finger (pad and finger bar): it may touch the cube it grasps, and only that.
    Finger,
}

/// One collision shape of the robot.
#[derive(Clone, Debug)]
pub struct RobotPart {
    /// The URDF link it belongs to (`forearm_link`, `rg2_left_finger`).
    pub link: String,
    /// Link or finger.
    pub kind: PartKind,
    /// The kinematic frame it rides on: 0 the arm's base (it never moves: a planner checks it
    /// against the robot's own moving links only), `i` in 1..=6 the
    /// frame that joint `i` turns (the DH frame `i`; 6 is `tool0`, which the gripper rides on).
    pub frame: usize,
    /// The shape's pose in that frame. For a finger, at the width of
    /// [`RobotShapes::gripper_width_m`].
    pub frame_from_part: Isometry3<f64>,
    /// The shape.
    pub solid: Solid,
}

/// Every collision shape of a robot, with the fingers at one gripper width.
#[derive(Clone, Debug, Default)]
pub struct RobotShapes {
    /// The parts.
    pub parts: Vec<RobotPart>,
    /// The width between the pads the fingers are placed at, m.
    pub gripper_width_m: f64,
    /// The pairs of links joined by a joint in the robot's tree (parent, child), after links
    /// on fixed joints were merged into their parents: what an allowed-collision matrix
    /// calls adjacent ([`crate::SelfCollision`]).
    pub adjacent: Vec<(String, String)>,
}

impl RobotShapes {
    /// The largest distance from frame `frame`'s origin of any point of the parts riding on it
    /// (through their bounding spheres), m.
    pub fn part_extent_m(&self, frame: usize) -> f64 {
        self.parts
            .iter()
            .filter(|p| p.frame == frame)
            .map(|p| {
                let (c, r) = p.solid.bounding_sphere();
                (p.frame_from_part * c).coords.norm() + r
            })
            .fold(0.0, f64::max)
    }

    /// Upper bounds `rho[i]` (i = 0..6 for joints 1..6) of the distance from joint `i + 1`'s
    /// axis of any point of the robot beyond it, from the seven frames of one configuration
    /// (`frames[0]` the base .. `frames[6]` tool0) and `extra_m`, the extent of what the
    /// tool carries beyond `tool0` (a held cube: the distance of its far corner from tool0).
    ///
    /// The bound is the chain's link lengths (distances between consecutive frame origins,
    /// which no joint changes) plus each later frame's part extent: a joint-space step `dq`
    /// moves no point of the robot farther than `sum(rho[i] * |dq[i]|)`.
    pub fn reach_bounds_m(&self, frames: &[Isometry3<f64>; 7], extra_m: f64) -> [f64; 6] {
        let mut rho = [0.0; 6];
        for (joint, slot) in rho.iter_mut().enumerate() {
            // Joint `joint + 1` turns frame `joint + 1` about an axis through frame `joint`'s
            // origin (DH: z of frame `joint`).
            let mut worst: f64 = 0.0;
            let mut chain = 0.0;
            for frame in joint + 1..=6 {
                chain += (frames[frame].translation.vector - frames[frame - 1].translation.vector)
                    .norm();
                let mut extent = self.part_extent_m(frame);
                if frame == 6 {
                    extent = extent.max(extra_m);
                }
                worst = worst.max(chain + extent);
            }
            *slot = worst;
        }
        rho
    }

    /// Upper bounds `by_frame[f][j]` (j < f) of how far joint `j + 1` moves any point riding
    /// on frame `f` per radian, relative to frame `j` and every frame before it, from the
    /// seven frames of one configuration; `held` is a sphere (centre in tool0, radius) that
    /// rides on frame 6 too (a held cube). Each is at most [`Self::reach_bounds_m`]'s
    /// `rho[j]`, which bounds every frame after joint `j + 1` at once.
    ///
    /// Two distances no joint changes make them: a point of frame `f` keeps its distance from
    /// frame `f - 1`'s origin and from joint `f`'s axis (frame `f` turns about that axis,
    /// which passes through that origin), consecutive origins keep theirs, and frame `j +
    /// 1`'s origin keeps its distance from joint `j + 1`'s axis (on a UR the DH `a`, 0 for
    /// the shoulder and wrists, whose next origins lie on the axis). So joint `f` moves it at
    /// most its distance from its own axis per radian, and an earlier joint `j + 1` at most
    /// frame `j + 1`'s origin's distance from that axis, plus the chain of origins from frame
    /// `j + 1` to frame `f - 1`, plus the point's distance from frame `f - 1`'s origin. A pair
    /// whose mover rides on frame `f` closes by at most `sum(by_frame[f][j] |dq[j]|)` over
    /// the joints between the pair's frames.
    pub fn reach_bounds_by_frame_m(
        &self,
        frames: &[Isometry3<f64>; 7],
        held: Option<(Point3<f64>, f64)>,
    ) -> [[f64; 6]; 7] {
        let mut by_frame = [[0.0; 6]; 7];
        for f in 1..=6 {
            let mut spheres: Vec<(Point3<f64>, f64)> = self
                .parts
                .iter()
                .filter(|p| p.frame == f)
                .map(|p| {
                    let (c, r) = p.solid.bounding_sphere();
                    (frames[f] * p.frame_from_part * c, r)
                })
                .collect();
            if f == 6 {
                spheres.extend(held.map(|(c, r)| (frames[6] * c, r)));
            }
            let origin = Point3::from(frames[f - 1].translation.vector);
            let axis: Vector3<f64> = frames[f - 1].rotation * Vector3::z();
            let (mut from_axis, mut from_origin) = (0.0_f64, 0.0_f64);
            for (c, r) in &spheres {
                let d = c - origin;
                from_origin = from_origin.max(d.norm() + r);
                from_axis = from_axis.max((d - axis * d.dot(&axis)).norm() + r);
            }
            by_frame[f][f - 1] = from_axis.min(from_origin);
            // The chain of origins from frame j + 1 to frame f - 1.
            let mut chain = 0.0;
            for j in (0..f - 1).rev() {
                let (o, next) = (
                    frames[j].translation.vector,
                    frames[j + 1].translation.vector,
                );
                let z: Vector3<f64> = frames[j].rotation * Vector3::z();
                let off = next - o;
                let off_axis = (off - z * off.dot(&z)).norm();
                by_frame[f][j] = off_axis + chain + from_origin;
                chain += off.norm();
            }
        }
        by_frame
    }
}
