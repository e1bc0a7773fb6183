//! One capture of `scenes/camera.toml` at its start (the arm at home), written as PNGs with
//! the perception's segmentation beside it, and what the perception finds against the truth:
//! `cargo run --release -p sim --example capture -- OUT_DIR [SETS...]`.
//! (docs/vision.png is OUT_DIR/capture_and_segments.png.)

use std::path::{Path, PathBuf};
use std::time::Instant;

use scene::Scene;
use sim::Cell;
use vision::Frame;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().cloned().unwrap_or_else(|| "capture".into()));
    let sets: Vec<String> = args.iter().skip(1).cloned().collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/camera.toml");
    let scene = Scene::load(&path, &sets)?;
    let camera = scene.perception.camera.clone();
    let cell = Cell::new(&scene)?;
    let t = Instant::now();
    // CAPTURES=N times the capture over N runs (default 20).
    let n: u64 = std::env::var("CAPTURES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    let mut capture = None;
    for k in 0..n {
        capture = cell.capture(&scene, &camera, k);
    }
    let capture = capture.ok_or("no camera")?;
    println!(
        "{:.2} ms per capture",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("rgb.png"), capture.frame.rgb_png()?)?;
    std::fs::write(out.join("depth.png"), capture.frame.depth_png()?)?;
    // One class per cube, named as the cube (the runner's classes_of names them by colour).
    let classes: Vec<vision::ColorClass> = scene
        .cubes
        .iter()
        .map(|(name, c)| vision::ColorClass {
            name: name.clone(),
            rgb: c.color_rgb,
        })
        .collect();
    let palette = sim::camera::palette_of(&scene);
    let found = vision::detect(&capture, &classes, &palette.background());
    // The capture and its segmentation side by side, a 4-pixel white gap between.
    let (w, h) = (capture.frame.width_px, capture.frame.height_px);
    let mut both = Frame::empty(2 * w + 4, h);
    let labels = vision::segment::labels_rgb(&found.labels, &classes);
    for j in 0..h {
        for i in 0..2 * w + 4 {
            let k = both.index(i, j);
            both.rgb[k] = if i < w {
                capture.frame.rgb[capture.frame.index(i, j)]
            } else if i < w + 4 {
                [255, 255, 255]
            } else {
                labels[capture.frame.index(i - w - 4, j)]
            };
        }
    }
    std::fs::write(out.join("capture_and_segments.png"), both.rgb_png()?)?;
    for d in &found.found {
        let name = &d.class;
        let truth = cell.cube_pose(name).ok_or("no cube")?;
        let e = (d.world_from_cube.translation.vector - truth.translation.vector) * 1e3;
        println!(
            "{name}: error [{:.2}, {:.2}, {:.2}] mm, size {:.2} mm, {} px ({} on the top, {} edge samples)",
            e.x,
            e.y,
            e.z,
            d.size_m * 1e3,
            d.pixels,
            d.fit.top_pixels,
            d.fit.edge_samples
        );
    }
    for r in &found.rejected {
        println!("rejected {}: {} ({} px)", r.class, r.why, r.pixels);
    }
    Ok(())
}
