//! The in-hand re-measurements: after the lift the cube is measured in the hand and the carry
//! and place re-planned with it; before the final descent the target and the cube in the hand
//! are measured again and the descent checked for collisions.

use std::collections::BTreeMap;

use control::{BodyRef, CartesianMove, Plant};
use geometry::Solid;
use nalgebra::{Isometry3, Vector3};
use scene::Task;

use super::{Exec, Stop};
use crate::clearance::{Allowed, Carried, Checker, World, cube_shape};
use crate::failure::FailureKind;
use crate::plan::{CARTESIAN_ACCEL_M_S2, PLACE_GAP_M, PlacePlan, Planned};
use crate::support::{base_table, place_target, support_yaw, target_support};

impl<P: Plant> Exec<'_, P> {
    /// Re-plans the carry and the place with the cube as perception sees it in the hand now,
    /// keeping the planned yaw and branch where they are still clear.
    pub(super) fn replan_place(
        &mut self,
        task: &Task,
        planned: &Planned,
    ) -> Result<PlacePlan, Stop> {
        let name = task.cube.as_str();
        let in_hand = self.observe(name)?;
        let tcp_from_cube = self.world_from_tcp(&self.plant.arm_q()).inverse() * in_hand;
        let mut seen = self.observed_poses()?;
        seen.insert(name.to_string(), in_hand);
        let target = place_target(self.scene, task, &seen);
        let mut world = World::new(self.scene, &seen, self.planner.uncertainty_m);
        world.remove_cube(name);
        let (support, yaws) = self.place_yaws(task, planned, &seen, &tcp_from_cube, target);
        // The carry may need the search again, as the task's plan did.
        self.planner
            .searches_left
            .set(crate::plan::SEARCHES_PER_HEIGHT);
        let place = self
            .planner
            .plan_place(
                &world,
                name,
                &tcp_from_cube,
                &self.hold.q,
                target,
                &support,
                &yaws,
                planned.pick.grasp_tilt_rad,
                task.release_height_m,
                planned.pick.carry_z_m,
                Some((planned.place.place_yaw_rad, planned.place.branch)),
            )
            .map_err(|e| self.plan_failed(e, name));
        self.planner.searches_left.set(0);
        place
    }

    fn place_yaws(
        &self,
        task: &Task,
        planned: &Planned,
        seen: &BTreeMap<String, Isometry3<f64>>,
        tcp_from_cube: &Isometry3<f64>,
        target: Vector3<f64>,
    ) -> (BodyRef, Vec<f64>) {
        let support = target_support(task);
        let support_yaw = support_yaw(task, seen);
        let mut pick = planned.pick.clone();
        pick.tcp_from_cube = *tcp_from_cube;
        let start = seen
            .get(&task.cube)
            .copied()
            .unwrap_or_else(Isometry3::identity);
        let mut yaws = vec![planned.place.place_yaw_rad];
        yaws.extend(self.planner.place_yaws(&pick, &start, target, support_yaw));
        (support, yaws)
    }

    /// The final descent: from above the target to the release, with the target and the
    /// cube in the hand measured again, checked for collisions.
    pub(super) fn final_place(&mut self, task: &Task) -> Result<CartesianMove, Stop> {
        let name = task.cube.as_str();
        let in_hand = self.observe(name)?;
        let world_from_tcp_now = self.world_from_tcp(&self.plant.arm_q());
        let tcp_from_cube = world_from_tcp_now.inverse() * in_hand;
        let mut seen = self.observed_poses()?;
        seen.insert(name.to_string(), in_hand);
        let target = place_target(self.scene, task, &seen);
        let release = target + Vector3::new(0.0, 0.0, PLACE_GAP_M + task.release_height_m);
        let rotation = self.world_from_tcp(&self.hold.q).rotation;
        let position = release - rotation * tcp_from_cube.translation.vector;
        let goal = Isometry3::from_parts(position.into(), rotation);
        let line = CartesianMove::plan(
            self.planner.model,
            self.hold.q,
            self.planner.world_from_base.inverse() * goal,
            self.scene.motion.cartesian_speed_m_s,
            CARTESIAN_ACCEL_M_S2,
        )
        .map_err(|e| {
            let kind = match e {
                control::PlanError::Unreachable { .. } => FailureKind::IkUnreachable,
                _ => FailureKind::SingularPath,
            };
            self.fail(kind, Some(name), format!("the place descent: {e}"))
        })?;
        let mut world = World::new(self.scene, &seen, self.planner.uncertainty_m);
        world.remove_cube(name);
        let mut allowed = Allowed::default();
        allowed.carried.insert(target_support(task));
        if let Some(table) = base_table(self.scene) {
            allowed.shoulder.insert(BodyRef::Table(table));
        }
        let carried = Carried {
            name: name.to_string(),
            tcp_from_cube,
            solid: Solid::new(&cube_shape(self.cube_size(name))),
        };
        if let Some(robot) = self.planner.closed.get(name).or(self.planner.open.as_ref()) {
            let checker = Checker {
                model: self.planner.model,
                world_from_base: self.planner.world_from_base,
                world: &world,
            };
            checker
                .check(
                    line.samples_q(),
                    robot,
                    Some(&carried),
                    &allowed,
                    self.scene.motion.approach_clearance_m,
                )
                .map_err(|b| {
                    self.fail(
                        FailureKind::NoPath,
                        Some(name),
                        format!("the place descent: {b}"),
                    )
                })?;
        }
        Ok(line)
    }
}
