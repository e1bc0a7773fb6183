//! The `body_order` check: one pick and place under six solver orders (0 to 3 sleeping
//! bystanders, the robot inserted first, the cubes inserted in reverse) puts the cube in the
//! same place in the hand within [`BODY_ORDER_M`]. [`measure`] runs the six, [`judge`] judges
//! their poses.

use rayon::prelude::*;
use runner::RunOptions;
use scene::ValidScene;
use sim::{BuildOrder, Cell};

use crate::options::load;
use crate::{Check, Options, QualityError, Status};

/// Body-order agreement, m.
pub const BODY_ORDER_M: f64 = 1e-4;

/// A cube's centre in the TCP frame at the grip and at the release, m.
pub type InHandPoses = ([f64; 3], [f64; 3]);

/// The in-hand poses of one pick and place run under six solver orders.
pub fn measure(options: &Options) -> Result<Vec<InHandPoses>, QualityError> {
    let variants = [
        (0, BuildOrder::default()),
        (1, BuildOrder::default()),
        (2, BuildOrder::default()),
        (3, BuildOrder::default()),
        (
            3,
            BuildOrder {
                robot_first: true,
                cubes_reversed: false,
            },
        ),
        (
            3,
            BuildOrder {
                robot_first: false,
                cubes_reversed: true,
            },
        ),
    ];
    variants
        .par_iter()
        .map(|(k, order)| {
            let scene = order_scene(options, *k)?;
            let mut cell = Cell::with_order(&scene, order).map_err(cellrun::RunError::from)?;
            let model = cellrun::controller_model(&scene, &cell)?;
            let report = runner::run_mission(
                &mut cell,
                &scene,
                &scene.missions[0],
                &model,
                &RunOptions::default(),
            )
            .map_err(|e| QualityError::Other(e.to_string()))?;
            let grasp = report
                .tasks
                .first()
                .and_then(|t| t.grasp.clone())
                .ok_or_else(|| QualityError::Other(format!("no grasp with {k} bystanders")))?;
            Ok((grasp.in_hand_at_grip_m, grasp.in_hand_at_release_m))
        })
        .collect()
}

/// The largest distance between any two of `poses` at the grip, or at the release, m.
pub fn spread(poses: &[InHandPoses]) -> f64 {
    let d = |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
    let mut worst: f64 = 0.0;
    for a in poses {
        for b in poses {
            worst = worst.max(d(a.0, b.0)).max(d(a.1, b.1));
        }
    }
    worst
}

/// Judges the poses of the runs under the six orders.
pub fn judge(poses: &[InHandPoses]) -> Check {
    let bound = format!("within {} mm", BODY_ORDER_M * 1e3);
    if poses.len() < 2 {
        return Check::error(
            "body_order",
            format!("{} runs to compare", poses.len()),
            bound,
        );
    }
    let worst = spread(poses);
    Check::new(
        "body_order",
        Status::of(worst <= BODY_ORDER_M),
        format!("in-hand poses differ by up to {:.3} mm", worst * 1e3),
        bound,
        worst / BODY_ORDER_M,
    )
}

/// The body-order scene: the red cube alone at the spot (-0.10, 0.50) on the front
/// table, moved to the left table, with `bystanders` cubes resting on the right table.
pub fn order_scene(options: &Options, bystanders: usize) -> Result<ValidScene, QualityError> {
    let mut sets = vec![
        "missions=[{ name = \"one\", tasks = [{ cube = \"red\", table = \"left\" }] }]".to_string(),
    ];
    let spots = [[0.45, -0.1], [0.55, 0.0], [0.45, 0.1]];
    for (i, [x, y]) in spots.iter().take(bystanders).enumerate() {
        sets.push(format!("cubes.s{i}.position_m=[{x}, {y}, 0.725]"));
    }
    let mut scene = load(options, "default.toml", &sets)?.into_scene();
    scene
        .cubes
        .retain(|name, _| name == "red" || name.starts_with('s'));
    if let Some(red) = scene.cubes.get_mut("red") {
        red.position_m = [-0.10, 0.50, 0.725];
    }
    Ok(scene.validated()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_order_that_moves_the_cube_in_the_hand_misses() {
        let same = ([0.0, 0.0, 0.001], [0.0, 0.0, 0.0012]);
        let close = ([0.0, 0.00005, 0.001], [0.0, 0.0, 0.0012]);
        assert_eq!(judge(&[same, same, close]).status, Status::Pass);
        let moved = ([0.0, 0.0, 0.001], [0.0, 0.0003, 0.0012]);
        let check = judge(&[same, moved, close]);
        assert_eq!(check.status, Status::Miss, "{check:?}");
        assert!((check.ratio - 3.0).abs() < 1e-9, "{check:?}");
        assert_eq!(judge(&[same]).status, Status::Error);
    }
}
