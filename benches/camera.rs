//! Benchmarks of the camera: one 320 x 240 capture of `scenes/camera.toml` (the arm at home,
//! three cubes in view), rendered by ray casting on one core and on rayon's pool, and the
//! perception's pass over it (segmentation and the cube fits).
//!
//! `cargo bench --bench camera`; the goal is under 10 ms per capture on one core.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use sim::Cell;

fn bench_camera(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/camera.toml");
    let scene = scene::Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    let cell = Cell::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let one_core = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    c.bench_function("capture_320x240_one_core", |b| {
        b.iter(|| one_core.install(|| black_box(cell.capture(&scene, "top", 7))))
    });
    c.bench_function("capture_320x240_rayon", |b| {
        b.iter(|| black_box(cell.capture(&scene, "top", 7)))
    });
    let capture = cell
        .capture(&scene, "top", 7)
        .unwrap_or_else(|| panic!("a camera"));
    let classes = runner::classes_of(&scene);
    let background = sim::camera::palette_of(&scene).background();
    c.bench_function("detect_320x240", |b| {
        b.iter(|| black_box(vision::detect(&capture, &classes, &background)))
    });
}

criterion_group!(benches, bench_camera);
criterion_main!(benches);
