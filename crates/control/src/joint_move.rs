//! Joint-space moves: a straight line in joint space, synchronised so that every joint
//! starts and arrives together, under per-joint speed limits.

use kinematics::{Joints, UrModel};
use nalgebra::Isometry3;

use crate::all_finite;
use crate::error::{PlanError, require_positive};
use crate::profile::TrapezoidalProfile;

/// UR5 (CB3) joint speed limit, every joint: 180 deg/s (UR manual, via ROS `joint_limits.yaml`).
pub const UR5_JOINT_SPEED_LIMIT_RAD_S: f64 = std::f64::consts::PI;

/// The scene's slow joint speed used for joint moves unless a scene says otherwise.
pub const DEFAULT_JOINT_SPEED_RAD_S: f64 = 0.5;

/// Joint acceleration used for joint moves unless a scene says otherwise. UR does not publish
/// acceleration limits; URScript's `movej` default is 1.4 rad/s^2, this is a little gentler.
pub const DEFAULT_JOINT_ACCEL_RAD_S2: f64 = 1.0;

/// Speed limit per joint. `Default` is the UR5's: [`UR5_JOINT_SPEED_LIMIT_RAD_S`] on every
/// joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSpeedLimits {
    /// Highest joint speed magnitude, per joint (default pi rad/s each).
    pub qd_max_rad_s: Joints,
}

impl JointSpeedLimits {
    /// The UR5's limits (pi rad/s on every joint).
    pub const UR5: Self = Self {
        qd_max_rad_s: [UR5_JOINT_SPEED_LIMIT_RAD_S; 6],
    };

    /// The same limit on every joint.
    pub fn uniform(qd_max_rad_s: f64) -> Self {
        Self {
            qd_max_rad_s: [qd_max_rad_s; 6],
        }
    }
}

impl Default for JointSpeedLimits {
    fn default() -> Self {
        Self::UR5
    }
}

/// Desired joint state at one time: position, velocity (the feed-forward) and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSample {
    /// Joint positions.
    pub q: Joints,
    /// Joint velocities.
    pub qd: Joints,
    /// Joint accelerations.
    pub qdd: Joints,
}

impl JointSample {
    /// At rest at `q`.
    pub fn at_rest(q: Joints) -> Self {
        Self {
            q,
            qd: [0.0; 6],
            qdd: [0.0; 6],
        }
    }
}

/// Something a mission runner can execute: a desired joint state for every time in
/// `[0, duration_s]`, at rest at both ends and clamped outside.
pub trait Trajectory {
    /// Time from start to goal.
    fn duration_s(&self) -> f64;
    /// Desired joint state `t_s` seconds after the start (clamped to `[0, duration_s]`).
    /// Cheap: constant time, no IK.
    fn sample(&self, t_s: f64) -> JointSample;
    /// Joint positions at the start.
    fn q_start(&self) -> Joints;
    /// Joint positions at the goal.
    fn q_goal(&self) -> Joints;
}

/// A synchronised joint-space move: `q(t) = q_start + (q_goal - q_start) s(t)` with one
/// trapezoidal profile `s` from 0 to 1 shared by all joints, so all joints start, cruise and
/// arrive together and the path is a straight line in joint space. The profile is the fastest
/// one for which every joint stays within `min(max_speed_rad_s, limit)` and `max_accel_rad_s2`;
/// the joint with the longest travel relative to its limit sets the pace.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMove {
    q_start: Joints,
    q_goal: Joints,
    delta: Joints,
    profile: TrapezoidalProfile,
}

/// Joint travel below which a move is considered empty.
const NO_MOTION_RAD: f64 = 1e-12;

impl JointMove {
    /// Plans a move from `q_start` to `q_goal` with every joint speed at most
    /// `min(max_speed_rad_s, limits.qd_max_rad_s[i])` and every joint acceleration at most
    /// `max_accel_rad_s2`. Joint values are taken as given (no wrapping): the caller chooses
    /// the goal's 2 pi representative (see [`plan_joint_move_to_pose`]).
    pub fn new(
        q_start: Joints,
        q_goal: Joints,
        max_speed_rad_s: f64,
        max_accel_rad_s2: f64,
        limits: &JointSpeedLimits,
    ) -> Result<Self, PlanError> {
        if !all_finite(&q_start) {
            return Err(PlanError::NonFinite { what: "q_start" });
        }
        if !all_finite(&q_goal) {
            return Err(PlanError::NonFinite { what: "q_goal" });
        }
        require_positive("max_speed_rad_s", max_speed_rad_s)?;
        require_positive("max_accel_rad_s2", max_accel_rad_s2)?;
        for &limit in &limits.qd_max_rad_s {
            require_positive("qd_max_rad_s", limit)?;
        }
        let delta: Joints = std::array::from_fn(|i| q_goal[i] - q_start[i]);
        // Rate limits on the shared parameter s in [0, 1]: joint i moves at |delta_i| * sd.
        let mut sd_max = f64::INFINITY;
        let mut sdd_max = f64::INFINITY;
        for (d, limit) in delta.iter().zip(&limits.qd_max_rad_s) {
            let travel = d.abs();
            if travel > NO_MOTION_RAD {
                sd_max = sd_max.min(max_speed_rad_s.min(*limit) / travel);
                sdd_max = sdd_max.min(max_accel_rad_s2 / travel);
            }
        }
        let profile = if sd_max.is_finite() {
            TrapezoidalProfile::new(1.0, sd_max, sdd_max)?
        } else {
            TrapezoidalProfile::zero()
        };
        Ok(Self {
            q_start,
            q_goal,
            delta,
            profile,
        })
    }

    /// Time from start to goal.
    pub fn duration_s(&self) -> f64 {
        self.profile.duration_s()
    }

    /// Desired joint state at `t_s` (clamped to `[0, duration_s]`; exactly `q_goal` at and
    /// after the end).
    pub fn sample(&self, t_s: f64) -> JointSample {
        if t_s >= self.profile.duration_s() {
            return JointSample::at_rest(self.q_goal);
        }
        let p = self.profile.sample(t_s);
        JointSample {
            q: std::array::from_fn(|i| self.q_start[i] + self.delta[i] * p.s),
            qd: std::array::from_fn(|i| self.delta[i] * p.sd),
            qdd: std::array::from_fn(|i| self.delta[i] * p.sdd),
        }
    }

    /// Joint positions at the start.
    pub fn q_start(&self) -> Joints {
        self.q_start
    }

    /// Joint positions at the goal.
    pub fn q_goal(&self) -> Joints {
        self.q_goal
    }

    /// Highest speed each joint reaches.
    pub fn peak_qd_rad_s(&self) -> Joints {
        std::array::from_fn(|i| self.delta[i].abs() * self.profile.peak_speed())
    }
}

impl Trajectory for JointMove {
    fn duration_s(&self) -> f64 {
        JointMove::duration_s(self)
    }
    fn sample(&self, t_s: f64) -> JointSample {
        JointMove::sample(self, t_s)
    }
    fn q_start(&self) -> Joints {
        self.q_start
    }
    fn q_goal(&self) -> Joints {
        self.q_goal
    }
}

/// A joint move from `q_start` to the IK solution for `base_from_tcp_goal` nearest `q_start`
/// within the joint limits (any branch: a joint move may change configuration), under the
/// UR5 speed limits and `max_speed_rad_s`, `max_accel_rad_s2`.
///
/// A goal in a singular configuration is accepted (a joint move through or to a singularity
/// is harmless); a Cartesian move starting there would be refused.
pub fn plan_joint_move_to_pose(
    model: &UrModel,
    q_start: Joints,
    base_from_tcp_goal: Isometry3<f64>,
    max_speed_rad_s: f64,
    max_accel_rad_s2: f64,
) -> Result<JointMove, PlanError> {
    if !all_finite(&q_start) {
        return Err(PlanError::NonFinite { what: "q_start" });
    }
    if !crate::pose_is_finite(&base_from_tcp_goal) {
        return Err(PlanError::NonFinite {
            what: "base_from_tcp_goal",
        });
    }
    let result = model.ik_tcp(&base_from_tcp_goal, q_start[5]);
    if result.solutions().is_empty() {
        return Err(PlanError::Unreachable {
            at_fraction: 1.0,
            reason: result
                .unreachable()
                .map(|u| u.to_string())
                .unwrap_or_else(|| "no IK solution".to_owned()),
        });
    }
    let Some(solution) = model.nearest_within_limits(&result, &q_start) else {
        return Err(PlanError::Unreachable {
            at_fraction: 1.0,
            reason: "no IK solution within the joint limits".to_owned(),
        });
    };
    if !all_finite(&solution.q) {
        return Err(PlanError::NonFinite {
            what: "IK solution",
        });
    }
    JointMove::new(
        q_start,
        solution.q,
        max_speed_rad_s,
        max_accel_rad_s2,
        &JointSpeedLimits::UR5,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const Q_A: Joints = [0.1, -1.6, 1.4, -1.4, -1.57, 0.3];
    const Q_B: Joints = [1.2, -1.0, 0.9, -2.0, -1.2, -0.8];
    /// 0.05 deg: the brief's arrival tolerance.
    const ARRIVAL_TOLERANCE_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;

    fn times(duration_s: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| duration_s * i as f64 / n as f64)
    }

    #[test]
    fn all_joints_arrive_together_at_t() -> Result<(), PlanError> {
        let m = JointMove::new(Q_A, Q_B, 0.5, 1.0, &JointSpeedLimits::UR5)?;
        let end = m.sample(m.duration_s());
        assert_eq!(end, JointSample::at_rest(Q_B));
        // Continuous into the end: a microsecond before it, every joint is already there.
        let just_before = m.sample(m.duration_s() - 1e-6);
        for (q, goal) in just_before.q.iter().zip(&Q_B) {
            assert!((q - goal).abs() <= ARRIVAL_TOLERANCE_RAD);
        }
        // Synchronised: every joint has covered the same fraction of its travel at every t,
        // and no joint arrives early.
        for t in times(m.duration_s(), 500) {
            let s = m.sample(t);
            let fractions: Vec<f64> = (0..6)
                .map(|i| (s.q[i] - Q_A[i]) / (Q_B[i] - Q_A[i]))
                .collect();
            for f in &fractions {
                assert!((f - fractions[0]).abs() < 1e-12, "{fractions:?}");
            }
            if t < m.duration_s() * 0.99 {
                assert!(fractions[0] < 1.0 - 1e-9);
            }
        }
        Ok(())
    }

    #[test]
    fn speed_never_exceeds_the_limit_and_the_slowest_joint_reaches_it() -> Result<(), PlanError> {
        let limits = JointSpeedLimits::UR5;
        let m = JointMove::new(Q_A, Q_B, 0.5, 1.0, &limits)?;
        let mut peak: f64 = 0.0;
        for t in times(m.duration_s(), 2000) {
            let s = m.sample(t);
            for qd in s.qd {
                assert!(qd.abs() <= 0.5 + 1e-12);
                peak = peak.max(qd.abs());
            }
            for qdd in s.qdd {
                assert!(qdd.abs() <= 1.0 + 1e-12);
            }
        }
        assert!(
            (peak - 0.5).abs() < 1e-9,
            "the pacing joint cruises at the limit: {peak}"
        );
        Ok(())
    }

    #[test]
    fn hardware_limit_caps_a_fast_request() -> Result<(), PlanError> {
        let m = JointMove::new(Q_A, Q_B, 10.0, 100.0, &JointSpeedLimits::UR5)?;
        let peak = m.peak_qd_rad_s().into_iter().fold(0.0, f64::max);
        assert!((peak - UR5_JOINT_SPEED_LIMIT_RAD_S).abs() < 1e-9, "{peak}");
        // A per-joint limit on the wrist slows the whole move down.
        let mut slow_wrist = JointSpeedLimits::UR5;
        slow_wrist.qd_max_rad_s[5] = 0.1;
        let m2 = JointMove::new(Q_A, Q_B, 10.0, 100.0, &slow_wrist)?;
        assert!((m2.peak_qd_rad_s()[5] - 0.1).abs() < 1e-9);
        assert!(m2.duration_s() > m.duration_s());
        Ok(())
    }

    #[test]
    fn velocity_is_the_derivative_of_position() -> Result<(), PlanError> {
        let m = JointMove::new(Q_A, Q_B, 0.5, 1.0, &JointSpeedLimits::UR5)?;
        let h = 1e-6;
        for t in times(m.duration_s(), 97).skip(1) {
            let (a, b, s) = (m.sample(t - h), m.sample(t + h), m.sample(t));
            for i in 0..6 {
                let fd = (b.q[i] - a.q[i]) / (2.0 * h);
                assert!((fd - s.qd[i]).abs() < 1e-5);
            }
        }
        Ok(())
    }

    #[test]
    fn clamped_outside_the_move() -> Result<(), PlanError> {
        let m = JointMove::new(Q_A, Q_B, 0.5, 1.0, &JointSpeedLimits::UR5)?;
        assert_eq!(m.sample(-1.0), JointSample::at_rest(Q_A));
        assert_eq!(m.sample(m.duration_s() + 1.0), JointSample::at_rest(Q_B));
        assert_eq!(m.sample(f64::NAN), JointSample::at_rest(Q_A));
        Ok(())
    }

    #[test]
    fn empty_move_has_zero_duration() -> Result<(), PlanError> {
        let m = JointMove::new(Q_A, Q_A, 0.5, 1.0, &JointSpeedLimits::UR5)?;
        assert_eq!(m.duration_s(), 0.0);
        assert_eq!(m.sample(0.0), JointSample::at_rest(Q_A));
        Ok(())
    }

    #[test]
    fn rejects_bad_inputs() {
        let l = JointSpeedLimits::UR5;
        let mut bad = Q_A;
        bad[2] = f64::NAN;
        assert!(matches!(
            JointMove::new(bad, Q_B, 0.5, 1.0, &l),
            Err(PlanError::NonFinite { what: "q_start" })
        ));
        assert!(matches!(
            JointMove::new(Q_A, Q_B, 0.0, 1.0, &l),
            Err(PlanError::InvalidParameter {
                name: "max_speed_rad_s",
                ..
            })
        ));
        assert!(matches!(
            JointMove::new(Q_A, Q_B, 0.5, -1.0, &l),
            Err(PlanError::InvalidParameter { .. })
        ));
        assert!(JointMove::new(Q_A, Q_B, 0.5, 1.0, &JointSpeedLimits::uniform(0.0)).is_err());
    }

    #[test]
    fn joint_move_to_pose_reaches_the_pose_on_the_nearest_solution() -> Result<(), PlanError> {
        let model = UrModel::ur5().with_tool(Isometry3::translation(0.0, 0.0, 0.2));
        let goal = model.base_from_tcp(&Q_B);
        let m = plan_joint_move_to_pose(&model, Q_A, goal, 0.5, 1.0)?;
        let reached = model.base_from_tcp(&m.sample(m.duration_s()).q);
        assert!((reached.translation.vector - goal.translation.vector).norm() < 1e-9);
        assert!(reached.rotation.angle_to(&goal.rotation) < 1e-9);
        // Q_B is on the same branch as Q_A and close to it: it is the nearest solution.
        for (q, expected) in m.q_goal().iter().zip(&Q_B) {
            assert!((q - expected).abs() < 1e-9, "{:?}", m.q_goal());
        }
        Ok(())
    }

    #[test]
    fn joint_move_to_an_unreachable_pose_is_refused() {
        let model = UrModel::ur5();
        let far = Isometry3::translation(2.0, 0.0, 0.3);
        assert!(matches!(
            plan_joint_move_to_pose(&model, Q_A, far, 0.5, 1.0),
            Err(PlanError::Unreachable { .. })
        ));
    }
}
