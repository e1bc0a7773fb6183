//! The `seed_cell` preset is today's distribution, bit for bit: a hash of the scenes that
//! seeds 1..=50 give, computed on the generator before presets existed.

use std::path::Path;

use scene::Scene;
use scene::random::{RandomSpec, generate};

use super::{base, default_path};

/// FNV-1a, 64 bits: a hash with no dependency and the same value everywhere.
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The hash of every scene `spec` gives for seeds 1..=50, written without the checkout's
/// absolute paths (URDFs relative to `scenes/`, no source line).
pub fn hash_of_seeds(spec: &RandomSpec) -> u64 {
    let base = base();
    let folder = default_path()
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    (1..=50u64).fold(0xCBF2_9CE4_8422_2325, |h, seed| {
        let mut scene: Scene = generate(&base, spec, seed)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"))
            .into_scene();
        scene.source = None;
        let text = scene.to_toml_string_relative_to(&folder);
        // `physics.stack_pgs_iterations`, `free_solver_iterations`, `stack_solver_iterations`
        // and `gripper.drive_inertia_kg` came later, and every resolved scene writes them: the
        // generator's own output is what is pinned, so those lines are left out, and the
        // default of `internal_pgs_iterations` (2 since the UR10e's grips) is written as the 1
        // it was.
        let text: String = text
            .lines()
            .filter(|l| {
                !l.starts_with("stack_pgs_iterations")
                    && !l.starts_with("free_solver_iterations")
                    && !l.starts_with("drive_inertia_kg")
                    && !l.starts_with("stack_solver_iterations")
            })
            .map(|l| {
                if l == "internal_pgs_iterations = 2" {
                    "internal_pgs_iterations = 1"
                } else {
                    l
                }
            })
            .flat_map(|l| [l, "\n"])
            .collect();
        fnv1a(h, text.as_bytes())
    })
}

#[test]
fn the_seed_cell_preset_is_the_generator_before_presets() {
    // Computed on commit 3191347 (before presets) with `RandomSpec::default()`: 0x113df9a078962377.
    // Re-pinned when `[motion]` gained `plan_budget_s` and `plan_max_samples`, which every
    // resolved scene now writes: with those two lines left out the hash is still the old one.
    let hash = hash_of_seeds(&RandomSpec::default());
    assert_eq!(hash, PINNED, "{hash:#018x}");
}

const PINNED: u64 = 0x7191_f58a_20d1_a797;
