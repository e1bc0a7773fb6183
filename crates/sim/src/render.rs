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
use rapier3d::math::{Matrix, Pose, Vector};
use rapier3d::parry::bounding_volume::Aabb;
use rapier3d::parry::query::Ray;
use rapier3d::parry::shape::Shape;
use rayon::prelude::*;
use vision::{Frame, Palette, View};

use crate::Cell;
use crate::convert::vector_from_na;

/// The side of a tile, pixels.
const TILE_PX: u32 = 16;

/// One collider as the camera sees it, with what every ray from the eye shares precomputed
/// (every ray of a capture starts at the eye).
struct Target<'a> {
    solid: Solid<'a>,
    world_from_shape: Pose,
    /// The eye in the shape's frame.
    eye_local: Vector,
    /// The rotation from the world into the shape's frame, as a matrix.
    local_from_world: Matrix,
    aabb: Aabb,
    /// The distance from the eye to the nearest point of `aabb`, m: no ray meets the target
    /// sooner.
    nearest_m: f32,
    /// The pixels `[x0, y0, x1, y1]` (inclusive) that `aabb` may cover.
    rect_px: [u32; 4],
    albedo_rgb: [f64; 3],
}

/// A collider's shape, the two the cell is built of cast in closed form.
enum Solid<'a> {
    /// A box of these half extents.
    Cuboid(Vector),
    /// parry's cylinder (axis y).
    Cylinder { half_height: f32, radius: f32 },
    /// Anything else, cast by parry.
    Other(&'a dyn Shape),
}

impl Cell {
    /// Renders `view`: each pixel's colour is its surface's albedo from `palette` (cubes by
    /// name, then tables, floor, robot and pads) shaded by [`vision::shade::shade`], its depth
    /// the z of the hit in the optical frame plus the view's Gaussian noise, 0 (and black)
    /// where the ray through its centre meets nothing within the depth range. Where a pixel
    /// straddles two surfaces its colour is the average over its area (3 x 3 rays), as a
    /// sensor integrates it: an edge's place within the pixel shows in the blend. The depth is
    /// always the centre ray's.
    pub fn render(&self, view: &View, palette: &Palette) -> Frame {
        let eye = vector_from_na(&view.world_from_camera.translation.vector);
        let mut targets = self.targets(palette, eye);
        let k = view.intrinsics;
        let tiles_x = k.width_px.div_ceil(TILE_PX);
        let tiles_y = k.height_px.div_ceil(TILE_PX);
        let mut tiles: Vec<Vec<usize>> = vec![Vec::new(); (tiles_x * tiles_y) as usize];
        for (t, target) in targets.iter_mut().enumerate() {
            let Some([x0, y0, x1, y1]) = screen_rect(view, &target.aabb) else {
                continue;
            };
            target.rect_px = [x0, y0, x1, y1];
            for ty in y0 / TILE_PX..=(y1 / TILE_PX).min(tiles_y - 1) {
                for tx in x0 / TILE_PX..=(x1 / TILE_PX).min(tiles_x - 1) {
                    tiles[(ty * tiles_x + tx) as usize].push(t);
                }
            }
        }
        // Nearest first, so that a ray stops at the first target farther than its hit.
        let targets = targets;
        let nearest = |t: &usize| targets[*t].nearest_m;
        for tile in &mut tiles {
            tile.sort_by(|a, b| nearest(a).total_cmp(&nearest(b)));
        }
        let sampler = Sampler {
            targets: &targets,
            tiles: &tiles,
            tiles_x,
            eye,
            rotation: {
                let q = view.world_from_camera.rotation;
                rapier3d::math::Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32)
            },
            focal_px: k.focal_px() as f32,
            centre_px: (k.width_px as f32 / 2.0, k.height_px as f32 / 2.0),
            view,
        };
        let width = k.width_px as usize;
        // Pass 1: one ray through each pixel's centre.
        let mut frame = Frame::empty(k.width_px, k.height_px);
        let mut surfaces = vec![NO_SURFACE; frame.rgb.len()];
        frame
            .rgb
            .par_chunks_mut(width)
            .zip(frame.depth_m.par_chunks_mut(width))
            .zip(surfaces.par_chunks_mut(width))
            .enumerate()
            .for_each(|(j, ((rgb_row, depth_row), surface_row))| {
                for i in 0..width {
                    let index = (j * width + i) as u64;
                    let Some(hit) = sampler.sample(i as u32, j as u32, 0.5, 0.5) else {
                        continue;
                    };
                    let noisy = hit.depth_m
                        + view.depth_noise_m * vision::noise::gaussian(view.seed, index);
                    rgb_row[i] = vision::shade::shade(hit.albedo_rgb, hit.normal);
                    depth_row[i] = noisy.max(0.0) as f32;
                    surface_row[i] = (hit.target, hit.normal.map(|n| n as f32));
                }
            });
        // Pass 2: the colour of a pixel on an edge (a neighbour on another collider, or on a
        // face of its own turned more than 18 degrees away: a box's edge, not a cylinder's
        // curve) is its area's average, from SUBPIXELS x SUBPIXELS rays; elsewhere one ray
        // gives nearly the same.
        let height = k.height_px as usize;
        let edge = |i: usize, j: usize| {
            let here = surfaces[j * width + i];
            let differs = |q: usize| {
                let there = surfaces[q];
                there.0 != here.0 || (0..3).map(|a| there.1[a] * here.1[a]).sum::<f32>() < 0.95
            };
            (i > 0 && differs(j * width + i - 1))
                || (i + 1 < width && differs(j * width + i + 1))
                || (j > 0 && differs((j - 1) * width + i))
                || (j + 1 < height && differs((j + 1) * width + i))
        };
        frame
            .rgb
            .par_chunks_mut(width)
            .enumerate()
            .for_each(|(j, rgb_row)| {
                for (i, rgb) in rgb_row.iter_mut().enumerate() {
                    if edge(i, j) {
                        // What the sub-rays can meet: the surfaces of the pixel and its
                        // eight neighbours, nearest first.
                        let mut near: Vec<usize> = Vec::with_capacity(9);
                        for (di, dj) in NEIGHBOURHOOD {
                            let (a, b) = (i as i64 + di, j as i64 + dj);
                            if a < 0 || b < 0 || a >= width as i64 || b >= height as i64 {
                                continue;
                            }
                            let t = surfaces[b as usize * width + a as usize].0;
                            if t != usize::MAX && !near.contains(&t) {
                                near.push(t);
                            }
                        }
                        near.sort_by(|a, b| nearest(a).total_cmp(&nearest(b)));
                        let centre = surfaces[j * width + i];
                        let centre = (centre.0 != usize::MAX).then(|| {
                            let k = vision::shade::shade_factor(centre.1.map(f64::from));
                            targets[centre.0].albedo_rgb.map(|a| a * k)
                        });
                        *rgb = sampler.area_colour(i as u32, j as u32, &near, centre);
                    }
                }
            });
        frame
    }

    /// Every collider with its world pose, bounding box and albedo, as seen from `eye`.
    fn targets(&self, palette: &Palette, eye: Vector) -> Vec<Target<'_>> {
        let world = self.world();
        let names = self.body_names();
        let pads = self.pad_colliders();
        let mut out = Vec::new();
        for (handle, collider) in world.colliders.iter() {
            let Some(body) = collider.parent().and_then(|p| world.bodies.get(p)) else {
                continue;
            };
            if !body.is_enabled() {
                continue; // a feeder's piece not sent yet
            }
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
            let shape = collider.shape();
            let solid = if let Some(c) = shape.as_cuboid() {
                Solid::Cuboid(c.half_extents)
            } else if let Some(c) = shape.as_cylinder() {
                Solid::Cylinder {
                    half_height: c.half_height,
                    radius: c.radius,
                }
            } else {
                Solid::Other(shape)
            };
            let aabb = shape.compute_aabb(&world_from_shape);
            out.push(Target {
                solid,
                nearest_m: (aabb.mins.max(eye.min(aabb.maxs)) - eye).length(),
                rect_px: [0, 0, 0, 0],
                aabb,
                eye_local: world_from_shape.inverse_transform_point(eye),
                local_from_world: Matrix::from_quat(world_from_shape.rotation.inverse()),
                world_from_shape,
                albedo_rgb,
            });
        }
        out
    }
}

/// A pixel and its eight neighbours.
const NEIGHBOURHOOD: [(i64, i64); 9] = [
    (0, 0),
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

/// A pixel with no surface: no target, no normal.
const NO_SURFACE: (usize, [f32; 3]) = (usize::MAX, [0.0; 3]);

/// Rays per side of a pixel where it straddles two surfaces (9 rays).
const SUBPIXELS: u32 = 3;

/// What a ray met.
struct Hit {
    /// The depth, m (z in the optical frame).
    depth_m: f64,
    normal: [f64; 3],
    albedo_rgb: [f64; 3],
    target: usize,
}

/// Casts the rays of one view.
struct Sampler<'a> {
    targets: &'a [Target<'a>],
    tiles: &'a [Vec<usize>],
    tiles_x: u32,
    eye: Vector,
    rotation: rapier3d::math::Rotation,
    focal_px: f32,
    centre_px: (f32, f32),
    view: &'a View,
}

impl Sampler<'_> {
    /// The ray through point `(du, dv)` (0..1) of pixel `(i, j)`, within the depth range,
    /// against the pixel's tile.
    fn sample(&self, i: u32, j: u32, du: f32, dv: f32) -> Option<Hit> {
        let tile = &self.tiles[((j / TILE_PX) * self.tiles_x + i / TILE_PX) as usize];
        self.sample_among(i, j, du, dv, tile)
    }

    /// The same against the targets `among`, nearest first.
    fn sample_among(&self, i: u32, j: u32, du: f32, dv: f32, among: &[usize]) -> Option<Hit> {
        // Not normalised: its optical z is 1, so a hit's time of impact is its depth.
        let optical = Vector::new(
            (i as f32 + du - self.centre_px.0) / self.focal_px,
            (j as f32 + dv - self.centre_px.1) / self.focal_px,
            1.0,
        );
        let ray = Ray::new(self.eye, self.rotation * optical);
        let [near, far] = self.view.depth_range_m;
        let (t, normal, albedo_rgb, target) = cast(self.targets, among, (i, j), &ray, far)?;
        let depth_m = f64::from(t);
        (near..=far).contains(&depth_m).then_some(Hit {
            depth_m,
            normal,
            albedo_rgb,
            target,
        })
    }

    /// The average colour of pixel `(i, j)` over a regular grid of rays cast against the
    /// targets `among` (black where they meet nothing). The grid's centre ray is the pixel's
    /// own: `centre` is its shaded colour when it met a surface, which is not cast again.
    fn area_colour(&self, i: u32, j: u32, among: &[usize], centre: Option<[f64; 3]>) -> [u8; 3] {
        let mut sum = centre.unwrap_or([0.0; 3]);
        for a in 0..SUBPIXELS {
            for b in 0..SUBPIXELS {
                if centre.is_some() && 2 * a + 1 == SUBPIXELS && 2 * b + 1 == SUBPIXELS {
                    continue;
                }
                let du = (a as f32 + 0.5) / SUBPIXELS as f32;
                let dv = (b as f32 + 0.5) / SUBPIXELS as f32;
                if let Some(hit) = self.sample_among(i, j, du, dv, among) {
                    let k = vision::shade::shade_factor(hit.normal);
                    for (total, albedo) in sum.iter_mut().zip(hit.albedo_rgb) {
                        *total += albedo * k;
                    }
                }
            }
        }
        let n = f64::from(SUBPIXELS * SUBPIXELS);
        sum.map(|c| (c / n * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
    }
}

/// The nearest hit of `ray` from the eye through pixel `(i, j)` among the `tile`'s targets,
/// up to a little past `far_m` of depth: time of impact (the depth, the ray's optical z being
/// 1), world normal, albedo.
fn cast(
    targets: &[Target<'_>],
    tile: &[usize],
    (i, j): (u32, u32),
    ray: &Ray,
    far_m: f64,
) -> Option<(f32, [f64; 3], [f64; 3], usize)> {
    let mut best_t = (far_m * 1.001) as f32;
    let mut best = None;
    let inv_dir = Vector::ONE / ray.dir;
    let length_squared = ray.dir.length_squared();
    for &index in tile {
        let target = &targets[index];
        // The tile is nearest first: this target and all after it are beyond the hit.
        if target.nearest_m * target.nearest_m >= best_t * best_t * length_squared {
            break;
        }
        let [x0, y0, x1, y1] = target.rect_px;
        if i < x0 || i > x1 || j < y0 || j > y1 {
            continue;
        }
        if !box_entered_before(&target.aabb, ray.origin, inv_dir, best_t) {
            continue;
        }
        let hit = match target.solid {
            Solid::Cuboid(half_extents) => cast_cuboid(target, half_extents, ray.dir),
            Solid::Cylinder {
                half_height,
                radius,
            } => cast_cylinder(target, half_height, radius, ray.dir),
            Solid::Other(shape) => shape
                .cast_ray_and_get_normal(&target.world_from_shape, ray, best_t, true)
                .map(|hit| (hit.time_of_impact, hit.normal)),
        };
        if let Some((t, n)) = hit.filter(|(t, _)| *t < best_t) {
            best_t = t;
            best = Some((n, index));
        }
    }
    best.map(|(n, index)| {
        let n = [f64::from(n.x), f64::from(n.y), f64::from(n.z)];
        (best_t, n, targets[index].albedo_rgb, index)
    })
}

/// Whether the ray from `origin` with inverse direction `inv_dir` enters `aabb` before
/// `max_t` (the slab test; an axis-parallel ray's infinities compare as they should).
fn box_entered_before(aabb: &Aabb, origin: Vector, inv_dir: Vector, max_t: f32) -> bool {
    let a = (aabb.mins - origin) * inv_dir;
    let b = (aabb.maxs - origin) * inv_dir;
    let near = a.min(b).max_element().max(0.0);
    let far = a.max(b).min_element();
    near <= far && near < max_t
}

/// A ray from the eye with world direction `dir` against a solid box (parry's cuboid of
/// `half_extents`) at the target's pose, by the slab test in its frame: the time of impact
/// and the world normal of the face it enters.
fn cast_cuboid(target: &Target<'_>, half_extents: Vector, dir: Vector) -> Option<(f32, Vector)> {
    let o = target.eye_local;
    let d = target.local_from_world * dir;
    // Each axis's slab: entered and left at a and b (in either order). A direction component
    // of 0 gives infinities of one sign (outside the slab: never inside) or of both (inside:
    // no bound).
    let inv = Vector::ONE / d;
    let a = (-half_extents - o) * inv;
    let b = (half_extents - o) * inv;
    let (near, far) = (a.min(b), a.max(b));
    let t_in = near.max_element();
    // Not entered, entered behind the eye, or the eye inside the box.
    if !(t_in > 0.0 && t_in <= far.min_element()) {
        return None;
    }
    let n = if near.x == t_in {
        Vector::new(-d.x.signum(), 0.0, 0.0)
    } else if near.y == t_in {
        Vector::new(0.0, -d.y.signum(), 0.0)
    } else {
        Vector::new(0.0, 0.0, -d.z.signum())
    };
    Some((t_in, target.world_from_shape.rotation * n))
}

/// A ray from the eye with world direction `dir` against a solid cylinder (parry's: axis y,
/// `half_height`, `radius`) at the target's pose, in closed form (parry casts rays on
/// cylinders by GJK, about ten times slower): the time of impact and the world normal.
fn cast_cylinder(
    target: &Target<'_>,
    half_height: f32,
    radius: f32,
    dir: Vector,
) -> Option<(f32, Vector)> {
    let o = target.eye_local;
    let d = target.local_from_world * dir;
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
    best.map(|(t, n)| (t, target.world_from_shape.rotation * n))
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
    Some([
        clamp(lo[0], w),
        clamp(lo[1], h),
        clamp(hi[0], w),
        clamp(hi[1], h),
    ])
}
