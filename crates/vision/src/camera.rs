//! The pinhole camera: its intrinsics, where it is, and the rays of its pixels.
//!
//! The optical frame is the usual one: x to the right of the image, y down, z out of the lens.
//! Pixel `(u, v)` (column, row) spans `[u, u + 1) x [v, v + 1)`; its ray goes through its
//! centre. The depth of a point is its z in the optical frame (what an RGB-D camera reports),
//! not its distance along the ray.

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// What the lens and the sensor make of the world: the image size and the field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Vertical field of view, rad (MuJoCo's `fovy`); pixels are square.
    pub fov_y_rad: f64,
}

impl Intrinsics {
    /// The focal length in pixels.
    pub fn focal_px(&self) -> f64 {
        f64::from(self.height_px) / 2.0 / (self.fov_y_rad / 2.0).tan()
    }

    /// The direction of pixel `(u, v)`'s ray (sub-pixel coordinates: the centre of pixel
    /// `(i, j)` is `(i + 0.5, j + 0.5)`) in the optical frame, scaled to unit depth (z = 1).
    pub fn ray_at_unit_depth(&self, u: f64, v: f64) -> Vector3<f64> {
        let f = self.focal_px();
        Vector3::new(
            (u - f64::from(self.width_px) / 2.0) / f,
            (v - f64::from(self.height_px) / 2.0) / f,
            1.0,
        )
    }

    /// The ray through the centre of pixel `(i, j)`, at unit depth.
    pub fn pixel_ray(&self, i: u32, j: u32) -> Vector3<f64> {
        self.ray_at_unit_depth(f64::from(i) + 0.5, f64::from(j) + 0.5)
    }

    /// Where a point in the optical frame lands on the image (sub-pixel), if in front.
    pub fn project(&self, camera_p: &Vector3<f64>) -> Option<(f64, f64)> {
        (camera_p.z > 0.0).then(|| {
            let f = self.focal_px();
            (
                f * camera_p.x / camera_p.z + f64::from(self.width_px) / 2.0,
                f * camera_p.y / camera_p.z + f64::from(self.height_px) / 2.0,
            )
        })
    }

    /// The number of pixels.
    pub fn pixels(&self) -> usize {
        self.width_px as usize * self.height_px as usize
    }
}

/// One capture's camera: where it was, what it resolves, and how its depth is noisy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The optical frame in the world.
    pub world_from_camera: Isometry3<f64>,
    /// The lens and sensor.
    pub intrinsics: Intrinsics,
    /// Nearest and farthest depth measured, m; outside, a pixel reads 0 (no return).
    pub depth_range_m: [f64; 2],
    /// Standard deviation of the Gaussian depth noise, m.
    pub depth_noise_m: f64,
    /// Seed of this capture's noise (each pixel's noise depends on it and the pixel only).
    pub seed: u64,
}

impl View {
    /// The world point that pixel `(i, j)` sees at depth `depth_m`.
    pub fn back_project(&self, i: u32, j: u32, depth_m: f64) -> Point3<f64> {
        self.world_from_camera * Point3::from(self.intrinsics.pixel_ray(i, j) * depth_m)
    }

    /// The camera's position in the world.
    pub fn eye(&self) -> Point3<f64> {
        Point3::from(self.world_from_camera.translation.vector)
    }

    /// Pixel `(i, j)`'s ray in the world, unit length.
    pub fn world_ray(&self, i: u32, j: u32) -> Vector3<f64> {
        (self.world_from_camera.rotation * self.intrinsics.pixel_ray(i, j)).normalize()
    }

    /// Where pixel `(i, j)`'s ray crosses the horizontal plane at height `z_m`, if it does
    /// (ahead of the camera).
    pub fn on_plane(&self, i: u32, j: u32, z_m: f64) -> Option<Point3<f64>> {
        let eye = self.eye();
        let dir = self.world_ray(i, j);
        let t = (z_m - eye.z) / dir.z;
        (dir.z.abs() > 1e-9 && t > 0.0).then(|| eye + dir * t)
    }
}

/// The optical frame of a camera at `eye` looking at `target`: z toward the target, the
/// image's up (-y) toward world +z, or toward world +y when the view is within 1e-6 of
/// vertical. `None` if the two points are closer than 1 mm.
pub fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Option<Isometry3<f64>> {
    let z = target - eye;
    if z.norm() < 1e-3 {
        return None;
    }
    let z = z.normalize();
    let up = if z.cross(&Vector3::z()).norm() < 1e-6 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    // x = y_down x z ... with y = -up projected: x = z x up (right-handed: x right, y down).
    let x = z.cross(&up).normalize();
    let y = z.cross(&x);
    let rotation = Rotation3::from_basis_unchecked(&[x, y, z]);
    Some(Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&rotation),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn intrinsics() -> Intrinsics {
        Intrinsics {
            width_px: 320,
            height_px: 240,
            fov_y_rad: 60f64.to_radians(),
        }
    }

    #[test]
    fn a_pixel_projects_back_to_itself() {
        let k = intrinsics();
        let p = k.pixel_ray(17, 200) * 1.3;
        let (u, v) = k.project(&p).expect("in front");
        assert!((u - 17.5).abs() < 1e-9 && (v - 200.5).abs() < 1e-9);
        // The top row's ray is half the field of view above the axis.
        let top = k.ray_at_unit_depth(160.0, 0.0);
        assert!((top.y.atan2(top.z) + 30f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn looking_down_the_image_up_is_world_y_and_right_is_world_x() {
        let eye = Point3::new(0.1, 0.2, 1.7);
        let pose = look_at(eye, Point3::new(0.1, 0.2, 0.7)).expect("a view");
        let forward = pose.rotation * Vector3::z();
        assert!((forward + Vector3::z()).norm() < 1e-12);
        assert!((pose.rotation * Vector3::x() - Vector3::x()).norm() < 1e-12);
        assert!((pose.rotation * -Vector3::y() - Vector3::y()).norm() < 1e-12);
        assert!(look_at(eye, eye).is_none());
        // An oblique view keeps the image's up toward the sky.
        let oblique = look_at(eye, Point3::new(1.0, 0.2, 0.7)).expect("a view");
        assert!((oblique.rotation * -Vector3::y()).z > 0.0);
    }

    #[test]
    fn a_ray_meets_a_plane_where_its_depth_says() {
        let view = View {
            world_from_camera: look_at(Point3::new(0.0, 0.0, 1.7), Point3::new(0.0, 0.0, 0.7))
                .expect("a view"),
            intrinsics: intrinsics(),
            depth_range_m: [0.1, 5.0],
            depth_noise_m: 0.0,
            seed: 0,
        };
        let on = view.on_plane(40, 30, 0.7).expect("below the camera");
        let back = view.back_project(40, 30, 1.0);
        assert!((on - back).norm() < 1e-12, "{on} {back}");
    }
}
