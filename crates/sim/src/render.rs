//! The camera's view of the cell: RGB and depth by casting one ray per pixel against the
//! colliders the physics uses (parry3d's exact ray casts on each collider's own shape).
//!
//! To keep a capture cheap, each collider's world bounding box is projected into the image
//! once per capture, and the image is cut into 16 x 16 pixel tiles each listing the colliders
//! whose projection overlaps it: a pixel's ray is cast only against its tile's list (a box
//! test first, then the shape). A collider with a corner behind the camera (the floor) is in
//! every tile. Rows are rendered in parallel on rayon; every pixel is a function of the view
//! and the cell alone (its depth noise of the capture's seed and its index), so the image does
//! not depend on the number of threads. Reads the cell; writes nothing.

use nalgebra::{Point3, Vector3};
use rapier3d::math::{Pose, Vector};
use rapier3d::parry::bounding_volume::Aabb;
use rapier3d::parry::query::{Ray, RayCast};
use rapier3d::parry::shape::Shape;
use rayon::prelude::*;
use vision::{Frame, Palette, View};

use crate::Cell;
use crate::convert::vector_from_na;

/// The side of a tile, pixels.
const TILE_PX: u32 = 16;

/// One collider as the camera sees it.
struct Target<'a> {
    shape: &'a dyn Shape,
    world_from_shape: Pose,
    aabb: Aabb,
    albedo_rgb: [f64; 3],
}

impl Cell {
    /// Renders `view`: each pixel's colour is its surface's albedo from `palette` (cubes by
    /// name, then tables, floor, robot and pads) shaded by [`vision::shade::shade`], its depth
    /// the z of the hit in the optical frame plus the view's Gaussian noise, 0 (and black)
    /// where the ray meets nothing within the depth range.
    pub fn render(&self, view: &View, palette: &Palette) -> Frame {
        let targets = self.targets(palette);
        let k = view.intrinsics;
        let tiles_x = k.width_px.div_ceil(TILE_PX);
        let tiles_y = k.height_px.div_ceil(TILE_PX);
        let mut tiles: Vec<Vec<usize>> = vec![Vec::new(); (tiles_x * tiles_y) as usize];
        for (t, target) in targets.iter().enumerate() {
            let Some([x0, y0, x1, y1]) = screen_rect(view, &target.aabb) else {
                continue;
            };
            for ty in y0 / TILE_PX..=(y1 / TILE_PX).min(tiles_y - 1) {
                for tx in x0 / TILE_PX..=(x1 / TILE_PX).min(tiles_x - 1) {
                    tiles[(ty * tiles_x + tx) as usize].push(t);
                }
            }
        }
        let eye = vector_from_na(&view.world_from_camera.translation.vector);
        // Nearest first, so that a near hit culls the farther boxes (the floor) in one test.
        let nearest: Vec<f32> = targets
            .iter()
            .map(|t| (t.aabb.mins.max(eye.min(t.aabb.maxs)) - eye).length())
            .collect();
        for tile in &mut tiles {
            tile.sort_by(|a, b| nearest[*a].total_cmp(&nearest[*b]));
        }
        let mut frame = Frame::empty(k.width_px, k.height_px);
        let width = k.width_px as usize;
        let focal_px = k.focal_px() as f32;
        let (cx, cy) = (k.width_px as f32 / 2.0, k.height_px as f32 / 2.0);
        let rotation = {
            let q = view.world_from_camera.rotation;
            rapier3d::math::Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32)
        };
        frame
            .rgb
            .par_chunks_mut(width)
            .zip(frame.depth_m.par_chunks_mut(width))
            .enumerate()
            .for_each(|(j, (rgb_row, depth_row))| {
                let j = j as u32;
                for i in 0..k.width_px {
                    let tile = &tiles[((j / TILE_PX) * tiles_x + i / TILE_PX) as usize];
                    let unit = Vector::new(
                        (i as f32 + 0.5 - cx) / focal_px,
                        (j as f32 + 0.5 - cy) / focal_px,
                        1.0,
                    )
                    .normalize();
                    let ray = Ray::new(eye, rotation * unit);
                    let Some((t, normal, albedo)) = cast(&targets, tile, &ray, view) else {
                        continue;
                    };
                    let depth = f64::from(t * unit.z);
                    let [near, far] = view.depth_range_m;
                    if depth < near || depth > far {
                        continue;
                    }
                    let index = u64::from(j) * u64::from(k.width_px) + u64::from(i);
                    let noisy = depth + view.depth_noise_m * vision::noise::gaussian(view.seed, index);
                    rgb_row[i as usize] = vision::shade::shade(albedo, normal);
                    depth_row[i as usize] = noisy.max(0.0) as f32;
                }
            });
        frame
    }

    /// Every collider with its world pose, bounding box and albedo.
    fn targets(&self, palette: &Palette) -> Vec<Target<'_>> {
        let world = self.world();
        let names = self.body_names();
        let pads = self.pad_colliders();
        let mut out = Vec::new();
        for (handle, collider) in world.colliders.iter() {
            let Some(body) = collider.parent().and_then(|p| world.bodies.get(p)) else {
                continue;
            };
            let body_pose = *body.position();
            let world_from_shape = match collider.position_wrt_parent() {
                Some(rel) => body_pose * *rel,
                None => body_pose,
            };
            let name = collider
                .parent()
                .and_then(|p| names.get(&p))
                .map_or("", String::as_str);
            let albedo_rgb = if let Some(cube) = name.strip_prefix("cube ") {
                palette
                    .cubes
                    .get(cube)
                    .copied()
                    .unwrap_or(crate::snapshot::UNKNOWN_CUBE_RGB)
            } else if name.starts_with("table ") {
                palette.table_rgb
            } else if name == "floor" {
                palette.floor_rgb
            } else if pads.contains(&handle) {
                palette.pad_rgb
            } else {
                palette.robot_rgb
            };
            out.push(Target {
                shape: collider.shape(),
                aabb: collider.shape().compute_aabb(&world_from_shape),
                world_from_shape,
                albedo_rgb,
            });
        }
        out
    }
}

/// The nearest hit of `ray` among the `tile`'s targets: time of impact, world normal, albedo.
fn cast(
    targets: &[Target<'_>],
    tile: &[usize],
    ray: &Ray,
    view: &View,
) -> Option<(f32, [f64; 3], [f64; 3])> {
    let mut best_t = (view.depth_range_m[1] * 2.0) as f32;
    let mut best = None;
    for &t in tile {
        let target = &targets[t];
        if target.aabb.cast_local_ray(ray, best_t, true).is_none_or(|entry| entry >= best_t) {
            continue;
        }
        let hit = if let Some(c) = target.shape.as_cylinder() {
            cast_cylinder(&target.world_from_shape, c.half_height, c.radius, ray)
        } else if let Some(c) = target.shape.as_cuboid() {
            cast_cuboid(&target.world_from_shape, c.half_extents, ray)
        } else {
            target
                .shape
                .cast_ray_and_get_normal(&target.world_from_shape, ray, best_t, true)
                .map(|hit| (hit.time_of_impact, hit.normal))
        };
        if let Some((t, n)) = hit.filter(|(t, _)| *t < best_t) {
            best_t = t;
            best = Some((
                t,
                [f64::from(n.x), f64::from(n.y), f64::from(n.z)],
                target.albedo_rgb,
            ));
        }
    }
    best
}

/// A ray from outside against a solid box (parry's cuboid of `half_extents`) at
/// `world_from_shape`, by the slab test in its frame: the time of impact and the world normal
/// of the face it enters.
fn cast_cuboid(world_from_shape: &Pose, half_extents: Vector, ray: &Ray) -> Option<(f32, Vector)> {
    let o = world_from_shape.inverse_transform_point(ray.origin);
    let d = world_from_shape.rotation.inverse() * ray.dir;
    let (mut t_in, mut t_out, mut axis) = (0.0f32, f32::INFINITY, usize::MAX);
    for i in 0..3 {
        let (oi, di, hi) = (o[i], d[i], half_extents[i]);
        if di.abs() < 1e-12 {
            if oi.abs() > hi {
                return None;
            }
            continue;
        }
        let (a, b) = ((-hi - oi) / di, (hi - oi) / di);
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        if near > t_in {
            t_in = near;
            axis = i;
        }
        t_out = t_out.min(far);
        if t_in > t_out {
            return None;
        }
    }
    if axis == usize::MAX {
        return None; // the camera is inside the box
    }
    let mut n = Vector::ZERO;
    n[axis] = -d[axis].signum();
    Some((t_in, world_from_shape.rotation * n))
}

/// A ray from outside against a solid cylinder (parry's: axis y, `half_height`, `radius`) at
/// `world_from_shape`, in closed form (parry casts rays on cylinders by GJK, about ten times
/// slower): the time of impact and the world normal.
fn cast_cylinder(
    world_from_shape: &Pose,
    half_height: f32,
    radius: f32,
    ray: &Ray,
) -> Option<(f32, Vector)> {
    let o = world_from_shape.inverse_transform_point(ray.origin);
    let d = world_from_shape.rotation.inverse() * ray.dir;
    let mut best: Option<(f32, Vector)> = None;
    let mut keep = |t: f32, n: Vector| {
        if t >= 0.0 && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, n));
        }
    };
    // The side: (ox + t dx)^2 + (oz + t dz)^2 = r^2, entering root.
    let a = d.x * d.x + d.z * d.z;
    if a > 1e-12 {
        let b = o.x * d.x + o.z * d.z;
        let c = o.x * o.x + o.z * o.z - radius * radius;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let p = o + d * t;
            if p.y.abs() <= half_height {
                keep(t, Vector::new(p.x, 0.0, p.z) / radius);
            }
        }
    }
    // The cap facing the ray.
    if d.y.abs() > 1e-12 {
        let y = if o.y > 0.0 { half_height } else { -half_height };
        let t = (y - o.y) / d.y;
        let p = o + d * t;
        if p.x * p.x + p.z * p.z <= radius * radius {
            keep(t, Vector::new(0.0, y.signum(), 0.0));
        }
    }
    best.map(|(t, n)| (t, world_from_shape.rotation * n))
}

/// The pixels `[x0, y0, x1, y1]` (inclusive) that a world box may cover; the whole image when
/// a corner is behind the camera, `None` when the box is entirely off the image.
fn screen_rect(view: &View, aabb: &Aabb) -> Option<[u32; 4]> {
    let k = view.intrinsics;
    let full = [0, 0, k.width_px - 1, k.height_px - 1];
    let camera_from_world = view.world_from_camera.inverse();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for c in 0..8 {
        let pick = |bit: usize, a: f32, b: f32| f64::from(if c & bit == 0 { a } else { b });
        let corner = Point3::new(
            pick(1, aabb.mins.x, aabb.maxs.x),
            pick(2, aabb.mins.y, aabb.maxs.y),
            pick(4, aabb.mins.z, aabb.maxs.z),
        );
        let p: Vector3<f64> = (camera_from_world * corner).coords;
        let Some((u, v)) = (p.z > 1e-3).then(|| k.project(&p)).flatten() else {
            return Some(full);
        };
        lo = [lo[0].min(u), lo[1].min(v)];
        hi = [hi[0].max(u), hi[1].max(v)];
    }
    let (w, h) = (f64::from(k.width_px), f64::from(k.height_px));
    if hi[0] < 0.0 || hi[1] < 0.0 || lo[0] >= w || lo[1] >= h {
        return None;
    }
    let clamp = |x: f64, max: f64| x.floor().clamp(0.0, max - 1.0) as u32;
    Some([clamp(lo[0], w), clamp(lo[1], h), clamp(hi[0], w), clamp(hi[1], h)])
}
