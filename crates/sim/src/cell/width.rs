//! How the gripper's width follows from its driven joint, worked out once at build time: how
//! each moving link sits on `tool0` as a function of the driver, which links are the pads, and
//! the width map (the sum of the finger joints, or the pad separation tabulated over the
//! driver's range).

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs::{Joint, JointType};

use super::TOOL0_LINK;
use super::dyn_err;
use super::robot::{Finger, RobotUrdfs};
use crate::SimError;
use crate::convert::{iso_from_pose, na_from_vector};
use crate::linkage::{self, JointMotion, LinkMotion, PlacedPad, TableError, WidthTable};

/// How close the pads' measured separation must be to the sum of the finger joints for a
/// prismatic gripper to keep the sum as its width, m (the pads are `f32` shapes).
const JOINT_SUM_TOLERANCE_M: f64 = 1e-6;

/// Millimetres per metre, for messages.
const MM_PER_M: f64 = 1e3;

/// How the width (the separation of the pads) follows from the driven joint.
#[derive(Clone, Debug)]
pub(super) enum WidthMap {
    /// The sum of the finger joints: two mirrored prismatic fingers whose inner faces meet at
    /// the centre at q = 0, as the project's RG2 (checked against the pads at build time).
    JointSum,
    /// Measured between two pads along the closing axis, tabulated over the driver's range.
    Pads {
        table: WidthTable,
        /// The closing axis in `tool0`, from pad `pads[0]` to pad `pads[1]`.
        axis_tool0: Vector3<f64>,
        /// Indices into the gripper's fingers.
        pads: [usize; 2],
    },
}

/// The width as the sum of a prismatic gripper's joints: `gain * q_driver + offset`.
#[derive(Clone, Copy, Debug)]
pub(super) struct JointSum {
    /// 1 + the followers' `<mimic>` multipliers.
    pub gain: f64,
    /// The sum of the followers' `<mimic>` offsets, m.
    pub offset: f64,
}

/// What the width map is worked out from.
pub(super) struct WidthInputs<'a> {
    /// The pad links with their colliders.
    pub fingers: &'a [Finger],
    /// How each moving gripper link sits on `tool0` as a function of the driver.
    pub motions: &'a BTreeMap<String, LinkMotion>,
    /// The driven joint.
    pub driver: &'a Joint,
    /// For a gripper of prismatic joints only, the sum of its joints.
    pub joint_sum: Option<JointSum>,
    /// The gripper's URDF, for messages.
    pub path: &'a Path,
}

impl WidthInputs<'_> {
    fn driver_range(&self) -> [f64; 2] {
        [self.driver.limit.lower, self.driver.limit.upper]
    }

    fn err(&self, element: String, message: String) -> SimError {
        SimError::Urdf {
            path: self.path.to_path_buf(),
            element,
            message,
        }
    }
}

/// How each moving gripper link (`urdfs.moving_links`) sits on `tool0` as a function of the
/// driver (`root_from_links`: the arm with the gripper attached, at all joints zero).
pub(super) fn gripper_link_motions(
    urdfs: &RobotUrdfs,
    root_from_links: &BTreeMap<String, Isometry3<f64>>,
) -> BTreeMap<String, LinkMotion> {
    let names = urdfs
        .gripper
        .robot
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let motions = urdfs
        .gripper_joints
        .iter()
        .map(|j| {
            let mimic = j.mimic.as_ref();
            let motion = JointMotion {
                axis: Vector3::from(*j.axis.xyz).normalize(),
                prismatic: j.joint_type == JointType::Prismatic,
                multiplier: mimic.and_then(|m| m.multiplier).unwrap_or(1.0),
                offset: mimic.and_then(|m| m.offset).unwrap_or(0.0),
            };
            (j.name.clone(), motion)
        })
        .collect();
    let tool0_from_root = root_from_links
        .get(TOOL0_LINK)
        .map(Isometry3::inverse)
        .unwrap_or_else(Isometry3::identity);
    linkage::link_motions(
        &urdfs.arm.robot.joints,
        &names,
        &motions,
        |link| root_from_links.get(link).map(|p| tool0_from_root * p),
        &urdfs.moving_links,
    )
}

/// The pad links: `named` (`gripper.pad_links`), each checked to be a moving gripper link with
/// colliders, or, when none are named, the moving links with colliders that keep their
/// orientation over the driver's range (a parallel gripper's fingertips: the vendor RG2's
/// inner fingers, not its knuckles), or every moving link with colliders if none does.
pub(super) fn choose_pads(
    named: &[String],
    urdfs: &RobotUrdfs,
    with_colliders: &[String],
    motions: &BTreeMap<String, LinkMotion>,
) -> Result<Vec<String>, SimError> {
    let err = |element: String, message: String| SimError::Urdf {
        path: urdfs.gripper.path.clone(),
        element,
        message,
    };
    let driver = &urdfs.driver_joint;
    if named.is_empty() {
        if with_colliders.is_empty() {
            return Err(err(
                "robot".into(),
                "no link moved by the gripper's joints has collision geometry: nothing can grasp"
                    .into(),
            ));
        }
        let range = [driver.limit.lower, driver.limit.upper];
        return Ok(linkage::automatic_pads(with_colliders, motions, range));
    }
    for link in named {
        if !urdfs.moving_links.contains(link) {
            return Err(err(
                format!("link '{link}'"),
                format!(
                    "gripper.pad_links names it, but no gripper joint moves it (the moving links: {})",
                    urdfs.moving_links.join(", ")
                ),
            ));
        }
        if !with_colliders.contains(link) {
            return Err(err(
                format!("link '{link}'"),
                "gripper.pad_links names it, but it has no collision geometry".into(),
            ));
        }
    }
    Ok(named.to_vec())
}

/// One collider of a pad: its shape and its pose on the pad's link.
struct PadPart {
    link_from_collider: Isometry3<f64>,
    shape: SharedShape,
}

/// A pad as the width table sees it: how its link moves, and its colliders.
struct PadGeometry<'a> {
    motion: &'a LinkMotion,
    parts: Vec<PadPart>,
}

impl<'a> PadGeometry<'a> {
    fn of(
        world: &PhysicsWorld,
        finger: &Finger,
        motions: &'a BTreeMap<String, LinkMotion>,
    ) -> Result<Self, SimError> {
        let motion = motions
            .get(&finger.link)
            .ok_or_else(|| dyn_err(&finger.link, "pad link has no motion"))?;
        let parts = finger
            .colliders
            .iter()
            .filter_map(|h| world.colliders.get(*h))
            .map(|c| PadPart {
                link_from_collider: c
                    .position_wrt_parent()
                    .map(iso_from_pose)
                    .unwrap_or_else(Isometry3::identity),
                shape: c.shared_shape().clone(),
            })
            .collect();
        Ok(Self { motion, parts })
    }

    /// Its colliders placed in `tool0` with the driver at `q`.
    fn placed(&self, q: f64) -> PlacedPad<'_> {
        let tool0_from_link = self.motion.world_from_link(&Isometry3::identity(), q);
        self.parts
            .iter()
            .map(|p| (tool0_from_link * p.link_from_collider, p.shape.as_ref()))
            .collect()
    }

    /// The mean of its colliders' bounding-box centres in `tool0`, the driver at `q`.
    fn centre(&self, q: f64) -> Point3<f64> {
        let parts = self.placed(q);
        let sum: Vector3<f64> = parts
            .iter()
            .map(|(pose, shape)| {
                let aabb = shape.compute_local_aabb();
                let c = (na_from_vector(aabb.mins) + na_from_vector(aabb.maxs)) / 2.0;
                (pose * Point3::from(c)).coords
            })
            .sum();
        Point3::from(sum / parts.len().max(1) as f64)
    }
}

/// How the width follows from the driver: the pad separation along the closing axis,
/// tabulated over the driver's range from the pads' motions and collider shapes. For a gripper
/// of prismatic joints only (`inputs.joint_sum`), the sum of the joints is kept when it equals
/// that separation (the project's RG2), as it did before the table existed, and when there
/// are not two pads to measure between.
pub(super) fn width_map(
    world: &PhysicsWorld,
    inputs: &WidthInputs<'_>,
    warnings: &mut Vec<String>,
) -> Result<WidthMap, SimError> {
    let [a, b] = inputs.fingers else {
        if inputs.joint_sum.is_some() {
            return Ok(WidthMap::JointSum);
        }
        let names: Vec<&str> = inputs.fingers.iter().map(|f| f.link.as_str()).collect();
        return Err(inputs.err(
            "robot".into(),
            format!(
                "the width is measured between two pads, and {} links are pads ({}): name two with gripper.pad_links",
                names.len(),
                names.join(", ")
            ),
        ));
    };
    let pads = [
        PadGeometry::of(world, a, inputs.motions)?,
        PadGeometry::of(world, b, inputs.motions)?,
    ];
    let range = inputs.driver_range();
    let Some(axis_tool0) = linkage::closing_axis(|k, q| pads[k].centre(q), range) else {
        return Err(inputs.err(
            format!("joint '{}'", inputs.driver.name),
            format!(
                "moving it over its range does not move the pads '{}' and '{}' apart",
                a.link, b.link
            ),
        ));
    };
    let separation = |q: f64| {
        linkage::pad_separation(&pads[0].placed(q), &pads[1].placed(q), &axis_tool0).map(|s| s.0)
    };
    let table = WidthTable::new(range, linkage::WIDTH_TABLE_INTERVALS, separation);
    choose_width_map(inputs, table, axis_tool0, warnings)
}

/// The width map from the tabulated pad separation (or why it could not be tabulated) and
/// the sum of the joints, if the gripper has one.
fn choose_width_map(
    inputs: &WidthInputs<'_>,
    table: Result<WidthTable, TableError>,
    axis_tool0: Vector3<f64>,
    warnings: &mut Vec<String>,
) -> Result<WidthMap, SimError> {
    let pads = |table| WidthMap::Pads {
        table,
        axis_tool0,
        pads: [0, 1],
    };
    match (table, inputs.joint_sum) {
        (Ok(table), Some(sum)) => {
            let agrees = table
                .samples()
                .all(|(q, w)| (sum.gain * q + sum.offset - w).abs() < JOINT_SUM_TOLERANCE_M);
            Ok(if agrees {
                WidthMap::JointSum
            } else {
                pads(table)
            })
        }
        (Ok(table), None) => Ok(pads(table)),
        (Err(e), Some(_)) => {
            warnings.push(format!(
                "{}: the pad separation could not be tabulated ({e:?}); the width is the sum of the finger joints",
                inputs.path.display()
            ));
            Ok(WidthMap::JointSum)
        }
        (Err(TableError::NotMonotonic { q, width_m }), None) => {
            let [lo, hi] = inputs.driver_range();
            Err(inputs.err(
                format!("joint '{}'", inputs.driver.name),
                format!(
                    "the pad separation is not monotonic over the joint's range [{lo:.4}, {hi:.4}]: it turns near {q:.4} (width {:.1} mm), so a width would not give one joint value",
                    width_m * MM_PER_M
                ),
            ))
        }
        (Err(TableError::Unmeasurable), None) => Err(inputs.err(
            format!(
                "link '{}'",
                inputs.fingers.first().map_or("", |f| f.link.as_str())
            ),
            "a pad collider's shape has no support function: the width cannot be measured".into(),
        )),
    }
}
