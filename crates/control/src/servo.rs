//! Joint servo: what a UR controller does between the trajectory and the motors.
//!
//! The sim's joint motor is a force-based PD spring, `torque = k (q_target - q) + c
//! (qd_target - qd)`; the scene's defaults are `k` = 1e4 N m/rad and `c` = 632 N m s/rad,
//! overdamped on every joint (see `scene::Robot::DEFAULT_JOINT_STIFFNESS_NM_RAD` for why not
//! stiffer). Fed the trajectory directly it tracks with the velocity feed-forward, but any
//! steady load shows up as a steady error `load / k`: gravity on the links and the carried
//! cube's weight (measured: 0.012 deg at k = 1e5 holding a pick pose).
//!
//! Holding against gravity is done by integral action, not gravity compensation: gravity
//! compensation would need the link masses and centres of mass, which the controller does not
//! know (they live in the URDF the sim loads) and which change when a cube is carried. (The
//! runner adds the gripped cube's weight on top as a feed-forward of the position target, as a
//! UR program sets its payload: the integral then removes only what that model misses.) The
//! integral term `e_i` accumulates `ki (q_des - q) dt` and is added to the position target, so
//! in steady state the spring is pre-stretched by exactly `load / k` and `q = q_des`. It is
//! clamped to `+-integral_limit_rad` (anti-windup: a blocked joint, e.g. in a collision, must
//! not wind up an ever larger target). To hold a pose, keep calling [`JointServo::step`] with
//! the pose and zero velocity ([`JointServo::hold`]).
//!
//! Timing: [`JointServo::step`] takes where the joints should be at the end of the coming step
//! (sample the trajectory at `t + dt`). The error it integrates is the one that exists now:
//! the previous step's desired position (where the joints were asked to be at `t`) minus the
//! measured one, so a moving trajectory does not bias the integral by `qd dt`.
//!
//! `ki` must stay below the motor's own rate. For the overdamped default the motor is a first
//! order lag with time constant `tau = c / k` (63 ms at k = 1e4, c = 632), and the loop's
//! characteristic equation `tau s^2 + s + ki = 0` has damping ratio `1 / (2 sqrt(tau ki))`:
//! 0.63 for the default `ki` of 10 /s, which removes a step in load in about 0.1-0.2 s.

use kinematics::Joints;

/// Motor targets for the six arm joints, for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmCommand {
    /// Position target of each joint motor.
    pub q_target: Joints,
    /// Velocity target (feed-forward) of each joint motor.
    pub qd_target: Joints,
}

impl ArmCommand {
    /// Hold still at `q`.
    pub fn hold(q: Joints) -> Self {
        Self {
            q_target: q,
            qd_target: [0.0; 6],
        }
    }
}

/// Options of the [`JointServo`]. `Default` gives the values in the field comments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoOptions {
    /// Integral gain `ki` (default 10 /s): the integral grows by `ki * error * dt`.
    pub integral_gain_per_s: f64,
    /// Anti-windup clamp on each joint's integral term (default 0.05 rad).
    pub integral_limit_rad: f64,
}

impl Default for ServoOptions {
    fn default() -> Self {
        Self {
            integral_gain_per_s: 10.0,
            integral_limit_rad: 0.05,
        }
    }
}

/// Position-mode joint servo with velocity feed-forward and clamped integral action.
#[derive(Debug, Clone, PartialEq)]
pub struct JointServo {
    options: ServoOptions,
    integral_rad: Joints,
    /// The desired position of the previous step: where the joints should be now.
    previous_q_desired: Option<Joints>,
}

impl Default for JointServo {
    fn default() -> Self {
        Self::new(ServoOptions::default())
    }
}

impl JointServo {
    /// A servo with zero integral state. Non-finite or negative option values are treated
    /// as 0 (no integral action).
    pub fn new(options: ServoOptions) -> Self {
        let sane = |x: f64| if x.is_finite() && x > 0.0 { x } else { 0.0 };
        Self {
            options: ServoOptions {
                integral_gain_per_s: sane(options.integral_gain_per_s),
                integral_limit_rad: sane(options.integral_limit_rad),
            },
            integral_rad: [0.0; 6],
            previous_q_desired: None,
        }
    }

    /// One control step of `dt_s`. `q_desired`, `qd_desired`: where the joints should be at
    /// the end of this step (the trajectory sampled at `t + dt`); `q_measured`: where they
    /// are now. Updates the integral with the current tracking error (the previous step's
    /// `q_desired` minus `q_measured`; nothing on the first step) and returns the motor
    /// targets `q_target = q_desired + e_i`, `qd_target = qd_desired`.
    ///
    /// A joint whose measurement or desired value is not finite, or a `dt_s` that is not
    /// finite and positive, leaves the integral unchanged.
    pub fn step(
        &mut self,
        q_desired: &Joints,
        qd_desired: &Joints,
        q_measured: &Joints,
        dt_s: f64,
    ) -> ArmCommand {
        let limit = self.options.integral_limit_rad;
        if let Some(q_now) = self.previous_q_desired {
            if dt_s.is_finite() && dt_s > 0.0 {
                for ((e, wanted), measured) in
                    self.integral_rad.iter_mut().zip(&q_now).zip(q_measured)
                {
                    let error = wanted - measured;
                    if error.is_finite() {
                        let next = *e + self.options.integral_gain_per_s * error * dt_s;
                        *e = next.clamp(-limit, limit);
                    }
                }
            }
        }
        self.previous_q_desired = Some(*q_desired);
        ArmCommand {
            q_target: std::array::from_fn(|i| q_desired[i] + self.integral_rad[i]),
            qd_target: *qd_desired,
        }
    }

    /// Hold `q_hold` at rest: [`JointServo::step`] with zero desired velocity.
    pub fn hold(&mut self, q_hold: &Joints, q_measured: &Joints, dt_s: f64) -> ArmCommand {
        self.step(q_hold, &[0.0; 6], q_measured, dt_s)
    }

    /// The integral term of each joint (the offset added to the position target).
    pub fn integral_rad(&self) -> Joints {
        self.integral_rad
    }

    /// Forget the integral and the previous desired position (e.g. after a reset of the
    /// plant).
    pub fn reset(&mut self) {
        self.integral_rad = [0.0; 6];
        self.previous_q_desired = None;
    }

    /// The options in force (after sanitising).
    pub fn options(&self) -> ServoOptions {
        self.options
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1-DOF joint: inertia `i_kg_m2` driven by the sim's PD motor plus a constant load,
    /// integrated implicitly (as rapier's multibody solver effectively does) so the stiff
    /// spring is stable at the sim's dt.
    struct SpringJoint {
        q: f64,
        qd: f64,
        i_kg_m2: f64,
        k: f64,
        c: f64,
        load_n_m: f64,
    }

    impl SpringJoint {
        fn new(load_n_m: f64) -> Self {
            let k = 1e5;
            Self {
                q: 0.0,
                qd: 0.0,
                i_kg_m2: 2.0,
                k,
                c: 2.0 * k.sqrt(),
                load_n_m,
            }
        }

        /// Backward Euler: solve for qd_next in
        /// I (qd' - qd) / dt = k (qt - q - dt qd') + c (qdt - qd') + load.
        fn step(&mut self, q_target: f64, qd_target: f64, dt: f64) {
            let rhs = self.i_kg_m2 * self.qd
                + dt * (self.k * (q_target - self.q) + self.c * qd_target + self.load_n_m);
            let lhs = self.i_kg_m2 + dt * (self.k * dt + self.c);
            self.qd = rhs / lhs;
            self.q += dt * self.qd;
        }
    }

    const DT_S: f64 = 1.0 / 240.0;

    fn settle(servo: &mut JointServo, joint: &mut SpringJoint, q_des: f64, seconds: f64) {
        let steps = (seconds / DT_S) as usize;
        for _ in 0..steps {
            let mut q_measured = [0.0; 6];
            q_measured[0] = joint.q;
            let mut q_desired = [0.0; 6];
            q_desired[0] = q_des;
            let cmd = servo.step(&q_desired, &[0.0; 6], &q_measured, DT_S);
            joint.step(cmd.q_target[0], cmd.qd_target[0], DT_S);
        }
    }

    #[test]
    fn integral_action_removes_a_constant_load() {
        let load = -60.0; // N m, about the UR5 shoulder's gravity load at a pick pose
        let q_des = 0.3;

        let mut no_integral = JointServo::new(ServoOptions {
            integral_gain_per_s: 0.0,
            ..ServoOptions::default()
        });
        let mut joint = SpringJoint::new(load);
        settle(&mut no_integral, &mut joint, q_des, 3.0);
        let sag = q_des - joint.q;
        assert!(
            (sag - 60.0 / 1e5).abs() < 1e-7,
            "P-only sag is load / k: {sag}"
        );

        let mut servo = JointServo::default();
        let mut joint = SpringJoint::new(load);
        settle(&mut servo, &mut joint, q_des, 3.0);
        let error = q_des - joint.q;
        println!("steady error: P only {sag:.3e} rad, with integral {error:.3e} rad");
        assert!(error.abs() < 1e-9, "{error}");
        assert!((servo.integral_rad()[0] - 60.0 / 1e5).abs() < 1e-9);
    }

    #[test]
    fn the_integral_is_clamped() {
        let mut servo = JointServo::default();
        // A joint stuck far from the target (e.g. against an obstacle).
        for _ in 0..10_000 {
            servo.step(&[1.0; 6], &[0.0; 6], &[0.0; 6], DT_S);
        }
        assert_eq!(servo.integral_rad(), [0.05; 6]);
        let cmd = servo.step(&[1.0; 6], &[0.0; 6], &[0.0; 6], DT_S);
        assert_eq!(cmd.q_target, [1.05; 6]);
        servo.reset();
        assert_eq!(servo.integral_rad(), [0.0; 6]);
    }

    #[test]
    fn feed_forward_passes_through_and_bad_measurements_are_ignored() {
        let mut servo = JointServo::default();
        let qd = [0.1, -0.2, 0.3, 0.0, 0.5, -0.6];
        let cmd = servo.step(&[0.5; 6], &qd, &[0.4; 6], DT_S);
        assert_eq!(cmd.qd_target, qd);
        assert_eq!(cmd.q_target, [0.5; 6], "no error history on the first step");
        let mut bad = [0.4; 6];
        bad[3] = f64::NAN;
        servo.step(&[0.5; 6], &qd, &bad, DT_S);
        assert_eq!(servo.integral_rad()[3], 0.0);
        assert!(servo.integral_rad()[0] > 0.0);
        let before = servo.integral_rad();
        servo.step(&[0.5; 6], &qd, &[0.0; 6], f64::NAN);
        assert_eq!(servo.integral_rad(), before);
    }

    #[test]
    fn a_perfectly_tracking_plant_leaves_the_integral_at_zero() {
        // The plant reaches every target exactly (like the fake plant): the trajectory
        // sampled ahead must not look like an error.
        let mut servo = JointServo::default();
        let mut q = [0.0; 6];
        for k in 1..=1000 {
            let t = k as f64 * DT_S;
            let q_des = [0.5 * t; 6];
            let cmd = servo.step(&q_des, &[0.5; 6], &q, DT_S);
            q = cmd.q_target;
        }
        assert!(
            servo.integral_rad().iter().all(|e| e.abs() < 1e-15),
            "{:?}",
            servo.integral_rad()
        );
    }

    #[test]
    fn bad_options_disable_the_integral() {
        let servo = JointServo::new(ServoOptions {
            integral_gain_per_s: f64::NAN,
            integral_limit_rad: -1.0,
        });
        assert_eq!(servo.options().integral_gain_per_s, 0.0);
        assert_eq!(servo.options().integral_limit_rad, 0.0);
    }
}
