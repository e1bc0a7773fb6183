//! The protective stop's two exemptions hold only while the held cube stands on its own
//! support: carried free, a push stops the arm at the plain bound.

use std::collections::BTreeSet;
use std::path::Path;

use control::{BodyRef, Contact};
use nalgebra::Isometry3;
use scene::Scene;

use super::{Held, TOUCH_DISTANCE_M, Watch};
use crate::plan::Phase;
use crate::report::GraspReport;

/// The default scene's watch, holding red (which stood on the front table) in `phase`.
fn holding(phase: Phase) -> Watch {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let scene = Scene::load(&path, &[]).expect("the default scene loads");
    let mut watch = Watch::new(&scene);
    watch.phase = Some(phase);
    watch.task_cube = Some("red".to_string());
    watch.place_support = Some(BodyRef::Table("left".to_string()));
    watch.held = Some(Held {
        cube: "red".to_string(),
        tcp_from_cube: Isometry3::identity(),
        resting_on: BTreeSet::from([BodyRef::Table("front".to_string())]),
        mass_kg: 2.0,
        grasp: GraspReport {
            force_n: 20.0,
            coulomb_bound_n: 13.0,
            force_margin: 1.5,
            grip_width_m: 0.05,
            peak_friction_utilisation: Vec::new(),
            in_hand_slip_m: 0.0,
            load_budget_m_s2: f64::INFINITY,
            held_slowdown: 1.0,
            within_budget: true,
            planned_peak_accel_m_s2: 0.0,
            peak_accel_m_s2: 0.0,
            in_hand_at_grip_m: [0.0; 3],
            in_hand_at_release_m: [0.0; 3],
            in_hand_rotation_deg: 0.0,
        },
        recent_m: Vec::new(),
    });
    watch
}

fn touch(other: BodyRef, distance_m: f64) -> Contact {
    Contact {
        a: BodyRef::Cube("red".to_string()),
        b: other,
        force_n: 5.0,
        distance_m,
    }
}

fn table(name: &str) -> BodyRef {
    BodyRef::Table(name.to_string())
}

#[test]
fn the_held_cube_stands_only_on_its_own_support() {
    let lift = holding(Phase::Lift);
    assert!(lift.held_cube_supported(&[touch(table("front"), 0.0)]));
    // Its old support, but farther than a touch: lifted off.
    assert!(!lift.held_cube_supported(&[touch(table("front"), 2.0 * TOUCH_DISTANCE_M)]));
    // Anything else it touches is no rest (before the mend, any touch exempted the pads).
    assert!(!lift.held_cube_supported(&[touch(table("pillar"), 0.0)]));
    assert!(!lift.held_cube_supported(&[touch(BodyRef::Cube("blue".to_string()), 0.0)]));
    // In the carry nothing is its support; in the place only the target is.
    let carry = holding(Phase::Carry);
    assert!(!carry.held_cube_supported(&[touch(table("front"), 0.0)]));
    let place = holding(Phase::Place);
    assert!(place.held_cube_supported(&[touch(table("left"), 0.0)]));
    assert!(!place.held_cube_supported(&[touch(table("front"), 0.0)]));
}

#[test]
fn a_push_on_a_cube_carried_free_stops_at_the_plain_bound() {
    // A 2 kg cube at arm's length: about 12 N·m at the shoulder lift.
    let modelled = [0.0, 12.0, 6.0, 1.0, 0.0, 0.0];
    // The shoulder feels 10 N·m more than the model (the bound is 15).
    let mut felt = modelled;
    felt[1] += 10.0;
    assert!(
        holding(Phase::Carry)
            .torques(&felt, &modelled, false)
            .is_none()
    );
    // 20 N·m more: carried free, that is a push, and the arm stops ...
    felt[1] = modelled[1] + 20.0;
    let f = holding(Phase::Carry)
        .torques(&felt, &modelled, false)
        .expect("a protective stop");
    assert!(f.detail.contains("shoulder_lift_joint"), "{}", f.detail);
    assert!(f.detail.contains("bound 15.0"), "{}", f.detail);
    // ... while standing on its support the same reading may be the support taking the
    // weight (felt 0) or more: the bound widens by the payload's 12 N·m.
    assert!(
        holding(Phase::Lift)
            .torques(&felt, &modelled, true)
            .is_none()
    );
    let resting = [0.0; 6];
    assert!(
        holding(Phase::Lift)
            .torques(&resting, &modelled, true)
            .is_none()
    );
    // Resting is exempt only within the payload's own torque.
    felt[1] = modelled[1] + 28.0;
    assert!(
        holding(Phase::Lift)
            .torques(&felt, &modelled, true)
            .is_some()
    );
}
