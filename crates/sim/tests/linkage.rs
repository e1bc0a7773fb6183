//! Grippers that are not two prismatic fingers: a revolute driver whose width is tabulated from
//! the pads, a linkage whose width turns (a typed URDF error naming the driver), pads named by
//! `gripper.pad_links` (checked against the moving links), and `gripper.tcp_offset_m`.
//!
//! The grippers here are small hand-written URDFs: two swinging fingers (pendulums) on a box,
//! the right one `<mimic>`ing the left with multiplier -1.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use scene::{Scene, ValidScene};
use sim::{Cell, SimError};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A two-finger gripper whose fingers swing about x on pivots 30 mm either side of the centre,
/// 0.1 m from the flange. Each finger is a 10 x 10 x 40 mm box whose centre sits at
/// `(0, -finger_y, finger_z)` from its pivot (mirrored on the right); the driver's limits are
/// `[lo, hi]` rad.
fn swinging_gripper(finger_y: f64, finger_z: f64, lo: f64, hi: f64) -> String {
    let finger = |name: &str, y: f64| {
        format!(
            r#"<link name="{name}">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 {y} {finger_z}" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision>
  </link>"#
        )
    };
    format!(
        r#"<?xml version="1.0"?>
<robot name="swinging_gripper">
  <link name="palm">
    <inertial><mass value="0.3"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.03 0.1 0.08"/></geometry></collision>
  </link>
  {left}
  {right}
  <link name="tip_frame"/>
  <joint name="left_swing" type="revolute">
    <parent link="palm"/><child link="left_finger"/>
    <origin xyz="0 -0.03 0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="{lo}" upper="{hi}" effort="10" velocity="1"/>
  </joint>
  <joint name="right_swing" type="revolute">
    <parent link="palm"/><child link="right_finger"/>
    <origin xyz="0 0.03 0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="{mlo}" upper="{mhi}" effort="10" velocity="1"/>
    <mimic joint="left_swing" multiplier="-1" offset="0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="palm"/><child link="tip_frame"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
</robot>
"#,
        left = finger("left_finger", -finger_y),
        right = finger("right_finger", finger_y),
        mlo = -hi,
        mhi = -lo,
    )
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sim-linkage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

fn scene_with(urdf: &Path, extra: &[&str]) -> ValidScene {
    let mut sets = vec![
        format!("gripper.urdf={:?}", urdf.display().to_string()),
        "gripper.tcp_link=\"tip_frame\"".to_string(),
        "gripper.open_width_m=0.06".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(&repo().join("scenes/default.toml"), &sets).expect("the scene loads")
}

#[test]
fn a_swinging_gripper_gets_its_width_from_the_pads() {
    // Fingers hanging 40 mm below their pivots: turning q about x puts the left box's centre
    // at y = -0.03 - 0.04 sin q (the right one mirrored), so the width rises with q.
    let path = write("swing.urdf", &swinging_gripper(0.0, 0.04, -0.6, 0.3));
    let cell = Cell::new(&scene_with(&path, &[])).expect("a revolute driver loads");
    let width = cell.gripper_width_m();
    assert!(
        (width - 0.06).abs() < 1e-3,
        "opened to {width} m, the scene asks for 0.06"
    );
    // Every moving link turns with its joint, so none keeps its orientation: both are pads.
    let pads = cell.pad_forces_n();
    assert_eq!(pads.len(), 2, "{pads:?}");
}

#[test]
fn a_linkage_whose_width_turns_is_a_urdf_error_naming_the_driver() {
    // Fingers sticking out sideways: the boxes' centres are 0.06 + 0.08 cos q apart, widest at
    // q = 0, inside the range.
    let path = write("turning.urdf", &swinging_gripper(0.04, 0.0, -0.5, 0.3));
    let err = match Cell::new(&scene_with(&path, &[])) {
        Ok(_) => panic!("a turning linkage loaded"),
        Err(e) => e,
    };
    assert!(matches!(err, SimError::Urdf { .. }), "{err:?}");
    let line = err.to_string();
    assert!(
        line.contains("left_swing")
            && line.contains("not monotonic")
            && line.contains("turning.urdf"),
        "{line}"
    );
}

#[test]
fn pad_links_must_be_moving_links_with_colliders() {
    let path = write("pads.urdf", &swinging_gripper(0.0, 0.04, -0.6, 0.3));
    for (pads, needle) in [
        ("[\"palm\", \"left_finger\"]", "no gripper joint moves it"),
        ("[\"left_finger\", \"nope\"]", "no gripper joint moves it"),
    ] {
        let set = format!("gripper.pad_links={pads}");
        let err = match Cell::new(&scene_with(&path, &[&set])) {
            Ok(_) => panic!("{pads} loaded"),
            Err(e) => e,
        };
        let line = err.to_string();
        assert!(line.contains(needle), "{pads}: {line}");
    }
    // One pad is not enough to measure a width between.
    let err = match Cell::new(&scene_with(&path, &["gripper.pad_links=[\"left_finger\"]"])) {
        Ok(_) => panic!("one pad loaded"),
        Err(e) => e,
    };
    assert!(err.to_string().contains("two"), "{err}");
    // Both named: as chosen.
    let cell = Cell::new(&scene_with(
        &path,
        &["gripper.pad_links=[\"left_finger\", \"right_finger\"]"],
    ))
    .expect("two pads load");
    assert_eq!(cell.pad_forces_n().len(), 2);
}

#[test]
fn the_tcp_offset_moves_the_tcp_in_its_links_frame() {
    let path = write("tcp.urdf", &swinging_gripper(0.0, 0.04, -0.6, 0.3));
    let at_link = Cell::new(&scene_with(&path, &[]))
        .expect("loads")
        .tool0_from_tcp();
    let offset = Cell::new(&scene_with(
        &path,
        &["gripper.tcp_offset_m=[0.001, -0.002, 0.03]"],
    ))
    .expect("loads")
    .tool0_from_tcp();
    let moved = offset.translation.vector - at_link.translation.vector;
    assert!(
        (moved - Vector3::new(0.001, -0.002, 0.03)).norm() < 1e-9,
        "{moved:?}"
    );
    assert!((at_link.translation.vector - Vector3::new(0.0, 0.0, 0.12)).norm() < 1e-9);
}
