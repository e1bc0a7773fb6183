//! Tests of the Cartesian planner against the analytic kinematics (no physics).

use super::*;
use proptest::prelude::*;

/// The brief's bound on the TCP's distance from the line.
const LINE_TOLERANCE_M: f64 = 1e-4;
/// Slack on speed bounds measured by finite differences.
const SPEED_SLACK: f64 = 1e-3;
/// TCP offset from tool0 used in these tests (about the RG2's).
const TCP_Z_M: f64 = 0.2;
/// A pick-like configuration well away from every singularity.
const Q_PICK: Joints = [0.0, -1.8, 1.8, -1.57, -1.57, 0.0];

fn model() -> UrModel {
    UrModel::ur5().with_tool(Isometry3::translation(0.0, 0.0, TCP_Z_M))
}

fn translated(pose: &Isometry3<f64>, d: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(pose.translation.vector + d),
        pose.rotation,
    )
}

/// Distance of `p` from the segment `a`-`b`.
fn distance_to_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

struct Tracking {
    max_line_distance_m: f64,
    max_reference_error_m: f64,
    max_tcp_speed_m_s: f64,
    max_joint_speed_rad_s: f64,
}

/// Samples `mv` at `n` + 1 times and measures how the FK of the sampled joints follows the line.
fn track(model: &UrModel, mv: &CartesianMove, n: usize) -> Tracking {
    let a = mv.base_from_tcp_start().translation.vector;
    let b = mv.base_from_tcp_goal().translation.vector;
    let mut out = Tracking {
        max_line_distance_m: 0.0,
        max_reference_error_m: 0.0,
        max_tcp_speed_m_s: 0.0,
        max_joint_speed_rad_s: 0.0,
    };
    let dt = mv.duration_s() / n as f64;
    let mut previous: Option<Vector3<f64>> = None;
    for i in 0..=n {
        let t = dt * i as f64;
        let sample = mv.sample(t);
        let p = model.base_from_tcp(&sample.q).translation.vector;
        out.max_line_distance_m = out.max_line_distance_m.max(distance_to_segment(&p, &a, &b));
        let reference = mv.base_from_tcp_at(t).translation.vector;
        out.max_reference_error_m = out.max_reference_error_m.max((p - reference).norm());
        if let Some(prev) = previous {
            out.max_tcp_speed_m_s = out.max_tcp_speed_m_s.max((p - prev).norm() / dt);
        }
        previous = Some(p);
        for qd in sample.qd {
            out.max_joint_speed_rad_s = out.max_joint_speed_rad_s.max(qd.abs());
        }
    }
    out
}

#[test]
fn tcp_stays_on_the_line_and_under_the_speed() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let turn = UnitQuaternion::from_scaled_axis(Vector3::new(0.1, -0.2, 0.25));
    let goal = Isometry3::from_parts(
        Translation3::from(start.translation.vector + Vector3::new(0.12, -0.15, -0.2)),
        turn * start.rotation,
    );
    let mv = CartesianMove::plan(&model, Q_PICK, goal, 0.1, 0.5)?;
    let tr = track(&model, &mv, 5000);
    println!(
        "line {:.3} m, {} samples, T {:.3} s: max distance from line {:.3e} m, from reference {:.3e} m, \
         planner's check {:.3e} m / {:.3e} rad, TCP speed {:.5} m/s, joint speed {:.4} rad/s",
        mv.length_m(),
        mv.samples_q().len(),
        mv.duration_s(),
        tr.max_line_distance_m,
        tr.max_reference_error_m,
        mv.max_path_error_m(),
        mv.max_orientation_error_rad(),
        tr.max_tcp_speed_m_s,
        tr.max_joint_speed_rad_s
    );
    assert!(tr.max_line_distance_m < LINE_TOLERANCE_M);
    assert!(tr.max_reference_error_m < LINE_TOLERANCE_M);
    assert!(tr.max_tcp_speed_m_s <= 0.1 * (1.0 + SPEED_SLACK));
    assert!(
        tr.max_tcp_speed_m_s > 0.099,
        "a 0.28 m line cruises at the speed"
    );
    // Orientation follows the slerp everywhere.
    for i in 0..=500 {
        let t = mv.duration_s() * i as f64 / 500.0;
        let reached = model.base_from_tcp(&mv.sample(t).q);
        assert!(reached.rotation.angle_to(&mv.base_from_tcp_at(t).rotation) < 1e-6);
    }
    // Arrives at the goal, starts exactly at q_start.
    let end = model.base_from_tcp(&mv.sample(mv.duration_s()).q);
    assert!((end.translation.vector - goal.translation.vector).norm() < 1e-9);
    assert_eq!(mv.sample(0.0).q, Q_PICK);
    Ok(())
}

#[test]
fn joint_velocity_feed_forward_is_the_derivative_of_the_joint_path() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let goal = translated(&start, Vector3::new(0.0, 0.0, -0.1));
    let mv = CartesianMove::plan(&model, Q_PICK, goal, 0.1, 0.5)?;
    let h = 1e-5;
    for i in 1..200 {
        let t = mv.duration_s() * i as f64 / 200.0;
        let (a, b, s) = (mv.sample(t - h), mv.sample(t + h), mv.sample(t));
        for j in 0..6 {
            let fd = (b.q[j] - a.q[j]) / (2.0 * h);
            assert!(
                (fd - s.qd[j]).abs() < 1e-4,
                "t {t}, joint {j}: {fd} vs {}",
                s.qd[j]
            );
        }
    }
    Ok(())
}

#[test]
fn a_line_through_the_wrist_singularity_is_refused() -> Result<(), PlanError> {
    let model = model();
    // q5 = 0: wrist 1 and wrist 3 axes parallel. Moving the TCP along the shoulder-lift axis
    // (base -y at q1 = 0) with a fixed orientation turns q1, and q5 with it, through 0.
    let q_mid: Joints = [0.0, -1.8, 1.8, -1.57, 0.0, 0.0];
    let mid = model.base_from_tcp(&q_mid);
    let start = translated(&mid, Vector3::new(0.0, 0.06, 0.0));
    let goal = translated(&mid, Vector3::new(0.0, -0.06, 0.0));
    let q_start = model
        .nearest_within_limits(&model.ik_tcp(&start, 0.0), &q_mid)
        .map(|s| s.q)
        .ok_or(PlanError::NonFinite { what: "test start" })?;
    assert!(
        q_start[4].sin().abs() > 0.1,
        "the start itself is clear: {q_start:?}"
    );
    match CartesianMove::plan(&model, q_start, goal, 0.1, 0.5) {
        Err(PlanError::Singular {
            kind: SingularityKind::Wrist,
            at_fraction,
        }) => assert!(at_fraction > 0.0 && at_fraction < 0.5, "{at_fraction}"),
        other => panic!("expected a wrist singularity, got {other:?}"),
    }
    // With the singularity checks off, the crossing shows up as a branch flip or a joint jump.
    let reckless = CartesianOptions {
        min_abs_sin_wrist: 0.0,
        min_abs_sin_elbow: 0.0,
        min_shoulder_distance_m: 0.0,
        ..CartesianOptions::default()
    };
    let result = CartesianMove::plan_with_options(&model, q_start, goal, &reckless);
    assert!(
        matches!(
            result,
            Err(PlanError::BranchFlip { .. }
                | PlanError::JointJump { .. }
                | PlanError::Singular {
                    kind: SingularityKind::Degenerate,
                    ..
                })
        ),
        "{result:?}"
    );
    Ok(())
}

#[test]
fn a_line_leaving_the_reach_sphere_is_refused_as_unreachable() {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let p = start.translation.vector;
    let outward = Vector3::new(p.x, p.y, 0.0).normalize() * 0.8;
    let goal = translated(&start, outward);
    match CartesianMove::plan(&model, Q_PICK, goal, 0.1, 0.5) {
        Err(PlanError::Unreachable {
            at_fraction,
            reason,
        }) => {
            println!("unreachable at {at_fraction}: {reason}");
            assert!(at_fraction > 0.0 && at_fraction < 1.0);
        }
        other => panic!("expected unreachable, got {other:?}"),
    }
}

#[test]
fn a_line_passing_over_the_base_is_refused_at_the_shoulder_singularity() {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    // Move the wrist centre radially towards the base axis, to 0.115 m from it (just outside
    // the d4 = 0.109 m cylinder it can never enter): its distance from the plane of the base
    // and lift axes falls to sqrt(0.115^2 - d4^2) = 0.036 m < 0.05 m.
    let to_wrist_centre = start.rotation * Vector3::new(0.0, 0.0, -(TCP_Z_M + 0.0823));
    let wc = start.translation.vector + to_wrist_centre;
    let radial = Vector3::new(wc.x, wc.y, 0.0);
    let wc_goal = radial.normalize() * 0.115 + Vector3::new(0.0, 0.0, wc.z);
    let goal = translated(&start, wc_goal - wc);
    match CartesianMove::plan(&model, Q_PICK, goal, 0.1, 0.5) {
        Err(PlanError::Singular {
            kind: SingularityKind::Shoulder,
            at_fraction,
        }) => assert!(at_fraction > 0.5 && at_fraction < 1.0, "{at_fraction}"),
        other => panic!("expected a shoulder singularity, got {other:?}"),
    }
}

#[test]
fn a_start_near_a_singularity_is_refused_at_fraction_zero() {
    let model = model();
    let q: Joints = [0.0, -1.8, 1.8, -1.57, 0.01, 0.0];
    let goal = translated(&model.base_from_tcp(&q), Vector3::new(0.0, 0.0, 0.05));
    assert_eq!(
        CartesianMove::plan(&model, q, goal, 0.1, 0.5),
        Err(PlanError::Singular {
            at_fraction: 0.0,
            kind: SingularityKind::Wrist
        })
    );
}

#[test]
fn the_branch_never_changes_along_a_planned_line() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let goal = translated(&start, Vector3::new(-0.1, 0.1, 0.15));
    let mv = CartesianMove::plan(&model, Q_PICK, goal, 0.1, 0.5)?;
    assert_same_branch_throughout(&model, &mv);
    Ok(())
}

/// Every sample of `mv` is on the IK branch of its start.
fn assert_same_branch_throughout(model: &UrModel, mv: &CartesianMove) {
    let branch_of = |q: &Joints| {
        model
            .nearest_within_limits(&model.ik_tcp(&model.base_from_tcp(q), q[5]), q)
            .map(|s| s.branch)
    };
    let first = branch_of(&mv.q_start());
    assert!(first.is_some());
    for q in mv.samples_q() {
        assert!(branch_of(q) == first, "branch changed at {q:?}");
    }
}

#[test]
fn joint_speed_limits_slow_the_whole_line_down() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let goal = translated(&start, Vector3::new(0.1, 0.1, -0.1));
    let fast = CartesianMove::plan(&model, Q_PICK, goal, 0.25, 1.0)?;
    let options = CartesianOptions {
        speed_m_s: 0.25,
        accel_m_s2: 1.0,
        joint_speed_limits: JointSpeedLimits::uniform(0.1),
        ..CartesianOptions::default()
    };
    let slow = CartesianMove::plan_with_options(&model, Q_PICK, goal, &options)?;
    assert!(slow.duration_s() > fast.duration_s());
    let tr = track(&model, &slow, 4000);
    assert!(
        tr.max_joint_speed_rad_s <= 0.1 * (1.0 + SPEED_SLACK),
        "{}",
        tr.max_joint_speed_rad_s
    );
    assert!(tr.max_reference_error_m < LINE_TOLERANCE_M);
    Ok(())
}

#[test]
fn coarse_sampling_is_caught_by_the_path_check() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let goal = translated(&start, Vector3::new(0.1, 0.1, -0.1));
    let coarse = CartesianOptions {
        sample_spacing_m: 0.1,
        sample_spacing_rad: 1.0,
        min_samples: 1,
        max_joint_step_rad: 1.0,
        ..CartesianOptions::default()
    };
    let result = CartesianMove::plan_with_options(&model, Q_PICK, goal, &coarse);
    assert!(
        matches!(result, Err(PlanError::PathDeviation { error_m, .. }) if error_m > LINE_TOLERANCE_M),
        "{result:?}"
    );
    // The default spacing (1 mm) passes with a wide margin.
    let fine = CartesianMove::plan(&model, Q_PICK, goal, 0.1, 0.5)?;
    assert!(fine.max_path_error_m() < LINE_TOLERANCE_M / 100.0);
    Ok(())
}

#[test]
fn pure_rotation_and_empty_moves() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let turned = Isometry3::from_parts(
        start.translation,
        start.rotation * UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 0.5)),
    );
    let rot = CartesianMove::plan(&model, Q_PICK, turned, 0.1, 0.5)?;
    assert!(rot.length_m() < 1e-12 && (rot.rotation_rad() - 0.5).abs() < 1e-12);
    // Limited by the default angular speed 0.5 rad/s and acceleration 1 rad/s^2.
    assert!((rot.duration_s() - (0.5 / 0.5 + 0.5 / 1.0)).abs() < 1e-9);
    let tr = track(&model, &rot, 1000);
    assert!(tr.max_line_distance_m < LINE_TOLERANCE_M);
    // wrist 3 alone turns by 0.5 rad (tool z is its axis).
    assert!((rot.q_goal()[5] - Q_PICK[5] - 0.5).abs() < 1e-9);

    let empty = CartesianMove::plan(&model, Q_PICK, start, 0.1, 0.5)?;
    assert_eq!(empty.duration_s(), 0.0);
    assert_eq!(empty.sample(0.3), JointSample::at_rest(Q_PICK));
    assert_eq!(empty.q_goal(), Q_PICK);
    Ok(())
}

#[test]
fn a_half_turn_does_not_panic() -> Result<(), PlanError> {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    let flipped = Isometry3::from_parts(
        start.translation,
        start.rotation
            * UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, std::f64::consts::PI)),
    );
    let mv = CartesianMove::plan(&model, Q_PICK, flipped, 0.1, 0.5)?;
    assert!((mv.rotation_rad() - std::f64::consts::PI).abs() < 1e-9);
    Ok(())
}

#[test]
fn bad_inputs_are_errors() {
    let model = model();
    let start = model.base_from_tcp(&Q_PICK);
    assert!(matches!(
        CartesianMove::plan(&model, Q_PICK, start, 0.0, 0.5),
        Err(PlanError::InvalidParameter {
            name: "speed_m_s",
            ..
        })
    ));
    let nan_goal = translated(&start, Vector3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(
        CartesianMove::plan(&model, Q_PICK, nan_goal, 0.1, 0.5),
        Err(PlanError::NonFinite { .. })
    ));
    let mut q = Q_PICK;
    q[0] = f64::INFINITY;
    assert!(matches!(
        CartesianMove::plan(&model, q, start, 0.1, 0.5),
        Err(PlanError::NonFinite { what: "q_start" })
    ));
    let mut beyond = Q_PICK;
    beyond[2] = 3.5; // the elbow is limited to +-pi
    assert!(matches!(
        CartesianMove::plan(&model, beyond, start, 0.1, 0.5),
        Err(PlanError::Unreachable {
            at_fraction: 0.0,
            ..
        })
    ));
    let far = translated(&start, Vector3::new(1e9, 0.0, 0.0));
    assert!(matches!(
        CartesianMove::plan(&model, Q_PICK, far, 0.1, 0.5),
        Err(PlanError::InvalidParameter {
            name: "sample count",
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    /// Random reachable starts away from singularities and random offsets of up to 0.1 m (and
    /// a small turn): either a plan whose every sample reproduces the line within 0.1 mm on
    /// one branch and under the speed, or an error; never a panic.
    #[test]
    fn random_small_lines_plan_exactly_or_are_refused(
        q in prop::array::uniform6(-3.0f64..3.0),
        offset in prop::array::uniform3(-0.1f64..0.1),
        turn in prop::array::uniform3(-0.2f64..0.2),
    ) {
        let model = model();
        let m = SingularityMeasures::of(&model, &q);
        prop_assume!(m.abs_sin_wrist > 0.2 && m.abs_sin_elbow > 0.2 && m.shoulder_distance_m > 0.1);
        let mut d = Vector3::from(offset);
        if d.norm() > 0.1 {
            d *= 0.1 / d.norm();
        }
        let start = model.base_from_tcp(&q);
        let goal = Isometry3::from_parts(
            Translation3::from(start.translation.vector + d),
            UnitQuaternion::from_scaled_axis(Vector3::from(turn)) * start.rotation,
        );
        match CartesianMove::plan(&model, q, goal, 0.1, 0.5) {
            Ok(mv) => {
                let tr = track(&model, &mv, 600);
                prop_assert!(tr.max_line_distance_m < LINE_TOLERANCE_M, "{}", tr.max_line_distance_m);
                prop_assert!(tr.max_reference_error_m < LINE_TOLERANCE_M, "{}", tr.max_reference_error_m);
                prop_assert!(tr.max_tcp_speed_m_s <= 0.1 * (1.0 + SPEED_SLACK));
                prop_assert!(tr.max_joint_speed_rad_s <= std::f64::consts::PI * (1.0 + SPEED_SLACK));
                assert_same_branch_throughout(&model, &mv);
                let end = model.base_from_tcp(&mv.q_goal());
                prop_assert!((end.translation.vector - goal.translation.vector).norm() < 1e-9);
            }
            Err(e) => {
                // Refused with a reason that can be printed.
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }
}
