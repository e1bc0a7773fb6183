//! The gripper's linkage as the simulator sees it: how every moving gripper link sits on the
//! flange as a function of the one driven joint, which links are the pads, and the width (the
//! separation of the pads' inner faces along the closing axis) as a function of the driver.
//!
//! A gripper has one driven joint and any number of `<mimic>` followers of it, each
//! `q = multiplier * q_driver + offset`, prismatic or revolute, in any tree: the project's RG2
//! moves each finger with one prismatic joint; a vendor-style RG2 moves each fingertip through
//! a revolute four-bar (an outer knuckle, then an inner finger that counter-rotates to stay
//! parallel). [`LinkMotion`] composes the joints from the flange down to a link, so any such
//! tree is placed exactly. [`WidthTable`] samples the pad separation over the driver's range,
//! from those poses and the pad colliders' shapes, and inverts it for width commands.
//!
//! It knows nothing of rapier's multibody: it works on URDF joints, poses and parry shapes.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::parry::shape::Shape;
use rapier3d_urdf::urdf_rs;

use crate::convert::{iso_from_pose, iso_from_urdf, na_from_vector, vector_from_na};

/// How many intervals [`WidthTable`] samples the driver's range in. At 512 over the vendor
/// RG2's 1.34 rad a linear interpolation is within 0.3 um of the sampled function and the
/// slope changes by under 0.5 % from one interval to the next.
pub(crate) const WIDTH_TABLE_INTERVALS: usize = 512;

/// Tolerance within which two link orientations count as equal, rad: a link that keeps its
/// orientation over the stroke (a parallel fingertip) does so to rounding.
const SAME_ORIENTATION_RAD: f64 = 1e-6;

/// One movable joint's motion as a function of the driver: its value is
/// `multiplier * q_driver + offset` (1 and 0 for the driver itself).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct JointMotion {
    /// The URDF `<axis>`, normalised.
    pub axis: Vector3<f64>,
    /// Prismatic (else revolute or continuous).
    pub prismatic: bool,
    /// The `<mimic>` multiplier.
    pub multiplier: f64,
    /// The `<mimic>` offset (m or rad).
    pub offset: f64,
}

impl JointMotion {
    /// The joint's motion (child from joint frame) at driver value `q_driver`.
    pub fn transform(&self, q_driver: f64) -> Isometry3<f64> {
        let q = self.multiplier * q_driver + self.offset;
        if self.prismatic {
            Isometry3::from_parts(
                Translation3::from(self.axis * q),
                UnitQuaternion::identity(),
            )
        } else {
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_scaled_axis(self.axis * q),
            )
        }
    }
}

/// How a moving gripper link sits on `tool0` as a function of the driver: the joints from the
/// first moving one above the link down to the link, composed.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LinkMotion {
    /// The pose in `tool0` of the child link of the first moving joint, with that joint at 0.
    tool0_from_first_at_zero: Isometry3<f64>,
    /// That joint's motion.
    first: JointMotion,
    /// The joints below it down to the link, in order: each one's origin (parent from joint
    /// frame) and, if it moves, its motion.
    below: Vec<(Isometry3<f64>, Option<JointMotion>)>,
}

impl LinkMotion {
    /// A link moved by one joint (`below` empty) or by a chain of them.
    pub fn new(
        tool0_from_first_at_zero: Isometry3<f64>,
        first: JointMotion,
        below: Vec<(Isometry3<f64>, Option<JointMotion>)>,
    ) -> Self {
        Self {
            tool0_from_first_at_zero,
            first,
            below,
        }
    }

    /// The link's pose in the world with the flange at `world_from_tool0` and the driver at
    /// `q_driver`. (For a link moved by one joint this is `world_from_tool0 *
    /// tool0_from_link_at_zero * motion`, evaluated in that order.)
    pub fn world_from_link(
        &self,
        world_from_tool0: &Isometry3<f64>,
        q_driver: f64,
    ) -> Isometry3<f64> {
        let mut pose =
            world_from_tool0 * self.tool0_from_first_at_zero * self.first.transform(q_driver);
        for (parent_from_joint, motion) in &self.below {
            pose *= parent_from_joint;
            if let Some(motion) = motion {
                pose *= motion.transform(q_driver);
            }
        }
        pose
    }

    /// Whether the link keeps its orientation (relative to `tool0`) at every `q` given.
    pub fn keeps_orientation(&self, qs: &[f64]) -> bool {
        let rotations: Vec<UnitQuaternion<f64>> = qs
            .iter()
            .map(|q| self.world_from_link(&Isometry3::identity(), *q).rotation)
            .collect();
        rotations
            .windows(2)
            .all(|w| w[0].angle_to(&w[1]) < SAME_ORIENTATION_RAD)
    }
}

/// The motion of each of `links` (moving gripper links) from the attached robot's `joints`:
/// walking up from the link through the gripper's joints (`motions` holds the movable ones by
/// name; `gripper_joints` names all of the gripper's joints), the first moving joint from the
/// top starts the chain, placed by `tool0_from_link_at_zero` (the tree's pose at all joints 0).
/// A link with no moving joint above it is left out.
pub(crate) fn link_motions(
    joints: &[urdf_rs::Joint],
    gripper_joints: &BTreeSet<String>,
    motions: &BTreeMap<String, JointMotion>,
    tool0_from_link_at_zero: impl Fn(&str) -> Option<Isometry3<f64>>,
    links: &[String],
) -> BTreeMap<String, LinkMotion> {
    let mut out = BTreeMap::new();
    for link in links {
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut cur = link.as_str();
        while let Some(j) = joints
            .iter()
            .find(|j| j.child.link == cur && gripper_joints.contains(&j.name))
        {
            if path.len() > joints.len() {
                break; // a loop: validation refuses these, so this is only a guard
            }
            path.push(j);
            cur = &j.parent.link;
        }
        path.reverse();
        let Some(k) = path.iter().position(|j| motions.contains_key(&j.name)) else {
            continue;
        };
        let (Some(first), Some(tool0_from_first_at_zero)) = (
            motions.get(&path[k].name),
            tool0_from_link_at_zero(&path[k].child.link),
        ) else {
            continue;
        };
        let below = path[k + 1..]
            .iter()
            .map(|j| {
                (
                    iso_from_urdf(j.origin.xyz.0, j.origin.rpy.0),
                    motions.get(&j.name).cloned(),
                )
            })
            .collect();
        out.insert(
            link.clone(),
            LinkMotion::new(tool0_from_first_at_zero, first.clone(), below),
        );
    }
    out
}

/// The moving links that keep their orientation over the driver's range `[lo, hi]` (a
/// parallel gripper's fingertips), in the order given; all of `links` if none does.
pub(crate) fn automatic_pads(
    links: &[String],
    motions: &BTreeMap<String, LinkMotion>,
    range: [f64; 2],
) -> Vec<String> {
    let [lo, hi] = range;
    let qs = [lo, lo + 0.25 * (hi - lo), 0.5 * (lo + hi), hi];
    let parallel: Vec<String> = links
        .iter()
        .filter(|l| motions.get(*l).is_some_and(|m| m.keeps_orientation(&qs)))
        .cloned()
        .collect();
    if parallel.is_empty() {
        links.to_vec()
    } else {
        parallel
    }
}

/// The point of a shape placed at `frame_from_shape` farthest along `dir` (a unit vector in
/// that frame), with its `p . dir`: a convex shape's support point, a mesh's farthest vertex,
/// the farthest over a compound's parts; `None` for a shape without either.
pub(crate) fn support_along(
    shape: &dyn Shape,
    frame_from_shape: &Isometry3<f64>,
    dir: &Vector3<f64>,
) -> Option<(f64, Point3<f64>)> {
    let best = |a: Option<(f64, Point3<f64>)>, b: (f64, Point3<f64>)| match a {
        Some(a) if a.0 >= b.0 => a,
        _ => b,
    };
    if let Some(compound) = shape.as_compound() {
        let mut out = None;
        for (shape_from_part, part) in compound.shapes() {
            let pose = frame_from_shape * iso_from_pose(shape_from_part);
            out = Some(best(out, support_along(part.as_ref(), &pose, dir)?));
        }
        return out;
    }
    if let Some(support) = shape.as_support_map() {
        let local_dir = frame_from_shape.rotation.inverse() * dir;
        let local = na_from_vector(support.local_support_point(vector_from_na(&local_dir)));
        let p = frame_from_shape * Point3::from(local);
        return Some((p.coords.dot(dir), p));
    }
    if let Some(mesh) = shape.as_trimesh() {
        let mut out = None;
        for v in mesh.vertices() {
            let p = frame_from_shape * Point3::from(na_from_vector(*v));
            out = Some(best(out, (p.coords.dot(dir), p)));
        }
        return out;
    }
    None
}

/// A pad as placed: its collider shapes, each with its pose (in the world, or in `tool0`).
pub(crate) type PlacedPad<'a> = Vec<(Isometry3<f64>, &'a dyn Shape)>;

/// The separation of two pads' inner faces along `axis` (unit, pointing from pad `a` to pad
/// `b`): the nearest point of `b` minus the farthest point of `a`, each along the axis, with
/// those two points. Negative when the pads overlap along the axis.
pub(crate) fn pad_separation(
    a: &PlacedPad<'_>,
    b: &PlacedPad<'_>,
    axis: &Vector3<f64>,
) -> Option<(f64, Point3<f64>, Point3<f64>)> {
    let farthest = |pad: &PlacedPad<'_>, dir: &Vector3<f64>| {
        let mut out: Option<(f64, Point3<f64>)> = None;
        for (pose, shape) in pad {
            let s = support_along(*shape, pose, dir)?;
            if out.is_none_or(|o| s.0 > o.0) {
                out = Some(s);
            }
        }
        out
    };
    let (a_far, a_point) = farthest(a, axis)?;
    let (b_near, b_point) = farthest(b, &-axis)?;
    Some((-b_near - a_far, a_point, b_point))
}

/// The closing axis of two pads moved by `place(pad, q)` over the driver's range: the unit
/// direction in which their centres' offset changes, pointing from pad 0 to pad 1 at mid-range.
/// `None` if the offset does not change (the driver does not move the pads apart).
pub(crate) fn closing_axis(
    centre: impl Fn(usize, f64) -> Point3<f64>,
    range: [f64; 2],
) -> Option<Vector3<f64>> {
    let [lo, hi] = range;
    let offset = |q: f64| centre(1, q) - centre(0, q);
    let change = offset(hi) - offset(lo);
    let axis = change.try_normalize(1e-9)?;
    Some(if axis.dot(&offset(0.5 * (lo + hi))) < 0.0 {
        -axis
    } else {
        axis
    })
}

/// The pad separation sampled over the driver's range, with its inverse.
///
/// Between samples it is linear; beyond the range it is extended along the end intervals (so
/// that a width outside the stroke maps to a driver value outside the limits, which the
/// caller reports). It is strictly monotonic by construction ([`WidthTable::new`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct WidthTable {
    /// Driver values, evenly spaced from the lower to the upper limit.
    q: Vec<f64>,
    /// The width at each.
    w: Vec<f64>,
}

/// Why a [`WidthTable`] could not be made.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum TableError {
    /// The width could not be evaluated (a pad shape without a support function).
    Unmeasurable,
    /// The width stops rising or falling at this driver value, with this width.
    NotMonotonic { q: f64, width_m: f64 },
}

impl WidthTable {
    /// Samples `width(q)` at `intervals + 1` evenly spaced values over `[lo, hi]`.
    pub fn new(
        range: [f64; 2],
        intervals: usize,
        width: impl Fn(f64) -> Option<f64>,
    ) -> Result<Self, TableError> {
        let [lo, hi] = range;
        let n = intervals.max(1);
        let q: Vec<f64> = (0..=n)
            .map(|i| lo + (hi - lo) * i as f64 / n as f64)
            .collect();
        let w = q
            .iter()
            .map(|q| width(*q))
            .collect::<Option<Vec<f64>>>()
            .ok_or(TableError::Unmeasurable)?;
        let rising = w[n] > w[0];
        for i in 0..n {
            let step = w[i + 1] - w[i];
            let ok = if rising { step > 0.0 } else { step < 0.0 };
            if !ok || !step.is_finite() {
                return Err(TableError::NotMonotonic {
                    q: q[i],
                    width_m: w[i],
                });
            }
        }
        Ok(Self { q, w })
    }

    /// The interval index for driver value `q` (the end intervals outside the range).
    fn interval_of_q(&self, q: f64) -> usize {
        let n = self.q.len() - 1;
        let h = (self.q[n] - self.q[0]) / n as f64;
        let i = ((q - self.q[0]) / h).floor();
        if i.is_nan() || i < 0.0 {
            0
        } else {
            (i as usize).min(n - 1)
        }
    }

    /// The width at driver value `q`, m.
    pub fn width(&self, q: f64) -> f64 {
        let i = self.interval_of_q(q);
        let t = (q - self.q[i]) / (self.q[i + 1] - self.q[i]);
        self.w[i] + t * (self.w[i + 1] - self.w[i])
    }

    /// The slope dw/dq at driver value `q` (m per driver unit), of the interval it is in.
    pub fn slope(&self, q: f64) -> f64 {
        let i = self.interval_of_q(q);
        (self.w[i + 1] - self.w[i]) / (self.q[i + 1] - self.q[i])
    }

    /// The driver value giving width `width_m` (extrapolated beyond the range).
    pub fn q_for_width(&self, width_m: f64) -> f64 {
        let n = self.w.len() - 1;
        let rising = self.w[n] > self.w[0];
        // The first interval whose far end is past `width_m`, by bisection.
        let past = |i: usize| {
            if rising {
                self.w[i + 1] >= width_m
            } else {
                self.w[i + 1] <= width_m
            }
        };
        let (mut a, mut b) = (0usize, n - 1);
        while a < b {
            let m = (a + b) / 2;
            if past(m) {
                b = m;
            } else {
                a = m + 1;
            }
        }
        let i = a;
        let t = (width_m - self.w[i]) / (self.w[i + 1] - self.w[i]);
        self.q[i] + t * (self.q[i + 1] - self.q[i])
    }

    /// The sampled driver values and widths.
    pub fn samples(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.q.iter().copied().zip(self.w.iter().copied())
    }

    /// The smallest and the largest width over the driver's range, m.
    pub fn width_range(&self) -> [f64; 2] {
        let (a, b) = (self.w[0], self.w[self.w.len() - 1]);
        [a.min(b), a.max(b)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounding of a few f64 operations on metre-sized numbers.
    const TOLERANCE_M: f64 = 1e-12;

    #[test]
    fn a_table_interpolates_and_inverts_a_falling_linkage() {
        // Width of a 55 mm four-bar pad: 2 (a + 0.055 cos(q + phi)), falling over the range.
        let width = |q: f64| Some(2.0 * (0.01 + 0.055 * (q + 0.77).cos()));
        let table =
            WidthTable::new([-0.55, 0.78], WIDTH_TABLE_INTERVALS, width).expect("monotonic");
        for k in 0..=100 {
            let q = -0.55 + 1.33 * k as f64 / 100.0;
            let exact = width(q).unwrap_or(f64::NAN);
            assert!((table.width(q) - exact).abs() < 5e-7, "width at {q}");
            assert!(
                (table.q_for_width(table.width(q)) - q).abs() < 1e-9,
                "inverse at {q}"
            );
            let slope = -2.0 * 0.055 * (q + 0.77).sin();
            assert!((table.slope(q) - slope).abs() < 3e-4, "slope at {q}");
        }
        let [lo, hi] = table.width_range();
        assert!(lo < hi && (hi - width(-0.55).unwrap_or(0.0)).abs() < TOLERANCE_M);
        // Outside the stroke the map is extended, so a too-wide command is out of the limits.
        assert!(table.q_for_width(hi + 0.01) < -0.55);
    }

    #[test]
    fn a_turning_linkage_is_refused_where_it_turns() {
        let err = WidthTable::new([-1.0, 1.0], 64, |q: f64| Some(q * q)).expect_err("turns");
        match err {
            TableError::NotMonotonic { q, .. } => assert!(q.abs() < 0.05, "{q}"),
            other => panic!("{other:?}"),
        }
        let err = WidthTable::new([0.0, 1.0], 8, |_| None).expect_err("unmeasurable");
        assert_eq!(err, TableError::Unmeasurable);
    }

    #[test]
    fn a_chain_of_joints_composes_and_a_counter_rotating_tip_stays_parallel() {
        let knuckle = JointMotion {
            axis: -Vector3::x(),
            prismatic: false,
            multiplier: 1.0,
            offset: 0.0,
        };
        let tip = JointMotion {
            axis: Vector3::x(),
            prismatic: false,
            multiplier: 1.0,
            offset: 0.0,
        };
        let origin = Isometry3::translation(0.0, -0.04, 0.038);
        let motion = LinkMotion::new(
            Isometry3::translation(0.0, -0.017, 0.126),
            knuckle,
            vec![(origin, Some(tip))],
        );
        let q = 0.3;
        let pose = motion.world_from_link(&Isometry3::identity(), q);
        // The tip's origin swings on the 55 mm knuckle; its orientation does not change.
        let swung =
            UnitQuaternion::from_scaled_axis(-Vector3::x() * q) * Vector3::new(0.0, -0.04, 0.038);
        let expect = Vector3::new(0.0, -0.017, 0.126) + swung;
        assert!((pose.translation.vector - expect).norm() < TOLERANCE_M);
        assert!(pose.rotation.angle() < 1e-12);
        assert!(motion.keeps_orientation(&[-0.5, 0.0, 0.7]));
        let links = ["knuckle".to_string(), "tip".to_string()];
        let mut motions = BTreeMap::new();
        motions.insert(
            "knuckle".to_string(),
            LinkMotion::new(Isometry3::identity(), motion.first.clone(), Vec::new()),
        );
        motions.insert("tip".to_string(), motion);
        assert_eq!(automatic_pads(&links, &motions, [-0.5, 0.7]), ["tip"]);
    }

    #[test]
    fn extents_of_a_box_and_a_hull() {
        use rapier3d::parry::shape::{ConvexPolyhedron, Cuboid};
        let cuboid = Cuboid::new(vector_from_na(&Vector3::new(0.01, 0.004, 0.015)));
        let at = Isometry3::translation(0.0, 0.004, 0.2);
        let (e, p) = support_along(&cuboid, &at, &-Vector3::y()).expect("a support map");
        assert!(
            e.abs() < 1e-9 && p.y.abs() < 1e-9,
            "inner face at y = 0: {e}"
        );
        let points: Vec<_> = [
            [0.0, 0.0, 0.0],
            [0.0, 0.02, 0.0],
            [0.01, 0.0, 0.0],
            [0.0, 0.0, 0.03],
        ]
        .iter()
        .map(|p| vector_from_na(&Vector3::from(*p)))
        .collect();
        let hull = ConvexPolyhedron::from_convex_hull(&points).expect("a hull");
        let (e, _) =
            support_along(&hull, &Isometry3::identity(), &Vector3::y()).expect("a support map");
        assert!((e - 0.02).abs() < 1e-7, "{e}");
        // Two boxes 30 mm apart face to face along y.
        let left: PlacedPad<'_> = vec![(Isometry3::translation(0.0, -0.019, 0.2), &cuboid)];
        let right: PlacedPad<'_> = vec![(Isometry3::translation(0.0, 0.019, 0.2), &cuboid)];
        let (gap, a, b) = pad_separation(&left, &right, &Vector3::y()).expect("boxes");
        assert!(
            (gap - 0.030).abs() < 1e-9 && (a.y + 0.015).abs() < 1e-9 && (b.y - 0.015).abs() < 1e-9,
            "{gap}"
        );
    }
}
