//! The held cube's inertial load: how hard a planned move may accelerate a cube the pads
//! hold by friction, and the uniform time scaling that keeps it within that budget.
//!
//! Two pads squeeze with `F` each, friction `mu`: together they can hold a load up to
//! `2 mu F` along their faces. A cube of mass `m` whose centre accelerates by `a` needs the
//! pads to push it with `m (a - g)`. The budget asks `m |a - g| <= GRIP_USAGE_LIMIT 2 mu F`.
//!
//! It takes the whole vector `a - g`, not only its part in the pads' plane. Along the
//! squeeze axis the load is carried by the normal forces, but not for free: it presses one
//! pad harder and unloads the other, and the unloaded pad's friction `mu (F - m a_y / 2)` is
//! where a slip starts (the UR10e's seed-5 lift: normals 11.7 N and 6.5 N at a 9.3 N grip,
//! the lighter pad at 97 % of its friction). The full norm is the simple conservative bound;
//! the planner does not know the gripper's closing axis either.
//!
//! A uniform time scaling by `k` (the move played `k` times slower) divides every
//! acceleration along the same path by `k^2` and every speed by `k`: `a_k(t) = a(t / k) / k^2`
//! exactly, centripetal terms included. The load at a point, `|a / k^2 - g|`, is convex in
//! `c = 1 / k^2`, so the set of scalings within the budget is an interval of `c` that contains
//! `c = 0` whenever the weight alone is within it: the smallest `k` is found by bisection. When
//! even the weight alone is over budget (or the needed `k` is over [`MAX_HELD_SLOWDOWN`]), the
//! move is played at [`MAX_HELD_SLOWDOWN`] and physics judges: a grip weaker than its cube
//! needs must slip, and the planner does not hide it.

use kinematics::Joints;
use nalgebra::Vector3;

use crate::joint_move::{JointSample, Trajectory};

/// Fraction of the pads' friction capacity `2 mu F` a held cube's planned load `m |a - g|`
/// may use; the other 10 % is for what the plan does not model (the arm's own vibration, the
/// pads' normal forces sharing the squeeze unevenly, perception's error in the cube's mass
/// centre).
///
/// Why 0.9 and not less: the random scenes grip down to 1.1 times Coulomb's bound
/// `m (|g| + 0.5) / (2 mu)` (the `wide` preset's `force_margin`), so the weight alone takes
/// `9.81 / (1.1 * 10.31) = 86.5 %` of such a grip's friction. At 0.8 those cubes would be over
/// budget at rest, so their moves could not be bounded at all; at 0.9 they keep
/// `sqrt(10.21^2 - 9.81^2) = 2.8 m/s^2` sideways and `0.4 m/s^2` upwards.
pub const GRIP_USAGE_LIMIT: f64 = 0.9;

/// Slowest uniform time scaling of a held move: 4 times the duration, a sixteenth of the
/// accelerations. A held cube that needs more (or whose weight alone is over budget) is moved
/// at this scaling and physics decides whether it holds.
pub const MAX_HELD_SLOWDOWN: f64 = 4.0;

/// Spacing of the time samples at which a trajectory's acceleration is evaluated, s.
pub const ACCEL_SAMPLE_S: f64 = 0.004;

/// Finite-difference step for the acceleration at one sample, s: well below the profiles'
/// acceleration phases (0.1 s and up), well above rounding.
const FD_STEP_S: f64 = 1e-3;

/// Bisection steps on `1 / k^2`: 2^-40 of the interval.
const BISECTION_STEPS: usize = 40;

/// What the pads hold: the cube's mass, the grip and the gravity it hangs in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldLoad {
    /// The cube's mass, kg.
    pub mass_kg: f64,
    /// The grip force each pad presses with, N.
    pub grip_force_n: f64,
    /// The pads' friction coefficient against the cube.
    pub pad_friction: f64,
    /// Gravity, m/s^2 (world frame).
    pub gravity_m_s2: Vector3<f64>,
}

/// How a held move is timed: its uniform slow-down and the peak acceleration it plans.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldTiming {
    /// The time scaling: 1 is the move as planned, 2 twice as long.
    pub slowdown: f64,
    /// The largest `|a|` of the cube's centre along the scaled move, m/s^2.
    pub peak_accel_m_s2: f64,
    /// The largest `|a - g|` along the scaled move, m/s^2 (what the pads carry, per kg).
    pub peak_load_m_s2: f64,
    /// Whether the scaled move keeps the load within [`HeldLoad::load_budget_m_s2`].
    pub within_budget: bool,
}

impl HeldLoad {
    /// The largest `|a - g|` the budget allows, m/s^2: `GRIP_USAGE_LIMIT * 2 mu F / m`
    /// (infinite for a massless cube).
    pub fn load_budget_m_s2(&self) -> f64 {
        if self.mass_kg <= 0.0 {
            return f64::INFINITY;
        }
        GRIP_USAGE_LIMIT * 2.0 * self.pad_friction * self.grip_force_n / self.mass_kg
    }

    /// The largest `|a / k^2 - g|` over `accels` at time scaling `k`.
    fn peak_load(&self, accels: &[Vector3<f64>], k: f64) -> f64 {
        let c = 1.0 / (k * k);
        accels
            .iter()
            .map(|a| (a * c - self.gravity_m_s2).norm())
            .fold(self.gravity_m_s2.norm(), f64::max)
    }

    /// The smallest uniform time scaling `k >= 1` that keeps the load of the cube
    /// accelerating by `accels` (sampled along the move as planned) within the budget, capped
    /// at [`MAX_HELD_SLOWDOWN`]; with the peak acceleration and load it then plans.
    pub fn timing(&self, accels: &[Vector3<f64>]) -> HeldTiming {
        let budget = self.load_budget_m_s2();
        let within = |k: f64| self.peak_load(accels, k) <= budget;
        let slowdown = if within(1.0) {
            1.0
        } else if !within(MAX_HELD_SLOWDOWN) {
            MAX_HELD_SLOWDOWN
        } else {
            // Bisection on c = 1 / k^2 in [1 / MAX^2, 1]: within at the low end, not at 1.
            let (mut lo, mut hi) = (1.0 / (MAX_HELD_SLOWDOWN * MAX_HELD_SLOWDOWN), 1.0);
            for _ in 0..BISECTION_STEPS {
                let mid = 0.5 * (lo + hi);
                if within(1.0 / mid.sqrt()) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            1.0 / lo.sqrt()
        };
        let c = 1.0 / (slowdown * slowdown);
        let peak_accel_m_s2 = accels.iter().map(|a| a.norm() * c).fold(0.0, f64::max);
        let peak_load_m_s2 = self.peak_load(accels, slowdown);
        HeldTiming {
            slowdown,
            peak_accel_m_s2,
            peak_load_m_s2,
            within_budget: peak_load_m_s2 <= budget,
        }
    }
}

/// The acceleration of the point `point(q)` (the held cube's centre, world frame) along
/// `trajectory` as planned, every [`ACCEL_SAMPLE_S`] from start to end, by central
/// differences of its position over `q(t)`.
pub fn point_accelerations(
    trajectory: &dyn Trajectory,
    point: &dyn Fn(&Joints) -> Vector3<f64>,
) -> Vec<Vector3<f64>> {
    let duration = trajectory.duration_s();
    if duration <= 0.0 {
        return Vec::new();
    }
    let n = (duration / ACCEL_SAMPLE_S).ceil() as usize;
    let h = FD_STEP_S;
    let at = |t: f64| point(&trajectory.sample(t).q);
    (0..=n)
        .map(|i| {
            let t = duration * i as f64 / n as f64;
            (at(t + h) - at(t) * 2.0 + at(t - h)) / (h * h)
        })
        .collect()
}

/// A trajectory played `slowdown` times slower (uniform time scaling): the same path, every
/// speed divided by `slowdown` and every acceleration by its square.
pub struct TimeScaled<'a> {
    inner: &'a dyn Trajectory,
    slowdown: f64,
}

impl<'a> TimeScaled<'a> {
    /// `inner` played `slowdown` (>= 1; anything else, or non-finite, counts as 1) times
    /// slower.
    pub fn new(inner: &'a dyn Trajectory, slowdown: f64) -> Self {
        let slowdown = if slowdown.is_finite() && slowdown >= 1.0 {
            slowdown
        } else {
            1.0
        };
        Self { inner, slowdown }
    }
}

impl Trajectory for TimeScaled<'_> {
    fn duration_s(&self) -> f64 {
        self.inner.duration_s() * self.slowdown
    }
    fn sample(&self, t_s: f64) -> JointSample {
        let k = self.slowdown;
        let s = self.inner.sample(t_s / k);
        JointSample {
            q: s.q,
            qd: s.qd.map(|v| v / k),
            qdd: s.qdd.map(|v| v / (k * k)),
        }
    }
    fn q_start(&self) -> Joints {
        self.inner.q_start()
    }
    fn q_goal(&self) -> Joints {
        self.inner.q_goal()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joint_move::{JointMove, JointSpeedLimits};
    use kinematics::UrModel;
    use nalgebra::Isometry3;

    const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

    fn load(grip_force_n: f64) -> HeldLoad {
        HeldLoad {
            mass_kg: 1.0,
            grip_force_n,
            pad_friction: 0.8,
            gravity_m_s2: G,
        }
    }

    /// A pan swing of a UR10e with its arm stretched out: the cube's centre far from the axis.
    fn swing() -> (UrModel, JointMove) {
        let model = UrModel::ur10e().with_tool(Isometry3::translation(0.0, 0.0, 0.2));
        let a = [0.0, -0.6, 0.6, -1.57, -1.57, 0.0];
        let b = [2.0, -0.6, 0.6, -1.57, -1.57, 0.0];
        let m = JointMove::new(a, b, 1.0, 3.0, &JointSpeedLimits::UR5).expect("valid move");
        (model, m)
    }

    #[test]
    fn the_budget_slows_a_swing_until_the_load_fits() {
        let (model, m) = swing();
        let point = |q: &Joints| model.base_from_tcp(q).translation.vector;
        let accels = point_accelerations(&m, &point);
        let fast = accels.iter().map(|a| a.norm()).fold(0.0, f64::max);
        assert!(fast > 2.0, "the swing is hard: {fast} m/s^2");
        // 7 N at mu 0.8 holds 11.2 m/s^2 per kg, 10.08 within the budget: room for 2.3
        // m/s^2 sideways, not for the swing's.
        let weak = load(7.0);
        let timing = weak.timing(&accels);
        assert!(timing.slowdown > 1.0 && timing.slowdown < MAX_HELD_SLOWDOWN);
        assert!(timing.within_budget);
        assert!(timing.peak_load_m_s2 <= weak.load_budget_m_s2() + 1e-9);
        // Tight: a little faster would not fit.
        assert!(weak.peak_load(&accels, timing.slowdown * 0.99) > weak.load_budget_m_s2());
        // The scaled trajectory's accelerations are the planned ones divided by k^2.
        let slow = TimeScaled::new(&m, timing.slowdown);
        assert!((slow.duration_s() - m.duration_s() * timing.slowdown).abs() < 1e-12);
        let measured = point_accelerations(&slow, &point);
        let peak = measured.iter().map(|a| a.norm()).fold(0.0, f64::max);
        assert!(
            (peak - timing.peak_accel_m_s2).abs() < 0.05 * timing.peak_accel_m_s2,
            "{peak} against {}",
            timing.peak_accel_m_s2
        );
        // A strong grip needs no slow-down.
        assert_eq!(load(40.0).timing(&accels).slowdown, 1.0);
    }

    #[test]
    fn a_weight_over_the_budget_is_played_at_the_slowest_scaling_and_reported() {
        let (model, m) = swing();
        let point = |q: &Joints| model.base_from_tcp(q).translation.vector;
        let accels = point_accelerations(&m, &point);
        // 6 N at mu 0.8 holds 9.6 m/s^2 per kg: not even the weight.
        let timing = load(6.0).timing(&accels);
        assert_eq!(timing.slowdown, MAX_HELD_SLOWDOWN);
        assert!(!timing.within_budget);
    }

    #[test]
    fn time_scaling_keeps_the_path_and_divides_the_rates() {
        let (_, m) = swing();
        let slow = TimeScaled::new(&m, 2.0);
        let t = 0.3 * m.duration_s();
        let (a, b) = (m.sample(t), slow.sample(2.0 * t));
        assert_eq!(a.q, b.q);
        for i in 0..6 {
            assert!((a.qd[i] / 2.0 - b.qd[i]).abs() < 1e-12);
            assert!((a.qdd[i] / 4.0 - b.qdd[i]).abs() < 1e-12);
        }
        assert_eq!(slow.q_goal(), m.q_goal());
        assert_eq!(TimeScaled::new(&m, f64::NAN).duration_s(), m.duration_s());
    }
}
