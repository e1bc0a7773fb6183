//! The perception's error over random cube placements on the right table of the default
//! scene, seen by a camera 1 m above it:
//! `cargo run --release -p sim --example perception_error -- N [SETS...]`.

use std::path::Path;

use scene::Scene;
use sim::Cell;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: u64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(20);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let mut pos = Vec::new();
    let mut yaw = Vec::new();
    let mut size = Vec::new();
    let mut missing = 0;
    let mut rng = 12345u64;
    let mut next = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    for seed in 0..n {
        let mut sets: Vec<String> = vec![
            "cameras.top.position_m=[0.5, 0.0, 1.7]".into(),
            "cameras.top.look_at_m=[0.5, 0.0, 0.7]".into(),
        ];
        for (k, name) in ["red", "green", "blue"].iter().enumerate() {
            let x = 0.5 + (next() - 0.5) * 0.06 + (k as f64 - 1.0) * 0.11;
            let y = (next() - 0.5) * 0.2;
            let a = next() * 1.6;
            sets.push(format!("cubes.{name}.position_m=[{x}, {y}, 0.725]"));
            sets.push(format!("cubes.{name}.yaw_rad={a}"));
        }
        sets.extend(args.iter().skip(1).cloned());
        let scene = Scene::load(&path, &sets)?;
        let cell = Cell::new(&scene)?;
        let capture = cell.capture(&scene, "top", seed).ok_or("no camera")?;
        if seed == 0 {
            std::fs::write("/tmp/cap/rand_rgb.png", capture.frame.rgb_png()?)?;
        }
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
        for name in scene.cubes.keys() {
            let Some(d) = found.found.iter().find(|d| &d.class == name) else {
                missing += 1;
                continue;
            };
            let truth = cell.cube_pose(name).ok_or("no cube")?;
            let e = d.world_from_cube.translation.vector - truth.translation.vector;
            let yaw_true = truth.rotation.euler_angles().2;
            let y = d.world_from_cube.rotation.euler_angles().2;
            let q = std::f64::consts::FRAC_PI_2;
            let dy = ((y - yaw_true + q / 2.0).rem_euclid(q) - q / 2.0).to_degrees();
            pos.push(e.norm() * 1e3);
            yaw.push(dy.abs());
            size.push((d.size_m - scene.cubes[name].size_m).abs() * 1e3);
        }
    }
    for (what, v) in [
        ("position mm", &mut pos),
        ("yaw deg", &mut yaw),
        ("size mm", &mut size),
    ] {
        v.sort_by(|a, b| a.total_cmp(b));
        let at = |q: f64| {
            v.get(((v.len() as f64 - 1.0) * q) as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        println!(
            "{what}: median {:.3}, p90 {:.3}, max {:.3}",
            at(0.5),
            at(0.9),
            at(1.0)
        );
    }
    println!("missing {missing} of {}", n * 3);
    Ok(())
}
