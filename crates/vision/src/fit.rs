//! A cube's pose from one region of its colour: the top face's height from the depth, its
//! outline from the colour and depth edges, and a square fitted to that outline.
//!
//! 1. Every pixel of the region is back-projected with its depth. The top face is the highest
//!    level of many points: the median height of the points within 1 cm of the region's 95th
//!    percentile height.
//! 2. A pixel is on the top face when its point is within `3 sigma + 2 mm` of that height and
//!    (for a cube with a colour) it is lit as a face that looks up is, brighter than any side.
//! 3. Wherever a top pixel borders a pixel that is not, the true edge lies between where the
//!    two pixels' rays cross the top's plane: the midpoint is an edge sample, off by at most
//!    half a pixel's footprint and unbiased. A neighbour nearer the camera than the plane
//!    hides the edge (an occluder); one off the image truncates it: neither gives a sample.
//! 4. A square is fitted to the samples: the yaw of the smallest bounding rectangle (1 degree
//!    steps), then Gauss-Newton on the yaw and the four edges' offsets, each sample on its
//!    nearest edge, outliers past a pixel's footprint dropped. The size is the mean of the
//!    two spans; an edge with too few samples takes its offset from the opposite edge and
//!    that size. The centre is the middle of the spans, half the size below the top.
//!
//! The yaw is returned in [-45, 45) degrees: a cube looks the same every quarter turn.

use nalgebra::{
    DMatrix, DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector2, Vector3,
};

use crate::camera::View;
use crate::frame::Frame;
use crate::shade::shade_factor;

/// A cube fitted to its pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubeFit {
    /// The cube's centre and yaw in the world (upright).
    pub world_from_cube: Isometry3<f64>,
    /// Its edge length, m.
    pub size_m: f64,
    /// Pixels seen on its top face.
    pub top_pixels: usize,
    /// Edge samples the square was fitted to.
    pub edge_samples: usize,
    /// How many of the four edges had samples of their own.
    pub edges_seen: usize,
}

/// Why a region gave no cube.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitFailure {
    /// Fewer than [`MIN_TOP_PIXELS`] pixels on the top face.
    NoTopFace,
    /// Both edges along one side of the square are hidden or off the image.
    EdgesHidden,
}

impl std::fmt::Display for FitFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FitFailure::NoTopFace => "too little of its top face in view",
            FitFailure::EdgesHidden => "two opposite edges of its top hidden or off the image",
        })
    }
}

/// The fewest top-face pixels a cube is fitted from.
pub const MIN_TOP_PIXELS: usize = 6;
/// The fewest samples an edge is fitted from.
const MIN_EDGE_SAMPLES: usize = 3;

/// Fits a cube to `pixels` (indices into `frame`), all of the class of albedo `albedo_rgb`.
pub fn fit_cube(
    view: &View,
    frame: &Frame,
    pixels: &[usize],
    albedo_rgb: [f64; 3],
) -> Result<CubeFit, FitFailure> {
    let w = frame.width_px as usize;
    let at = |p: usize| ((p % w) as u32, (p / w) as u32);
    let tol = 3.0 * view.depth_noise_m + 0.002;
    let z_top = top_height(view, frame, pixels).ok_or(FitFailure::NoTopFace)?;
    let mut top = vec![false; frame.rgb.len()];
    let mut count = 0;
    let bright = lit_from_above(albedo_rgb);
    for &p in pixels {
        let (i, j) = at(p);
        let depth = f64::from(frame.depth_m[p]);
        let z = view.back_project(i, j, depth).z;
        if depth > 0.0 && (z - z_top).abs() < tol && bright(frame.rgb[p]) {
            top[p] = true;
            count += 1;
        }
    }
    if count < MIN_TOP_PIXELS {
        return Err(FitFailure::NoTopFace);
    }
    let mask = TopMask {
        top: &top,
        z_m: z_top,
        tolerance_m: tol,
    };
    let first = edge_samples(view, frame, &mask, albedo_rgb, None);
    let footprint_m = (view.eye().z - z_top).abs() / view.intrinsics.focal_px();
    let first = fit_square(&first, footprint_m).ok_or(FitFailure::EdgesHidden)?;
    // Again with the sides' shading from the fitted yaw (a turned cube's side is not square
    // to the pixel grid).
    let samples = edge_samples(view, frame, &mask, albedo_rgb, Some(first.yaw));
    let square = fit_square(&samples, footprint_m).ok_or(FitFailure::EdgesHidden)?;
    let centre = Vector3::new(square.centre.x, square.centre.y, z_top - square.size / 2.0);
    Ok(CubeFit {
        world_from_cube: Isometry3::from_parts(
            Translation3::from(centre),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), square.yaw),
        ),
        size_m: square.size,
        top_pixels: count,
        edge_samples: square.samples,
        edges_seen: square.edges_seen,
    })
}

/// A test that a pixel is lit as a face looking up is (brighter than any side could be);
/// always true for a near-black albedo, whose shading cannot be told.
fn lit_from_above(albedo: [f64; 3]) -> impl Fn([u8; 3]) -> bool {
    let aa: f64 = albedo.iter().map(|a| a * a).sum();
    let sides = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let side = sides.iter().map(|n| shade_factor(*n)).fold(0.0, f64::max);
    let threshold = (shade_factor([0.0, 0.0, 1.0]) + side) / 2.0;
    move |rgb| {
        if aa < 0.01 {
            return true;
        }
        let pa: f64 = rgb
            .iter()
            .zip(&albedo)
            .map(|(c, a)| f64::from(*c) / 255.0 * a)
            .sum();
        pa / aa > threshold
    }
}

/// The height of the region's top face: the median of the points within 1 cm below its 95th
/// percentile height.
fn top_height(view: &View, frame: &Frame, pixels: &[usize]) -> Option<f64> {
    let w = frame.width_px as usize;
    let mut zs: Vec<f64> = pixels
        .iter()
        .filter(|p| frame.depth_m[**p] > 0.0)
        .map(|&p| {
            let (i, j) = ((p % w) as u32, (p / w) as u32);
            view.back_project(i, j, f64::from(frame.depth_m[p])).z
        })
        .collect();
    if zs.len() < MIN_TOP_PIXELS {
        return None;
    }
    zs.sort_by(|a, b| b.total_cmp(a));
    let high = zs[zs.len() / 20];
    let near: Vec<f64> = zs
        .iter()
        .copied()
        .filter(|z| *z <= high + 0.01 && *z >= high - 0.01)
        .collect();
    near.get(near.len() / 2).copied()
}

/// Where the edge lies from the centre of top pixel `p` toward its neighbour `q`, in steps:
/// `c_p + c_q - 1/2`, each `c` the top face's share of the pixel by its colour. Each pixel is
/// unmixed into the top's colour (`lit`), the colour of the cube's side below this edge
/// (`side`, when the camera sees that side) and the colour beyond (`far`, the pixel past
/// `q`), by least squares with the shares summing to one.
fn edge_offset(p: [u8; 3], q: [u8; 3], far: [u8; 3], lit: [f64; 3], side: Option<[f64; 3]>) -> f64 {
    let unit = |c: [u8; 3]| c.map(|x| f64::from(x) / 255.0);
    let far = unit(far);
    let distance =
        |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
    if distance(lit, far) < MIN_CONTRAST && side.is_none_or(|s| distance(lit, s) < MIN_CONTRAST) {
        return 0.5;
    }
    let share = |c: [f64; 3]| top_share(c, lit, side, far);
    share(unit(p)) + share(unit(q)) - 0.5
}

/// The share of the top colour in `c`, unmixed against `side` (if any) and `far`.
fn top_share(c: [f64; 3], lit: [f64; 3], side: Option<[f64; 3]>, far: [f64; 3]) -> f64 {
    let a: [f64; 3] = std::array::from_fn(|i| lit[i] - far[i]);
    let y: [f64; 3] = std::array::from_fn(|i| c[i] - far[i]);
    let dot = |u: &[f64; 3], v: &[f64; 3]| (0..3).map(|i| u[i] * v[i]).sum::<f64>();
    let two = |u: &[f64; 3]| {
        let t = dot(&y, u) / dot(u, u);
        t.clamp(0.0, 1.0)
    };
    let Some(side) = side else {
        return two(&a);
    };
    let b: [f64; 3] = std::array::from_fn(|i| side[i] - far[i]);
    let (aa, ab, bb) = (dot(&a, &a), dot(&a, &b), dot(&b, &b));
    let det = aa * bb - ab * ab;
    if det < 1e-6 {
        return two(&a);
    }
    let (ya, yb) = (dot(&y, &a), dot(&y, &b));
    let top = (ya * bb - yb * ab) / det;
    let sides = (yb * aa - ya * ab) / det;
    if sides < 0.0 {
        two(&a)
    } else {
        top.clamp(0.0, 1.0)
    }
}

/// The colours of two faces closer than this (RGB in [0, 1]) are not told apart for an
/// edge's place within a pixel: the edge is then put midway between the two pixels.
const MIN_CONTRAST: f64 = 0.08;

/// The edge samples of the top mask, in the world's x, y: for each top pixel `p` beside a
/// pixel `q` that is not, the edge lies `c_p + c_q - 1/2` of the way from `p`'s centre to
/// `q`'s, where `c` is how much of each pixel is the top face by its colour (the renderer
/// averages an edge pixel's area, as a sensor does), against the colour of the pixel beyond
/// `q`. Exact for an edge along the pixel grid; with too little contrast, midway.
///
/// The side below an edge faces the step's direction, or, given the cube's `yaw`, the one of
/// its four sides nearest that direction.
fn edge_samples(
    view: &View,
    frame: &Frame,
    mask: &TopMask<'_>,
    albedo: [f64; 3],
    yaw: Option<f64>,
) -> Vec<Vector2<f64>> {
    let (top, z_top, tol) = (mask.top, mask.z_m, mask.tolerance_m);
    let lit = albedo.map(|a| a * shade_factor([0.0, 0.0, 1.0]));
    let (w, h) = (frame.width_px as i64, frame.height_px as i64);
    let camera_from_world = view.world_from_camera.inverse();
    let mut out = Vec::new();
    for (p, _) in top.iter().enumerate().filter(|(_, t)| **t) {
        let (i, j) = ((p as i64) % w, (p as i64) / w);
        let Some(inside) = view.on_plane(i as u32, j as u32, z_top) else {
            continue;
        };
        for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (ni, nj) = (i + di, j + dj);
            if ni < 0 || nj < 0 || ni >= w || nj >= h {
                continue; // truncated by the image's border
            }
            let q = (nj * w + ni) as usize;
            if top[q] {
                continue;
            }
            let Some(outside) = view.on_plane(ni as u32, nj as u32, z_top) else {
                continue;
            };
            let plane_depth = (camera_from_world * outside).z;
            let depth = f64::from(frame.depth_m[q]);
            if depth > 0.0 && depth < plane_depth - tol {
                continue; // something in front hides the edge
            }
            let (bi, bj) = (ni + di, nj + dj);
            let far = if bi >= 0 && bj >= 0 && bi < w && bj < h && !top[(bj * w + bi) as usize] {
                (bj * w + bi) as usize
            } else {
                q
            };
            let outward = Vector3::new(outside.x - inside.x, outside.y - inside.y, 0.0);
            let face = |n: Vector3<f64>| match yaw {
                None => n,
                Some(yaw) => (0..4)
                    .map(|k| {
                        let u = normal(yaw, k);
                        Vector3::new(u.x, u.y, 0.0)
                    })
                    .max_by(|a, b| a.dot(&n).total_cmp(&b.dot(&n)))
                    .unwrap_or(n),
            };
            let side = (outward.norm() > 0.0)
                .then(|| face(outward.normalize()))
                .filter(|n| {
                    // The camera sees the side below this edge.
                    n.dot(&(view.eye() - inside)) > 0.0
                });
            let side = side.map(|n| albedo.map(|a| a * shade_factor([n.x, n.y, 0.0])));
            let e = edge_offset(frame.rgb[p], frame.rgb[q], frame.rgb[far], lit, side);
            let at: Point3<f64> = inside + (outside - inside) * e;
            out.push(Vector2::new(at.x, at.y));
        }
    }
    out
}

/// The top face's pixels and its plane.
struct TopMask<'a> {
    top: &'a [bool],
    z_m: f64,
    tolerance_m: f64,
}

struct Square {
    centre: Vector2<f64>,
    yaw: f64,
    size: f64,
    samples: usize,
    edges_seen: usize,
}

/// The unit outward normal of edge `k` (0..4) of a square at `yaw`.
fn normal(yaw: f64, k: usize) -> Vector2<f64> {
    let a = yaw + k as f64 * std::f64::consts::FRAC_PI_2;
    Vector2::new(a.cos(), a.sin())
}

/// The yaw in [0, 90) degrees (1 degree steps) of the smallest rectangle around `points`,
/// and that rectangle's edge offsets from `centre`.
fn smallest_rectangle(points: &[Vector2<f64>], centre: Vector2<f64>) -> (f64, [f64; 4]) {
    let mut best = (f64::INFINITY, 0.0, [0.0; 4]);
    for step in 0..90 {
        let yaw = f64::from(step).to_radians();
        let mut d = [f64::NEG_INFINITY; 4];
        for p in points {
            for (k, dk) in d.iter_mut().enumerate() {
                *dk = dk.max(normal(yaw, k).dot(&(p - centre)));
            }
        }
        let area = (d[0] + d[2]) * (d[1] + d[3]);
        if area < best.0 {
            best = (area, yaw, d);
        }
    }
    (best.1, best.2)
}

fn fit_square(samples: &[Vector2<f64>], footprint_m: f64) -> Option<Square> {
    if samples.len() < 2 * MIN_EDGE_SAMPLES {
        return None;
    }
    let mut centre = samples.iter().sum::<Vector2<f64>>() / samples.len() as f64;
    let (mut yaw, mut d) = smallest_rectangle(samples, centre);
    let mut used = samples.len();
    let mut seen = [true; 4];
    for iteration in 0..6 {
        let gate = if iteration < 2 {
            f64::INFINITY
        } else {
            footprint_m.max(0.002)
        };
        // Each sample on its nearest edge.
        let mut rows: Vec<(usize, Vector2<f64>)> = Vec::new();
        for s in samples {
            let rel = s - centre;
            let (k, r) = (0..4)
                .map(|k| (k, normal(yaw, k).dot(&rel) - d[k]))
                .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                .unwrap_or((0, 0.0));
            if r.abs() <= gate {
                rows.push((k, rel));
            }
        }
        let mut counts = [0usize; 4];
        for (k, _) in &rows {
            counts[*k] += 1;
        }
        seen = counts.map(|c| c >= MIN_EDGE_SAMPLES);
        if !(seen[0] || seen[2]) || !(seen[1] || seen[3]) {
            return None;
        }
        // Unknowns: the yaw's change, then the offset of each edge seen.
        let index: Vec<Option<usize>> = {
            let mut next = 1;
            seen.iter()
                .map(|s| {
                    s.then(|| {
                        next += 1;
                        next - 1
                    })
                })
                .collect()
        };
        let unknowns = 1 + seen.iter().filter(|s| **s).count();
        let rows: Vec<&(usize, Vector2<f64>)> = rows.iter().filter(|(k, _)| seen[*k]).collect();
        let mut a = DMatrix::zeros(rows.len(), unknowns);
        let mut b = DVector::zeros(rows.len());
        for (r, (k, rel)) in rows.iter().enumerate() {
            a[(r, 0)] = normal(yaw, k + 1).dot(rel);
            if let Some(col) = index[*k] {
                a[(r, col)] = -1.0;
            }
            b[r] = -normal(yaw, *k).dot(rel);
        }
        let x = (a.transpose() * &a).lu().solve(&(a.transpose() * b))?;
        yaw += x[0];
        for k in 0..4 {
            if let Some(col) = index[k] {
                d[k] = x[col];
            }
        }
        used = rows.len();
        // Sizes from the spans seen; an edge not seen from the opposite one.
        let spans: Vec<f64> = [(0, 2), (1, 3)]
            .iter()
            .filter(|(p, q)| seen[*p] && seen[*q])
            .map(|(p, q)| d[*p] + d[*q])
            .collect();
        if spans.is_empty() {
            return None;
        }
        let size = spans.iter().sum::<f64>() / spans.len() as f64;
        for (p, q) in [(0, 2), (1, 3), (2, 0), (3, 1)] {
            if !seen[p] {
                d[p] = size - d[q];
            }
        }
        // Re-centre between the edges.
        let shift = normal(yaw, 0) * (d[0] - d[2]) / 2.0 + normal(yaw, 1) * (d[1] - d[3]) / 2.0;
        centre += shift;
        d = [d[0] + d[2], d[1] + d[3], d[0] + d[2], d[1] + d[3]].map(|s| s / 2.0);
    }
    let size = (d[0] + d[1]) / 1.0;
    let quarter = std::f64::consts::FRAC_PI_2;
    let yaw = (yaw + quarter / 2.0).rem_euclid(quarter) - quarter / 2.0;
    Some(Square {
        centre,
        yaw,
        size,
        samples: used,
        edges_seen: seen.iter().filter(|s| **s).count(),
    })
}
