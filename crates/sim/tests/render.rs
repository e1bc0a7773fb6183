//! The camera's render: depths and colours are the geometry's and the lighting's, the image
//! does not depend on the number of threads, and the perception finds the cubes it shows.

use std::path::Path;

use scene::{Scene, ValidScene};
use sim::Cell;
use vision::shade::{TABLE_RGB, shade};

fn scene(sets: &[&str]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::load(&path, &sets).unwrap_or_else(|e| panic!("{e}"))
}

/// A camera straight above `x, y` at 1.7 m, without depth noise, and the red cube moved to
/// the left table (the arm at home hides the front table from above).
fn above(x: f64, y: f64) -> ValidScene {
    scene(&[
        &format!("cameras.down.position_m=[{x}, {y}, 1.7]"),
        &format!("cameras.down.look_at_m=[{x}, {y}, 0.0]"),
        "cameras.down.depth_noise_m=0.0",
        "cubes.red.position_m=[-0.5, 0.05, 0.725]",
    ])
}

#[test]
fn the_centre_pixel_sees_the_top_below_at_its_depth_and_in_its_light() {
    // The empty right table, then the red cube's top.
    let s = above(0.5, 0.0);
    let cell = Cell::new(&s).expect("a cell");
    let capture = cell.capture(&s, "down", 0).expect("a camera");
    let frame = &capture.frame;
    let centre = frame.index(160, 120);
    let table = s.tables["right"].top_z_m;
    assert!((f64::from(frame.depth_m[centre]) - (1.7 - table)).abs() < 1e-5);
    assert_eq!(frame.rgb[centre], shade(TABLE_RGB, [0.0, 0.0, 1.0]));

    let [x, y, z] = s.cubes["red"].position_m;
    let s = above(x, y);
    let cell = Cell::new(&s).expect("a cell");
    let frame = cell.capture(&s, "down", 0).expect("a camera").frame;
    let centre = frame.index(160, 120);
    let top = z + s.cubes["red"].size_m / 2.0;
    assert!((f64::from(frame.depth_m[centre]) - (1.7 - top)).abs() < 1e-5);
    assert_eq!(
        frame.rgb[centre],
        shade(s.cubes["red"].color_rgb, [0.0, 0.0, 1.0])
    );
}

#[test]
fn a_capture_is_the_same_on_one_thread_and_on_many() {
    let s = scene(&[
        "cameras.top.position_m=[0.0, 1.0, 1.7]",
        "cameras.top.look_at_m=[0.0, 0.5, 0.7]",
    ]);
    let cell = Cell::new(&s).expect("a cell");
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("a pool")
    };
    let one = pool(1)
        .install(|| cell.capture(&s, "top", 42))
        .expect("a camera");
    let three = pool(3)
        .install(|| cell.capture(&s, "top", 42))
        .expect("a camera");
    assert_eq!(one, three);
    let other_seed = cell.capture(&s, "top", 43).expect("a camera");
    assert_ne!(
        one.frame.depth_m, other_seed.frame.depth_m,
        "the noise follows the seed"
    );
}

#[test]
fn the_perception_finds_every_cube_it_is_shown_within_a_millimetre() {
    let s = scene(&[
        "cameras.top.position_m=[0.0, 1.0, 1.7]",
        "cameras.top.look_at_m=[0.0, 0.5, 0.7]",
        "cubes.red.yaw_rad=0.3",
        "cubes.green.yaw_rad=-0.6",
    ]);
    let cell = Cell::new(&s).expect("a cell");
    let capture = cell.capture(&s, "top", 1).expect("a camera");
    let classes: Vec<vision::ColorClass> = s
        .cubes
        .iter()
        .map(|(name, c)| vision::ColorClass {
            name: name.clone(),
            rgb: c.color_rgb,
        })
        .collect();
    let background = sim::camera::palette_of(&s).background();
    let found = vision::detect(&capture, &classes, &background);
    assert_eq!(found.found.len(), 3, "{:?}", found.rejected);
    for d in &found.found {
        let truth = cell.cube_pose(&d.class).expect("a cube");
        let error = (d.world_from_cube.translation.vector - truth.translation.vector).norm();
        assert!(error < 1e-3, "{}: {error} m", d.class);
        let yaw = |p: &nalgebra::Isometry3<f64>| {
            let x = p.rotation * nalgebra::Vector3::x();
            x.y.atan2(x.x)
        };
        let q = std::f64::consts::FRAC_PI_2;
        let dyaw = (yaw(&d.world_from_cube) - yaw(&truth) + q / 2.0).rem_euclid(q) - q / 2.0;
        assert!(
            dyaw.abs() < 1f64.to_radians(),
            "{}: {} deg",
            d.class,
            dyaw.to_degrees()
        );
        assert!((d.size_m - s.cubes[&d.class].size_m).abs() < 1e-3);
    }
}

#[test]
fn a_wrist_camera_rides_on_the_flange_and_looks_along_its_z_axis() {
    let s = scene(&[
        "cameras.hand.mount=\"wrist\"",
        "cameras.hand.offset_m=[0.0, 0.08, 0.0]",
    ]);
    let cell = Cell::new(&s).expect("a cell");
    let view = cell
        .camera_view(&s.cameras["hand"], 0)
        .expect("a wrist camera has a view");
    let world_from_tool0 = cell.world_from_tool0();
    let expected = world_from_tool0 * nalgebra::Point3::new(0.0, 0.08, 0.0);
    assert!((view.eye() - expected).norm() < 1e-12);
    let axis = view.world_from_camera.rotation * nalgebra::Vector3::z();
    let flange_z = world_from_tool0.rotation * nalgebra::Vector3::z();
    assert!((axis - flange_z).norm() < 1e-12);
    // At home the flange looks down at the front table: the centre pixel sees something.
    let capture = cell.capture(&s, "hand", 0).expect("a capture");
    let centre = capture.frame.index(160, 120);
    assert!(capture.frame.depth_m[centre] > 0.0);
}

#[test]
fn a_wrist_camera_without_rpy_has_the_pose_of_the_bare_offset_bit_for_bit() {
    let s = scene(&[
        "cameras.hand.mount=\"wrist\"",
        "cameras.hand.offset_m=[0.01, 0.08, -0.02]",
        "cameras.hand.rpy_rad=[0.0, 0.0, 0.0]",
    ]);
    let cell = Cell::new(&s).expect("a cell");
    let view = cell.camera_view(&s.cameras["hand"], 0).expect("a view");
    // The pose as it was computed before the camera took a rotation.
    let before = cell.world_from_tool0()
        * nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(0.01, 0.08, -0.02),
            Default::default(),
        );
    let bits = |iso: &nalgebra::Isometry3<f64>| -> Vec<u64> {
        let q = iso.rotation.quaternion().coords;
        let t = iso.translation.vector;
        q.iter().chain(t.iter()).map(|x| x.to_bits()).collect()
    };
    assert_eq!(bits(&view.world_from_camera), bits(&before));
}

#[test]
fn a_wrist_camera_pitched_a_quarter_turn_looks_along_the_flange_x_axis() {
    let quarter = std::f64::consts::FRAC_PI_2;
    let view_of = |rpy: [f64; 3]| {
        let s = scene(&[
            "cameras.hand.mount=\"wrist\"",
            "cameras.hand.offset_m=[0.0, 0.08, 0.0]",
            &format!(
                "cameras.hand.rpy_rad=[{:?}, {:?}, {:?}]",
                rpy[0], rpy[1], rpy[2]
            ),
        ]);
        let cell = Cell::new(&s).expect("a cell");
        let view = cell.camera_view(&s.cameras["hand"], 0).expect("a view");
        (view, cell.world_from_tool0())
    };
    let (view, world_from_tool0) = view_of([0.0, quarter, 0.0]);
    // The rotation turns the camera about its own origin: it stays at the offset.
    let at = world_from_tool0 * nalgebra::Point3::new(0.0, 0.08, 0.0);
    assert!((view.eye() - at).norm() < 1e-12);
    let flange = |v: nalgebra::Vector3<f64>| world_from_tool0.rotation * v;
    let camera = |v: nalgebra::Vector3<f64>| view.world_from_camera.rotation * v;
    // Ry(pi/2): the view (z) along the flange's +x, the image's x along the flange's -z, its
    // y (down) unchanged.
    let x = nalgebra::Vector3::x();
    let y = nalgebra::Vector3::y();
    let z = nalgebra::Vector3::z();
    assert!((camera(z) - flange(x)).norm() < 1e-12);
    assert!((camera(x) + flange(z)).norm() < 1e-12);
    assert!((camera(y) - flange(y)).norm() < 1e-12);

    // Fixed axes, roll first: Ry(pi/2) Rx(pi/2) takes z to -y, which the pitch keeps (the
    // other order, Rx Ry, would give +x; the roll taken for the yaw, Rz Ry, +y).
    let (view, world_from_tool0) = view_of([quarter, quarter, 0.0]);
    let axis = view.world_from_camera.rotation * z;
    assert!((axis + world_from_tool0.rotation * y).norm() < 1e-12);
}
