//! The swept check against the robot itself, on a stick-figure UR5 (capsules along its DH
//! links, a box for the gripper, two finger boxes).

use std::sync::Arc;

use geometry::{PairRule, PartKind, RobotPart, RobotShapes, SelfCollision, Shape, Solid};
use kinematics::UrModel;
use nalgebra::{Isometry3, Point3};

use super::*;

const NAMES: [&str; 7] = [
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
];

fn part(link: &str, kind: PartKind, frame: usize, pose: Isometry3<f64>, shape: Shape) -> RobotPart {
    RobotPart {
        link: link.to_string(),
        kind,
        frame,
        frame_from_part: pose,
        solid: Solid::new(&shape),
    }
}

/// Each link a capsule from the previous DH frame's origin to its own (the base and the
/// shoulder balls), the gripper a box on tool0, the fingers `width_m` apart.
fn stick_ur5(model: &UrModel, width_m: f64) -> RobotShapes {
    let f = model.base_from_dh_frames(&[0.0; 6]);
    let radius = [0.07, 0.06, 0.05, 0.04, 0.04, 0.04, 0.04];
    let mut parts = vec![
        part(
            NAMES[0],
            PartKind::Link,
            0,
            Isometry3::identity(),
            Shape::Ball { radius_m: 0.07 },
        ),
        part(
            NAMES[1],
            PartKind::Link,
            1,
            Isometry3::identity(),
            Shape::Ball { radius_m: 0.06 },
        ),
    ];
    for i in 2..=6 {
        let a = f[i].inverse() * Point3::from(f[i - 1].translation.vector);
        parts.push(part(
            NAMES[i],
            PartKind::Link,
            i,
            Isometry3::identity(),
            Shape::Capsule {
                a_m: a.coords.into(),
                b_m: [0.0; 3],
                radius_m: radius[i],
            },
        ));
    }
    parts.push(part(
        NAMES[6],
        PartKind::Link,
        6,
        Isometry3::translation(0.0, 0.0, 0.08),
        Shape::Cuboid {
            half_extents_m: [0.02, 0.04, 0.06],
        },
    ));
    for (name, side) in [("left_finger", 1.0), ("right_finger", -1.0)] {
        parts.push(part(
            name,
            PartKind::Finger,
            6,
            Isometry3::translation(0.0, side * (width_m / 2.0 + 0.005), 0.18),
            Shape::Cuboid {
                half_extents_m: [0.01, 0.005, 0.02],
            },
        ));
    }
    let mut adjacent: Vec<(String, String)> = NAMES
        .windows(2)
        .map(|w| (w[0].to_string(), w[1].to_string()))
        .collect();
    adjacent.push((NAMES[6].into(), "left_finger".into()));
    adjacent.push((NAMES[6].into(), "right_finger".into()));
    RobotShapes {
        parts,
        gripper_width_m: width_m,
        adjacent,
    }
}

const HOME: Joints = [0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];
use std::f64::consts::FRAC_PI_2;

fn geometry_of(model: &UrModel) -> RobotGeometry {
    let variants = [stick_ur5(model, 0.08), stick_ur5(model, 0.05)];
    let acm = self_collision(model, &variants, 0.05, &HOME);
    RobotGeometry {
        shapes: variants[0].clone(),
        self_collision: Arc::new(acm),
    }
}

fn check(model: &UrModel, robot: &RobotGeometry, path: &[Joints]) -> Result<Clear, Blocked> {
    let world = World::default();
    let checker = Checker {
        model,
        world_from_base: Isometry3::identity(),
        world: &world,
    };
    checker.check(path, robot, None, &Allowed::default(), 0.01)
}

#[test]
fn the_matrix_follows_the_tree_and_the_samples() {
    let model = UrModel::ur5();
    let robot = geometry_of(&model);
    let acm = &robot.self_collision;
    assert_eq!(
        acm.rule("upper_arm_link", "forearm_link"),
        Some(PairRule::Adjacent)
    );
    assert_eq!(
        acm.rule("wrist_3_link", "left_finger"),
        Some(PairRule::Adjacent)
    );
    // Two fingers 5 cm apart or more: their distance is the gripper's alone.
    assert_eq!(
        acm.rule("left_finger", "right_finger"),
        Some(PairRule::Never)
    );
    assert_eq!(
        acm.rule("held cube", "left_finger"),
        Some(PairRule::Adjacent)
    );
    // The folds: the wrist onto the shoulder, the hand onto the base.
    assert!(acm.checks("wrist_1_link", "shoulder_link"));
    assert!(acm.checks("wrist_3_link", "base_link"));
    assert!(acm.checks("held cube", "upper_arm_link"));
    // The same seed, the same matrix.
    assert_eq!(
        *acm.as_ref(),
        geometry_of(&model).self_collision.as_ref().clone()
    );
}

#[test]
fn folding_the_elbow_into_the_arm_is_refused_naming_both_links() {
    let model = UrModel::ur5();
    let robot = geometry_of(&model);
    let mut folded = HOME;
    folded[2] = 3.0;
    let blocked = check(&model, &robot, &[HOME, folded]).expect_err("the fold is refused");
    let links = |s: &str| NAMES.contains(&s);
    assert!(links(&blocked.part), "{blocked}");
    assert!(
        matches!(&blocked.body, BodyRef::Link { link, .. } if links(link)),
        "{blocked}"
    );
    assert!(blocked.at_fraction > 0.3, "{blocked}");
    let text = blocked.to_string();
    assert!(
        text.contains(" would hit ") || text.contains(" would pass "),
        "{text}"
    );
}

#[test]
fn the_same_fold_passes_when_the_matrix_allows_every_pair() {
    // The red case of the test above: the refusal comes from the matrix's checked pairs.
    let model = UrModel::ur5();
    let mut robot = geometry_of(&model);
    let mut allow_all: SelfCollision = robot.self_collision.as_ref().clone();
    for p in &mut allow_all.pairs {
        p.rule = PairRule::Never;
    }
    robot.self_collision = Arc::new(allow_all);
    let mut folded = HOME;
    folded[2] = 3.0;
    assert!(check(&model, &robot, &[HOME, folded]).is_ok());
}

#[test]
fn ordinary_moves_stay_clear_of_the_arm_itself() {
    let model = UrModel::ur5();
    let robot = geometry_of(&model);
    let reach = [0.3, -1.2, 1.4, -1.8, -FRAC_PI_2, 0.4];
    let turn = [2.5, -1.9, 1.9, -1.6, -FRAC_PI_2, -0.4];
    let clear = check(&model, &robot, &[HOME, reach, turn, HOME]).expect("clear");
    assert!(clear.min_distance_m >= 0.01, "{clear:?}");
}

#[test]
fn a_held_cube_swung_into_the_shoulder_is_refused() {
    let mut model = UrModel::ur5();
    model.tool0_from_tcp = Isometry3::translation(0.0, 0.0, 0.19);
    let robot = geometry_of(&model);
    let world = World::default();
    let checker = Checker {
        model: &model,
        world_from_base: Isometry3::identity(),
        world: &world,
    };
    let carried = Carried {
        name: "red".into(),
        tcp_from_cube: Isometry3::identity(),
        solid: Solid::new(&cube_shape(0.05)),
    };
    // The elbow folds and the wrist turns the hand back over the shoulder.
    let folded = [0.0, -FRAC_PI_2, 2.4, -1.0, -2.0, 0.0];
    let blocked = checker
        .check(
            &[HOME, folded],
            &robot,
            Some(&carried),
            &Allowed::default(),
            0.01,
        )
        .expect_err("the cube hits the arm");
    assert_eq!(blocked.part, "the held cube red", "{blocked}");
    assert!(matches!(&blocked.body, BodyRef::Link { link, .. } if link == "shoulder_link"));
    // The red case: with the matrix allowing the cube everything, the cube is not what the
    // check names.
    let mut allow_cube: SelfCollision = robot.self_collision.as_ref().clone();
    for p in allow_cube
        .pairs
        .iter_mut()
        .filter(|p| p.b == geometry::HELD_CUBE)
    {
        p.rule = PairRule::Never;
    }
    let robot = RobotGeometry {
        self_collision: Arc::new(allow_cube),
        ..robot
    };
    let other = checker.check(
        &[HOME, folded],
        &robot,
        Some(&carried),
        &Allowed::default(),
        0.01,
    );
    if let Err(b) = &other {
        assert!(!b.part.contains("held cube"), "{b}");
    }
}

#[test]
fn a_tilted_hand_keeps_its_closing_axis_level_and_the_cube_its_yaw() {
    let p = Vector3::new(0.4, 0.1, 0.8);
    assert_eq!(tcp_tilted(p, 0.7, 0.0), tcp_down(p, 0.7));
    for tilt in [0.4, -0.7, 1.3] {
        let tilted = tcp_tilted(p, 0.7, tilt);
        let down = tcp_down(p, 0.7);
        // The fingers close along the TCP's y: level, and where the straight hand's is.
        let y = tilted.rotation * Vector3::y();
        assert!((y - down.rotation * Vector3::y()).norm() < 1e-12, "{y}");
        // The hand leans by the tilt from straight down.
        let z = tilted.rotation * Vector3::z();
        assert!((z.dot(&-Vector3::z()) - tilt.cos()).abs() < 1e-12);
        // A level cube at yaw 0.2 in that hand: its yaw in the hand, read untilted, is the
        // straight hand's.
        let cube = Isometry3::from_parts(
            p.into(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2),
        );
        let in_tilted = untilted_in_hand(&(tilted.inverse() * cube).rotation, tilt);
        let in_down = (down.inverse() * cube).rotation;
        assert!(in_tilted.angle_to(&in_down) < 1e-12);
    }
}

/// A point's displacement relative to frame `lo` between two configurations, m.
fn moved_in_frame(
    model: &UrModel,
    lo: usize,
    f: usize,
    p: &Point3<f64>,
    a: &Joints,
    b: &Joints,
) -> f64 {
    let at = |q: &Joints| {
        let frames = model.base_from_dh_frames(q);
        frames[lo].inverse() * frames[f] * p
    };
    (at(b) - at(a)).norm()
}

#[test]
fn no_point_of_a_frame_moves_farther_than_its_reach_bounds() {
    // Points on the bounding spheres of every part (and of a held cube), moved along random
    // straight joint-space segments from random configurations: relative to every earlier
    // frame, never farther (at the end or anywhere on the way) than the bounds taken at the
    // start say, and the bounds never beyond the whole robot's.
    let mut model = UrModel::ur5();
    model.tool0_from_tcp = Isometry3::translation(0.0, 0.0, 0.19);
    let shapes = stick_ur5(&model, 0.08);
    let cube = Solid::new(&cube_shape(0.05));
    let (c, r) = cube.bounding_sphere();
    let held = (model.tool0_from_tcp * c, r);
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut unit = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..40 {
        let a: Joints = std::array::from_fn(|_| (unit() - 0.5) * 6.0);
        let dq: Joints = std::array::from_fn(|_| (unit() - 0.5) * 1.2);
        let frames = model.base_from_dh_frames(&a);
        let by_frame = shapes.reach_bounds_by_frame_m(&frames, Some(held));
        let rho = shapes.reach_bounds_m(&frames, held.0.coords.norm() + held.1);
        let mut points: Vec<(usize, Point3<f64>)> = Vec::new();
        for part in &shapes.parts {
            let (c, r) = part.solid.bounding_sphere();
            let u = nalgebra::Vector3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5).normalize();
            points.push((part.frame, part.frame_from_part * (c + u * r)));
        }
        points.push((6, held.0 + nalgebra::Vector3::new(0.0, held.1, 0.0)));
        for (f, p) in points.iter().filter(|(f, _)| *f > 0) {
            for lo in 0..*f {
                assert!(by_frame[*f][lo] <= rho[lo] + 1e-12, "frame {f} joint {lo}");
                for k in 1..=4 {
                    let s = f64::from(k) / 4.0;
                    // Only the joints between the two frames move.
                    let b: Joints = std::array::from_fn(|j| {
                        if (lo..*f).contains(&j) {
                            a[j] + dq[j] * s
                        } else {
                            a[j]
                        }
                    });
                    let bound: f64 = (lo..*f).map(|j| by_frame[*f][j] * (dq[j] * s).abs()).sum();
                    let moved = moved_in_frame(&model, lo, *f, p, &a, &b);
                    assert!(
                        moved <= bound + 1e-9,
                        "frame {f} from {lo}: {moved} > {bound}"
                    );
                }
            }
        }
    }
}

/// The least distance the check measures at `q` alone, m.
fn distance_at(model: &UrModel, robot: &RobotGeometry, q: Joints) -> f64 {
    match check(model, robot, &[q]) {
        Ok(clear) => clear.min_distance_m,
        Err(blocked) => blocked.distance_m,
    }
}

#[test]
fn a_start_within_the_clearance_may_be_left_but_not_closed_in_on() {
    // Fold the elbow until the arm is within its self-clearance of itself, not touching.
    let model = UrModel::ur5();
    let robot = geometry_of(&model);
    let mut start = HOME;
    let mut d = distance_at(&model, &robot, start);
    while d > 0.6 * SELF_CLEARANCE_M && start[2] < 3.2 {
        start[2] += 0.001;
        d = distance_at(&model, &robot, start);
    }
    assert!(
        d > 0.0 && d < SELF_CLEARANCE_M,
        "{d} m at elbow {}",
        start[2]
    );
    // Leaving is allowed: the pair keeps half the distance it starts at.
    let away = check(&model, &robot, &[start, HOME]).expect("it may leave");
    assert!(away.min_distance_m >= d / 2.0, "{away:?}");
    // Folding on is not.
    let mut deeper = start;
    deeper[2] = 3.0;
    let blocked = check(&model, &robot, &[start, deeper]).expect_err("the fold is refused");
    assert!(blocked.distance_m < d / 2.0, "{blocked}");
}
