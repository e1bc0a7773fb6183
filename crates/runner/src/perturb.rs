//! The seeded perturbation of the cubes' start poses (`[perturb]`).

use scene::Scene;

/// How many perturbations [`perturbed`] draws, at most, looking for a valid layout.
pub const MAX_PERTURB_DRAWS: usize = 100;

/// The scene with its cubes' start poses perturbed by `[perturb]` (uniform in
/// `±position_m` in x and y and `±yaw_rad` about z), drawn from `seed`. With no perturbation
/// configured the scene is returned unchanged, whatever the seed.
///
/// A draw that leaves the layout invalid (two cubes overlapping, a cube over no table or cut
/// into another table: what [`Scene::validate`] checks) is discarded and the next numbers of
/// the same seeded stream are drawn, up to [`MAX_PERTURB_DRAWS`] times: the start poses are
/// uniform over the valid layouts, and the same seed always gives the same scene. If no draw
/// is valid (a perturbation too large for the cell) the last one is returned, and
/// [`crate::run_mission`] refuses to run it with [`crate::MissionError::InvalidScene`].
pub fn perturbed(scene: &Scene, seed: u64) -> Scene {
    let p = &scene.perturb;
    if p.position_m == 0.0 && p.yaw_rad == 0.0 {
        return scene.clone();
    }
    let mut rng = control::SplitMix64::new(seed ^ 0x05ee_d0fc_0be5);
    let mut out = scene.clone();
    for draw in 1..=MAX_PERTURB_DRAWS {
        out = scene.clone();
        for cube in out.cubes.values_mut() {
            let mut uniform = |half: f64| half * (2.0 * rng.next_f64() - 1.0);
            cube.position_m[0] += uniform(p.position_m);
            cube.position_m[1] += uniform(p.position_m);
            cube.yaw_rad += uniform(p.yaw_rad);
        }
        if out.validate().is_ok() {
            if draw > 1 {
                tracing::debug!(seed, draw, "perturbation re-drawn: earlier layouts invalid");
            }
            return out;
        }
    }
    out
}
