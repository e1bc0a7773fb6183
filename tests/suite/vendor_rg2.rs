//! The vendor-style OnRobot RG2 description drops in (issue #16): a revolute four-bar (the
//! driven `finger_joint` and five `<mimic>` joints), STL meshes, no TCP link. It is read from
//! `../shared/third_party/onrobot_rg2` beside the checkout, never copied into the project;
//! `tests/data/vendor-rg2.toml` is the default scene with it.
//!
//! Its width is tabulated over the driver's range from the pads, its motor squeezes each pad
//! with the commanded force through the linkage, the default missions pass with it, and its
//! grip holds and slips where friction says, with one difference from the project's prismatic
//! RG2 that the linkage explains (see `the_grip_holds_above_coulombs_bound_and_slips_below`).
//!
//! Without `../shared` these tests say so and skip; `.ci/run` requires it.

use crate::common;
use common::{repo, third_party};

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

use kinematics::UrModel;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use runner::{FailureKind, Verdict};
use scene::{Scene, ValidScene};
use sim::{Cell, GripperCommand};
use ur5cell::run::{RunReport, run_scene};

/// The vendor URDF, relative to `../shared/third_party`.
const VENDOR_URDF: &str = "onrobot_rg2/rg2.urdf";

/// The TCP of the vendor model: the centre of the pads' contact faces at a 50 mm grip, in
/// `onrobot_rg2_base_link` (derived in `tests/data/vendor-rg2.toml`).
const TCP_OFFSET: &str = "gripper.tcp_offset_m=[0.0, 0.0, 0.2117]";

/// The overrides that put the vendor RG2 on the default scene's arm.
fn vendor_sets(urdf: &Path, extra: &[String]) -> Vec<String> {
    let mut sets = vec![
        format!("gripper.urdf={:?}", urdf.display().to_string()),
        "gripper.tcp_link=\"onrobot_rg2_base_link\"".to_string(),
        TCP_OFFSET.to_string(),
    ];
    sets.extend_from_slice(extra);
    sets
}

fn default_with(sets: &[String]) -> ValidScene {
    Scene::load(&repo().join("scenes/default.toml"), sets).expect("the scene loads")
}

#[test]
fn the_default_missions_pass_with_the_vendor_rg2() {
    let Some(urdf) = third_party(VENDOR_URDF) else {
        return;
    };
    let scene = default_with(&vendor_sets(&urdf, &[]));
    // The scene file for users is the same scene.
    let mut file = Scene::load(&repo().join("tests/data/vendor-rg2.toml"), &[])
        .expect("tests/data/vendor-rg2.toml loads")
        .into_scene();
    file.source = scene.source.clone();
    assert_eq!(
        file,
        Scene::clone(&scene),
        "tests/data/vendor-rg2.toml is the default scene with the vendor RG2"
    );

    let report = run_scene(&scene, 0).expect("it runs");
    assert_eq!(report.missions.len(), 2);
    for m in &report.missions {
        assert_eq!(
            m.verdict,
            Verdict::Pass,
            "mission {}: {:?}",
            m.name,
            m.failures
        );
        for c in &m.cubes {
            // Measured: at most 0.91 mm (the project's RG2: 0.6 mm).
            assert!(c.error_xy_m < 2e-3, "{} {}: {c:?}", m.name, c.name);
            assert!(c.error_z_m.abs() < 1e-3, "{} {}: {c:?}", m.name, c.name);
        }
        for t in &m.tasks {
            let g = t.grasp.as_ref().expect("a grasp");
            // The width is the pads' real separation: the 50 mm cube, squeezed a little.
            assert!(
                (g.grip_width_m - 0.05).abs() < 1e-3,
                "{} task {}: {g:?}",
                m.name,
                t.task
            );
            // Gripped on its axis, its centre 2 mm beyond the TCP: at the TCP itself the
            // inner knuckles, swung in by the close, would come within 2 mm of the cube's
            // top edge, so the planner grips it that much deeper (`grasp_depth_m`; the
            // project's RG2 grips at the centre).
            let at = Vector3::from(g.in_hand_at_grip_m);
            assert!(at.xy().norm() < 1e-3, "{} task {}: {g:?}", m.name, t.task);
            assert!(
                (0.001..0.004).contains(&at.z),
                "{} task {}: {g:?}",
                m.name,
                t.task
            );
        }
    }
}

/// Random scenes in the seed's cell with the vendor RG2: only its pads meet the cube. Seeds 4,
/// 5 and 6 failed while the planner gripped every cube at the TCP (`right_inner_knuckle
/// touched cube c1 with 0.4 N during the close`: the four-bar's knuckles swing in as it
/// closes); the grasp depth from the gripper's geometry keeps them off.
#[test]
fn random_scenes_with_the_vendor_rg2_touch_the_cube_with_the_pads_only() {
    let Some(urdf) = third_party(VENDOR_URDF) else {
        return;
    };
    let base = default_with(&vendor_sets(&urdf, &[]));
    let spec = scene::random::RandomSpec::default();
    for seed in [4, 6] {
        let s = scene::random::generate(&base, &spec, seed).expect("a scene");
        let r = run_scene(&s, seed).expect("it runs");
        assert_eq!(
            r.verdict,
            Verdict::Pass,
            "seed {seed}: {:?}",
            r.failure_kinds()
        );
    }
}

/// The arm configuration that puts the TCP at the red cube's centre, tool pointing down, with
/// the fingers closing along the cube's faces (world x).
fn grasp_configuration(scene: &Scene, cell: &Cell) -> [f64; 6] {
    let cube = scene.cubes["red"].position_m;
    let world_from_tcp = Isometry3::from_parts(
        Translation3::from(Vector3::from(cube)),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2),
    );
    let model = UrModel::ur5().with_tool(cell.tool0_from_tcp());
    let base_from_tcp = cell.world_from_base().inverse() * world_from_tcp;
    let result = model.ik_tcp(&base_from_tcp, 0.0);
    model
        .nearest_within_limits(&result, &scene.robot.home_q_rad)
        .expect("the red cube is reachable")
        .q
}

fn run_for(cell: &mut Cell, seconds: f64) {
    for _ in 0..(seconds / cell.dt_s()).round() as usize {
        cell.step().expect("stable step");
    }
}

/// `dz/dq / |dw/dq|` of the vendor RG2's pads at the 50 mm grip (q = 0.2952 rad): a pad's
/// travel away from the flange per unit of width, from the knuckle's 55 mm arm
/// (0, -0.039592, 0.038177): `(0.039592 cos q - 0.038177 sin q) / (2 (0.039592 sin q +
/// 0.038177 cos q))` = 26.77 / 96.09.
const ARC_RATIO: f64 = 0.27862;

/// Acceleration of gravity in the default scene, m/s^2.
const G: f64 = 9.81;

/// The TCP offset is the middle of the pads' contact faces at the 50 mm width: in the
/// planner's copy of the gripper, the hull points on each pad's inner face span z
/// symmetrically about the TCP.
fn assert_the_tcp_is_between_the_pads(probe: &Cell) {
    let tcp_z = probe.tool0_from_tcp().translation.z;
    let shapes = probe.robot_shapes(&UrModel::ur5(), 0.05);
    let mut pads = 0;
    for part in shapes
        .parts
        .iter()
        .filter(|p| p.kind == geometry::PartKind::Finger)
    {
        let geometry::Shape::ConvexHull { points_m } = part.solid.shape() else {
            panic!(
                "{}: a pad mesh is a convex hull: {:?}",
                part.link,
                part.solid.shape()
            );
        };
        let points: Vec<Point3<f64>> = points_m
            .iter()
            .map(|p| part.frame_from_part * Point3::from(*p))
            .collect();
        let inner = points
            .iter()
            .map(|p| p.y.abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            (inner - 0.025).abs() < 1e-4,
            "{}: inner face at {inner} m",
            part.link
        );
        let face: Vec<f64> = points
            .iter()
            .filter(|p| p.y.abs() < inner + 1e-4)
            .map(|p| p.z)
            .collect();
        let lo = face.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = face.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (0.5 * (lo + hi) - tcp_z).abs() < 2e-4 && (hi - lo - 0.0298).abs() < 5e-4,
            "{}: the contact face spans z {lo:.4} .. {hi:.4} m, the TCP is at {tcp_z:.4} m",
            part.link
        );
        pads += 1;
    }
    assert_eq!(pads, 2, "the pads are the two inner fingers");
}

/// What one squeeze of the red cube measured.
struct Squeeze {
    /// The commanded force, N.
    force: f64,
    /// Whether the pad friction anchors were on.
    anchors: bool,
    /// The mean normal force of the two pads, N.
    per_pad: f64,
    /// How hard the cube is pressed into the table beyond its weight, N.
    pressed: f64,
}

/// The force law's bound with the anchors off, as a share of the commanded force.
const LAW_OFF: f64 = 0.01;
/// With the anchors on: how far above the law a pad may press, as a share of the commanded
/// force (their static friction keeps part of the closing arc's history: measured 3.8 % at
/// 3 N, 0.6 and 0.4 % at 20 and 40 N), and how far below it (none: they only hold the pads up
/// the faces, as far as the measurement's noise, the law's 1 %).
const LAW_ON_ABOVE: f64 = 0.05;

/// Why `squeeze` breaks the linkage's force law, if it does.
///
/// The pads slide down the cube's faces as they close on their arc, and friction holds part
/// of the motor's torque: it presses the cube into the table. By virtual work, torque = F
/// |dw/dq| = 2 N |dw/dq| / 2 + (table force - weight) dz/dq, so N = F - ARC_RATIO (table -
/// weight). Measured with the anchors off: 2.67, 18.91 and 38.25 N per pad at 3, 20 and 40 N,
/// the cube pressed down by 1.18, 3.92 and 6.42 N: within 0.1 % of that. With the anchors on
/// (the default) the pads press between the law and [`LAW_ON_ABOVE`] over it.
fn force_law_miss(squeeze: &Squeeze) -> Option<String> {
    let Squeeze {
        force,
        anchors,
        per_pad,
        pressed,
    } = *squeeze;
    let expected = force - ARC_RATIO * pressed;
    let over = (per_pad - expected) / force;
    let (below, above) = if anchors {
        (-LAW_OFF, LAW_ON_ABOVE)
    } else {
        (-LAW_OFF, LAW_OFF)
    };
    (over < below || over > above).then(|| {
        format!(
            "{force} N commanded, anchors {anchors}: {per_pad:.3} N per pad measured, \
             {expected:.3} N by the law with the cube pressed {pressed:.3} N into the table \
             ({:+.2} % of the force, bound {:+.0} .. {:+.0} %)",
            over * 100.0,
            below * 100.0,
            above * 100.0
        )
    })
}

/// Squeezes the red cube with `force` (anchors on or off; `bare`: the bare linkage, without
/// the drive's inertia and at one solver sweep, else the scene's defaults), checks where the
/// pads stopped and what touches, opens the gripper again and checks it opened fully; returns
/// the forces.
fn squeeze(urdf: &Path, home: &str, force: f64, anchors: bool, bare: bool) -> Squeeze {
    let scene = default_with(&vendor_sets(
        urdf,
        &[
            home.to_string(),
            "gripper.open_width_m=0.07".into(),
            format!("physics.pad_friction_anchors={anchors}"),
        ]
        .into_iter()
        .chain(bare.then(|| "gripper.drive_inertia_kg=0".to_string()))
        .chain(bare.then(|| "physics.internal_pgs_iterations=1".to_string()))
        .collect::<Vec<_>>(),
    ));
    let cube_weight = scene.cubes["red"].mass_kg * G;
    let mut cell = Cell::new(&scene).expect("the cell builds");
    run_for(&mut cell, 0.3);
    cell.command_gripper(&GripperCommand {
        width_m: 0.0,
        force_n: force,
        speed_m_s: 0.05,
    });
    run_for(&mut cell, 1.0);
    let width = cell.gripper_width_m();
    assert!(
        (width - 0.05).abs() < 1e-3,
        "{force} N: the pads stopped at {width} m, not on the 50 mm cube"
    );
    let forces = cell.pad_forces_n();
    assert_eq!(forces.len(), 2, "two pads, the inner fingers: {forces:?}");
    let per_pad = forces.iter().sum::<f64>() / 2.0;
    // Only the fingertips touch the cube.
    let touching: Vec<_> = cell
        .robot_contact_forces()
        .into_iter()
        .filter(|c| Vector3::from(c.force_n).norm() > 1e-3)
        .collect();
    assert!(
        !touching.is_empty() && touching.iter().all(|c| c.finger),
        "{force} N: {touching:?}"
    );
    let table: f64 = cell
        .contacts()
        .iter()
        .filter(|c| {
            matches!(&c.a, control::BodyRef::Table(_))
                && matches!(&c.b, control::BodyRef::Cube(n) if n == "red")
        })
        .map(|c| c.force_n)
        .sum();
    // Loose: at 3 N the law itself takes 11-13 % off, the cube pressed into the table.
    assert!(
        (per_pad - force).abs() < 0.15 * force,
        "{force} N commanded, {per_pad:.2} N per pad ({forces:?})"
    );
    cell.command_gripper(&GripperCommand {
        width_m: 0.11,
        force_n: force,
        speed_m_s: 0.05,
    });
    run_for(&mut cell, 2.5);
    let open = cell.gripper_width_m();
    assert!(
        open > 0.103,
        "{force} N: opened to {open} m only (the stroke ends at 104.1 mm)"
    );
    Squeeze {
        force,
        anchors,
        per_pad,
        pressed: table - cube_weight,
    }
}

#[test]
fn the_linkage_squeezes_with_the_commanded_force_and_opens_fully() {
    let Some(urdf) = third_party(VENDOR_URDF) else {
        return;
    };
    let base = default_with(&vendor_sets(&urdf, &[]));
    let probe = Cell::new(&base).expect("the cell builds");
    assert_the_tcp_is_between_the_pads(&probe);

    let q = grasp_configuration(&base, &probe);
    let home = format!(
        "robot.home_q_rad=[{}]",
        q.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(",")
    );
    // The force law is held to 1 % with the pad friction anchors off: it takes the pads to
    // have slid down the faces to where the cube's statics leave them. With the anchors (the
    // default) their static friction keeps part of the closing arc's history, and the pads
    // press a little more, never less.
    //
    // The law is the linkage's statics, so it is measured on the bare linkage: without the
    // drive's inertia and at one solver sweep, where the solver converges it. With the drive's
    // inertia the heavier fingers settle slower into the same friction and keep more of the
    // close's history (at 3 N, one sweep: the two pads at 3.07 and 2.68 N, the table's
    // friction holding the cube against the difference), and at two sweeps with the anchors
    // off the pads read 5-14 % over the law at 3-40 N (the same settle, not converged). At the
    // scene's defaults (the drive's 0.1 kg, two sweeps, the anchors on) the law holds within
    // the anchors' bound: measured -0.1, +1.6 and +0.9 % at 3, 20 and 40 N.
    let mut misses = Vec::new();
    for force in [3.0, 20.0, 40.0] {
        misses.extend(force_law_miss(&squeeze(&urdf, &home, force, true, false)));
        for anchors in [false, true] {
            let s = squeeze(&urdf, &home, force, anchors, true);
            eprintln!(
                "{force} N, anchors {anchors}: {:.3} N per pad, the law gives {:.3} N",
                s.per_pad,
                force - ARC_RATIO * s.pressed
            );
            misses.extend(force_law_miss(&s));
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

#[test]
fn the_force_law_check_catches_a_wrong_force() {
    // The measured 3 N squeezes: within the bounds, anchors off and on.
    let off = Squeeze {
        force: 3.0,
        anchors: false,
        per_pad: 2.67,
        pressed: 1.18,
    };
    assert_eq!(force_law_miss(&off), None);
    let on = Squeeze {
        force: 3.0,
        anchors: true,
        per_pad: 2.715,
        pressed: 1.436,
    };
    assert_eq!(force_law_miss(&on), None);
    // A pad force that ignores the linkage (the commanded force itself, 15 % within the
    // force) breaks the law with the anchors off; one 2 % under the law breaks it either way.
    let ignored = Squeeze {
        per_pad: 3.0,
        ..off
    };
    assert!(force_law_miss(&ignored).is_some());
    for anchors in [false, true] {
        let weak = Squeeze {
            anchors,
            per_pad: 3.0 - ARC_RATIO * 1.18 - 0.02 * 3.0,
            ..off
        };
        let miss = force_law_miss(&weak).expect("a miss");
        assert!(miss.contains("-2.00 %"), "{miss}");
    }
    // With the anchors on, 6 % over the law is too much.
    let strong = Squeeze {
        per_pad: 3.0 - ARC_RATIO * 1.18 + 0.06 * 3.0,
        ..on
    };
    assert!(force_law_miss(&strong).is_some());
}

/// Coulomb's bound with the lift's acceleration, N.
fn bound(mass: f64, mu: f64) -> f64 {
    mass * (9.81 + runner::CARTESIAN_ACCEL_M_S2) / (2.0 * mu)
}

fn segregation_at(urdf: &Path, mass: f64, mu: f64, force: f64) -> RunReport {
    let mut list = vec![
        format!("gripper.pad_friction={mu}"),
        format!("gripper.force_n={force}"),
    ];
    for cube in ["red", "green", "blue"] {
        list.push(format!("cubes.{cube}.mass_kg={mass}"));
    }
    let mut s = default_with(&vendor_sets(urdf, &list)).into_scene();
    s.missions.retain(|m| m.name == "segregation");
    run_scene(&s.validated().expect("still valid"), 0).expect("runs")
}

fn slipped(report: &RunReport) -> bool {
    report
        .failure_kinds()
        .iter()
        .any(|k| matches!(k, FailureKind::Slip | FailureKind::Drop))
}

/// The grip is friction's, as with the project's RG2 (tests/suite/grasp.rs): 10 % above Coulomb's
/// bound `m (g + a) / (2 mu)` the cube is carried; 20 % below it slips, at pad friction 0.3.
///
/// One difference is the linkage's, not the solver's: the pads swing on the knuckles' arc,
/// moving away from the flange as they close (dz/dq = 26.8 mm/rad against dw/dq = 96.1 mm/rad
/// at the 50 mm grip), so a held cube's weight, through pad friction, turns the driver
/// towards closing. By virtual work each pad's normal force is then `F + r f`, with `f` the
/// friction each pad carries and `r = 2 (dz/dq) / |dw/dq| = 0.56`, and the cube slips only
/// below `(1 - mu r)` times Coulomb's bound: 0.83 at mu 0.3, where it is measured to slip at
/// 0.8 and be carried at 0.9 and 1.1 (0.9 slipped while lifts took the full 0.5 m/s^2; now a
/// grip whose cube's weight alone is over its budget is lifted four times slower,
/// `control::held_load`, and the linkage's tightening holds it), but 0.33 at mu 1.2, where a 2 kg cube is carried at 0.6 of the
/// bound and slips at 0.3 (measured: carried 0.37 mm in the hand at 0.6, slipped at 0.4, 0.3
/// and 0.2). The model's joints are frictionless, so the load back-drives the driver; whether
/// a real RG2's gearing lets it is not known here (robot-facts.md does not say).
///
/// Not asserted: the default 0.1 kg cube at pad friction 0.8, gripped with 0.58-0.71 N (far
/// below the RG2's 3 N minimum), slips or not from task to task (0.6x slips; 0.9x carried;
/// 1.1x slips on the second task; 1.25x and above carried), where the project's RG2 slips
/// at 0.9x and is carried at 1.1x.
#[test]
fn the_grip_holds_above_coulombs_bound_and_slips_below() {
    let Some(urdf) = third_party(VENDOR_URDF) else {
        return;
    };
    for (mass, mu) in [(0.05, 0.3), (1.0, 0.3)] {
        let b = bound(mass, mu);
        let below = segregation_at(&urdf, mass, mu, 0.8 * b);
        assert!(
            slipped(&below),
            "{mass} kg, mu {mu}: at 0.8 x {b:.2} N it should slip: {:?}",
            below.failure_kinds()
        );
        let above = segregation_at(&urdf, mass, mu, 1.1 * b);
        assert_eq!(
            above.verdict,
            Verdict::Pass,
            "{mass} kg, mu {mu}: at 1.1 x {b:.2} N it should be carried: {:?}",
            above.failure_kinds()
        );
    }
    // Grippy pads on a heavy cube: the linkage tightens under the load.
    let (mass, mu) = (2.0, 1.2);
    let b = bound(mass, mu);
    for (factor, carried) in [(1.1, true), (0.6, true), (0.3, false)] {
        let r = segregation_at(&urdf, mass, mu, factor * b);
        if carried {
            assert_eq!(
                r.verdict,
                Verdict::Pass,
                "{mass} kg, mu {mu}: at {factor} x {b:.2} N it should be carried: {:?}",
                r.failure_kinds()
            );
        } else {
            assert!(
                slipped(&r),
                "{mass} kg, mu {mu}: at {factor} x {b:.2} N it should slip: {:?}",
                r.failure_kinds()
            );
        }
    }
}

#[test]
fn a_tilted_grasp_keeps_the_knuckles_off_the_cube() {
    // Wide seed 23: a pillar between the base and c1 leaves only a hand tilted 74.5 deg
    // (docs/planning.md, "Tilted grasps"). The level cube then turns the other way in the
    // hand, and its corners come nearer the four-bar's knuckles: with the grasp depth measured
    // for the hand straight down, right_inner_knuckle pressed on c1 with 13 N in the close.
    if third_party(VENDOR_URDF).is_none() {
        return;
    }
    let cell = Scene::load(&repo().join("tests/data/vendor-rg2.toml"), &[])
        .expect("tests/data/vendor-rg2.toml loads");
    let scene = scene::random::generate(&cell, &scene::random::RandomSpec::wide(), 23)
        .expect("wide seed 23 generates");
    let report: RunReport = run_scene(&scene, 23).expect("it runs");
    let tilted = report
        .missions
        .iter()
        .flat_map(|m| &m.tasks)
        .filter_map(|t| t.plan.as_ref())
        .any(|p| p.grasp_tilt_rad.abs() > 0.1);
    assert!(tilted, "no task needed a tilted hand any more");
    assert_eq!(
        report.verdict,
        Verdict::Pass,
        "{:?}",
        report.missions[0].failures
    );
}
