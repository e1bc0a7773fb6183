//! The end-to-end suite: every test of the root package in one binary, so it is linked once
//! and its tests share one pool of threads (a long test overlaps the others instead of
//! running after them). One module per former file; `cargo test --release --test suite NAME`
//! runs the tests whose path contains NAME (e.g. `grasp::`).

mod common;

mod architecture;
mod bad_inputs;
mod bad_sweep_inputs;
mod camera;
mod cli;
mod determinism;
mod docs;
mod episode;
mod failure_kinds;
mod grasp;
mod grasp_order;
mod heavy_stack;
mod held_load;
mod inspection;
mod kin_cli;
mod missions;
mod other_arms;
mod physics_failures;
mod planning;
mod random_scenes;
mod replay_browser;
mod robustness;
mod self_collision;
mod slurm;
mod sweep;
mod table_friction;
mod vendor_rg2;
