//! The UR arm model: DH parameters, joint limits and a fixed tool, with the frame-named entry
//! points (`base_from_tool0`, `base_from_tcp`, `ik_tcp`, ...) and the choice of one IK solution
//! near a reference. Owns the joint limits and the tool; knows nothing of physics, URDF files
//! or how the joints are driven.

use nalgebra::{Isometry3, Matrix4, Quaternion, UnitQuaternion};
use std::f64::consts::{PI, TAU};

use crate::Joints;
use crate::dh::DhParams;
use crate::fk;
use crate::ik::{self, IkResult, IkSolution};

/// Slack (rad) by which a joint value may exceed a limit and still be accepted (clamped onto the
/// limit) by [`JointLimits::shift_into_limits`], so a reference sitting exactly on a limit does
/// not push its own IK solution a full turn away through rounding.
pub const LIMIT_SLACK_RAD: f64 = 1e-9;

/// Joint position limits (rad), `shoulder_pan_joint` ..= `wrist_3_joint`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower limits (rad).
    pub lower_rad: Joints,
    /// Upper limits (rad).
    pub upper_rad: Joints,
}

impl JointLimits {
    /// UR limits as in the ROS descriptions' `joint_limits.yaml`: +-2 pi on every joint except
    /// the elbow, +-pi (robot-facts.md section 2.4; the same file values for every UR model).
    pub const fn ur_default() -> Self {
        Self {
            lower_rad: [-TAU, -TAU, -PI, -TAU, -TAU, -TAU],
            upper_rad: [TAU, TAU, PI, TAU, TAU, TAU],
        }
    }

    /// True when every joint is within its limits (inclusive). False for non-finite values.
    pub fn contains(&self, q: &Joints) -> bool {
        (0..6).all(|i| q[i] >= self.lower_rad[i] && q[i] <= self.upper_rad[i])
    }

    /// Shifts each joint of `q` by a multiple of 2 pi into its limits, choosing per joint the
    /// value nearest `q_reference`. `None` when some joint has no such value (or a value is
    /// non-finite, or a lower limit exceeds its upper limit).
    ///
    /// Values within [`LIMIT_SLACK_RAD`] outside a limit are clamped onto it.
    pub fn shift_into_limits(&self, q: &Joints, q_reference: &Joints) -> Option<Joints> {
        let mut shifted = [0.0; 6];
        for i in 0..6 {
            shifted[i] = shift_joint(q[i], self.lower_rad[i], self.upper_rad[i], q_reference[i])?;
        }
        Some(shifted)
    }
}

impl Default for JointLimits {
    /// [`JointLimits::ur_default`].
    fn default() -> Self {
        Self::ur_default()
    }
}

fn shift_joint(q: f64, lower: f64, upper: f64, reference: f64) -> Option<f64> {
    if !(q.is_finite() && lower.is_finite() && upper.is_finite() && reference.is_finite())
        || lower > upper
    {
        return None;
    }
    // Fast path: the turn nearest the reference, if it is admissible (it is the best then).
    // `as i64` truncates (and saturates), so this rounds half away from zero without a libm call.
    // Branch-free: with random references a `|d| <= pi` test mispredicts half the time.
    let x = (reference - q) * (1.0 / TAU);
    let v = q + ((x + 0.5_f64.copysign(x)) as i64) as f64 * TAU;
    if v >= lower - LIMIT_SLACK_RAD && v <= upper + LIMIT_SLACK_RAD {
        return Some(v.max(lower).min(upper));
    }
    // Admissible turns k: lower <= q + 2 pi k <= upper (with slack). The distance to the
    // reference is convex in k, so the best admissible k is the unconstrained one, clamped.
    let k_min = ((lower - LIMIT_SLACK_RAD - q) / TAU).ceil();
    let k_max = ((upper + LIMIT_SLACK_RAD - q) / TAU).floor();
    if k_min > k_max {
        return None;
    }
    let k = ((reference - q) / TAU).round().max(k_min).min(k_max);
    Some((q + k * TAU).max(lower).min(upper))
}

/// `base_link_from_base`: `Rz(pi)`. `base` is the DH base frame (UR controller "Base");
/// `base_link` is the ROS REP-103 frame (x forward), `base` turned by pi about z
/// (robot-facts.md section 1.2). Exact: it negates x and y without rounding.
pub fn base_link_from_base() -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::new_unchecked(Quaternion::new(0.0, 0.0, 0.0, 1.0)),
    )
}

/// Names accepted by [`UrModel::by_name`].
pub const MODEL_NAMES: [&str; 6] = ["ur3", "ur5", "ur10", "ur3e", "ur5e", "ur10e"];

/// A UR arm: DH parameters, joint limits and a fixed tool on the flange.
///
/// Frames: `base` is the DH base frame, `tool0` the flange (DH frame 6, z out of the flange),
/// `tcp` the tool centre point, `tool0_from_tcp` away from `tool0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrModel {
    /// DH lengths.
    pub dh: DhParams,
    /// Joint position limits, used by [`UrModel::nearest_within_limits`].
    pub limits: JointLimits,
    /// The tool: the TCP pose in the flange frame. Identity (TCP = tool0) by default.
    pub tool0_from_tcp: Isometry3<f64>,
}

impl UrModel {
    /// A model from DH lengths, with [`JointLimits::ur_default`] and no tool.
    pub fn from_dh(dh: DhParams) -> Self {
        Self {
            dh,
            limits: JointLimits::ur_default(),
            tool0_from_tcp: Isometry3::identity(),
        }
    }

    /// UR3 (CB3).
    pub fn ur3() -> Self {
        Self::from_dh(DhParams::ur3())
    }

    /// UR5 (CB3), the project's arm.
    pub fn ur5() -> Self {
        Self::from_dh(DhParams::ur5())
    }

    /// UR10 (CB3).
    pub fn ur10() -> Self {
        Self::from_dh(DhParams::ur10())
    }

    /// UR3e.
    pub fn ur3e() -> Self {
        Self::from_dh(DhParams::ur3e())
    }

    /// UR5e.
    pub fn ur5e() -> Self {
        Self::from_dh(DhParams::ur5e())
    }

    /// UR10e.
    pub fn ur10e() -> Self {
        Self::from_dh(DhParams::ur10e())
    }

    /// The model called `name` (one of [`MODEL_NAMES`], case-insensitive), or `None`.
    pub fn by_name(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "ur3" => Some(Self::ur3()),
            "ur5" => Some(Self::ur5()),
            "ur10" => Some(Self::ur10()),
            "ur3e" => Some(Self::ur3e()),
            "ur5e" => Some(Self::ur5e()),
            "ur10e" => Some(Self::ur10e()),
            _ => None,
        }
    }

    /// The same model with a tool: `tool0_from_tcp` is the TCP pose in the flange frame.
    pub fn with_tool(self, tool0_from_tcp: Isometry3<f64>) -> Self {
        Self {
            tool0_from_tcp,
            ..self
        }
    }

    /// The same model with other joint limits.
    pub fn with_limits(self, limits: JointLimits) -> Self {
        Self { limits, ..self }
    }

    /// Forward kinematics: the flange (`tool0`, DH frame 6) in the DH base frame.
    pub fn base_from_tool0(&self, q: &Joints) -> Isometry3<f64> {
        fk::base_from_tool0(&self.dh, q)
    }

    /// [`UrModel::base_from_tool0`] as a homogeneous matrix, straight from the closed form
    /// (no round trip through a quaternion, so exact zeros stay exact).
    pub fn base_from_tool0_matrix(&self, q: &Joints) -> Matrix4<f64> {
        let (rotation, position) = fk::tool0_matrix(&self.dh, q);
        let mut m = rotation.to_homogeneous();
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&position);
        m
    }

    /// The flange in the ROS `base_link` frame: `base_link_from_base() * base_from_tool0(q)`.
    pub fn base_link_from_tool0(&self, q: &Joints) -> Isometry3<f64> {
        base_link_from_base() * fk::base_from_tool0(&self.dh, q)
    }

    /// Forward kinematics of the tool: `base_from_tool0(q) * tool0_from_tcp`.
    pub fn base_from_tcp(&self, q: &Joints) -> Isometry3<f64> {
        fk::base_from_tool0(&self.dh, q) * self.tool0_from_tcp
    }

    /// Every DH frame in the base frame: index 0 is the base (identity), index `i` is DH frame
    /// `i` (on the axis of joint `i + 1`, for `i < 6`), index 6 is `tool0`.
    pub fn base_from_dh_frames(&self, q: &Joints) -> [Isometry3<f64>; 7] {
        fk::base_from_dh_frames(&self.dh, q)
    }

    /// Every IK solution putting the flange at `base_from_tool0`.
    ///
    /// `q6_reference` (rad) is used for theta6 only at the wrist singularity (then the result
    /// is degenerate). No heap allocation.
    pub fn ik_tool0(&self, base_from_tool0: &Isometry3<f64>, q6_reference: f64) -> IkResult {
        let rotation = base_from_tool0.rotation.to_rotation_matrix();
        ik::solve_tool0(
            &self.dh,
            rotation.matrix(),
            &base_from_tool0.translation.vector,
            q6_reference,
        )
    }

    /// Every IK solution putting the TCP at `base_from_tcp` (solves for
    /// `base_from_tcp * tool0_from_tcp^-1`).
    pub fn ik_tcp(&self, base_from_tcp: &Isometry3<f64>, q6_reference: f64) -> IkResult {
        self.ik_tool0(
            &(base_from_tcp * self.tool0_from_tcp.inverse()),
            q6_reference,
        )
    }

    /// The solution nearest `q_reference` after shifting each joint by 2 pi multiples into the
    /// limits; `None` if none fits (or `q_reference` is not finite).
    ///
    /// "Nearest" is the Euclidean joint-space distance; per joint the shift is the one nearest
    /// the reference, so a trajectory from `q_reference` never takes the long way round.
    /// The returned `q` is no longer wrapped to (-pi, pi]: it is the shifted value.
    pub fn nearest_within_limits(
        &self,
        result: &IkResult,
        q_reference: &Joints,
    ) -> Option<IkSolution> {
        if !q_reference.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut best: Option<(f64, IkSolution)> = None;
        for solution in result {
            let Some(q) = self.limits.shift_into_limits(&solution.q, q_reference) else {
                continue;
            };
            let cost: f64 = (0..6).map(|i| (q[i] - q_reference[i]).powi(2)).sum();
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((
                    cost,
                    IkSolution {
                        q,
                        branch: solution.branch,
                    },
                ));
            }
        }
        best.map(|(_, s)| s)
    }

    /// IK of the flange pose, then [`UrModel::nearest_within_limits`]; `q_reference[5]` is the
    /// theta6 reference at the wrist singularity.
    pub fn ik_tool0_nearest(
        &self,
        base_from_tool0: &Isometry3<f64>,
        q_reference: &Joints,
    ) -> Option<IkSolution> {
        let result = self.ik_tool0(base_from_tool0, q_reference[5]);
        self.nearest_within_limits(&result, q_reference)
    }

    /// IK of the TCP pose, then [`UrModel::nearest_within_limits`]; `q_reference[5]` is the
    /// theta6 reference at the wrist singularity.
    pub fn ik_tcp_nearest(
        &self,
        base_from_tcp: &Isometry3<f64>,
        q_reference: &Joints,
    ) -> Option<IkSolution> {
        let result = self.ik_tcp(base_from_tcp, q_reference[5]);
        self.nearest_within_limits(&result, q_reference)
    }
}

impl Default for UrModel {
    /// [`UrModel::ur5`].
    fn default() -> Self {
        Self::ur5()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_name_knows_every_model() {
        for name in MODEL_NAMES {
            assert!(UrModel::by_name(name).is_some(), "{name}");
            assert!(UrModel::by_name(&name.to_uppercase()).is_some(), "{name}");
        }
        assert_eq!(UrModel::by_name("ur5"), Some(UrModel::ur5()));
        assert_eq!(UrModel::by_name("UR10e"), Some(UrModel::ur10e()));
        assert_eq!(UrModel::by_name("ur7"), None);
    }

    #[test]
    fn shift_joint_picks_the_nearest_turn_inside_the_limits() {
        let near = |q, r| shift_joint(q, -TAU, TAU, r);
        assert_eq!(near(0.5, 0.4), Some(0.5));
        assert!((near(-0.5, 6.0).unwrap_or(f64::NAN) - (-0.5 + TAU)).abs() < 1e-12);
        assert!((near(0.5, -6.0).unwrap_or(f64::NAN) - (0.5 - TAU)).abs() < 1e-12);
        // 0.5 + 2 pi is beyond the limit, so 0.5 stays even for a reference near 2 pi.
        assert_eq!(near(0.5, 6.0), Some(0.5));
        // Far references are clamped to the admissible turns.
        assert!((near(-0.5, 100.0).unwrap_or(f64::NAN) - (-0.5 + TAU)).abs() < 1e-12);
        // On the limit exactly, rounding noise does not cost a turn.
        assert_eq!(near(1e-15, TAU), Some(TAU));
        // Elbow limits +-pi: both ends fit, the nearer one wins.
        assert_eq!(shift_joint(PI, -PI, PI, 3.0), Some(PI));
        assert_eq!(shift_joint(PI, -PI, PI, -3.0), Some(-PI));
        assert_eq!(shift_joint(0.1, 0.2, 0.3, 0.0), None);
        assert_eq!(shift_joint(f64::NAN, -PI, PI, 0.0), None);
        assert_eq!(shift_joint(0.0, 1.0, -1.0, 0.0), None);
    }

    #[test]
    fn base_link_negates_x_and_y() {
        let p = base_link_from_base() * nalgebra::Point3::new(1.0, 2.0, 3.0);
        assert_eq!(p, nalgebra::Point3::new(-1.0, -2.0, 3.0));
        // robot-facts.md 1.2: at q = 0, tool0 is at (0.81725, 0.19145, -0.005491) in base_link.
        let tool0 = UrModel::ur5()
            .base_link_from_tool0(&[0.0; 6])
            .translation
            .vector;
        assert!((tool0 - nalgebra::Vector3::new(0.81725, 0.19145, -0.005491)).norm() < 1e-12);
    }
}
