//! The seeded perturbation of the cubes' start poses (`[perturb]`).

use scene::{Scene, ValidScene};

use crate::MissionError;

/// How many perturbations [`perturbed`] draws, at most, looking for a valid layout.
pub const MAX_PERTURB_DRAWS: usize = 100;

/// The scene with its cubes' start poses perturbed by `[perturb]` (uniform in
/// `±position_m` in x and y and `±yaw_rad` about z), drawn from `seed`. With no perturbation
/// configured the scene is returned unchanged, whatever the seed.
///
/// A draw that leaves the layout invalid (two cubes overlapping, a cube over no table or cut
/// into another table: what [`Scene::validated`] checks) is discarded and the next numbers of
/// the same seeded stream are drawn, up to [`MAX_PERTURB_DRAWS`] times: the start poses are
/// uniform over the valid layouts, and the same seed always gives the same scene, validated.
/// If no draw is valid (a perturbation too large for the cell) the error is
/// [`MissionError::InvalidScene`] with the last draw's problems.
pub fn perturbed(scene: &ValidScene, seed: u64) -> Result<ValidScene, MissionError> {
    let p = &scene.perturb;
    if p.position_m == 0.0 && p.yaw_rad == 0.0 {
        return Ok(scene.clone());
    }
    let mut rng = control::SplitMix64::new(seed ^ 0x05ee_d0fc_0be5);
    let mut problems = Vec::new();
    for draw in 1..=MAX_PERTURB_DRAWS {
        let mut out = Scene::clone(scene);
        for cube in out.cubes.values_mut() {
            let mut uniform = |half: f64| half * (2.0 * rng.next_f64() - 1.0);
            cube.position_m[0] += uniform(p.position_m);
            cube.position_m[1] += uniform(p.position_m);
            cube.yaw_rad += uniform(p.yaw_rad);
        }
        match out.validated() {
            Ok(valid) => {
                if draw > 1 {
                    tracing::debug!(seed, draw, "perturbation re-drawn: earlier layouts invalid");
                }
                return Ok(valid);
            }
            Err(e) => problems = e.lines(),
        }
    }
    Err(MissionError::InvalidScene {
        why: format!(
            "no valid start in {MAX_PERTURB_DRAWS} draws of [perturb] \
             (position_m = {}, yaw_rad = {})",
            p.position_m, p.yaw_rad
        ),
        problems,
    })
}
