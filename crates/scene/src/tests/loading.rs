//! Loading a scene file, the documented defaults and relative paths.

use super::*;

#[test]
fn base_scene_loads_with_documented_defaults() {
    let scene = ok(BASE, &[]);
    assert_eq!(scene.physics, Physics::default());
    assert_eq!(scene.physics.dt_s, 1.0 / 120.0);
    assert_eq!(scene.physics.solver_iterations, 8);
    assert_eq!(scene.physics.contact_natural_frequency_hz, 120.0);
    assert_eq!(scene.physics.contact_damping_ratio, 5.0);
    assert_eq!(scene.physics.gravity_m_s2, [0.0, 0.0, -9.81]);
    assert_eq!(scene.robot.joint_stiffness_nm_rad, 1e4);
    assert_eq!(scene.robot.joint_damping_nms_rad, 2.0 * 1e5_f64.sqrt());
    assert_eq!(scene.robot.flange_link, "tool0");
    assert_eq!(scene.gripper.force_n, 20.0);
    assert_eq!(scene.gripper.speed_m_s, 0.05);
    assert_eq!(scene.gripper.pad_friction, 0.8);
    assert_eq!(scene.gripper.open_width_m, 0.08);
    assert_eq!(scene.gripper.tcp_link, "rg2_tcp");
    assert_eq!(scene.gripper.tcp_offset_m, [0.0; 3]);
    assert!(scene.gripper.pad_links.is_empty());
    assert_eq!(scene.motion, Motion::default());
    assert_eq!(scene.limits, Limits::default());
    assert_eq!(scene.verdict, VerdictRules::default());
    assert_eq!(scene.perception, Perception::default());
    assert_eq!(scene.perturb, Perturb::default());
    assert_eq!(scene.tables["left"].top_z_m, 0.70);
    assert_eq!(scene.tables["left"].size_m, [0.4, 0.4]);
    assert_eq!(scene.tables["left"].friction, 0.5);
    let red = &scene.cubes["red"];
    assert_eq!((red.size_m, red.mass_kg, red.friction), (0.05, 0.1, 0.5));
    assert_eq!(red.color_rgb, Cube::default_color_rgb("red"));
    assert_ne!(red.color_rgb, scene.cubes["blue"].color_rgb);
    assert_eq!(scene.missions.len(), 2);
    assert_eq!(
        scene.missions[0].tasks[2],
        Task {
            cube: "blue".into(),
            place: Place::Table {
                table: "front".into(),
                at_m: [0.0, 0.0]
            },
            release_height_m: 0.0,
            offset_m: [0.0, 0.0],
        }
    );
    assert_eq!(
        scene.missions[1].tasks[1].place,
        Place::OnCube { on: "red".into() }
    );
    assert_eq!(scene.source.as_deref(), Some(origin().as_path()));
}

#[test]
fn relative_paths_resolve_against_the_scene_folder() {
    let scene = ok(BASE, &[]);
    assert_eq!(scene.robot.urdf, data_dir().join("stub.urdf"));
    assert!(scene.robot.urdf.is_absolute());
    // `..` is removed: tests/data/../data/stub.urdf is tests/data/stub.urdf.
    let scene = ok(BASE, &["gripper.urdf=\"../data/./stub.urdf\""]);
    assert_eq!(scene.gripper.urdf, data_dir().join("stub.urdf"));
    // An absolute path is kept.
    let absolute = data_dir().join("stub.urdf");
    let set = format!("robot.urdf={:?}", absolute.display().to_string());
    let scene = ok(BASE, &[set.as_str()]);
    assert_eq!(scene.robot.urdf, absolute);
}

#[test]
fn relative_is_lexical() {
    let base = Path::new("/a/b");
    assert_eq!(
        relative(base, Path::new("/a/b/c.urdf")),
        PathBuf::from("c.urdf")
    );
    assert_eq!(
        relative(base, Path::new("/a/x/c.urdf")),
        PathBuf::from("../x/c.urdf")
    );
    assert_eq!(relative(base, Path::new("/y")), PathBuf::from("../../y"));
    assert_eq!(
        relative(base, Path::new("rel.urdf")),
        PathBuf::from("rel.urdf")
    );
    assert_eq!(relative(base, Path::new("")), PathBuf::new());
}

#[test]
fn a_scene_written_relative_to_a_folder_loads_from_there_and_names_no_absolute_path() {
    let scene = ok(BASE, &[]);
    let folder = data_dir().join("sub");
    let text = scene.to_toml_string_relative_to(&folder);
    assert!(text.contains("urdf = \"../stub.urdf\""), "{text}");
    let again = Scene::from_toml_str(&text, &folder.join("saved.toml"), &[]);
    assert_eq!(
        again
            .map(|s| (s.robot.urdf.clone(), s.gripper.urdf.clone()))
            .ok(),
        Some((scene.robot.urdf.clone(), scene.gripper.urdf.clone()))
    );
}

#[test]
fn resolve_is_lexical() {
    let base = Path::new("/a/b");
    assert_eq!(
        resolve(base, Path::new("../c/./d")),
        PathBuf::from("/a/c/d")
    );
    assert_eq!(resolve(base, Path::new("/x/../y")), PathBuf::from("/y"));
    assert_eq!(resolve(base, Path::new("")), PathBuf::new());
}

#[test]
fn resolved_scene_round_trips_through_toml() {
    let scene = ok(BASE, &["missions[1].tasks[2].offset_m=[0.03, 0.0]"]);
    let text = scene.to_toml_string();
    assert!(text.starts_with("# Resolved scene, loaded from "), "{text}");
    let again = ok(&text, &[]);
    assert_eq!(again, scene);
}

#[test]
fn damping_follows_an_overridden_stiffness_unless_given() {
    let scene = ok(BASE, &["robot.joint_stiffness_nm_rad=1e3"]);
    assert_eq!(scene.robot.joint_damping_nms_rad, 200.0);
    let scene = ok(
        BASE,
        &[
            "robot.joint_stiffness_nm_rad=1e3",
            "robot.joint_damping_nms_rad=50",
        ],
    );
    assert_eq!(scene.robot.joint_damping_nms_rad, 50.0);
}

#[test]
fn load_reads_a_file_and_names_it_when_it_cannot() {
    let missing = data_dir().join("no-such-scene.toml");
    match Scene::load(&missing, &[]) {
        Err(e @ SceneError::Io { .. }) => {
            let line = e.lines().join("\n");
            assert!(line.contains("no-such-scene.toml"), "{line}");
            assert!(line.contains("cannot read"), "{line}");
        }
        other => panic!("expected Io, got {other:?}"),
    }
}
