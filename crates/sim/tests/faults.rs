//! Numerical faults (issue 8): a state that turns non-finite or a body that moves faster than
//! any body of the cell should stops the stepping with an error naming the step and the body,
//! never a panic inside rapier.
//!
//! Scene validation keeps every number the simulator uses within what its `f32` world holds
//! (issue 8's bounds), so a non-finite state cannot be reached through a scene file; here the
//! guard is driven by editing a loaded scene's public fields past validation.

use std::path::Path;

use scene::{Scene, ValidScene};
use sim::cell::MAX_SANE_SPEED_M_S;
use sim::{Cell, GripperCommand, SimError};

fn default_scene(overrides: &[&str]) -> ValidScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::load(&path, &overrides).expect("the scene loads")
}

/// Steps until an error or `max_steps`; the error, if any.
fn run_until_error(cell: &mut Cell, max_steps: usize) -> Option<SimError> {
    (0..max_steps).find_map(|_| cell.step().err())
}

#[test]
fn a_non_finite_state_stops_at_its_step_naming_the_body() {
    // 1e39 m is finite in f64 and infinite in the simulator's f32: validation refuses it, so
    // it is written past validation here: `Cell::new` takes only a `ValidScene`, which this
    // scene cannot become.
    let mut scene = default_scene(&[]).into_scene();
    scene.cubes.get_mut("red").expect("red").position_m[0] = 1e39;
    let refused = scene.clone().validated().err().map(|e| e.to_string());
    assert!(
        refused
            .as_deref()
            .is_some_and(|e| e.contains("cubes.red.position_m")),
        "validation refuses the scene: {refused:?}"
    );
    let mut cell = Cell::new_unchecked(&scene).expect("the cell builds");
    match run_until_error(&mut cell, 10) {
        Some(SimError::NonFinite { step, body }) => {
            assert_eq!(step, 1);
            assert_eq!(body, "cube red");
        }
        other => panic!("expected a non-finite state, got {other:?}"),
    }
    let message = cell.step().err().map(|e| e.to_string()).unwrap_or_default();
    assert!(
        message.contains("step 2") && message.contains("cube red") && !message.contains('\n'),
        "the next step says so again: {message}"
    );
}

#[test]
fn a_body_thrown_faster_than_the_sane_bound_stops_the_run() {
    // Gravity of 100 g pointing up, the largest validation accepts: the cubes leave their table
    // at 4 m/s more every step.
    let scene = default_scene(&["physics.gravity_m_s2=[0.0, 0.0, 1000.0]"]);
    let mut cell = Cell::new(&scene).expect("the cell builds");
    match run_until_error(&mut cell, 50) {
        Some(SimError::Unstable {
            step,
            body,
            speed_m_s,
        }) => {
            assert!((1..=10).contains(&step), "step {step}");
            assert!(body.starts_with("cube "), "{body}");
            assert!(speed_m_s > MAX_SANE_SPEED_M_S && speed_m_s.is_finite());
        }
        other => panic!("expected an unstable state, got {other:?}"),
    }
}

#[test]
fn a_non_finite_command_is_refused_before_rapier_sees_it() {
    // A NaN finger width together with an infinite grip force used to panic inside rapier
    // (the finger turned NaN within one step's substeps). Now every non-finite command is
    // refused: the next step returns an error naming the command and field, the world is
    // not stepped, and the cell goes on with the previous command.
    type Command = fn(&mut Cell);
    let commands: [(&str, &str, Command); 6] = [
        ("NaN joint target", "q_target[1]", |c| {
            let mut q = c.arm_q();
            q[1] = f64::NAN;
            c.set_arm_targets(&q, &[0.0; 6]);
        }),
        ("infinite joint rate", "qd_target[0]", |c| {
            let q = c.arm_q();
            let mut qd = [0.0; 6];
            qd[0] = f64::INFINITY;
            c.set_arm_targets(&q, &qd);
        }),
        ("NaN finger width", "width_m", |c| {
            c.command_gripper(&GripperCommand {
                width_m: f64::NAN,
                force_n: 20.0,
                speed_m_s: 0.05,
            })
        }),
        ("infinite grip force", "force_n", |c| {
            c.command_gripper(&GripperCommand {
                width_m: 0.0,
                force_n: f64::INFINITY,
                speed_m_s: 0.05,
            })
        }),
        ("NaN finger speed", "speed_m_s", |c| {
            c.command_gripper(&GripperCommand {
                width_m: 0.0,
                force_n: 20.0,
                speed_m_s: f64::NAN,
            })
        }),
        ("NaN width and infinite force", "width_m", |c| {
            c.command_gripper(&GripperCommand {
                width_m: f64::NAN,
                force_n: f64::INFINITY,
                speed_m_s: 0.05,
            })
        }),
    ];
    let scene = default_scene(&[]);
    for (what, field, command) in commands {
        let mut cell = Cell::new(&scene).expect("the cell builds");
        let before = cell.state_hash();
        command(&mut cell);
        match cell.step() {
            Err(e @ SimError::NonFiniteCommand { .. }) => {
                let text = e.to_string();
                assert!(text.contains(field), "{what}: {text}");
            }
            other => panic!("{what}: expected the command refused, got {other:?}"),
        }
        assert_eq!(cell.steps(), 0, "{what}: the world stepped");
        assert_eq!(cell.state_hash(), before, "{what}: the state changed");
        for _ in 0..50 {
            cell.step().unwrap_or_else(|e| panic!("{what}: then {e}"));
        }
        assert!(cell.arm_q().iter().all(|x| x.is_finite()) && cell.gripper_width_m().is_finite());
    }
}

#[test]
fn every_input_that_panicked_inside_rapier_is_refused_by_validation() {
    // Found by issue 8's sweep of extreme values through `mission --set`: each panicked with
    // "min > max, or either was NaN" in rapier's joint-motor constraint (a joint position
    // turned NaN within one step's substeps, before the state check could see it), or hung.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    for set in [
        "physics.gravity_m_s2=[0.0, 0.0, -1e39]",
        "physics.gravity_m_s2=[1e30, 0.0, -9.81]",
        "physics.contact_natural_frequency_hz=1e39",
        "physics.contact_damping_ratio=1e30",
        "physics.dt_s=1e-50",
    ] {
        let loaded = Scene::load(&path, &[set.to_string()]);
        assert!(loaded.is_err(), "{set} must be refused");
    }
}
