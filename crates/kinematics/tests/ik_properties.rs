//! Property tests of the analytic IK against the forward kinematics, for every UR model:
//! every solution reproduces the pose, the configuration that made the pose is among the
//! solutions, the singular and unreachable poses behave as documented, and the choice of the
//! nearest solution gives the reference back.

use kinematics::{
    BOUNDARY_TOLERANCE_M, IkResult, Joints, MODEL_NAMES, Unreachable, UrModel, pose_error,
    wrap_to_pi,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::f64::consts::{PI, TAU};

/// Every IK solution must put the flange (or TCP) this close to the target (m) ...
const REPRODUCE_TOLERANCE_M: f64 = 1e-9;
/// ... and turn it this close (rad).
const REPRODUCE_TOLERANCE_RAD: f64 = 1e-9;
/// The generating configuration counts as found when each joint is this close (modulo 2 pi).
/// Looser than the pose tolerances: joint values are ill-conditioned near singularities,
/// and a random q may land near one.
const SAME_JOINTS_TOLERANCE_RAD: f64 = 1e-6;
/// The same at a shoulder or elbow singularity, where the joint values are only good to about
/// the square root of the rounding error (times the conditioning of the wrist).
const SINGULAR_JOINTS_TOLERANCE_RAD: f64 = 1e-5;
/// A distance well outside [`BOUNDARY_TOLERANCE_M`]: a pose pushed this far past a workspace
/// boundary must lose the branches that touched it.
const OUTSIDE_M: f64 = 1e-6;

fn model() -> impl Strategy<Value = UrModel> {
    prop::sample::select(MODEL_NAMES.to_vec()).prop_map(|name| match UrModel::by_name(name) {
        Some(m) => m,
        None => panic!("unknown model {name}"),
    })
}

/// A configuration uniformly inside the UR limits (+-2 pi, elbow +-pi).
fn joints_within_limits() -> impl Strategy<Value = Joints> {
    (
        -TAU..TAU,
        -TAU..TAU,
        -PI..PI,
        -TAU..TAU,
        -TAU..TAU,
        -TAU..TAU,
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
}

fn rotation() -> impl Strategy<Value = UnitQuaternion<f64>> {
    (-PI..PI, -PI..PI, -PI..PI)
        .prop_map(|(x, y, z)| UnitQuaternion::from_scaled_axis(Vector3::new(x, y, z)))
}

fn tool() -> impl Strategy<Value = Isometry3<f64>> {
    (-0.1..0.1, -0.1..0.1, 0.0..0.3, rotation())
        .prop_map(|(x, y, z, r)| Isometry3::from_parts(Translation3::new(x, y, z), r))
}

fn same_joints(a: &Joints, b: &Joints, tolerance: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| wrap_to_pi(x - y).abs() < tolerance)
}

fn contains(result: &IkResult, q: &Joints) -> bool {
    contains_within(result, q, SAME_JOINTS_TOLERANCE_RAD)
}

fn contains_within(result: &IkResult, q: &Joints, tolerance: f64) -> bool {
    result.iter().any(|s| same_joints(&s.q, q, tolerance))
}

/// Every solution is finite, wrapped, and reproduces `target` through `fk`.
fn check_solutions(
    result: &IkResult,
    target: &Isometry3<f64>,
    fk: impl Fn(&Joints) -> Isometry3<f64>,
    tolerance_m: f64,
) -> Result<(), TestCaseError> {
    for s in result {
        for v in s.q {
            prop_assert!(v.is_finite() && v > -PI && v <= PI, "{:?}", s.q);
        }
        let e = pose_error(&fk(&s.q), target);
        prop_assert!(
            e.position_m < tolerance_m && e.rotation_rad < REPRODUCE_TOLERANCE_RAD,
            "{} {:?}: off by {} m, {} rad",
            s.branch,
            s.q,
            e.position_m,
            e.rotation_rad
        );
    }
    Ok(())
}

/// Unit vector from the shoulder (DH frame 1 origin) to wrist 1 (frame 3 origin).
fn shoulder_to_wrist1(m: &UrModel, q: &Joints) -> Vector3<f64> {
    let frames = m.base_from_dh_frames(q);
    (frames[3].translation.vector - frames[1].translation.vector).normalize()
}

fn translated(by: Vector3<f64>, pose: &Isometry3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(pose.translation.vector + by),
        pose.rotation,
    )
}

/// 512 cases from a fixed seed, so every run checks the same poses; `PROPTEST_CASES` and
/// `PROPTEST_RNG_SEED` still override both for a longer or different search.
fn config() -> ProptestConfig {
    let from_env = ProptestConfig::default();
    ProptestConfig {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            from_env.cases
        } else {
            512
        },
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            from_env.rng_seed
        } else {
            RngSeed::Fixed(0x5eed_0005)
        },
        failure_persistence: None,
        ..from_env
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn solutions_reproduce_fk_and_contain_q(m in model(), q in joints_within_limits()) {
        let target = m.base_from_tool0(&q);
        let result = m.ik_tool0(&target, q[5]);
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
        prop_assert!(result.unreachable().is_none());
        // With q6 itself as the reference, q is found even at the wrist singularity.
        prop_assert!(contains(&result, &q), "{q:?} not among {:?}", result.solutions());
        if !result.is_degenerate() {
            let with_other_reference = m.ik_tool0(&target, q[5] + 1.0);
            prop_assert!(contains(&with_other_reference, &q));
        }
    }

    #[test]
    fn solutions_reproduce_fk_with_a_tool(m in model(), t in tool(), q in joints_within_limits()) {
        let m = m.with_tool(t);
        let target = m.base_from_tcp(&q);
        let result = m.ik_tcp(&target, q[5]);
        // A TCP up to 0.35 m from the flange amplifies the flange's rounding a little.
        check_solutions(&result, &target, |q| m.base_from_tcp(q), REPRODUCE_TOLERANCE_M)?;
        prop_assert!(contains(&result, &q));
        let nearest = m.ik_tcp_nearest(&target, &q);
        prop_assert!(nearest.is_some_and(|s| same_joints(&s.q, &q, SAME_JOINTS_TOLERANCE_RAD)));
    }

    #[test]
    fn nearest_within_limits_gives_the_reference_back(m in model(), q in joints_within_limits()) {
        let result = m.ik_tool0(&m.base_from_tool0(&q), q[5]);
        let nearest = m.nearest_within_limits(&result, &q);
        prop_assert!(nearest.is_some());
        if let Some(s) = nearest {
            // Not just modulo 2 pi: the very values, turns included.
            for i in 0..6 {
                prop_assert!((s.q[i] - q[i]).abs() < SAME_JOINTS_TOLERANCE_RAD, "{:?} vs {q:?}", s.q);
            }
            prop_assert!(m.limits.contains(&s.q));
        }
    }

    #[test]
    fn nearest_never_takes_the_long_way_round(
        m in model(),
        q in joints_within_limits(),
        step in prop::array::uniform6(-0.05..0.05_f64),
    ) {
        // A small Cartesian step from q: the chosen solution is a small joint step too, even when
        // a joint crosses +-pi (where the wrapped IK output jumps by 2 pi).
        // (Another branch may be nearer still, near a singularity; never farther.)
        let q_next: Joints = std::array::from_fn(|i| q[i] + step[i]);
        prop_assume!(m.limits.contains(&q_next));
        let result = m.ik_tool0(&m.base_from_tool0(&q_next), q_next[5]);
        let chosen = m.nearest_within_limits(&result, &q);
        prop_assert!(chosen.is_some());
        let step_norm = step.iter().map(|s| s * s).sum::<f64>().sqrt();
        if let Some(s) = chosen {
            let moved = (0..6).map(|i| (s.q[i] - q[i]).powi(2)).sum::<f64>().sqrt();
            prop_assert!(moved <= step_norm + 1e-6, "{:?} from {q:?}", s.q);
        }
    }

    #[test]
    fn wrist_singularity_takes_q6_from_the_reference(
        m in model(),
        q in joints_within_limits(),
        q5 in prop::sample::select(vec![0.0, PI, -PI, TAU]),
        reference in -PI..PI,
    ) {
        let q = [q[0], q[1], q[2], q[3], q5, q[5]];
        let target = m.base_from_tool0(&q);
        let result = m.ik_tool0(&target, reference);
        prop_assert!(result.is_degenerate());
        prop_assert!(!result.is_empty());
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
        // q's own shoulder branch is the singular one; the other shoulder normally is not.
        let own = result.iter().find(|s| (wrap_to_pi(s.q[0] - q[0])).abs() < SAME_JOINTS_TOLERANCE_RAD);
        prop_assert!(own.is_some_and(|s| result.is_degenerate_for(s.branch.shoulder)));
        // Theta6 is the reference, unless the arm cannot reach with it: then the nearest
        // theta6 it can, which puts the arm on its reach boundary.
        for s in result.iter().filter(|s| result.is_degenerate_for(s.branch.shoulder)) {
            let is_reference = (s.q[5] - wrap_to_pi(reference)).abs() < 1e-12;
            prop_assert!(is_reference || result.is_elbow_singular(), "{:?}", s.q);
        }
        // With q6 itself as the reference, q is one of them.
        prop_assert!(contains(&m.ik_tool0(&target, q[5]), &q));
    }

    #[test]
    fn near_wrist_singularity_is_still_exact(
        m in model(),
        q in joints_within_limits(),
        q5 in prop::sample::select(vec![1e-6, -1e-8, 1e-9, PI - 1e-7]),
    ) {
        let q = [q[0], q[1], q[2], q[3], q5, q[5]];
        let target = m.base_from_tool0(&q);
        let result = m.ik_tool0(&target, 0.0);
        prop_assert!(!result.is_degenerate());
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
    }

    #[test]
    fn shoulder_singularity_from_a_constructed_pose(
        m in model(),
        azimuth in -PI..PI,
        height in 0.0..1.0_f64,
        below in any::<bool>(),
        r in rotation(),
    ) {
        // Wrist centre exactly d4 from the base axis, at a height that every orientation can
        // reach (wrist 1 then lies within d5 of it, between the folded and stretched reach);
        // the flange d6 further along tool z.
        let dh = m.dh;
        let lowest = dh.min_elbow_reach_m() + dh.d5 + 0.01;
        let highest = dh.max_elbow_reach_m() - dh.d5 - 0.01;
        let height_above_shoulder = (lowest + height * (highest - lowest)) * if below { -1.0 } else { 1.0 };
        let horizontal = Vector3::new(azimuth.cos(), azimuth.sin(), 0.0);
        let wrist_centre = horizontal * m.dh.d4 + Vector3::z() * (m.dh.d1 + height_above_shoulder);
        let z6 = r * Vector3::z();
        let target = Isometry3::from_parts(Translation3::from(wrist_centre + z6 * m.dh.d6), r);
        let result = m.ik_tool0(&target, 0.0);
        prop_assert!(result.is_shoulder_singular());
        prop_assert!(!result.is_empty(), "{:?}", result.unreachable());
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;

        // A hair inside the cylinder, but within tolerance: still solved, by clamping.
        let inward = translated(-horizontal * (0.1 * BOUNDARY_TOLERANCE_M), &target);
        let clamped = m.ik_tool0(&inward, 0.0);
        prop_assert!(!clamped.is_empty());
        check_solutions(&clamped, &inward, |q| m.base_from_tool0(q), 2.0 * REPRODUCE_TOLERANCE_M)?;

        // Clearly inside: no solution, and the reason says so.
        let inside = translated(-horizontal * OUTSIDE_M, &target);
        let none = m.ik_tool0(&inside, 0.0);
        prop_assert!(none.is_empty());
        prop_assert_eq!(none.unreachable(), Some(Unreachable::InsideShoulderCylinder));

        // Just outside: both shoulders again, apart.
        let outside = translated(horizontal * OUTSIDE_M, &target);
        let two_sided = m.ik_tool0(&outside, 0.0);
        prop_assert!(!two_sided.is_shoulder_singular());
        check_solutions(&two_sided, &outside, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
    }

    #[test]
    fn shoulder_singularity_from_joints_contains_q(
        m in model(),
        q in joints_within_limits(),
        theta234 in -PI..PI,
        elbow_sign in prop::sample::select(vec![1.0, -1.0]),
    ) {
        // Choose theta3 so that the wrist centre's reach along x1 is zero:
        // a2 c2 + a3 c23 + d5 s234 = 0, then theta4 = theta234 - theta23.
        // Away from the wrist singularity: theta1 is only good to about 1e-8 rad here (sqrt of
        // rounding), which theta6 divides by sin theta5.
        prop_assume!(q[4].sin().abs() > 0.1);
        let dh = m.dh;
        let c23 = -(dh.d5 * theta234.sin() + dh.a2 * q[1].cos()) / dh.a3;
        prop_assume!(c23.abs() <= 0.999);
        let theta23 = elbow_sign * c23.acos();
        let q = [
            q[0],
            q[1],
            wrap_to_pi(theta23 - q[1]),
            wrap_to_pi(theta234 - theta23),
            q[4],
            q[5],
        ];
        // Nor near the elbow's, which would compound the two square-root losses.
        prop_assume!(q[2].sin().abs() > 5e-2);
        let target = m.base_from_tool0(&q);
        let result = m.ik_tool0(&target, q[5]);
        prop_assert!(result.is_shoulder_singular());
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
        prop_assert!(contains_within(&result, &q, SINGULAR_JOINTS_TOLERANCE_RAD));
    }

    #[test]
    fn reach_boundary_stretched_arm(
        m in model(),
        q in joints_within_limits(),
        folded in any::<bool>(),
    ) {
        // theta3 = 0: stretched, wrist 1 at |a2| + |a3|; theta3 = pi: folded, at ||a2| - |a3||.
        // Away from the wrist singularity, which would divide the precision by sin theta5.
        prop_assume!(q[4].sin().abs() > 1e-2);
        let q = [q[0], q[1], if folded { PI } else { 0.0 }, q[3], q[4], q[5]];
        let target = m.base_from_tool0(&q);
        let result = m.ik_tool0(&target, q[5]);
        prop_assert!(result.is_elbow_singular());
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
        prop_assert!(contains_within(&result, &q, SINGULAR_JOINTS_TOLERANCE_RAD));
        let branch = result
            .iter()
            .find(|s| same_joints(&s.q, &q, SINGULAR_JOINTS_TOLERANCE_RAD))
            .map(|s| s.branch);

        // Push the whole pose past the boundary along shoulder -> wrist 1 (outward when
        // stretched, inward when folded). This keeps theta1, theta5, theta6 of q's branch
        // and moves wrist 1 by the same distance, so that branch (both elbows) disappears.
        let outward = shoulder_to_wrist1(&m, &q) * if folded { -1.0 } else { 1.0 };
        let pushed = translated(outward * OUTSIDE_M, &target);
        let beyond = m.ik_tool0(&pushed, q[5]);
        check_solutions(&beyond, &pushed, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
        if let Some(b) = branch {
            prop_assert!(beyond.iter().all(|s| s.branch.shoulder != b.shoulder || s.branch.wrist != b.wrist));
        }
        if beyond.is_empty() {
            let expected = if folded { Unreachable::TooCloseToShoulder } else { Unreachable::BeyondReach };
            prop_assert_eq!(beyond.unreachable(), Some(expected));
        }

        // Within the tolerance the branch is kept (clamped onto the boundary).
        let hair = translated(outward * (0.1 * BOUNDARY_TOLERANCE_M), &target);
        let kept = m.ik_tool0(&hair, q[5]);
        check_solutions(&kept, &hair, |q| m.base_from_tool0(q), 2.0 * REPRODUCE_TOLERANCE_M)?;
        prop_assert!(contains_within(&kept, &q, SINGULAR_JOINTS_TOLERANCE_RAD));
    }

    #[test]
    fn far_poses_are_beyond_reach(m in model(), azimuth in -PI..PI, z in -0.5..0.5_f64, r in rotation()) {
        // Farther from the base axis than |a2| + |a3| + d4 + d5 + d6 (plus a margin): no branch
        // can reach, whatever the orientation.
        let dh = m.dh;
        let radius = dh.max_elbow_reach_m() + dh.d4 + dh.d5 + dh.d6 + 0.01;
        let target = Isometry3::from_parts(
            Translation3::new(radius * azimuth.cos(), radius * azimuth.sin(), dh.d1 + z),
            r,
        );
        let result = m.ik_tool0(&target, 0.0);
        prop_assert!(result.is_empty());
        prop_assert_eq!(result.unreachable(), Some(Unreachable::BeyondReach));
    }

    #[test]
    fn any_pose_gives_exact_solutions_or_a_reason(
        m in model(),
        p in prop::array::uniform3(-1.5..1.5_f64),
        r in rotation(),
        reference in -10.0..10.0_f64,
    ) {
        let target = Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), r);
        let result = m.ik_tool0(&target, reference);
        check_solutions(&result, &target, |q| m.base_from_tool0(q), REPRODUCE_TOLERANCE_M)?;
        prop_assert_eq!(result.is_empty(), result.unreachable().is_some());
        prop_assert!(result.len() <= 8 && result.len() % 2 == 0);
    }
}

#[test]
fn wrist_singular_and_stretched_moves_theta6_off_an_unreachable_reference() {
    // Wrist singular (q5 = 0) with the arm stretched: with theta6 = 0 the left shoulder could
    // not reach wrist 1, so its solutions take the nearest theta6 that can.
    let m = UrModel::ur3();
    let q = [0.0, 0.0, 0.0, 2.5946547290866495, 0.0, 5.284023266040427];
    let target = m.base_from_tool0(&q);
    let result = m.ik_tool0(&target, 0.0);
    assert!(result.is_degenerate_for(kinematics::Shoulder::Left));
    let left: Vec<_> = result
        .iter()
        .filter(|s| s.branch.shoulder == kinematics::Shoulder::Left)
        .collect();
    assert!(!left.is_empty());
    for s in left {
        assert!(s.q[5].abs() > 0.1, "{:?}", s.q);
        let e = pose_error(&m.base_from_tool0(&s.q), &target);
        assert!(e.position_m < REPRODUCE_TOLERANCE_M && e.rotation_rad < REPRODUCE_TOLERANCE_RAD);
    }
}

#[test]
fn non_finite_poses_are_rejected_without_nan() {
    let m = UrModel::ur5();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let target = Isometry3::translation(bad, 0.2, 0.3);
        let result = m.ik_tool0(&target, 0.0);
        assert!(result.is_empty());
        assert_eq!(result.unreachable(), Some(Unreachable::NonFinite));
        let fine = m.base_from_tool0(&[0.1, -1.0, 1.0, -1.0, 1.0, 0.0]);
        assert_eq!(
            m.ik_tool0(&fine, bad).unreachable(),
            Some(Unreachable::NonFinite)
        );
        assert_eq!(
            m.nearest_within_limits(&m.ik_tool0(&fine, 0.0), &[bad; 6]),
            None
        );
    }
}

#[test]
fn unreachable_reasons_read_as_sentences() {
    for reason in [
        Unreachable::BeyondReach,
        Unreachable::TooCloseToShoulder,
        Unreachable::InsideShoulderCylinder,
        Unreachable::WristOrientation,
        Unreachable::NonFinite,
    ] {
        let text = reason.to_string();
        assert!(text.starts_with("the "), "{text}");
        assert!(text.len() > 30, "{text}");
    }
}

#[test]
fn wrist_centre_on_the_base_axis_is_inside_the_cylinder() {
    let m = UrModel::ur5();
    // Tool pointing down, wrist centre on the base axis.
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI);
    let target = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.5 - m.dh.d6), down);
    let result = m.ik_tool0(&target, 0.0);
    assert_eq!(
        result.unreachable(),
        Some(Unreachable::InsideShoulderCylinder)
    );
}

#[test]
fn crossing_pi_on_the_base_joint_does_not_unwind() {
    // The arm at q1 = 3.1 moves to q1 = 3.2: IK reports -3.08 (wrapped), the choice must be 3.2.
    let m = UrModel::ur5();
    let from = [3.1, -1.2, 1.4, -1.8, -1.5, 0.4];
    let to = [3.2, -1.2, 1.4, -1.8, -1.5, 0.4];
    let chosen = m.ik_tool0_nearest(&m.base_from_tool0(&to), &from);
    assert!(chosen.is_some_and(|s| (s.q[0] - 3.2).abs() < 1e-9));
    // Near the +2 pi limit, a joint that must go past it unwinds instead.
    let at_limit = [TAU - 0.01, -1.2, 1.4, -1.8, -1.5, 0.4];
    let past = [TAU + 0.2 - TAU, -1.2, 1.4, -1.8, -1.5, 0.4];
    let shifted = m.limits.shift_into_limits(&past, &at_limit);
    assert!(shifted.is_some_and(|q| (q[0] - 0.2).abs() < 1e-12 && q[1] == -1.2));
}

#[test]
fn limits_that_exclude_every_solution_give_none() {
    let mut m = UrModel::ur5();
    m.limits.lower_rad[1] = 0.5;
    m.limits.upper_rad[1] = 0.6;
    let q = [0.0, -1.0, 1.0, -1.0, 1.0, 0.0];
    let result = m.ik_tool0(&m.base_from_tool0(&q), 0.0);
    let admissible: Vec<_> = result
        .iter()
        .filter(|s| {
            let q2 = wrap_to_pi(s.q[1]);
            (0.5..=0.6).contains(&q2)
        })
        .collect();
    let chosen = m.nearest_within_limits(&result, &q);
    assert_eq!(chosen.is_some(), !admissible.is_empty());
}
