//! A scene camera on the cell: where it is at this moment (fixed, or riding on the flange)
//! and its capture, rendered by [`Cell::render`].

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use scene::{Camera, Scene};
use vision::{Capture, Intrinsics, Palette, View};

use crate::Cell;

/// The albedo of every body of `scene`: the cubes' (and the feeders' pieces') `color_rgb`, the fixed colours of the rest.
pub fn palette_of(scene: &Scene) -> Palette {
    Palette::new(
        (scene.cubes.iter())
            .chain(scene.pieces.iter().map(|p| (&p.name, &p.cube)))
            .map(|(name, cube)| (name.clone(), cube.color_rgb))
            .collect(),
    )
}

impl Cell {
    /// Where `camera` is now and what it resolves, its noise seeded by `seed`: a fixed camera
    /// at `position_m` looking at `look_at_m`; a wrist camera at `offset_m` in the flange
    /// frame, its optical axes the flange's turned by `rpy_rad` (URDF's roll, pitch, yaw
    /// about the flange's fixed axes). `None` for a fixed camera whose two points coincide
    /// (validation refuses it).
    pub fn camera_view(&self, camera: &Camera, seed: u64) -> Option<View> {
        let world_from_camera = if camera.mount == "wrist" {
            let [x, y, z] = camera.offset_m;
            let [roll, pitch, yaw] = camera.rpy_rad;
            // nalgebra's Euler angles are URDF's: Rz(yaw) Ry(pitch) Rx(roll). Zero angles give
            // the identity quaternion exactly (cos 0 = 1, sin 0 = 0), so an unturned camera's
            // pose is the bare offset's, bit for bit.
            let tool0_from_camera = Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            );
            self.world_from_tool0() * tool0_from_camera
        } else {
            vision::look_at(
                Point3::from(camera.position_m),
                Point3::from(camera.look_at_m),
            )?
        };
        Some(View {
            world_from_camera,
            intrinsics: Intrinsics {
                width_px: camera.resolution_px[0],
                height_px: camera.resolution_px[1],
                fov_y_rad: camera.fov_deg.to_radians(),
            },
            depth_range_m: camera.depth_range_m,
            depth_noise_m: camera.depth_noise_m,
            seed,
        })
    }

    /// A capture of the camera `name` of `scene` (the scene this cell was built from) now,
    /// its noise seeded by `seed`; `None` if the scene has no such camera.
    pub fn capture(&self, scene: &Scene, name: &str, seed: u64) -> Option<Capture> {
        let camera = scene.cameras.get(name)?;
        let view = self.camera_view(camera, seed)?;
        Some(Capture {
            camera: name.to_string(),
            time_s: self.time_s(),
            frame: self.render(&view, &palette_of(scene)),
            view,
        })
    }
}
