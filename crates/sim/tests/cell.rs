//! Simulation tests of the cell: the arm holds and matches the DH model, the gripper squeezes
//! with the commanded force, cubes rest, and third-party or broken URDFs load or fail cleanly.

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

use control::{JointServo, Plant, ServoOptions, Trajectory};
use kinematics::UrModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use scene::{Scene, ValidScene};
use sim::{Cell, GripperCommand, SimError};

/// Joint hold tolerance under gravity (issue: 0.1 deg per joint over 10 s).
const HOLD_TOLERANCE_RAD: f64 = 0.1 * PI / 180.0;
/// Simulated vs DH flange pose: position and angle.
const FK_TOLERANCE_M: f64 = 1e-3;
const FK_TOLERANCE_RAD: f64 = 0.1 * PI / 180.0;
/// Resting cubes may drift at most this much in 10 s.
const REST_DRIFT_M: f64 = 1e-4;
/// Measured squeeze force within this fraction of the command.
const FORCE_TOLERANCE: f64 = 0.10;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shared() -> PathBuf {
    repo().join("../shared")
}

fn default_scene(overrides: &[String]) -> ValidScene {
    Scene::load(&repo().join("scenes/default.toml"), overrides).expect("default scene loads")
}

fn q_override(q: &[f64; 6]) -> String {
    format!(
        "robot.home_q_rad=[{}]",
        q.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(",")
    )
}

fn run_for(cell: &mut Cell, seconds: f64) {
    let steps = (seconds / cell.dt_s()).round() as usize;
    for _ in 0..steps {
        cell.step().expect("stable step");
    }
}

/// Drives `trajectory` through the integral servo for its duration plus `extra_s`, calling
/// `each(cell, t)` after every step, `t` being the time the step's sample was for.
fn follow(
    cell: &mut Cell,
    servo: &mut JointServo,
    trajectory: &dyn Trajectory,
    extra_s: f64,
    mut each: impl FnMut(&Cell, f64),
) {
    let dt = cell.dt_s();
    let steps = ((trajectory.duration_s() + extra_s) / dt) as usize;
    for k in 0..steps {
        let t = k as f64 * dt + dt;
        let desired = trajectory.sample(t);
        let command = servo.step(&desired.q, &desired.qd, &Plant::arm_q(cell), dt);
        Plant::command_arm(cell, &command);
        Plant::step(cell).expect("stable");
        each(cell, t);
    }
}

#[test]
fn arm_holds_home_pose_under_gravity_for_10_s() {
    // Without the controller's gravity compensation: the motors and the servo's integral
    // term hold the links' weight, as the runner drives them.
    let scene = default_scene(&["robot.gravity_compensation=false".into()]);
    let mut cell = Cell::new(&scene).expect("cell builds");
    let home = scene.robot.home_q_rad;
    let mut servo = JointServo::new(ServoOptions::default());
    let steps = (10.0 / cell.dt_s()).round() as usize;
    let mut worst = [0.0f64; 6];
    for step in 0..steps {
        let command = servo.hold(&home, &cell.arm_q(), cell.dt_s());
        cell.set_arm_targets(&command.q_target, &command.qd_target);
        cell.step().expect("stable step");
        // After the first second the integral term has taken up the links' weight.
        if step as f64 * cell.dt_s() > 1.0 {
            let q = cell.arm_q();
            for i in 0..6 {
                worst[i] = worst[i].max((q[i] - home[i]).abs());
            }
        }
    }
    for (name, sag) in cell.arm_joint_names().iter().zip(worst) {
        assert!(
            sag < HOLD_TOLERANCE_RAD,
            "joint {name} sagged {:.4} deg",
            sag.to_degrees()
        );
    }
    // The motors alone (no integral term) sag by load / stiffness: bounded, not drifting.
    let mut cell = Cell::new(&scene).expect("cell builds");
    run_for(&mut cell, 5.0);
    let q5 = cell.arm_q();
    run_for(&mut cell, 5.0);
    let q10 = cell.arm_q();
    for i in 0..6 {
        assert!(
            (q10[i] - q5[i]).abs() < 1e-3 * PI / 180.0,
            "joint {} still moving: {:.5} deg in 5 s",
            cell.arm_joint_names()[i],
            (q10[i] - q5[i]).abs().to_degrees()
        );
    }
}

/// A deterministic spread of configurations within the limits (no RNG needed).
fn spread_configurations(n: usize) -> Vec<[f64; 6]> {
    (0..n)
        .map(|k| {
            let t = k as f64 + 1.0;
            std::array::from_fn(|i| {
                let phase = (t * (i as f64 + 1.0) * 0.618_033_988_75).fract();
                (phase * 2.0 - 1.0) * if i == 2 { 0.95 * PI } else { 2.0 * PI * 0.95 }
            })
        })
        .collect()
}

#[test]
fn simulated_tool0_matches_dh_fk_at_20_configurations() {
    let model = UrModel::ur5();
    for q in spread_configurations(20) {
        let scene = default_scene(&[q_override(&q)]);
        let cell = Cell::new(&scene).expect("cell builds");
        let measured = cell.arm_q();
        for i in 0..6 {
            assert!((measured[i] - q[i]).abs() < 1e-5, "start pose not applied");
        }
        let sim = cell.world_from_base().inverse() * cell.world_from_tool0();
        let dh = model.base_from_tool0(&q);
        let dp = (sim.translation.vector - dh.translation.vector).norm();
        let da = sim.rotation.angle_to(&dh.rotation);
        assert!(dp < FK_TOLERANCE_M, "q {q:?}: position off by {dp} m");
        assert!(
            da < FK_TOLERANCE_RAD,
            "q {q:?}: orientation off by {da} rad"
        );
    }
}

#[test]
fn cubes_rest_still_on_their_tables() {
    let scene = default_scene(&[]);
    let mut cell = Cell::new(&scene).expect("cell builds");
    let names: Vec<String> = cell.cube_names().map(str::to_string).collect();
    let start: Vec<Isometry3<f64>> = names
        .iter()
        .map(|n| cell.cube_pose(n).expect("cube"))
        .collect();
    // Let contacts form, then measure the drift over 10 s.
    run_for(&mut cell, 0.5);
    let settled: Vec<Isometry3<f64>> = names
        .iter()
        .map(|n| cell.cube_pose(n).expect("cube"))
        .collect();
    run_for(&mut cell, 10.0);
    for ((name, a), s) in names.iter().zip(&settled).zip(&start) {
        let b = cell.cube_pose(name).expect("cube");
        let drift = (b.translation.vector - a.translation.vector).norm();
        assert!(drift < REST_DRIFT_M, "cube {name} drifted {drift} m");
        let sink = s.translation.vector.z - b.translation.vector.z;
        assert!(
            sink.abs() < 1e-3,
            "cube {name} sank {sink} m into its table"
        );
    }
}

/// The arm configuration that puts the TCP at the red cube's centre, tool pointing down, with
/// the fingers closing along the cube's faces.
fn grasp_configuration(scene: &Scene, cell: &Cell) -> [f64; 6] {
    let cube = scene.cubes["red"].position_m;
    let world_from_tcp = Isometry3::from_parts(
        Translation3::from(Vector3::from(cube)),
        // z down, fingers (tcp y) along world x.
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

#[test]
fn gripper_squeezes_with_the_commanded_force_and_opens_fully() {
    let probe = Cell::new(&default_scene(&[])).expect("cell builds");
    for force in [5.0, 20.0, 40.0] {
        let base = default_scene(&[]);
        let q = grasp_configuration(&base, &probe);
        let scene = default_scene(&[q_override(&q), "gripper.open_width_m=0.07".into()]);
        let mut cell = Cell::new(&scene).expect("cell builds");
        run_for(&mut cell, 0.3);
        cell.command_gripper(&GripperCommand {
            width_m: 0.0,
            force_n: force,
            speed_m_s: 0.05,
        });
        run_for(&mut cell, 1.5);
        let width = cell.gripper_width_m();
        assert!(
            (width - 0.05).abs() < 0.002,
            "fingers stopped at {width} m, not on the 50 mm cube"
        );
        let forces = cell.pad_forces_n();
        assert!(forces.len() >= 2, "two pads: {forces:?}");
        let squeezing: Vec<f64> = forces.iter().copied().filter(|f| *f > 0.1).collect();
        assert!(squeezing.len() >= 2, "both pads touch: {forces:?}");
        // Each finger's pad colliders together push with the commanded force.
        let total: f64 = forces.iter().sum();
        let per_finger = total / 2.0;
        assert!(
            (per_finger - force).abs() < FORCE_TOLERANCE * force,
            "commanded {force} N, measured {per_finger:.2} N per finger ({forces:?})"
        );
        cell.command_gripper(&GripperCommand {
            width_m: 0.11,
            force_n: force,
            speed_m_s: 0.05,
        });
        run_for(&mut cell, 2.5);
        let open = cell.gripper_width_m();
        assert!(open > 0.109, "opened to {open} m only");
    }
}

#[test]
fn third_party_ur5_loads_and_matches_dh() {
    let urdf = shared().join("third_party/ur5_ros2/ur5.urdf");
    if !urdf.exists() {
        eprintln!(
            "skipped: {} is missing: the third-party robot descriptions live in ../shared/third_party beside the checkout (never copied into it)",
            urdf.display()
        );
        return;
    }
    let q = [0.3, -1.2, 1.1, -1.4, -1.5, 0.2];
    let scene = default_scene(&[
        format!("robot.urdf={:?}", urdf.display().to_string()),
        q_override(&q),
    ]);
    let cell = Cell::new(&scene).expect("the official UR5 loads");
    assert!(
        cell.warnings().iter().any(|w| w.contains(".dae")),
        "missing visual meshes are reported: {:?}",
        cell.warnings()
    );
    let sim = cell.world_from_base().inverse() * cell.world_from_tool0();
    let dh = UrModel::ur5().base_from_tool0(&q);
    assert!((sim.translation.vector - dh.translation.vector).norm() < FK_TOLERANCE_M);
    assert!(sim.rotation.angle_to(&dh.rotation) < FK_TOLERANCE_RAD);
}

#[test]
fn broken_urdfs_are_typed_errors_naming_the_element() {
    let good = std::fs::read_to_string(repo().join("assets/ur5/ur5.urdf")).expect("ur5 urdf");
    let dir = std::env::temp_dir().join(format!("sim-broken-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let cases: Vec<(&str, String, &str)> = vec![
        ("unparsable.urdf", "<robot name=".to_string(), "not a valid URDF"),
        (
            "missing-parent.urdf",
            good.replacen(
                "<parent link=\"shoulder_link\"/>",
                "<parent link=\"no_such_link\"/>",
                1,
            ),
            "no_such_link",
        ),
        (
            "no-tool0.urdf",
            good.replace("\"tool0\"", "\"tool_zero\""),
            "tool0",
        ),
        (
            "missing-mesh.urdf",
            good.replacen(
                "<collision name=\"base_ring\">",
                "<collision><geometry><mesh filename=\"meshes/none.stl\"/></geometry></collision><collision>",
                1,
            ),
            "none.stl",
        ),
    ];
    for (file, text, needle) in cases {
        assert_ne!(text, good, "{file}: the test case must change the file");
        let path = dir.join(file);
        std::fs::write(&path, text).expect("write");
        let scene = default_scene(&[format!("robot.urdf={:?}", path.display().to_string())]);
        let err = match Cell::new(&scene) {
            Ok(_) => panic!("{file} loaded"),
            Err(e) => e,
        };
        assert!(
            matches!(err, SimError::Urdf { .. } | SimError::Io { .. }),
            "{err:?}"
        );
        let line = err.to_string();
        assert!(
            line.contains(needle) && line.contains(file),
            "{file}: {line}"
        );
        assert!(!line.contains('\n'), "one line: {line}");
    }
}

#[test]
fn start_pose_outside_limits_is_an_error_not_a_panic() {
    let mut q = default_scene(&[]).robot.home_q_rad;
    q[2] = 3.5; // the elbow is limited to +-pi
    let scene = default_scene(&[q_override(&q)]);
    match Cell::new(&scene) {
        Err(SimError::StartOutsideLimits { joint, .. }) => assert_eq!(joint, "elbow_joint"),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("started outside the limits"),
    }
}

#[test]
fn same_scene_gives_the_same_state_hash() {
    let run = || {
        let mut cell = Cell::new(&default_scene(&[])).expect("cell builds");
        run_for(&mut cell, 1.0);
        cell.state_hash()
    };
    assert_eq!(run(), run());
}

/// TCP tracking along a 0.3 m straight line at 0.1 m/s, servo with integral action and
/// velocity feed-forward: the simulated TCP stays within 1 mm of the planned line.
#[test]
fn tcp_tracks_a_straight_line_within_1_mm() {
    use control::CartesianMove;
    let scene = default_scene(&[]);
    let mut cell = Cell::new(&scene).expect("cell builds");
    let model = UrModel::ur5().with_tool(cell.tool0_from_tcp());
    let q0 = Plant::arm_q(&cell);
    let base_from_start = model.base_from_tcp(&q0);
    let mut base_from_goal = base_from_start;
    // 0.3 m sideways along the front table, in the world frame.
    let world_from_base = cell.world_from_base();
    let shift = world_from_base.inverse_transform_vector(&Vector3::new(0.3, 0.0, 0.0));
    base_from_goal.translation.vector += shift;
    let line = CartesianMove::plan(&model, q0, base_from_goal, 0.1, 0.5).expect("plans");
    let mut servo = JointServo::default();
    let mut worst = 0.0f64;
    follow(&mut cell, &mut servo, &line, 0.5, |cell, t| {
        let planned = world_from_base * line.base_from_tcp_at(t);
        let err = (cell.world_from_tcp().translation.vector - planned.translation.vector).norm();
        worst = worst.max(err);
    });
    eprintln!("worst TCP error along the line: {:.3} mm", worst * 1e3);
    assert!(worst < 1e-3, "worst TCP error {worst} m");
}

/// A synchronised joint move in the simulated cell arrives within 0.05 deg per joint.
#[test]
fn joint_move_arrives_within_0_05_deg() {
    use control::{JointMove, JointSpeedLimits};
    let scene = default_scene(&[]);
    let mut cell = Cell::new(&scene).expect("cell builds");
    let q0 = Plant::arm_q(&cell);
    let goal = [
        q0[0] - 1.2,
        q0[1] + 0.3,
        q0[2] - 0.4,
        q0[3] + 0.2,
        q0[4],
        q0[5] + 0.5,
    ];
    let motion = JointMove::new(q0, goal, 0.5, 1.0, &JointSpeedLimits::default()).expect("plans");
    let mut servo = JointServo::default();
    follow(&mut cell, &mut servo, &motion, 0.25, |_, _| {});
    let q = Plant::arm_q(&cell);
    for i in 0..6 {
        let err = (q[i] - goal[i]).abs().to_degrees();
        assert!(err < 0.05, "joint {i} is {err} deg off after the move");
    }
}

/// Grips the red cube on the table with `force_n`, lifts it 0.1 m straight up at 0.1 m/s
/// (0.5 m/s² ramps), holds 1 s, and returns how far the cube moved in the hand, m.
fn slide_in_the_hand_during_a_lift(force_n: f64) -> f64 {
    slide_in_the_hand(force_n, &[], 0.0).0
}

/// Grips the red cube with `force_n`, lifts it 0.1 m, then holds the arm still for `hold_s`;
/// returns how far the cube moved in the hand from the grip to the end of the lift, and from
/// there to the end of the hold, m. `sets` are further scene overrides.
fn slide_in_the_hand(force_n: f64, sets: &[&str], hold_s: f64) -> (f64, f64) {
    use control::CartesianMove;
    let base = default_scene(&[]);
    let probe = Cell::new(&base).expect("cell builds");
    let q = grasp_configuration(&base, &probe);
    let mut overrides = vec![q_override(&q), "gripper.open_width_m=0.06".into()];
    overrides.extend(sets.iter().map(|s| s.to_string()));
    let scene = default_scene(&overrides);
    let mut cell = Cell::new(&scene).expect("cell builds");
    let mut servo = JointServo::default();
    let dt = cell.dt_s();
    let hold = |cell: &mut Cell, servo: &mut JointServo, q: &[f64; 6], seconds: f64| {
        for _ in 0..(seconds / dt).round() as usize {
            let command = servo.hold(q, &Plant::arm_q(cell), dt);
            Plant::command_arm(cell, &command);
            Plant::step(cell).expect("stable");
        }
    };
    cell.command_gripper(&GripperCommand {
        width_m: 0.0,
        force_n,
        speed_m_s: 0.05,
    });
    hold(&mut cell, &mut servo, &q, 1.0);
    let in_hand = |cell: &Cell| {
        cell.world_from_tcp().inverse() * cell.cube_pose("red").expect("the red cube")
    };
    let gripped = in_hand(&cell);
    let model = UrModel::ur5().with_tool(cell.tool0_from_tcp());
    let mut goal = model.base_from_tcp(&q);
    goal.translation.vector.z += 0.1;
    let lift = CartesianMove::plan(&model, q, goal, 0.1, 0.5).expect("plans");
    follow(&mut cell, &mut servo, &lift, 1.0, |_, _| {});
    let lifted = in_hand(&cell);
    let q_lifted = lift.sample(lift.duration_s()).q;
    hold(&mut cell, &mut servo, &q_lifted, hold_s);
    (
        (lifted.translation.vector - gripped.translation.vector).norm(),
        (in_hand(&cell).translation.vector - lifted.translation.vector).norm(),
    )
}

/// A held cube stays where the grip put it while the arm stands still: 10 s at 20 N move it
/// under 10 µm in the hand. Without the pad friction anchors it creeps toward the palm,
/// 0.37 µm per step (0.47 mm here), which is what the anchors are for; the second half shows
/// this test can fail.
#[test]
fn a_cube_held_still_stays_still_in_the_hand() {
    let (_, anchored) = slide_in_the_hand(20.0, &[], 10.0);
    let (_, loose) = slide_in_the_hand(20.0, &["physics.pad_friction_anchors=false"], 10.0);
    eprintln!(
        "10 s hold: {:.1} µm with the anchors, {:.1} µm without",
        anchored * 1e6,
        loose * 1e6
    );
    assert!(anchored < 1e-5, "moved {:.1} µm", anchored * 1e6);
    assert!(loose > 1e-4, "without anchors only {:.1} µm", loose * 1e6);
}

/// Friction, not the solver, decides whether a lifted cube stays in the hand. Coulomb's bound
/// for the default cube is m g / (2 mu) = 0.61 N (0.64 N with the lift's acceleration).
/// With the old joint gains (1e5 N m/rad, 632 N m s/rad) the 0.8 N grip let the cube slide
/// 4.1 mm here: the servo shook it loose.
#[test]
fn a_grip_above_coulombs_bound_lifts_the_cube_and_one_below_drops_it() {
    let held = slide_in_the_hand_during_a_lift(0.8);
    eprintln!(
        "0.8 N grip: the cube moved {:.3} mm in the hand",
        held * 1e3
    );
    assert!(held < 1e-3, "0.8 N: the cube moved {:.2} mm", held * 1e3);
    let dropped = slide_in_the_hand_during_a_lift(0.5);
    assert!(
        dropped > 0.03,
        "0.5 N: the cube moved only {:.2} mm",
        dropped * 1e3
    );
}

/// A joint driven past its URDF limit stops at the limit. (Limits are armed in rapier only
/// near them, to save the solver their rows; this checks the arming keeps up.) The last
/// wrist turns the flange about its own axis, so nothing of the arm meets anything on the
/// way to its limit; the elbow would not do: its forearm meets the upper arm (a
/// self-collision the physics models) at about 2.89 rad, before its limit at pi.
#[test]
fn a_joint_driven_past_its_limit_stops_at_it() {
    let q_start = [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0];
    let scene = default_scene(&[q_override(&q_start)]);
    let mut cell = Cell::new(&scene).expect("cell builds");
    let mut q = cell.arm_q();
    let joint = 5;
    let limit = 2.0 * PI;
    q[joint] = limit + 0.3;
    let mut peak = f64::MIN;
    for _ in 0..(6.0 / cell.dt_s()) as usize {
        cell.set_arm_targets(&q, &[0.0; 6]);
        cell.step().expect("stable step");
        peak = peak.max(cell.arm_q()[joint]);
    }
    eprintln!("wrist_3 peak {peak:.4} rad, limit {limit:.4} rad");
    assert!(
        peak > limit - 0.01,
        "wrist_3 never reached its limit: {peak}"
    );
    assert!(
        peak < limit + 0.01,
        "wrist_3 went {:.4} rad past its limit",
        peak - limit
    );
}
