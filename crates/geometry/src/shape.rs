//! [`Shape`] (the plain description), [`Solid`] (compiled for queries) and the distance
//! between two placed solids.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::math::{Pose, Rotation, Vector};
use parry3d::shape::SharedShape;
use serde::{Deserialize, Serialize};

/// The geometry of one collision shape, in its own frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Shape {
    /// A box centred on the frame's origin, edges along its axes.
    Cuboid {
        /// Half the edge lengths along x, y, z, m.
        half_extents_m: [f64; 3],
    },
    /// A cylinder centred on the frame's origin, its axis along the frame's z (as in URDF).
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Half the length along z, m.
        half_height_m: f64,
    },
    /// A sphere centred on the frame's origin.
    Ball {
        /// Radius, m.
        radius_m: f64,
    },
    /// The points within `radius_m` of the segment from `a_m` to `b_m`.
    Capsule {
        /// One end of the segment, m.
        a_m: [f64; 3],
        /// The other end, m.
        b_m: [f64; 3],
        /// Radius, m.
        radius_m: f64,
    },
    /// The convex hull of points (a mesh's hull: it contains the mesh).
    ConvexHull {
        /// The points, m.
        points_m: Vec<[f64; 3]>,
    },
}

impl Shape {
    /// The shape with every length grown by `margin_m` (a box's half extents, a radius; a
    /// hull's points pushed away from their centroid by `margin_m`), for clearance checks
    /// and for what perception might get wrong. Negative margins shrink, never below zero.
    pub fn grown(&self, margin_m: f64) -> Shape {
        let g = |x: f64| (x + margin_m).max(0.0);
        match self {
            Shape::Cuboid { half_extents_m } => Shape::Cuboid {
                half_extents_m: half_extents_m.map(g),
            },
            Shape::Cylinder {
                radius_m,
                half_height_m,
            } => Shape::Cylinder {
                radius_m: g(*radius_m),
                half_height_m: g(*half_height_m),
            },
            Shape::Ball { radius_m } => Shape::Ball {
                radius_m: g(*radius_m),
            },
            Shape::Capsule { a_m, b_m, radius_m } => Shape::Capsule {
                a_m: *a_m,
                b_m: *b_m,
                radius_m: g(*radius_m),
            },
            Shape::ConvexHull { points_m } => {
                let n = points_m.len().max(1) as f64;
                let c = points_m
                    .iter()
                    .fold(Vector3::zeros(), |acc, p| acc + Vector3::from(*p))
                    / n;
                Shape::ConvexHull {
                    points_m: points_m
                        .iter()
                        .map(|p| {
                            let d = Vector3::from(*p) - c;
                            let len = d.norm();
                            let scaled = if len > 0.0 {
                                d * ((len + margin_m).max(0.0) / len)
                            } else {
                                d
                            };
                            (c + scaled).into()
                        })
                        .collect(),
                }
            }
        }
    }

    /// The same shape with every number rounded to 1e-6 m (for recordings that must be the
    /// same byte for byte on every machine).
    pub fn rounded(&self) -> Shape {
        let r = |x: f64| (x * 1e6).round() / 1e6;
        let r3 = |p: [f64; 3]| p.map(r);
        match self {
            Shape::Cuboid { half_extents_m } => Shape::Cuboid {
                half_extents_m: r3(*half_extents_m),
            },
            Shape::Cylinder {
                radius_m,
                half_height_m,
            } => Shape::Cylinder {
                radius_m: r(*radius_m),
                half_height_m: r(*half_height_m),
            },
            Shape::Ball { radius_m } => Shape::Ball {
                radius_m: r(*radius_m),
            },
            Shape::Capsule { a_m, b_m, radius_m } => Shape::Capsule {
                a_m: r3(*a_m),
                b_m: r3(*b_m),
                radius_m: r(*radius_m),
            },
            Shape::ConvexHull { points_m } => Shape::ConvexHull {
                points_m: points_m.iter().map(|p| r3(*p)).collect(),
            },
        }
    }

    /// The centre and radius of a sphere that contains the shape, in its frame.
    fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        match self {
            Shape::Cuboid { half_extents_m } => {
                (Vector3::zeros(), Vector3::from(*half_extents_m).norm())
            }
            Shape::Cylinder {
                radius_m,
                half_height_m,
            } => (Vector3::zeros(), radius_m.hypot(*half_height_m)),
            Shape::Ball { radius_m } => (Vector3::zeros(), *radius_m),
            Shape::Capsule { a_m, b_m, radius_m } => {
                let (a, b) = (Vector3::from(*a_m), Vector3::from(*b_m));
                ((a + b) / 2.0, (b - a).norm() / 2.0 + radius_m)
            }
            Shape::ConvexHull { points_m } => {
                let n = points_m.len().max(1) as f64;
                let c = points_m
                    .iter()
                    .fold(Vector3::zeros(), |acc, p| acc + Vector3::from(*p))
                    / n;
                let r = points_m
                    .iter()
                    .map(|p| (Vector3::from(*p) - c).norm())
                    .fold(0.0, f64::max);
                (c, r)
            }
        }
    }
}

/// A [`Shape`] compiled for queries. Cheap to clone (the compiled shape is shared).
#[derive(Clone)]
pub struct Solid {
    shape: Shape,
    compiled: SharedShape,
    /// The compiled shape's pose in the shape's frame: a cylinder turned from parry's y axis
    /// to ours (z), a degenerate hull's box at its points' centre; identity otherwise. (Kept
    /// beside the shape rather than in a one-part compound: a compound's distance query
    /// walks its tree, which cost a third of a planning search.)
    local: Option<Pose>,
    sphere_center: Vector3<f64>,
    sphere_radius_m: f64,
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid").field("shape", &self.shape).finish()
    }
}

impl Solid {
    /// Compiles `shape`. A convex hull of fewer than four points that are not coplanar (which
    /// has no volume) becomes the box around its points.
    pub fn new(shape: &Shape) -> Solid {
        let f = |x: f64| x as f32;
        let v = |p: [f64; 3]| Vector::new(f(p[0]), f(p[1]), f(p[2]));
        let (compiled, local) = match shape {
            Shape::Cuboid { half_extents_m: h } => {
                (SharedShape::cuboid(f(h[0]), f(h[1]), f(h[2])), None)
            }
            Shape::Cylinder {
                radius_m,
                half_height_m,
            } => {
                // parry's cylinder axis is y; ours is z.
                let y_to_z = Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
                (
                    SharedShape::cylinder(f(*half_height_m), f(*radius_m)),
                    Some(Pose::from_parts(Vector::ZERO, y_to_z)),
                )
            }
            Shape::Ball { radius_m } => (SharedShape::ball(f(*radius_m)), None),
            Shape::Capsule { a_m, b_m, radius_m } => {
                (SharedShape::capsule(v(*a_m), v(*b_m), f(*radius_m)), None)
            }
            Shape::ConvexHull { points_m } => {
                let points: Vec<Vector> = points_m.iter().map(|p| v(*p)).collect();
                match SharedShape::convex_hull(&points) {
                    Some(hull) => (hull, None),
                    None => {
                        let (lo, hi) = bounds(points_m);
                        let c = (lo + hi) / 2.0;
                        let h = (hi - lo) / 2.0;
                        (
                            SharedShape::cuboid(f(h.x), f(h.y), f(h.z)),
                            Some(Pose::from_parts(
                                Vector::new(f(c.x), f(c.y), f(c.z)),
                                Rotation::IDENTITY,
                            )),
                        )
                    }
                }
            }
        };
        let (sphere_center, sphere_radius_m) = shape.bounding_sphere();
        Solid {
            shape: shape.clone(),
            compiled,
            local,
            sphere_center,
            sphere_radius_m,
        }
    }

    /// The shape it was compiled from.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The centre (in the shape's frame) and radius of a sphere containing it.
    pub fn bounding_sphere(&self) -> (Point3<f64>, f64) {
        (Point3::from(self.sphere_center), self.sphere_radius_m)
    }
}

fn bounds(points: &[[f64; 3]]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        let p = Vector3::from(*p);
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    if lo.x > hi.x {
        (Vector3::zeros(), Vector3::zeros())
    } else {
        (lo, hi)
    }
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// The distance between solid `a` at `world_from_a` and solid `b` at `world_from_b`, m: 0
/// when they touch or overlap.
///
/// When the distance is at least `enough_m`, a cheaper lower bound that is itself at least
/// `enough_m` may be returned instead (the distance of the bounding spheres): pass
/// `f64::INFINITY` for the exact value.
pub fn distance(
    world_from_a: &Isometry3<f64>,
    a: &Solid,
    world_from_b: &Isometry3<f64>,
    b: &Solid,
) -> f64 {
    distance_at_least(world_from_a, a, world_from_b, b, f64::INFINITY)
}

/// [`distance`] that may answer with a lower bound once that bound is at least `enough_m`
/// (the distance of the bounding spheres, or of one's sphere to the other when it is a box): the exact distance whenever it is below
/// `enough_m`, and a number at least `enough_m` otherwise. Planners ask for the nearest pair
/// and skip the exact query of every pair already farther than the nearest so far.
pub fn distance_at_least(
    world_from_a: &Isometry3<f64>,
    a: &Solid,
    world_from_b: &Isometry3<f64>,
    b: &Solid,
    enough_m: f64,
) -> f64 {
    let ca = world_from_a * Point3::from(a.sphere_center);
    let cb = world_from_b * Point3::from(b.sphere_center);
    let spheres = (ca - cb).norm() - a.sphere_radius_m - b.sphere_radius_m;
    if spheres >= enough_m {
        return spheres;
    }
    // A box's bounding sphere is loose (a table's reaches far above its top): the other
    // solid's sphere against the box itself is the tighter bound, and as cheap.
    let boxed = sphere_to_box(world_from_b, b, &ca, a.sphere_radius_m).max(sphere_to_box(
        world_from_a,
        a,
        &cb,
        b.sphere_radius_m,
    ));
    if boxed >= enough_m {
        return boxed;
    }
    let placed = |world_from: &Isometry3<f64>, solid: &Solid| match solid.local {
        Some(local) => pose(world_from) * local,
        None => pose(world_from),
    };
    match parry3d::query::distance(
        &placed(world_from_a, a),
        a.compiled.as_ref(),
        &placed(world_from_b, b),
        b.compiled.as_ref(),
    ) {
        Ok(d) => f64::from(d.distance),
        // Every pair of the shapes above is supported; if parry ever refuses one, the
        // bounding spheres are the safe answer (never farther than the truth).
        Err(_) => spheres.max(0.0),
    }
}

/// A lower bound of the distance from the solid `b` at `world_from_b`, if it is a box, to a
/// sphere at `center` of `radius_m` (anything inside that sphere is at least this far from
/// the box); `f64::NEG_INFINITY` for other shapes.
fn sphere_to_box(
    world_from_b: &Isometry3<f64>,
    b: &Solid,
    center: &Point3<f64>,
    radius_m: f64,
) -> f64 {
    let Shape::Cuboid { half_extents_m: h } = &b.shape else {
        return f64::NEG_INFINITY;
    };
    let p = world_from_b.inverse_transform_point(center);
    let outside = Vector3::new(
        (p.x.abs() - h[0]).max(0.0),
        (p.y.abs() - h[1]).max(0.0),
        (p.z.abs() - h[2]).max(0.0),
    );
    outside.norm() - radius_m
}

/// Whether solid `a` at `world_from_a` and solid `b` at `world_from_b` are closer than
/// `clearance_m` (touching or overlapping counts for any `clearance_m >= 0`).
pub fn intersects(
    world_from_a: &Isometry3<f64>,
    a: &Solid,
    world_from_b: &Isometry3<f64>,
    b: &Solid,
    clearance_m: f64,
) -> bool {
    distance_at_least(world_from_a, a, world_from_b, b, clearance_m) <= clearance_m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
        Isometry3::translation(x, y, z)
    }

    #[test]
    fn distances_between_primitives_match_their_geometry() {
        let cube = Solid::new(&Shape::Cuboid {
            half_extents_m: [0.025; 3],
        });
        let ball = Solid::new(&Shape::Ball { radius_m: 0.01 });
        let d = distance(&at(0.0, 0.0, 0.0), &cube, &at(0.1, 0.0, 0.0), &ball);
        assert!((d - 0.065).abs() < 1e-6, "{d}");
        // A z cylinder: its side is radius_m from the axis, its caps half_height_m away.
        let cylinder = Solid::new(&Shape::Cylinder {
            radius_m: 0.05,
            half_height_m: 0.2,
        });
        let side = distance(&at(0.0, 0.0, 0.0), &cylinder, &at(0.1, 0.0, 0.0), &ball);
        assert!((side - 0.04).abs() < 1e-5, "{side}");
        let cap = distance(&at(0.0, 0.0, 0.0), &cylinder, &at(0.0, 0.0, 0.3), &ball);
        assert!((cap - 0.09).abs() < 1e-5, "{cap}");
        let overlap = distance(&at(0.0, 0.0, 0.0), &cube, &at(0.01, 0.0, 0.0), &ball);
        assert_eq!(overlap, 0.0);
    }

    #[test]
    fn a_hull_of_a_cube_s_corners_is_the_cube() {
        let corners: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                let s = |b: i32| if i & b == 0 { -0.025 } else { 0.025 };
                [s(1), s(2), s(4)]
            })
            .collect();
        let hull = Solid::new(&Shape::ConvexHull { points_m: corners });
        let ball = Solid::new(&Shape::Ball { radius_m: 0.01 });
        let d = distance(&at(0.0, 0.0, 0.0), &hull, &at(0.0, 0.1, 0.0), &ball);
        assert!((d - 0.065).abs() < 1e-5, "{d}");
        // Too few points for a hull: the box around them.
        let flat = Solid::new(&Shape::ConvexHull {
            points_m: vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]],
        });
        let d = distance(&at(0.0, 0.0, 0.0), &flat, &at(0.05, 0.0, 0.05), &ball);
        assert!((d - 0.04).abs() < 1e-5, "{d}");
    }

    #[test]
    fn a_far_pair_may_answer_with_its_bounding_spheres() {
        let cube = Solid::new(&Shape::Cuboid {
            half_extents_m: [0.025; 3],
        });
        let exact = distance(&at(0.0, 0.0, 0.0), &cube, &at(1.0, 0.0, 0.0), &cube);
        let bound = distance_at_least(&at(0.0, 0.0, 0.0), &cube, &at(1.0, 0.0, 0.0), &cube, 0.1);
        assert!(bound <= exact + 1e-9 && bound >= 0.1);
        assert!(!intersects(
            &at(0.0, 0.0, 0.0),
            &cube,
            &at(0.06, 0.0, 0.0),
            &cube,
            0.005
        ));
        assert!(intersects(
            &at(0.0, 0.0, 0.0),
            &cube,
            &at(0.06, 0.0, 0.0),
            &cube,
            0.011
        ));
    }

    #[test]
    fn a_box_s_bound_is_never_beyond_the_distance_and_tighter_than_its_sphere() {
        // A table-like slab and a small cylinder above it, turned and moved about: the
        // bound the planner may take is never more than the exact distance.
        let slab = Solid::new(&Shape::Cuboid {
            half_extents_m: [0.2, 0.3, 0.35],
        });
        let link = Solid::new(&Shape::Cylinder {
            radius_m: 0.04,
            half_height_m: 0.06,
        });
        let slab_pose = Isometry3::new(Vector3::new(0.4, -0.1, 0.35), Vector3::z() * 0.7);
        let mut tighter = 0;
        for k in 0..200 {
            let t = f64::from(k);
            let p = Vector3::new(
                0.4 + 0.9 * (t * 0.37).sin(),
                -0.1 + 0.9 * (t * 0.23).cos(),
                0.3 + 0.6 * (t * 0.11).sin().abs() + 0.4,
            );
            let link_pose = Isometry3::new(p, Vector3::new(t * 0.3, t * 0.2, t * 0.1));
            let exact = distance(&link_pose, &link, &slab_pose, &slab);
            let bound = distance_at_least(&link_pose, &link, &slab_pose, &slab, 0.05);
            assert!(
                bound <= exact + 1e-5,
                "k {k}: bound {bound} beyond exact {exact}"
            );
            assert!(
                exact < 0.05 || bound >= 0.05,
                "k {k}: {bound} < 0.05 < {exact}"
            );
            if sphere_to_box(&slab_pose, &slab, &(link_pose * Point3::origin()), 0.0) > 0.0 {
                tighter += 1;
            }
        }
        assert!(tighter > 50, "{tighter}");
    }

    #[test]
    fn grown_shapes_are_bigger_by_the_margin() {
        let cube = Shape::Cuboid {
            half_extents_m: [0.025; 3],
        };
        let Shape::Cuboid { half_extents_m } = cube.grown(0.005) else {
            panic!("a grown box is a box");
        };
        assert!(half_extents_m.iter().all(|h| (h - 0.03).abs() < 1e-15));
        assert_eq!(
            Shape::Ball { radius_m: 0.01 }.grown(-1.0),
            Shape::Ball { radius_m: 0.0 }
        );
    }
}
