//! Straight-line TCP moves (approach, descent, lift, retreat), planned and checked in full
//! before they start.
//!
//! The TCP position moves along the segment from the current TCP pose to the goal, the
//! orientation turns about one fixed axis (slerp), both by the same path parameter `s` in
//! `[0, 1]`, timed by one trapezoidal profile. The path is sampled densely in `s` (every
//! `sample_spacing_m` of travel and `sample_spacing_rad` of rotation, at least `min_samples`
//! intervals); each sample is solved with the analytic IK on the solution nearest the previous
//! sample. The plan is refused, with the reason, if any sample is unreachable, near a
//! singularity, on another IK branch than the start, or more than `max_joint_step_rad` from
//! the previous one in any joint; and if the interpolated joint path strays from the line by
//! more than `line_tolerance_m` at any knot or interval midpoint.
//!
//! Sampling at a time is cheap (constant time, no IK): the joint samples are interpolated by
//! cubic Hermite segments whose tangents are finite-difference estimates of `dq/ds`; the joint
//! velocity feed-forward is `dq/ds * ds/dt`. The time scaling is slowed uniformly if the joint
//! speed limits would otherwise be exceeded somewhere on the path (joint accelerations are not
//! limited separately: near a singularity they could be, but those paths are refused anyway).

use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::{PlanError, require_non_negative, require_positive};
use crate::joint_move::{JointSample, JointSpeedLimits, Trajectory};
use crate::profile::TrapezoidalProfile;
use crate::singularity::{SingularityKind, SingularityMeasures};
use crate::{all_finite, pose_is_finite};

/// Options of a Cartesian move. `Default` gives the values in the field comments.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianOptions {
    /// Highest TCP linear speed (default 0.1 m/s).
    pub speed_m_s: f64,
    /// Highest TCP linear acceleration (default 0.5 m/s^2).
    pub accel_m_s2: f64,
    /// Highest TCP angular speed (default 0.5 rad/s).
    pub angular_speed_rad_s: f64,
    /// Highest TCP angular acceleration (default 1.0 rad/s^2).
    pub angular_accel_rad_s2: f64,
    /// Joint speed limits; the whole move is slowed down to respect them (default UR5, pi rad/s).
    pub joint_speed_limits: JointSpeedLimits,
    /// Largest TCP travel between two path samples (default 0.001 m).
    pub sample_spacing_m: f64,
    /// Largest TCP rotation between two path samples (default 0.005 rad).
    pub sample_spacing_rad: f64,
    /// Fewest path intervals, however short the move (default 20).
    pub min_samples: usize,
    /// Most path intervals; a longer move is refused (default 100 000, i.e. 100 m at 1 mm).
    pub max_samples: usize,
    /// Largest change of any joint between two consecutive samples (default 0.05 rad).
    pub max_joint_step_rad: f64,
    /// Smallest `|sin q5|` allowed on the path (default 0.05, about 2.9 deg from the wrist
    /// singularity).
    pub min_abs_sin_wrist: f64,
    /// Smallest `|sin q3|` allowed on the path (default 0.05, about 2.9 deg from a stretched
    /// or folded elbow).
    pub min_abs_sin_elbow: f64,
    /// Smallest radial distance of the wrist centre from the plane of the base and
    /// shoulder-lift axes (default 0.05 m).
    pub min_shoulder_distance_m: f64,
    /// Largest distance of the TCP (FK of the interpolated joints) from its point on the line,
    /// checked at every sample and interval midpoint (default 0.0001 m).
    pub line_tolerance_m: f64,
    /// Largest TCP orientation error against the slerp, checked at the same points (default
    /// 0.001 rad).
    pub orientation_tolerance_rad: f64,
}

impl Default for CartesianOptions {
    fn default() -> Self {
        Self {
            speed_m_s: 0.1,
            accel_m_s2: 0.5,
            angular_speed_rad_s: 0.5,
            angular_accel_rad_s2: 1.0,
            joint_speed_limits: JointSpeedLimits::UR5,
            sample_spacing_m: 0.001,
            sample_spacing_rad: 0.005,
            min_samples: 20,
            max_samples: 100_000,
            max_joint_step_rad: 0.05,
            min_abs_sin_wrist: 0.05,
            min_abs_sin_elbow: 0.05,
            min_shoulder_distance_m: 0.05,
            line_tolerance_m: 1e-4,
            orientation_tolerance_rad: 1e-3,
        }
    }
}

/// Travel (m) or rotation (rad) below which a move has none of it.
const NO_MOTION: f64 = 1e-12;

/// The line in Cartesian space: start pose, translation and rotation to the goal.
#[derive(Debug, Clone, PartialEq)]
struct Line {
    base_from_tcp_start: Isometry3<f64>,
    base_from_tcp_goal: Isometry3<f64>,
    /// Goal position minus start position, in base.
    travel_m: Vector3<f64>,
    /// Rotation from start to goal orientation, as a scaled axis in the start TCP frame.
    turn_rad: Vector3<f64>,
}

impl Line {
    fn new(base_from_tcp_start: Isometry3<f64>, base_from_tcp_goal: Isometry3<f64>) -> Self {
        let travel_m =
            base_from_tcp_goal.translation.vector - base_from_tcp_start.translation.vector;
        let turn = base_from_tcp_start.rotation.inverse() * base_from_tcp_goal.rotation;
        Self {
            base_from_tcp_start,
            base_from_tcp_goal,
            travel_m,
            turn_rad: turn.scaled_axis(),
        }
    }

    /// Pose at path fraction `s` in [0, 1]. Rotation about one fixed axis is the slerp, and
    /// unlike nalgebra's `slerp` it is defined for a half turn too.
    fn at(&self, s: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.base_from_tcp_start.translation.vector + self.travel_m * s),
            self.base_from_tcp_start.rotation * UnitQuaternion::from_scaled_axis(self.turn_rad * s),
        )
    }
}

/// A planned straight-line TCP move: checked joint samples along the line and their timing.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianMove {
    line: Line,
    /// Joint positions at `s = k / n`, k = 0..=n (`knots[0]` is exactly `q_start`).
    knots: Vec<Joints>,
    /// `dq/ds` at the knots.
    tangents: Vec<Joints>,
    profile: TrapezoidalProfile,
    max_path_error_m: f64,
    max_orientation_error_rad: f64,
    peak_qd_rad_s: Joints,
}

impl CartesianMove {
    /// Plans the line from the TCP pose at `q_start` to `base_from_tcp_goal` with TCP speed
    /// at most `speed_m_s` and acceleration at most `accel_m_s2`, the other options at their
    /// defaults (see [`CartesianOptions`]).
    pub fn plan(
        model: &UrModel,
        q_start: Joints,
        base_from_tcp_goal: Isometry3<f64>,
        speed_m_s: f64,
        accel_m_s2: f64,
    ) -> Result<Self, PlanError> {
        let options = CartesianOptions {
            speed_m_s,
            accel_m_s2,
            ..CartesianOptions::default()
        };
        Self::plan_with_options(model, q_start, base_from_tcp_goal, &options)
    }

    /// Plans the line from the TCP pose at `q_start` to `base_from_tcp_goal` with `options`.
    pub fn plan_with_options(
        model: &UrModel,
        q_start: Joints,
        base_from_tcp_goal: Isometry3<f64>,
        options: &CartesianOptions,
    ) -> Result<Self, PlanError> {
        validate(options)?;
        if !all_finite(&q_start) {
            return Err(PlanError::NonFinite { what: "q_start" });
        }
        if !pose_is_finite(&base_from_tcp_goal) {
            return Err(PlanError::NonFinite {
                what: "base_from_tcp_goal",
            });
        }
        check_within_limits(model, &q_start)?;
        let base_from_tcp_start = model.base_from_tcp(&q_start);
        if !pose_is_finite(&base_from_tcp_start) {
            return Err(PlanError::NonFinite {
                what: "TCP pose at q_start",
            });
        }
        let line = Line::new(base_from_tcp_start, base_from_tcp_goal);
        let length_m = line.travel_m.norm();
        let angle_rad = line.turn_rad.norm();

        let by_length = (length_m / options.sample_spacing_m).ceil();
        let by_angle = (angle_rad / options.sample_spacing_rad).ceil();
        let wanted = by_length.max(by_angle).max(options.min_samples as f64);
        if wanted > options.max_samples as f64 {
            return Err(PlanError::InvalidParameter {
                name: "sample count",
                value: wanted,
                requirement: "must not exceed max_samples (the move is too long)",
            });
        }
        if length_m < NO_MOTION && angle_rad < NO_MOTION {
            return Ok(Self::at_rest(line, q_start));
        }
        // `wanted` is an integer-valued float in [1, max_samples].
        let n = wanted as usize;
        let fraction = |k: usize| k as f64 / n as f64;

        // Pass 1: is the whole line inside the workspace? Done first so that a line leaving
        // the workspace is reported as such, not as the elbow singularity met on the way out.
        for k in 0..=n {
            let result = model.ik_tcp(&line.at(fraction(k)), q_start[5]);
            if result.solutions().is_empty() {
                return Err(PlanError::Unreachable {
                    at_fraction: fraction(k),
                    reason: result
                        .unreachable()
                        .map(|u| u.to_string())
                        .unwrap_or_else(|| "no IK solution".to_owned()),
                });
            }
        }

        // Pass 2: follow the solution nearest the previous sample and check it.
        let mut knots: Vec<Joints> = Vec::with_capacity(n + 1);
        let mut branch = None;
        let mut q_prev = q_start;
        for k in 0..=n {
            let at_fraction = fraction(k);
            let result = model.ik_tcp(&line.at(at_fraction), q_prev[5]);
            // The reachable workspace depends on the branch: the start's branch can run out of
            // reach (its elbow stretching or folding fully, q3 -> 0 like a square root, so
            // possibly within one sample) while other branches still reach the pose.
            if let Some(b) = &branch {
                if !result.solutions().iter().any(|s| s.branch == *b) {
                    return Err(PlanError::Unreachable {
                        at_fraction,
                        reason: "out of reach of the start's arm configuration (its IK branch \
                                 has no solution here; going on would need a configuration \
                                 change through the elbow singularity)"
                            .to_owned(),
                    });
                }
            }
            let Some(solution) = model.nearest_within_limits(&result, &q_prev) else {
                return Err(PlanError::Unreachable {
                    at_fraction,
                    reason: "no IK solution within the joint limits".to_owned(),
                });
            };
            if !all_finite(&solution.q) {
                return Err(PlanError::NonFinite {
                    what: "IK solution",
                });
            }
            if result.is_degenerate() {
                return Err(PlanError::Singular {
                    at_fraction,
                    kind: SingularityKind::Degenerate,
                });
            }
            check_singularities(model, &solution.q, options, at_fraction)?;
            match &branch {
                None => branch = Some(solution.branch),
                Some(b) if *b != solution.branch => {
                    return Err(PlanError::BranchFlip { at_fraction });
                }
                Some(_) => {}
            }
            for (joint, (q_new, q_old)) in solution.q.iter().zip(&q_prev).enumerate() {
                let jump_rad = (q_new - q_old).abs();
                if jump_rad > options.max_joint_step_rad {
                    return Err(PlanError::JointJump {
                        joint,
                        at_fraction,
                        jump_rad,
                    });
                }
            }
            // The first knot is q_start itself, so the move continues exactly from where the
            // arm is (the IK of its own FK differs from it by rounding only).
            let q = if k == 0 { q_start } else { solution.q };
            knots.push(q);
            q_prev = q;
        }

        let tangents = tangents(&knots, n);
        let mut mv = Self {
            line,
            knots,
            tangents,
            profile: TrapezoidalProfile::zero(),
            max_path_error_m: 0.0,
            max_orientation_error_rad: 0.0,
            peak_qd_rad_s: [0.0; 6],
        };

        // Check the interpolated path against the line at every knot and interval midpoint,
        // and find the largest |dq/ds| of each joint there.
        let mut max_dq_ds = [0.0_f64; 6];
        let checkpoints = (0..n)
            .flat_map(|k| [(k, 0.0), (k, 0.5)])
            .chain(std::iter::once((n - 1, 1.0)));
        for (segment, u) in checkpoints {
            let (q, dq_ds, _) = mv.hermite(segment, u);
            let s = (segment as f64 + u) / n as f64;
            let reached = model.base_from_tcp(&q);
            let wanted = mv.line.at(s);
            let error_m = (reached.translation.vector - wanted.translation.vector).norm();
            let angle_rad = reached.rotation.angle_to(&wanted.rotation);
            if !(error_m.is_finite() && angle_rad.is_finite()) {
                return Err(PlanError::NonFinite {
                    what: "interpolated TCP pose",
                });
            }
            if error_m > options.line_tolerance_m || angle_rad > options.orientation_tolerance_rad {
                return Err(PlanError::PathDeviation {
                    at_fraction: s,
                    error_m,
                });
            }
            mv.max_path_error_m = mv.max_path_error_m.max(error_m);
            mv.max_orientation_error_rad = mv.max_orientation_error_rad.max(angle_rad);
            for i in 0..6 {
                max_dq_ds[i] = max_dq_ds[i].max(dq_ds[i].abs());
            }
        }

        // Time scaling of s: TCP linear and angular limits, then joint speed limits.
        let mut sd_max = f64::INFINITY;
        let mut sdd_max = f64::INFINITY;
        if length_m >= NO_MOTION {
            sd_max = sd_max.min(options.speed_m_s / length_m);
            sdd_max = sdd_max.min(options.accel_m_s2 / length_m);
        }
        if angle_rad >= NO_MOTION {
            sd_max = sd_max.min(options.angular_speed_rad_s / angle_rad);
            sdd_max = sdd_max.min(options.angular_accel_rad_s2 / angle_rad);
        }
        for (max_rate, limit) in max_dq_ds
            .iter()
            .zip(&options.joint_speed_limits.qd_max_rad_s)
        {
            if *max_rate > 0.0 {
                sd_max = sd_max.min(limit / max_rate);
            }
        }
        mv.profile = TrapezoidalProfile::new(1.0, sd_max, sdd_max)?;
        mv.peak_qd_rad_s = std::array::from_fn(|i| max_dq_ds[i] * mv.profile.peak_speed());
        Ok(mv)
    }

    fn at_rest(line: Line, q: Joints) -> Self {
        Self {
            line,
            knots: vec![q],
            tangents: vec![[0.0; 6]],
            profile: TrapezoidalProfile::zero(),
            max_path_error_m: 0.0,
            max_orientation_error_rad: 0.0,
            peak_qd_rad_s: [0.0; 6],
        }
    }

    /// Number of path intervals (0 for an empty move).
    fn intervals(&self) -> usize {
        self.knots.len().saturating_sub(1)
    }

    /// Cubic Hermite interpolation on interval `k` at local parameter `u` in [0, 1]:
    /// `(q, dq/ds, d2q/ds2)`.
    fn hermite(&self, k: usize, u: f64) -> (Joints, Joints, Joints) {
        let n = self.intervals() as f64;
        let (Some(q0), Some(q1), Some(m0), Some(m1)) = (
            self.knots.get(k),
            self.knots.get(k + 1),
            self.tangents.get(k),
            self.tangents.get(k + 1),
        ) else {
            let q = self.knots.last().copied().unwrap_or([0.0; 6]);
            return (q, [0.0; 6], [0.0; 6]);
        };
        let h = 1.0 / n;
        let (u2, u3) = (u * u, u * u * u);
        let (h00, h10, h01, h11) = (
            2.0 * u3 - 3.0 * u2 + 1.0,
            u3 - 2.0 * u2 + u,
            -2.0 * u3 + 3.0 * u2,
            u3 - u2,
        );
        let (d00, d10, d01, d11) = (
            6.0 * u2 - 6.0 * u,
            3.0 * u2 - 4.0 * u + 1.0,
            -6.0 * u2 + 6.0 * u,
            3.0 * u2 - 2.0 * u,
        );
        let (e00, e10, e01, e11) = (
            12.0 * u - 6.0,
            6.0 * u - 4.0,
            -12.0 * u + 6.0,
            6.0 * u - 2.0,
        );
        let q =
            std::array::from_fn(|i| h00 * q0[i] + h10 * h * m0[i] + h01 * q1[i] + h11 * h * m1[i]);
        let dq = std::array::from_fn(|i| {
            (d00 * q0[i] + d10 * h * m0[i] + d01 * q1[i] + d11 * h * m1[i]) * n
        });
        let ddq = std::array::from_fn(|i| {
            (e00 * q0[i] + e10 * h * m0[i] + e01 * q1[i] + e11 * h * m1[i]) * n * n
        });
        (q, dq, ddq)
    }

    /// Time from start to goal.
    pub fn duration_s(&self) -> f64 {
        self.profile.duration_s()
    }

    /// Desired joint state at `t_s` (clamped to `[0, duration_s]`): constant time, no IK.
    pub fn sample(&self, t_s: f64) -> JointSample {
        let n = self.intervals();
        if n == 0 || t_s >= self.profile.duration_s() {
            return JointSample::at_rest(self.q_goal());
        }
        let p = self.profile.sample(t_s);
        let x = p.s * n as f64;
        // x is in [0, n]; the last interval also serves s = 1.
        let k = (x.floor().max(0.0) as usize).min(n - 1);
        let u = x - k as f64;
        let (q, dq_ds, d2q_ds2) = self.hermite(k, u);
        JointSample {
            q,
            qd: std::array::from_fn(|i| dq_ds[i] * p.sd),
            qdd: std::array::from_fn(|i| d2q_ds2[i] * p.sd * p.sd + dq_ds[i] * p.sdd),
        }
    }

    /// The line's TCP pose at `t_s` (the reference the joint samples reproduce).
    pub fn base_from_tcp_at(&self, t_s: f64) -> Isometry3<f64> {
        self.line.at(self.profile.sample(t_s).s)
    }

    /// TCP pose at the start (FK of `q_start`).
    pub fn base_from_tcp_start(&self) -> Isometry3<f64> {
        self.line.base_from_tcp_start
    }

    /// TCP pose at the goal, as requested.
    pub fn base_from_tcp_goal(&self) -> Isometry3<f64> {
        self.line.base_from_tcp_goal
    }

    /// Joint positions at the start (exactly the `q_start` planned from).
    pub fn q_start(&self) -> Joints {
        self.knots.first().copied().unwrap_or([0.0; 6])
    }

    /// Joint positions at the goal (the IK solution of the last sample).
    pub fn q_goal(&self) -> Joints {
        self.knots.last().copied().unwrap_or([0.0; 6])
    }

    /// The checked joint samples, evenly spaced in path fraction from start to goal.
    pub fn samples_q(&self) -> &[Joints] {
        &self.knots
    }

    /// Length of the line.
    pub fn length_m(&self) -> f64 {
        self.line.travel_m.norm()
    }

    /// Rotation of the TCP from start to goal.
    pub fn rotation_rad(&self) -> f64 {
        self.line.turn_rad.norm()
    }

    /// Largest distance between the TCP (FK of the interpolated joints) and its line point,
    /// over the samples and interval midpoints.
    pub fn max_path_error_m(&self) -> f64 {
        self.max_path_error_m
    }

    /// Largest orientation error at the same points.
    pub fn max_orientation_error_rad(&self) -> f64 {
        self.max_orientation_error_rad
    }

    /// Highest speed of each joint during the move (at the checked points).
    pub fn peak_qd_rad_s(&self) -> Joints {
        self.peak_qd_rad_s
    }
}

impl Trajectory for CartesianMove {
    fn duration_s(&self) -> f64 {
        CartesianMove::duration_s(self)
    }
    fn sample(&self, t_s: f64) -> JointSample {
        CartesianMove::sample(self, t_s)
    }
    fn q_start(&self) -> Joints {
        CartesianMove::q_start(self)
    }
    fn q_goal(&self) -> Joints {
        CartesianMove::q_goal(self)
    }
}

fn validate(o: &CartesianOptions) -> Result<(), PlanError> {
    require_positive("speed_m_s", o.speed_m_s)?;
    require_positive("accel_m_s2", o.accel_m_s2)?;
    require_positive("angular_speed_rad_s", o.angular_speed_rad_s)?;
    require_positive("angular_accel_rad_s2", o.angular_accel_rad_s2)?;
    for &limit in &o.joint_speed_limits.qd_max_rad_s {
        require_positive("joint_speed_limits.qd_max_rad_s", limit)?;
    }
    require_positive("sample_spacing_m", o.sample_spacing_m)?;
    require_positive("sample_spacing_rad", o.sample_spacing_rad)?;
    require_positive("min_samples", o.min_samples as f64)?;
    require_positive("max_samples", o.max_samples as f64)?;
    require_positive("max_joint_step_rad", o.max_joint_step_rad)?;
    require_non_negative("min_abs_sin_wrist", o.min_abs_sin_wrist)?;
    require_non_negative("min_abs_sin_elbow", o.min_abs_sin_elbow)?;
    require_non_negative("min_shoulder_distance_m", o.min_shoulder_distance_m)?;
    require_positive("line_tolerance_m", o.line_tolerance_m)?;
    require_positive("orientation_tolerance_rad", o.orientation_tolerance_rad)?;
    Ok(())
}

/// Slack on the joint limits for `q_start` (rounding of a joint parked on its limit).
const LIMIT_SLACK_RAD: f64 = 1e-9;

/// A start outside the joint limits would otherwise show up as a 2 pi joint jump at 0.
fn check_within_limits(model: &UrModel, q_start: &Joints) -> Result<(), PlanError> {
    let limits = &model.limits;
    for (joint, q) in q_start.iter().enumerate() {
        let (lower, upper) = (limits.lower_rad[joint], limits.upper_rad[joint]);
        if *q < lower - LIMIT_SLACK_RAD || *q > upper + LIMIT_SLACK_RAD {
            return Err(PlanError::Unreachable {
                at_fraction: 0.0,
                reason: format!(
                    "q_start is outside the joint limits: {} = {q} rad, limits [{lower}, {upper}]",
                    crate::JOINT_NAMES[joint]
                ),
            });
        }
    }
    Ok(())
}

fn check_singularities(
    model: &UrModel,
    q: &Joints,
    options: &CartesianOptions,
    at_fraction: f64,
) -> Result<(), PlanError> {
    let m = SingularityMeasures::of(model, q);
    let kind = if m.abs_sin_wrist < options.min_abs_sin_wrist {
        Some(SingularityKind::Wrist)
    } else if m.abs_sin_elbow < options.min_abs_sin_elbow {
        Some(SingularityKind::Elbow)
    } else if m.shoulder_distance_m < options.min_shoulder_distance_m {
        Some(SingularityKind::Shoulder)
    } else {
        None
    };
    match kind {
        Some(kind) => Err(PlanError::Singular { at_fraction, kind }),
        None => Ok(()),
    }
}

/// `dq/ds` at the knots (spacing `1/n`): central differences inside, second-order one-sided
/// differences at the ends (first-order if there is a single interval).
fn tangents(knots: &[Joints], n: usize) -> Vec<Joints> {
    let inv_h = n as f64;
    let last = knots.len().saturating_sub(1);
    (0..knots.len())
        .map(|k| {
            std::array::from_fn(|i| {
                let q = |j: usize| knots.get(j).map_or(0.0, |q| q[i]);
                if last == 0 {
                    0.0
                } else if last == 1 {
                    (q(1) - q(0)) * inv_h
                } else if k == 0 {
                    (-3.0 * q(0) + 4.0 * q(1) - q(2)) * 0.5 * inv_h
                } else if k == last {
                    (3.0 * q(last) - 4.0 * q(last - 1) + q(last - 2)) * 0.5 * inv_h
                } else {
                    (q(k + 1) - q(k - 1)) * 0.5 * inv_h
                }
            })
        })
        .collect()
}

#[cfg(test)]
#[path = "cartesian_tests.rs"]
mod tests;
