//! The `perception` check: over the random scenes, a camera 1 m above the work tables finds
//! the cubes from its pixels alone with a median error of at most [`PERCEPTION_MM`] and
//! [`PERCEPTION_DEG`], and sees at least [`PERCEPTION_SEEN`] of them. Each scene's cell is
//! built at its start (the arm at home) and captured once at 320 x 240 by the camera
//! [`CAMERA_SETS`] adds ([`measure`]); the fits are judged against the truth apart
//! ([`judge`]).

use rayon::prelude::*;
use scene::ValidScene;

use crate::options::seeds_range;
use crate::{Check, Options, Status};

/// The median position error allowed, mm.
pub const PERCEPTION_MM: f64 = 1.0;
/// The median yaw error allowed (modulo a quarter turn), deg.
pub const PERCEPTION_DEG: f64 = 1.0;
/// The share of the cubes the camera must find.
pub const PERCEPTION_SEEN: f64 = 0.95;

/// The camera the check adds to the default cell: 1 m above the tables' tops, beyond the front
/// table (where the arm at home does not hide it), looking at it, as `scenes/camera.toml`.
pub const CAMERA_SETS: [&str; 3] = [
    "cameras.check.position_m=[0.0, 1.0, 1.7]",
    "cameras.check.look_at_m=[0.0, 0.5, 0.7]",
    "cameras.check.resolution_px=[320, 240]",
];

/// One cube as the camera found it: position and yaw error, or `None` when it was not found.
pub type CubeError = Option<(f64, f64)>;

/// One random scene's seed and its cubes' errors, or why it could not be made.
pub type Seen = (u64, Result<Vec<CubeError>, String>);

/// Captures each random scene of `options` in `cell` (the default cell with the camera of
/// [`CAMERA_SETS`]) once at its start and fits its cubes, in parallel, in seed order.
pub fn measure(options: &Options, cell: &ValidScene) -> Vec<Seen> {
    let spec = scene::random::RandomSpec::default();
    options
        .seeds()
        .into_par_iter()
        .map(|seed| {
            let seen = scene::random::generate(cell, &spec, seed)
                .map_err(|e| e.to_string())
                .and_then(|scene| errors(&scene, seed));
            (seed, seen)
        })
        .collect()
}

/// The errors of every cube of `scene` seen by the check's camera.
fn errors(scene: &ValidScene, seed: u64) -> Result<Vec<CubeError>, String> {
    let cell = sim::Cell::new(scene).map_err(|e| e.to_string())?;
    let capture = cell
        .capture(scene, "check", seed)
        .ok_or("the check's camera is missing")?;
    let classes = runner::classes_of(scene);
    let background = sim::camera::palette_of(scene).background();
    let found = vision::detect(&capture, &classes, &background);
    let yaw = |p: &nalgebra::Isometry3<f64>| {
        let x = p.rotation * nalgebra::Vector3::x();
        x.y.atan2(x.x)
    };
    let quarter = std::f64::consts::FRAC_PI_2;
    let mut out = Vec::new();
    for (name, cube) in &scene.cubes {
        let truth = cell.cube_pose(name).ok_or("a cube is missing")?;
        // The cube's class: the one nearest its colour (the random cubes' colours differ).
        let class = classes
            .iter()
            .min_by(|a, b| {
                distance(a.rgb, cube.color_rgb).total_cmp(&distance(b.rgb, cube.color_rgb))
            })
            .map(|c| c.name.clone());
        let hit = found
            .found
            .iter()
            .find(|d| Some(&d.class) == class.as_ref());
        out.push(hit.map(|d| {
            let mm = (d.world_from_cube.translation.vector - truth.translation.vector).norm() * 1e3;
            let dyaw = (yaw(&d.world_from_cube) - yaw(&truth) + quarter / 2.0).rem_euclid(quarter)
                - quarter / 2.0;
            (mm, dyaw.abs().to_degrees())
        }));
    }
    Ok(out)
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum()
}

/// The value at quantile `q` of `values` (sorted here), `NaN` for none.
fn quantile(values: &mut [f64], q: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => f64::NAN,
        n => values[((n - 1) as f64 * q).round() as usize],
    }
}

/// Judges the errors of the scenes of seeds `seeds`.
pub fn judge(seen: &[Seen], seeds: &std::ops::Range<u64>) -> Check {
    let bound = format!(
        "median at most {PERCEPTION_MM} mm and {PERCEPTION_DEG} deg, at least {} % of the cubes seen",
        PERCEPTION_SEEN * 100.0
    );
    let note = seeds_range(seeds);
    let errors: Vec<CubeError> = seen
        .iter()
        .filter_map(|(_, r)| r.as_ref().ok())
        .flatten()
        .copied()
        .collect();
    let failed: Vec<String> = seen
        .iter()
        .filter_map(|(seed, r)| r.as_ref().err().map(|e| format!("{seed}: {e}")))
        .collect();
    if errors.is_empty() || !failed.is_empty() {
        let why = failed.first().cloned().unwrap_or_else(|| "no cube".into());
        return Check::error("perception", format!("no figure ({note}; {why})"), bound);
    }
    let mut mm: Vec<f64> = errors.iter().flatten().map(|e| e.0).collect();
    let mut deg: Vec<f64> = errors.iter().flatten().map(|e| e.1).collect();
    let share = mm.len() as f64 / errors.len() as f64;
    let (mm50, deg50) = (quantile(&mut mm, 0.5), quantile(&mut deg, 0.5));
    let (mm90, deg90) = (quantile(&mut mm, 0.9), quantile(&mut deg, 0.9));
    let pass = mm50 <= PERCEPTION_MM && deg50 <= PERCEPTION_DEG && share >= PERCEPTION_SEEN;
    let ratio = if mm.is_empty() {
        f64::INFINITY
    } else {
        (mm50 / PERCEPTION_MM)
            .max(deg50 / PERCEPTION_DEG)
            .max((1.0 - share) / (1.0 - PERCEPTION_SEEN))
    };
    Check::new(
        "perception",
        Status::of(pass),
        format!(
            "median {mm50:.2} mm, {deg50:.2} deg (p90 {mm90:.2} mm, {deg90:.2} deg); {} of {} cubes seen ({note}, 320 x 240 px, 1 m above the tables)",
            mm.len(),
            errors.len()
        ),
        bound,
        ratio,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seen(errors: &[CubeError]) -> Vec<Seen> {
        vec![(10_000, Ok(errors.to_vec()))]
    }

    #[test]
    fn small_errors_pass_and_a_large_median_or_unseen_cubes_miss() {
        let seeds = 10_000..10_001;
        let good = [Some((0.2, 0.1)), Some((0.4, 0.3)), Some((3.0, 4.0))];
        let check = judge(&seen(&good), &seeds);
        assert_eq!(check.status, Status::Pass, "{check:?}");
        assert!(
            check.figure.contains("median 0.40 mm, 0.30 deg"),
            "{}",
            check.figure
        );
        let bad = [Some((1.2, 0.1)), Some((1.4, 0.3)), Some((0.3, 0.1))];
        assert_eq!(judge(&seen(&bad), &seeds).status, Status::Miss);
        let turned = [Some((0.2, 1.1)), Some((0.4, 1.3)), Some((0.3, 0.1))];
        assert_eq!(judge(&seen(&turned), &seeds).status, Status::Miss);
        let unseen = [Some((0.2, 0.1)), None, Some((0.3, 0.1))];
        let check = judge(&seen(&unseen), &seeds);
        assert_eq!(check.status, Status::Miss, "{check:?}");
        assert!(
            check.figure.contains("2 of 3 cubes seen"),
            "{}",
            check.figure
        );
    }

    #[test]
    fn no_cube_or_a_scene_that_could_not_be_made_cannot_pass() {
        let seeds = 10_000..10_001;
        assert_eq!(judge(&seen(&[]), &seeds).status, Status::Error);
        let broken = vec![(10_000, Err("no layout".to_string()))];
        assert_eq!(judge(&broken, &seeds).status, Status::Error);
    }
}
