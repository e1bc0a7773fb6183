//! One joint-space query on its own, outside a task: for benchmarks and for comparing the
//! planner with others on the same problems (`../shared/peers/planning_queries.json`).

use std::cell::Cell;
use std::collections::BTreeMap;

use control::{Joints, Plant};
use kinematics::UrModel;
use scene::Scene;

use super::route::MoveSpec;
use super::task_plan::Query;
use super::{Phase, Planner};
use crate::clearance::World;

/// A joint move planned on its own.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMovePlan {
    /// Its waypoints, start and goal included, rad.
    pub waypoints_q: Vec<Joints>,
    /// The smallest distance to anything along it, m (`None`: the plant has no geometry).
    pub clearance_m: Option<f64>,
    /// How it was found.
    pub query: Query,
}

/// Plans a joint move of the robot of `plant` from `start` to `goal` in the cell of `scene`
/// (its tables and fixtures and its cubes where the scene puts them), the gripper open,
/// keeping `motion.clearance_m`: the templates first, then the search, as a task's moves
/// are planned; with `search_only` the templates are skipped. The plan, or the failure's
/// one-line detail.
pub fn plan_joint_move<P: Plant>(
    plant: &P,
    scene: &Scene,
    model: &UrModel,
    start: &Joints,
    goal: &Joints,
    search_only: bool,
) -> Result<JointMovePlan, String> {
    let (open, _) = crate::clearance::robot_geometry(plant, scene, model, start);
    let planner = Planner {
        model,
        scene,
        world_from_base: plant.world_from_base(),
        open,
        closed: BTreeMap::new(),
        uncertainty_m: 0.0,
        searches_left: Cell::new(1),
    };
    let cubes = scene
        .cubes
        .iter()
        .map(|(name, c)| {
            let pose = nalgebra::Isometry3::from_parts(
                nalgebra::Translation3::from(nalgebra::Vector3::from(c.position_m)),
                nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), c.yaw_rad),
            );
            (name.clone(), pose)
        })
        .collect();
    let world = World::new(scene, &cubes, 0.0);
    let spec = MoveSpec {
        world: &world,
        robot: planner.open.as_ref(),
        carried: None,
        phase: Phase::Carry,
        what: "the move",
        cube: "",
    };
    let route = if search_only {
        planner.search_only(&spec, start, goal)
    } else {
        planner.route(&spec, start, goal)
    }
    .map_err(|f| f.detail)?;
    Ok(JointMovePlan {
        waypoints_q: route.path,
        clearance_m: route.clear.map(|c| c.min_distance_m),
        query: route.query,
    })
}
