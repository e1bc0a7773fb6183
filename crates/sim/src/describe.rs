//! A collider's parry shape as the plain [`geometry::Shape`]s the rest of the workspace reads:
//! for the recorder's snapshot (bounding boxes for meshes) and for the planner's copy of the
//! robot (convex hulls). Below both `cell` and `snapshot`, so neither imports the other for it.

use geometry::Shape;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::parry::shape::Shape as ParryShape;

use crate::convert::{iso_from_pose, na_from_vector};

/// A collider's shape as [`Shape`]s, each with the pose of its frame in the collider's frame
/// (a compound gives one per part). With `hulls`, a shape without a simple form (a mesh, a
/// convex polyhedron) is given as the convex hull of its vertices; otherwise as its bounding
/// box (what the replay draws).
pub(crate) fn describe_collider(
    shape: &dyn ParryShape,
    hulls: bool,
) -> Vec<(Isometry3<f64>, Shape)> {
    if let Some(compound) = shape.as_compound() {
        compound
            .shapes()
            .iter()
            .map(|(collider_from_part, part)| {
                let (part_from_shape, shape) = describe(part.as_ref(), hulls);
                (iso_from_pose(collider_from_part) * part_from_shape, shape)
            })
            .collect()
    } else {
        vec![describe(shape, hulls)]
    }
}

/// A parry shape as a [`Shape`] and the pose of its frame in the shape's own frame.
fn describe(shape: &dyn ParryShape, hulls: bool) -> (Isometry3<f64>, Shape) {
    let v = |p: rapier3d::math::Vector| {
        let p = na_from_vector(p);
        [p.x, p.y, p.z]
    };
    if let Some(cuboid) = shape.as_cuboid() {
        return (
            Isometry3::identity(),
            Shape::Cuboid {
                half_extents_m: v(cuboid.half_extents),
            },
        );
    }
    if let Some(ball) = shape.as_ball() {
        return (
            Isometry3::identity(),
            Shape::Ball {
                radius_m: f64::from(ball.radius),
            },
        );
    }
    if let Some(cylinder) = shape.as_cylinder() {
        // parry's cylinder axis is y; turn the frame so that its z is that axis.
        let y_from_z =
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
        return (
            Isometry3::from_parts(Translation3::identity(), y_from_z),
            Shape::Cylinder {
                radius_m: f64::from(cylinder.radius),
                half_height_m: f64::from(cylinder.half_height),
            },
        );
    }
    if let Some(capsule) = shape.as_capsule() {
        return (
            Isometry3::identity(),
            Shape::Capsule {
                a_m: v(capsule.segment.a),
                b_m: v(capsule.segment.b),
                radius_m: f64::from(capsule.radius),
            },
        );
    }
    if hulls {
        let points: Option<Vec<[f64; 3]>> = if let Some(mesh) = shape.as_trimesh() {
            Some(mesh.vertices().iter().map(|p| v(*p)).collect())
        } else {
            shape
                .as_convex_polyhedron()
                .map(|hull| hull.points().iter().map(|p| v(*p)).collect())
        };
        if let Some(points_m) = points {
            return (Isometry3::identity(), Shape::ConvexHull { points_m });
        }
    }
    let aabb = shape.compute_local_aabb();
    let center = (na_from_vector(aabb.mins) + na_from_vector(aabb.maxs)) / 2.0;
    let half = (na_from_vector(aabb.maxs) - na_from_vector(aabb.mins)) / 2.0;
    (
        Isometry3::from_parts(Translation3::from(center), UnitQuaternion::identity()),
        Shape::Cuboid {
            half_extents_m: [half.x, half.y, half.z],
        },
    )
}
