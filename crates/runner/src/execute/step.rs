//! One physics step's share of the execution that the runner and the step-wise
//! [`crate::episode`] both use: the payload's feed-forward and the watch's checks, in the order
//! the runner has always made them.

use std::collections::BTreeSet;

use control::{BodyRef, HeldLoad, Plant};
use kinematics::{Joints, UrModel};
use nalgebra::{Isometry3, Vector3};
use scene::{Scene, Task};

use crate::MissionError;
use crate::plan::{CARTESIAN_ACCEL_M_S2, PLACE_GAP_M, Phase};
use crate::report::GraspReport;
use crate::watch::{Finding, Held, Released, Watch};

use super::GRIP_SETTLE_S;

/// The payload the arm's servo carries by feed-forward, as a UR program sets its payload
/// (`set_payload`) once it has gripped: the gripped cube's mass as the scene gives it, and a
/// level ramped from 0 to 1 over the grip settle (the cube still stands on its support) and back
/// to 0 from the release.
///
/// Why: the servo's integral term alone takes the cube's weight only after the lift has begun
/// (0.1-0.2 s, `control::servo`), so the arm sagged and rocked while the load moved from the
/// table to the pads. At 2 kg and pad friction 0.8 that rocking swung the pad normals between 9
/// and 18 N, and the smallest grip that carried the segregation sequence was 13.3 % over
/// Coulomb's bound. With the weight fed forward while the cube still stands on the table, the
/// pads take it over quasi-statically during the settle: 8.8 % (README, Physics;
/// `tests/suite/grasp.rs` runs that cell with and without). The links' own weight is compensated in
/// the plant; the feed-forward adds only the payload's. `robot.payload_feedforward = false`
/// turns it off.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Payload {
    pub mass_kg: f64,
    pub level: f64,
    pub target: f64,
}

impl Payload {
    /// Moves the level one step toward its target (the whole way in [`GRIP_SETTLE_S`]) and
    /// returns the mass carried now, kg, as `mass * level`; `None` when there is none.
    pub fn advance(&mut self, dt: f64) -> Option<f64> {
        let rate = dt / GRIP_SETTLE_S;
        self.level += (self.target - self.level).clamp(-rate, rate);
        (self.level > 0.0 && self.mass_kg > 0.0).then_some(self.mass_kg * self.level)
    }
}

/// The position offsets that make the joint motors carry the payload's weight: each joint's
/// share `-tau / k` of the torque the payload exerts (its weight at the TCP, at the ramp's
/// level), the ramp moved one step of `dt`.
pub(crate) fn payload_offsets(
    payload: &mut Payload,
    scene: &Scene,
    model: &UrModel,
    world_from_base: &Isometry3<f64>,
    watch: &Watch,
    q: &Joints,
    dt: f64,
) -> Joints {
    let Some(scale) = payload.advance(dt) else {
        return [0.0; 6];
    };
    let k = scene.robot.joint_stiffness_nm_rad;
    let world_from_tcp = world_from_base * model.base_from_tcp(q);
    let tau = Watch::load_torques_nm(
        model,
        world_from_base,
        q,
        &world_from_tcp.translation.vector,
        &(watch.gravity * scale),
    );
    std::array::from_fn(|i| -tau[i] / k)
}

/// The watch's checks after one step of an arm under control (not stopped), tracking
/// `hold_q`: `Err` a finding that stops the arm (a drop or slip, a collision, the protective
/// stop, a following error), `Ok(Some)` a released cube that fell (reported at the task's
/// end, the arm goes on). Bystanders that moved are noted in `watch.disturbance`.
pub(crate) fn watch_step<P: Plant>(
    watch: &mut Watch,
    plant: &P,
    model: &UrModel,
    world_from_base: &Isometry3<f64>,
    hold_q: &Joints,
) -> Result<Option<Finding>, Finding> {
    let q = plant.arm_q();
    let world_from_tcp = world_from_base * model.base_from_tcp(&q);
    // The held cube first: one that left the hand and landed somewhere was dropped, not
    // a held cube touching something.
    if let Some(f) = watch.held_cube(plant, &world_from_tcp) {
        return Err(f);
    }
    let contacts = plant.contacts();
    if let Some(f) = watch.contacts(&contacts) {
        return Err(f);
    }
    // While the cube stands on its support between the pads (the close, the release, the
    // start of the lift and the end of the place), the pads' forces on it are the grasp's
    // own: rapier resolves a cube squeezed on its support (statically indeterminate) by
    // pressing it into the support with up to about 30 N (measured on 4 cm cubes, at every
    // solver setting tried), which the joints would read as a push. Then the protective
    // stop counts only the arm's own contacts; otherwise (a pad landing on a cube in the
    // descent, the held cube carried into anything) every contact counts. Only its own
    // support counts as standing: a held cube touching anything else is not resting.
    let supported = watch.held_cube_supported(&contacts);
    let grasping = matches!(watch.phase, Some(Phase::Close | Phase::Release)) || supported;
    if let Some(mut forces) = plant.robot_contact_forces() {
        if grasping {
            forces.retain(|f| !f.finger);
        }
        let felt = Watch::contact_torques_nm(model, world_from_base, &q, &forces);
        let cube = watch
            .held
            .as_ref()
            .map(|h| world_from_tcp * h.tcp_from_cube);
        let expected = watch.payload_torques_nm(model, world_from_base, &q, cube.as_ref());
        if let Some(f) = watch.torques(&felt, &expected, supported) {
            return Err(f);
        }
    }
    let dt = plant.dt_s();
    if let Some(f) = watch.following(hold_q, &q, dt) {
        return Err(f);
    }
    // A released cube that falls, or a bystander that moves, does not stop the arm.
    let fallen = watch.released_cube(plant);
    watch.disturbances(plant);
    Ok(fallen)
}

/// A grip just made: the watch's reference for the cube in the hand, and its load.
pub(crate) struct Grip {
    pub held: Held,
    pub load: HeldLoad,
}

/// The grip on `name` as it stands now: the cube's true pose in the hand (the watch's
/// reference), what it rests on (what it touches now, and `start_support`, what it stood on
/// when the task began: the squeeze may have lifted it a hair off its support), and the grasp's
/// figures so far.
pub(crate) fn grip_of<P: Plant>(
    plant: &P,
    scene: &Scene,
    model: &UrModel,
    world_from_base: &Isometry3<f64>,
    name: &str,
    start_support: &BodyRef,
) -> Result<Grip, MissionError> {
    let q = plant.arm_q();
    let world_from_tcp = world_from_base * model.base_from_tcp(&q);
    let truth = plant
        .cube_pose(name)
        .ok_or_else(|| MissionError::UnknownCube(name.to_string()))?;
    let me = BodyRef::Cube(name.to_string());
    let mut resting_on: BTreeSet<BodyRef> = plant
        .contacts()
        .into_iter()
        .filter_map(|c| {
            let other = if c.a == me {
                c.b
            } else if c.b == me {
                c.a
            } else {
                return None;
            };
            (!matches!(other, BodyRef::Link { .. })).then_some(other)
        })
        .collect();
    resting_on.insert(start_support.clone());
    let tcp_from_cube = world_from_tcp.inverse() * truth;
    let mass_kg = scene.cubes.get(name).map_or(0.1, |c| c.mass_kg);
    let g = Vector3::from(scene.physics.gravity_m_s2).norm();
    let mu = scene.gripper.pad_friction;
    let bound = mass_kg * (g + CARTESIAN_ACCEL_M_S2) / (2.0 * mu);
    let force = scene.gripper.force_n;
    let load = HeldLoad {
        mass_kg,
        grip_force_n: force,
        pad_friction: mu,
        gravity_m_s2: Vector3::from(scene.physics.gravity_m_s2),
    };
    let held = Held {
        cube: name.to_string(),
        tcp_from_cube,
        resting_on,
        mass_kg,
        grasp: GraspReport {
            force_n: force,
            coulomb_bound_n: bound,
            force_margin: if bound > 0.0 {
                force / bound
            } else {
                f64::INFINITY
            },
            grip_width_m: plant.gripper_width_m(),
            peak_friction_utilisation: Vec::new(),
            in_hand_slip_m: 0.0,
            in_hand_rotation_deg: 0.0,
            load_budget_m_s2: load.load_budget_m_s2(),
            held_slowdown: 1.0,
            within_budget: true,
            planned_peak_accel_m_s2: 0.0,
            peak_accel_m_s2: 0.0,
            in_hand_at_grip_m: tcp_from_cube.translation.vector.into(),
            in_hand_at_release_m: tcp_from_cube.translation.vector.into(),
        },
        recent_m: Vec::new(),
    };
    Ok(Grip { held, load })
}

/// The cube `name` just let go for `task`: the watch follows its fall from where it is now.
pub(crate) fn released<P: Plant>(plant: &P, name: &str, task: &Task) -> Released {
    let z = plant.cube_pose(name).map_or(0.0, |p| p.translation.z);
    Released {
        cube: name.to_string(),
        release_z_m: z,
        expected_fall_m: PLACE_GAP_M + task.release_height_m,
        reported: false,
    }
}
