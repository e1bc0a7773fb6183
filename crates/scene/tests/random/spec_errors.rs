//! Bad specs and cells the spec cannot use give errors naming the key, not hangs.

use scene::Scene;
use scene::random::{RandomError, RandomSpec, generate};

use super::base;

/// The first line of the error `generate` gives for `spec` on the default cell.
fn spec_error(spec: &RandomSpec) -> String {
    match generate(&base(), spec, 0) {
        Ok(_) => panic!("{spec:?} was accepted"),
        Err(e) => e.to_string().lines().next().unwrap_or_default().to_string(),
    }
}

#[test]
fn each_invalid_field_gives_an_error_naming_it() {
    let cases = [
        count_table_and_spacing_cases(),
        band_yaw_stack_and_task_cases(),
        cube_and_grip_cases(),
    ]
    .into_iter()
    .flatten();
    for (spec, expected) in cases {
        let message = spec_error(&spec);
        assert!(
            message.starts_with(expected),
            "expected {expected:?}\n     got {message:?}"
        );
    }
}

/// Bad cube counts, tables and spacings, and the message each gives.
fn count_table_and_spacing_cases() -> Vec<(RandomSpec, &'static str)> {
    let d = RandomSpec::default;
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        (
            RandomSpec {
                cubes: [0, 3],
                ..d()
            },
            "random.cubes[0]: must be at least 1, got 0",
        ),
        (
            RandomSpec {
                cubes: [1, 9],
                ..d()
            },
            "random.cubes[1]: must be at most 8, got 9",
        ),
        (
            RandomSpec {
                cubes: [4, 2],
                ..d()
            },
            "random.cubes: [4, 2] is not an increasing range",
        ),
        (
            RandomSpec {
                tables: names(&["left", "left"]),
                ..d()
            },
            "random.tables[1]: table \"left\" is listed twice",
        ),
        (
            RandomSpec {
                tables: names(&["left", "back"]),
                ..d()
            },
            "random.tables[1]: unknown table \"back\" (the base scene has: center, front, left, right)",
        ),
        (
            RandomSpec {
                spacing_m: 0.05,
                ..d()
            },
            "random.spacing_m: must be at least the largest cube's diagonal, random.edge_m[1] x sqrt(2) = 0.084853 m, or two cubes could touch, got 0.05",
        ),
        (
            RandomSpec {
                spacing_m: f64::NAN,
                ..d()
            },
            "random.spacing_m: must be a finite number, got nan",
        ),
    ]
}

/// Bad radius bands, yaws, stacks and task counts, and the message each gives.
fn band_yaw_stack_and_task_cases() -> Vec<(RandomSpec, &'static str)> {
    let d = RandomSpec::default;
    vec![
        (
            RandomSpec {
                radius_m: [0.8, 0.3],
                ..d()
            },
            "random.radius_m: [0.8, 0.3] is not an increasing range",
        ),
        (
            RandomSpec {
                radius_m: [-0.1, 0.5],
                ..d()
            },
            "random.radius_m[0]: must not be negative, got -0.1",
        ),
        (
            RandomSpec {
                radius_m: [0.3, f64::INFINITY],
                ..d()
            },
            "random.radius_m[1]: must be a finite number, got inf",
        ),
        (
            RandomSpec {
                yaw_rad: -0.1,
                ..d()
            },
            "random.yaw_rad: must be between 0.0 and 3.141592653589793, got -0.1",
        ),
        (
            RandomSpec {
                yaw_rad: 4.0,
                ..d()
            },
            "random.yaw_rad: must be between 0.0 and 3.141592653589793, got 4.0",
        ),
        (
            RandomSpec {
                stack_max: 0,
                ..d()
            },
            "random.stack_max: must be at least 1, got 0",
        ),
        (
            RandomSpec {
                stack_probability: 1.5,
                ..d()
            },
            "random.stack_probability: must be between 0.0 and 1.0, got 1.5",
        ),
        (
            RandomSpec {
                stack_probability: -0.1,
                ..d()
            },
            "random.stack_probability: must be between 0.0 and 1.0, got -0.1",
        ),
        (
            RandomSpec {
                tasks: [0, 2],
                ..d()
            },
            "random.tasks[0]: must be at least 1, got 0",
        ),
        (
            RandomSpec {
                tasks: [1, 51],
                ..d()
            },
            "random.tasks[1]: must be at most 50, got 51",
        ),
        (
            RandomSpec {
                tasks: [3, 2],
                ..d()
            },
            "random.tasks: [3, 2] is not an increasing range",
        ),
    ]
}

/// Bad cube edges and masses, grips and table margins, and the message each gives.
fn cube_and_grip_cases() -> Vec<(RandomSpec, &'static str)> {
    let d = RandomSpec::default;
    vec![
        (
            RandomSpec {
                edge_m: [0.0, 0.05],
                ..d()
            },
            "random.edge_m[0]: must be positive, got 0.0",
        ),
        (
            RandomSpec {
                edge_m: [0.06, 0.04],
                ..d()
            },
            "random.edge_m: [0.06, 0.04] is not an increasing range",
        ),
        (
            RandomSpec {
                mass_kg: [0.0, 1.0],
                ..d()
            },
            "random.mass_kg[0]: must be positive, got 0.0",
        ),
        (
            RandomSpec {
                mass_kg: [1.0, 0.5],
                ..d()
            },
            "random.mass_kg: [1.0, 0.5] is not an increasing range",
        ),
        (
            RandomSpec {
                force_n: [5.0, 150.0],
                ..d()
            },
            "random.force_n[1]: must be at most 100.0, got 150.0",
        ),
        (
            RandomSpec {
                force_n: [-1.0, 40.0],
                ..d()
            },
            "random.force_n[0]: must be positive, got -1.0",
        ),
        (
            RandomSpec {
                force_n: [40.0, 5.0],
                ..d()
            },
            "random.force_n: [40.0, 5.0] is not an increasing range",
        ),
        (
            RandomSpec {
                force_margin: 0.9,
                ..d()
            },
            "random.force_margin: must be at least 1.0, got 0.9",
        ),
        (
            RandomSpec {
                lift_accel_m_s2: -1.0,
                ..d()
            },
            "random.lift_accel_m_s2: must not be negative, got -1.0",
        ),
        (
            RandomSpec {
                table_margin_m: -0.01,
                ..d()
            },
            "random.table_margin_m: must not be negative, got -0.01",
        ),
        (
            RandomSpec {
                table_margin_m: f64::NAN,
                ..d()
            },
            "random.table_margin_m: must be a finite number, got nan",
        ),
    ]
}

#[test]
fn a_cell_the_spec_cannot_use_gives_an_error_naming_the_key() {
    let spec = RandomSpec::default();
    let first_line = |base: &Scene| match generate(base, &spec, 0) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };

    let mut narrow = base().into_scene();
    narrow.gripper.open_width_m = 0.065;
    let message = first_line(&narrow);
    assert!(
        message.starts_with("gripper.open_width_m: 0.065 m is not at least 0.01 m wider"),
        "{message}"
    );

    let mut slippery = base().into_scene();
    slippery.gripper.pad_friction = 0.0;
    let message = first_line(&slippery);
    assert!(
        message.starts_with("gripper.pad_friction: a 0.05 kg cube needs"),
        "{message}"
    );

    let mut alone = base().into_scene();
    alone.tables.retain(|name, _| name == "center");
    alone.cubes.clear();
    alone.missions.clear();
    let message = first_line(&alone);
    assert!(
        message.starts_with("random.tables: the base scene has no table besides"),
        "{message}"
    );

    let mut broken = base().into_scene();
    broken.physics.dt_s = 1.0;
    let message = first_line(&broken);
    assert!(message.contains("physics.dt_s"), "{message}");
    assert!(matches!(
        generate(&broken, &spec, 0),
        Err(RandomError::InvalidBase(_))
    ));
}

#[test]
fn a_crowded_spec_errors_instead_of_hanging() {
    let spec = RandomSpec {
        cubes: [6, 6],
        tables: vec!["front".to_string()],
        spacing_m: 0.3,
        ..RandomSpec::default()
    };
    match generate(&base(), &spec, 3) {
        Err(RandomError::Crowded { attempts, seed }) => assert_eq!((attempts, seed), (1000, 3)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn spec_text_errors_name_the_key() {
    let cases = [
        (
            "cube = [1, 2]",
            "random.cube: unknown key (did you mean `cubes`?)",
        ),
        (
            "colour = 1",
            "random.colour: unknown key (expected one of: preset, cubes, tables,",
        ),
        (
            "preset = \"narrow\"",
            "random.preset: unknown variant `narrow`, expected `seed_cell` or `wide`",
        ),
        ("preset = 1", "random.preset: invalid type"),
        (
            "preset = \"wide\"\ntables = [\"left\"]",
            "random.tables: applies to preset \"seed_cell\" only",
        ),
        (
            "preset = \"wide\"\npillars = [3, 1]",
            "random.pillars: [3, 1] is not an increasing range",
        ),
        (
            "preset = \"wide\"\nreorder_probability = 2",
            "random.reorder_probability: must be between",
        ),
        (
            "work_tables = [0, 2]",
            "random.work_tables[0]: must be at least 1, got 0",
        ),
        (
            "walls = [0, 9]",
            "random.walls[1]: must be at most 8, got 9",
        ),
        (
            "finger_m = [0.016, 0]",
            "random.finger_m[1]: must be positive",
        ),
        (
            "wall_rise_m = [-0.1, 0.1]",
            "random.wall_rise_m[0]: must not be negative",
        ),
        (
            "cubes = 3",
            "random.cubes: invalid type: integer `3`, expected",
        ),
        ("cubes = [1, 2, 3]", "random.cubes: invalid length 3"),
        (
            "spacing_m = \"wide\"",
            "random.spacing_m: invalid type: string",
        ),
        ("tables = [1]", "random.tables: invalid type: integer `1`"),
        (
            "radius_m = [0.8, 0.3]",
            "random.radius_m: [0.8, 0.3] is not an increasing range",
        ),
        ("cubes = [1, 2", "random: 1:"),
    ];
    for (text, expected) in cases {
        let message = match RandomSpec::from_toml_str(text) {
            Ok(spec) => panic!("{text:?} gave {spec:?}"),
            Err(e) => e.to_string(),
        };
        assert!(
            message.starts_with(expected),
            "{text:?}: expected {expected:?}\n got {message:?}"
        );
    }
}
