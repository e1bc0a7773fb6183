//! `tables.NAME.friction` is honoured: a cube on a table slides or stays by the smaller of
//! the cube's and the table's coefficient (`crates/sim/src/cell/friction.rs`, `docs/scene.md`).
//!
//! The tables are flat, so the slope is made by tilting gravity: at `tan(theta) = 0.3` a cube
//! stays where the pair's friction is above 0.3 and slides with `g (sin - mu cos)` where it is
//! below. Only the cubes on the front table move; the arm holds its home pose above them.

use std::path::Path;

use scene::Scene;
use sim::Cell;

/// Gravity tilted toward +y by `atan(0.3)`: the cubes on the front table have 0.175 m of top
/// ahead of them.
const TILTED_GRAVITY: &str = "physics.gravity_m_s2=[0.0, 2.8183, -9.3960]";
/// How long the cubes are left on the slope, s.
const SLOPE_S: f64 = 0.5;

/// How far each of red, blue and green moved along the slope in [`SLOPE_S`], m.
fn slide(sets: &[&str]) -> Vec<(String, f64)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml");
    let mut all = vec![TILTED_GRAVITY.to_string()];
    all.extend(sets.iter().map(|s| s.to_string()));
    let scene = Scene::load(&path, &all).expect("the scene loads");
    let mut cell = Cell::new(&scene).expect("the cell builds");
    let names = ["red", "blue", "green"];
    let start: Vec<f64> = names
        .iter()
        .map(|n| cell.cube_pose(n).expect("cube").translation.y)
        .collect();
    let steps = (SLOPE_S / cell.dt_s()).round() as usize;
    for _ in 0..steps {
        cell.step().expect("a stable step");
    }
    names
        .iter()
        .zip(start)
        .map(|(n, y0)| {
            let y = cell.cube_pose(n).expect("cube").translation.y;
            (n.to_string(), y - y0)
        })
        .collect()
}

/// The friction coefficient a slide of `d` m in [`SLOPE_S`] from rest implies:
/// `d = g (sin - mu cos) t^2 / 2`.
fn effective_mu(d: f64) -> f64 {
    let theta = 0.3f64.atan();
    let a = 2.0 * d / (SLOPE_S * SLOPE_S);
    (9.81 * theta.sin() - a) / (9.81 * theta.cos())
}

/// rapier's sliding friction falls short of the coefficient it is given: on this slope the
/// cubes slide as if with 0.935 of it (0.093 for 0.1, 0.187 for 0.2, 0.234 for 0.25, and a
/// 0.31 table lets them creep 12 mm in 0.5 s; 0 is exact). A slide within this fraction
/// below the pair's coefficient, and never above it, is that coefficient.
const SOLVER_SHORTFALL: f64 = 0.1;

/// Asserts that `name` slid as if on friction `mu`.
fn slid_on(slid: &[(String, f64)], name: &str, mu: f64) {
    let d = moved(slid, name);
    let eff = effective_mu(d);
    assert!(
        eff <= mu * 1.02 && eff >= mu * (1.0 - SOLVER_SHORTFALL),
        "{name} slid {d} m: as if on friction {eff}, not {mu}"
    );
}

fn moved(slid: &[(String, f64)], name: &str) -> f64 {
    slid.iter().find(|(n, _)| n == name).expect("cube").1
}

#[test]
fn a_slipperier_table_lets_its_cubes_slide_where_the_default_holds_them() {
    // Default: cube 0.5, table 0.5, above the slope's 0.3: nothing moves.
    let held = slide(&[]);
    for (name, d) in &held {
        assert!(d.abs() < 1e-3, "{name} moved {d} m at friction 0.5");
    }
    // A waxed front table, 0.2: every cube on it slides as Coulomb says, even red with its
    // own friction raised to 0.9 (the smaller coefficient decides; before the table's key was
    // honoured red kept its 0.9 and stayed).
    let waxed = slide(&["tables.front.friction=0.2", "cubes.red.friction=0.9"]);
    for name in ["red", "blue", "green"] {
        slid_on(&waxed, name, 0.2);
    }
}

#[test]
fn a_slipperier_cube_slides_on_a_grippy_table() {
    // The rule is symmetric: a 0.2 cube on a 0.9 table slides like a 0.9 cube on a 0.2 one,
    // and its neighbours (0.5 on 0.9) stay.
    let slid = slide(&["tables.front.friction=0.9", "cubes.blue.friction=0.2"]);
    slid_on(&slid, "blue", 0.2);
    for name in ["red", "green"] {
        let d = moved(&slid, name);
        assert!(d.abs() < 1e-3, "{name} moved {d} m at friction 0.5 on 0.9");
    }
}
