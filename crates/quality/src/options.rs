//! What the suite runs ([`Options`]) and how it loads the scenes of `scenes/` with the
//! suite's overrides. It knows nothing of the checks' bounds.

use std::path::{Path, PathBuf};

use scene::{Scene, ValidScene};

use crate::QualityError;

/// The first random seed the suite judges by default. The physics defaults (dt, substeps)
/// and the pad friction anchors' thresholds were tuned on seeds 0-199 (the quick suite's,
/// before this) and random scene 101 among them; a suite that judges the seeds it was tuned
/// on measures the tuning, not the setting. Nobody tuned on seeds from 10,000 up.
pub const FIRST_SEED: u64 = 10_000;

/// The random seeds the physics defaults and the anchor thresholds were tuned on: `0..200`.
pub const TUNED_SEEDS: std::ops::Range<u64> = 0..200;

/// What the suite runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// The repository root (where `scenes/` is).
    pub root: PathBuf,
    /// Overrides applied to every scene (`physics.dt_s=...`).
    pub sets: Vec<String>,
    /// Random scenes in the `random` and `in_hand` checks.
    pub random_scenes: u64,
    /// The first seed of those scenes: they are seeds `first_seed..first_seed + random_scenes`
    /// ([`FIRST_SEED`] by default).
    pub first_seed: u64,
    /// Cube masses of the threshold grid, kg.
    pub masses_kg: Vec<f64>,
    /// Pad frictions of the threshold grid.
    pub frictions: Vec<f64>,
    /// Worker threads.
    pub jobs: usize,
    /// The program the `determinism` check runs the default scene again with, in a second
    /// process, as a user's rerun is: it is given [`crate::determinism::RERUN_FLAG`], `--root`
    /// and the overrides, and prints the report (the `quality` binary sets its own path).
    /// `None`: the check cannot judge, and says so.
    pub rerun: Option<PathBuf>,
}

impl Options {
    /// The quick form: 200 random scenes, a 2 x 2 threshold grid (0.1 and 1 kg, pad friction
    /// 0.3 and 1.2).
    pub fn quick(root: PathBuf) -> Options {
        Options {
            root,
            sets: Vec::new(),
            random_scenes: 200,
            first_seed: FIRST_SEED,
            masses_kg: vec![0.1, 1.0],
            frictions: vec![0.3, 1.2],
            jobs: 2,
            rerun: None,
        }
    }

    /// The full form: 1000 random scenes, a 4 x 3 grid (0.05, 0.3, 1 and 2 kg; pad friction
    /// 0.3, 0.8 and 1.2).
    pub fn full(root: PathBuf) -> Options {
        Options {
            random_scenes: 1000,
            masses_kg: vec![0.05, 0.3, 1.0, 2.0],
            frictions: vec![0.3, 0.8, 1.2],
            ..Options::quick(root)
        }
    }

    /// The random seeds the suite judges.
    pub fn seeds(&self) -> std::ops::Range<u64> {
        self.first_seed..self.first_seed.saturating_add(self.random_scenes)
    }
}

/// `scenes/FILE` under the root, with the suite's overrides and then `extra`.
pub(crate) fn load(
    options: &Options,
    file: &str,
    extra: &[String],
) -> Result<ValidScene, QualityError> {
    let mut sets = options.sets.clone();
    sets.extend(extra.iter().cloned());
    Ok(Scene::load(&options.root.join("scenes").join(file), &sets)?)
}

/// The repository root this crate was built in (for `scenes/`): two folders above
/// `crates/quality`.
pub fn default_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .nth(2)
        .unwrap_or(manifest)
        .to_path_buf()
}

/// `seeds A-B` for the range `seeds`, or `no seeds`.
pub fn seeds_range(seeds: &std::ops::Range<u64>) -> String {
    match seeds.end.checked_sub(1) {
        Some(last) if last >= seeds.start => format!("seeds {}-{last}", seeds.start),
        _ => "no seeds".to_string(),
    }
}

/// What the suite says of the seeds it judged: their range, and whether any was tuned on.
pub fn seeds_note(seeds: &std::ops::Range<u64>) -> String {
    let tuned = seeds.start < TUNED_SEEDS.end && TUNED_SEEDS.start < seeds.end;
    format!(
        "{}, {}: the physics defaults and the anchor thresholds were tuned on seeds {}-{}",
        seeds_range(seeds),
        if tuned {
            "SOME OF THEM TUNED ON"
        } else {
            "none of them tuned on"
        },
        TUNED_SEEDS.start,
        TUNED_SEEDS.end - 1
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_note_says_whether_the_seeds_were_tuned_on() {
        let untuned = seeds_note(&(10_000..10_200));
        assert!(untuned.starts_with("seeds 10000-10199, none"), "{untuned}");
        let tuned = seeds_note(&(150..350));
        assert!(tuned.contains("SOME OF THEM TUNED ON"), "{tuned}");
        assert!(seeds_note(&(200..201)).contains("none"));
        assert!(seeds_note(&(5..5)).starts_with("no seeds"));
    }

    #[test]
    fn the_default_first_seed_is_past_the_tuned_ones() {
        let quick = Options::quick(PathBuf::new());
        assert_eq!(quick.first_seed, FIRST_SEED);
        assert!(quick.seeds().start >= TUNED_SEEDS.end);
        assert_eq!(quick.seeds(), 10_000..10_200);
    }
}
