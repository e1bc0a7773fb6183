//! Renders the default scene through a camera 1 m above the front table, writes the PNGs
//! and prints what the perception finds against the truth:
//! `cargo run --release -p sim --example capture -- OUT_DIR [SETS...]`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use scene::Scene;
use sim::Cell;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().cloned().unwrap_or_else(|| "capture".into()));
    let mut sets: Vec<String> = vec![
        "cameras.top.position_m=[0.0, 0.35, 1.7]".into(),
        "cameras.top.look_at_m=[0.0, 0.35, 0.7]".into(),
    ];
    sets.extend(args.iter().skip(1).cloned());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let scene = Scene::load(&path, &sets)?;
    let cell = Cell::new(&scene)?;
    let t = Instant::now();
    let n = 20;
    let mut capture = None;
    for k in 0..n {
        capture = cell.capture(&scene, "top", k);
    }
    let capture = capture.ok_or("no camera")?;
    println!("{:.2} ms per capture", t.elapsed().as_secs_f64() * 1e3 / n as f64);
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("rgb.png"), capture.frame.rgb_png()?)?;
    std::fs::write(out.join("depth.png"), capture.frame.depth_png()?)?;
    let classes: Vec<vision::ColorClass> = scene
        .cubes
        .iter()
        .map(|(name, c)| vision::ColorClass { name: name.clone(), rgb: c.color_rgb })
        .collect();
    let palette = sim::camera::palette_of(&scene);
    let found = vision::detect(&capture, &classes, &palette.background());
    for d in &found.found {
        let truth = sim::Cell::cube_pose(&cell, &d.class).ok_or("no cube")?;
        let e = (d.world_from_cube.translation.vector - truth.translation.vector) * 1e3;
        let yaw_true = truth.rotation.euler_angles().2;
        let yaw = d.world_from_cube.rotation.euler_angles().2;
        let q = std::f64::consts::FRAC_PI_2;
        let dy = ((yaw - yaw_true + q / 2.0).rem_euclid(q) - q / 2.0).to_degrees();
        println!(
            "{}: err [{:.2}, {:.2}, {:.2}] mm, yaw {:.2} deg, size {:.2} mm, {} px, {:?}",
            d.class, e.x, e.y, e.z, dy, d.size_m * 1e3, d.pixels, d.fit
        );
    }
    for r in &found.rejected {
        println!("rejected {}: {} ({} px)", r.class, r.why, r.pixels);
    }
    Ok(())
}
