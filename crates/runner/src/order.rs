//! Task order: the mission's list is kept wherever it works, and a task waits only for a
//! reason the cell shows.
//!
//! A task waits for a later one when its target is occupied by a cube that the later task
//! moves, or when a cube that the later task moves stands on the cube it is to pick. Each
//! step takes the first remaining task of the list; if it waits, the task it waits for goes
//! first (and if that one waits too, the one it waits for, and so on). When the chain of
//! waits comes back to a task in it, no order works and the mission is refused before
//! anything moves, naming the cycle. A task that waits for a cube no remaining task moves is not
//! held back (its planning says why it cannot be done).
//!
//! Plain geometry on the scene and the cubes' poses (where they are, or will be after the
//! tasks before): it knows nothing of plans or plants.

use std::collections::BTreeMap;

use control::BodyRef;
use nalgebra::Isometry3;
use scene::{Scene, Task};

use crate::support::{cube_size, place_target, support_of, target_support};

/// Cubes closer than this to only touching (a face on a face) do not overlap, m.
const TOUCH_M: f64 = 1e-3;

/// Why task `task` cannot go yet: `cube`, which task `until` moves, is in the way.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Wait {
    /// The waiting task (index into the mission's tasks).
    pub task: usize,
    /// The task it waits for (index).
    pub until: usize,
    /// The cube in the way.
    pub cube: String,
    /// `occupies its target` or `stands on its cube`.
    pub why: &'static str,
}

/// What task `i` of `tasks` waits for, with the cubes at `cubes`, among the `remaining`
/// tasks (indices, in the list's order); `None` if it can go.
pub(crate) fn wait_of(
    scene: &Scene,
    tasks: &[Task],
    i: usize,
    remaining: &[usize],
    cubes: &BTreeMap<String, Isometry3<f64>>,
) -> Option<Wait> {
    let task = &tasks[i];
    let mover = |cube: &str| -> Option<usize> {
        remaining
            .iter()
            .copied()
            .find(|&j| j != i && tasks[j].cube == cube)
    };
    for name in cubes.keys() {
        if name == &task.cube {
            continue;
        }
        if support_of(scene, cubes, name) == BodyRef::Cube(task.cube.clone())
            && let Some(until) = mover(name)
        {
            return Some(Wait {
                task: i,
                until,
                cube: name.clone(),
                why: "stands on its cube",
            });
        }
    }
    let target = place_target(scene, task, cubes);
    let size = cube_size(scene, &task.cube);
    let support = target_support(task);
    for (name, pose) in cubes {
        // The cube it is to stand on holds the target up; it does not occupy it.
        if name == &task.cube || support == BodyRef::Cube(name.clone()) {
            continue;
        }
        let s = cube_size(scene, name);
        let p = pose.translation.vector;
        // Footprints that may meet at some yaw, and heights that overlap.
        let reach = (size + s) / 2.0 * std::f64::consts::SQRT_2;
        let horizontal = (p.xy() - target.xy()).norm();
        let vertical = (p.z - target.z).abs();
        if horizontal < reach
            && vertical < (size + s) / 2.0 - TOUCH_M
            && let Some(until) = mover(name)
        {
            return Some(Wait {
                task: i,
                until,
                cube: name.clone(),
                why: "occupies its target",
            });
        }
    }
    None
}

/// The next task to do among `remaining` (in the list's order): the first, unless it waits;
/// then the task it waits for, unless that one waits too, and so on: the list's order is
/// kept but for the tasks pulled forward. The cycle of waits when the chain comes back.
pub(crate) fn next_task(
    scene: &Scene,
    tasks: &[Task],
    remaining: &[usize],
    cubes: &BTreeMap<String, Isometry3<f64>>,
) -> Result<usize, Vec<Wait>> {
    let mut chain: Vec<Wait> = Vec::new();
    let mut at = remaining[0];
    loop {
        let Some(wait) = wait_of(scene, tasks, at, remaining, cubes) else {
            return Ok(at);
        };
        let until = wait.until;
        chain.push(wait);
        if let Some(from) = chain.iter().position(|w| w.task == until) {
            return Err(chain.split_off(from));
        }
        at = until;
    }
}

/// The cycle as one line: `task 2 (red) waits for task 3 (blue): blue occupies its target;
/// task 3 (blue) waits for task 2 (red): red stands on its cube`.
pub(crate) fn describe_cycle(tasks: &[Task], cycle: &[Wait]) -> String {
    let parts: Vec<String> = cycle
        .iter()
        .map(|w| {
            format!(
                "task {} ({}) waits for task {} ({}): {} {}",
                w.task + 1,
                tasks[w.task].cube,
                w.until + 1,
                tasks[w.until].cube,
                w.cube,
                w.why
            )
        })
        .collect();
    format!("no task order works: {}", parts.join("; "))
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    /// The default scene (red, blue, green in a row on the front table) with `missions`.
    fn scene(missions: &str) -> scene::ValidScene {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
        scene::Scene::load(&path, &[format!("missions={missions}")]).expect("the scene loads")
    }

    fn cubes(scene: &Scene) -> BTreeMap<String, Isometry3<f64>> {
        scene
            .cubes
            .iter()
            .map(|(n, c)| {
                (
                    n.clone(),
                    Isometry3::translation(c.position_m[0], c.position_m[1], c.position_m[2]),
                )
            })
            .collect()
    }

    /// The whole order, each task's cube moved to its target (yaw 0) as it is done.
    fn order(scene: &Scene) -> Result<Vec<usize>, Vec<Wait>> {
        let tasks = &scene.missions[0].tasks;
        let mut at = cubes(scene);
        let mut remaining: Vec<usize> = (0..tasks.len()).collect();
        let mut out = Vec::new();
        while !remaining.is_empty() {
            let i = next_task(scene, tasks, &remaining, &at)?;
            let target = place_target(scene, &tasks[i], &at);
            at.insert(
                tasks[i].cube.clone(),
                Isometry3::translation(target.x, target.y, target.z),
            );
            remaining.retain(|&j| j != i);
            out.push(i + 1);
        }
        Ok(out)
    }

    #[test]
    fn the_lists_order_is_kept_where_it_works() {
        let s = scene(
            "[{ name = \"m\", tasks = [{ cube = \"red\", table = \"left\" }, { cube = \"blue\", on = \"red\" }, { cube = \"green\", on = \"blue\" }] }]",
        );
        assert_eq!(order(&s), Ok(vec![1, 2, 3]));
    }

    #[test]
    fn a_task_whose_target_a_later_task_clears_waits_for_it() {
        // Red goes where blue stands; blue leaves in task 3: 3 is pulled forward.
        let s = scene(
            "[{ name = \"m\", tasks = [{ cube = \"red\", table = \"front\", at_m = [0.0, 0.0] }, { cube = \"green\", table = \"right\" }, { cube = \"blue\", table = \"left\" }] }]",
        );
        assert_eq!(order(&s), Ok(vec![3, 1, 2]));
    }

    #[test]
    fn a_cube_under_another_waits_for_the_task_that_takes_the_top_one_off() {
        let s = scene(
            "[{ name = \"m\", tasks = [{ cube = \"green\", on = \"red\" }, { cube = \"red\", table = \"left\" }, { cube = \"green\", table = \"right\" }] }]",
        );
        assert_eq!(order(&s), Ok(vec![1, 3, 2]));
    }

    #[test]
    fn two_tasks_that_wait_for_each_other_are_a_cycle_named_whole() {
        let s = scene(
            "[{ name = \"m\", tasks = [{ cube = \"red\", table = \"front\", at_m = [0.0, 0.0] }, { cube = \"blue\", table = \"front\", at_m = [-0.1, 0.0] }] }]",
        );
        let cycle = order(&s).expect_err("no order");
        assert_eq!(cycle.len(), 2);
        let line = describe_cycle(&s.missions[0].tasks, &cycle);
        assert_eq!(
            line,
            "no task order works: task 1 (red) waits for task 2 (blue): blue occupies its target; \
             task 2 (blue) waits for task 1 (red): red occupies its target"
        );
    }

    #[test]
    fn a_cube_no_task_moves_does_not_hold_a_task_back() {
        // Blue stays where red is to go: planning, not the order, must say no.
        let s = scene(
            "[{ name = \"m\", tasks = [{ cube = \"red\", table = \"front\", at_m = [0.0, 0.0] }] }]",
        );
        assert_eq!(order(&s), Ok(vec![1]));
    }
}
