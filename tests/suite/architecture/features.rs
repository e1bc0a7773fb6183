//! The README's two commands share one build: `cargo run --release --bin mission` builds the
//! root package's normal dependencies, `cargo test --workspace --release` every member with its
//! dev-dependencies, and cargo reuses a dependency only when both resolve it with the same
//! features. A dev-dependency that turns on one more feature of a crate low in the graph
//! (serde's `alloc`, through criterion) rebuilds everything above it, rapier included: minutes
//! on 2 cores. The root package turns those features on itself (see its Cargo.toml); this
//! holds the two resolutions equal.

use std::collections::BTreeMap;
use std::process::Command;

/// Each package of `cargo tree`'s output (`name vX.Y.Z`, with its path for a workspace crate)
/// and the features it is built with. Build scripts' and proc macros' dependencies are left
/// out: cargo resolves those for the host apart from the target's (a test-only `syn` with
/// other features does not touch the `syn` that `serde_derive` is built with).
fn resolved(args: &[&str]) -> BTreeMap<String, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "tree",
            "--offline",
            "--locked",
            "--prefix",
            "none",
            "-f",
            "{p}|{f}",
        ])
        .args(args)
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    parse(&String::from_utf8_lossy(&out.stdout))
}

/// `name vX.Y.Z (path)|feature,feature` lines, `(*)` marks of repeats dropped.
fn parse(text: &str) -> BTreeMap<String, String> {
    text.lines()
        .filter_map(|l| {
            let (package, features) = l.split_once('|')?;
            let features = features.trim_end_matches(" (*)").trim();
            Some((package.trim().to_string(), features.to_string()))
        })
        .collect()
}

/// The packages both builds hold with different features.
fn drift(run: &BTreeMap<String, String>, test: &BTreeMap<String, String>) -> Vec<String> {
    run.iter()
        .filter_map(|(package, features)| {
            let other = test.get(package)?;
            (other != features).then(|| format!("{package}: run [{features}], test [{other}]"))
        })
        .collect()
}

#[test]
fn the_run_and_the_test_build_resolve_shared_dependencies_alike() {
    let run = resolved(&["-p", "ur5cell", "-e", "normal,no-proc-macro"]);
    let test = resolved(&["--workspace", "-e", "normal,dev,no-proc-macro"]);
    assert!(
        run.keys().any(|p| p.starts_with("rapier3d ")),
        "the run's tree holds rapier3d: {run:?}"
    );
    let drift = drift(&run, &test);
    assert!(
        drift.is_empty(),
        "the test build would rebuild these (and all above them): turn the features on in the \
         root package's [dependencies]: {drift:?}"
    );
}

#[test]
fn a_feature_only_the_tests_turn_on_is_drift() {
    let run = parse("serde v1.0.230|default,derive,std\nrapier3d v0.36.1|default (*)\n");
    let test = parse(
        "serde v1.0.230|alloc,default,derive,std\nrapier3d v0.36.1|default\nproptest v1.12.0|std\n",
    );
    assert_eq!(
        drift(&run, &test),
        ["serde v1.0.230: run [default,derive,std], test [alloc,default,derive,std]"]
    );
    assert!(drift(&test.clone(), &test).is_empty());
}
