//! Read-only snapshots of the cell for recorders and viewers: what every collider looks like
//! (its shape in its body's frame, a display name and a colour), and where every body is.
//!
//! Everything here is plain `f64` nalgebra: no rapier or glam type leaves this crate. Shapes
//! are the collision shapes, exactly what the physics sees; a shape without a simple form
//! (convex hull, triangle mesh, height field) is given as its bounding box.

use nalgebra::Isometry3;
use rapier3d::prelude::{ColliderHandle, RigidBodyHandle};
use scene::Scene;

use crate::Cell;
use crate::convert::iso_from_pose;
use crate::describe::describe_collider;

/// Colour of the tables, RGB in [0, 1].
pub const TABLE_RGB: [f64; 3] = vision::shade::TABLE_RGB;
/// Colour of the floor.
pub const FLOOR_RGB: [f64; 3] = vision::shade::FLOOR_RGB;
/// Colour of the robot's links (UR light grey-blue).
pub const ROBOT_RGB: [f64; 3] = vision::shade::ROBOT_RGB;
/// Colour of the finger pads.
pub const PAD_RGB: [f64; 3] = vision::shade::PAD_RGB;
/// Colour of a cube the scene does not know (never for a cell built from the same scene).
pub const UNKNOWN_CUBE_RGB: [f64; 3] = [0.5, 0.5, 0.5];

/// The geometry of one collision shape, in its own frame ([`ShapeInfo::body_from_shape`]).
pub use geometry::Shape;

/// One body of the world: a link, a table, a cube or the floor.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyInfo {
    /// Display name: `floor`, `table front`, `cube red`, `link wrist_1_link`.
    pub name: String,
    /// Whether the body never moves (floor, tables, the arm's fixed root).
    pub fixed: bool,
    /// Where it was when the layout was taken.
    pub world_from_body: Isometry3<f64>,
}

/// One collision shape, attached to a body.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeInfo {
    /// Index of its body in [`Layout::bodies`].
    pub body: usize,
    /// Display name, that of its body (`link wrist_1_link`, `table front`, `cube red`).
    pub name: String,
    /// Colour, RGB with each component in [0, 1] (as `color_rgb` in the scene): a cube's `color_rgb` from the scene, the tables grey,
    /// the robot light grey-blue, the pads dark.
    pub color_rgb: [f64; 3],
    /// The shape's frame in its body's frame.
    pub body_from_shape: Isometry3<f64>,
    /// The geometry.
    pub shape: Shape,
}

/// Every body and collision shape of a cell, in a stable order (the order the cell built
/// them): the static description a viewer needs once, and the key to per-frame poses.
///
/// A layout taken from one cell is valid for every cell built from the same scene (the
/// build is deterministic), so one layout serves all the missions of a run.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The bodies.
    pub bodies: Vec<BodyInfo>,
    /// The collision shapes.
    pub shapes: Vec<ShapeInfo>,
    handles: Vec<RigidBodyHandle>,
}

impl Layout {
    /// The index in [`Layout::bodies`] of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The indices in [`Layout::bodies`] of the bodies not in the cell now: a feeder's
    /// pieces not sent yet (disabled: no contact, no pose of their own).
    pub fn absent_bodies(&self, cell: &Cell) -> Vec<usize> {
        let bodies = &cell.world().bodies;
        self.handles
            .iter()
            .enumerate()
            .filter(|(_, handle)| bodies.get(**handle).is_some_and(|b| !b.is_enabled()))
            .map(|(i, _)| i)
            .collect()
    }

    /// The pose of every body now, in [`Layout::bodies`] order; `None` for fixed bodies
    /// (their pose is [`BodyInfo::world_from_body`]) and for bodies `cell` does not have.
    pub fn moving_poses(&self, cell: &Cell) -> Vec<Option<Isometry3<f64>>> {
        let bodies = &cell.world().bodies;
        self.handles
            .iter()
            .zip(&self.bodies)
            .map(|(handle, info)| {
                if info.fixed {
                    return None;
                }
                bodies.get(*handle).map(|b| iso_from_pose(b.position()))
            })
            .collect()
    }
}

impl Cell {
    /// Every body and collision shape of the cell, with colours from `scene` (the scene it
    /// was built from).
    pub fn layout(&self, scene: &Scene) -> Layout {
        let world = self.world();
        let names = self.body_names();
        let pads = self.pad_colliders();
        let mut bodies = Vec::new();
        let mut handles = Vec::new();
        for (handle, body) in world.bodies.iter() {
            handles.push(handle);
            bodies.push(BodyInfo {
                name: names.get(&handle).cloned().unwrap_or_else(|| "body".into()),
                fixed: body.is_fixed(),
                world_from_body: iso_from_pose(body.position()),
            });
        }
        let mut shapes = Vec::new();
        for (collider_handle, collider) in world.colliders.iter() {
            let Some(parent) = collider.parent() else {
                continue;
            };
            let Some(body) = handles.iter().position(|h| *h == parent) else {
                continue;
            };
            let name = bodies[body].name.clone();
            let color_rgb = color_of(&name, collider_handle, pads, scene);
            let body_from_collider = collider
                .position_wrt_parent()
                .map(iso_from_pose)
                .unwrap_or_else(Isometry3::identity);
            let mut push = |body_from_shape: Isometry3<f64>, shape: Shape| {
                shapes.push(ShapeInfo {
                    body,
                    name: name.clone(),
                    color_rgb,
                    body_from_shape,
                    shape,
                });
            };
            for (collider_from_shape, shape) in describe_collider(collider.shape(), false) {
                push(body_from_collider * collider_from_shape, shape);
            }
        }
        Layout {
            bodies,
            shapes,
            handles,
        }
    }
}

fn color_of(
    name: &str,
    collider: ColliderHandle,
    pads: &[ColliderHandle],
    scene: &Scene,
) -> [f64; 3] {
    if let Some(cube) = name.strip_prefix("cube ") {
        return scene
            .cube(cube)
            .map(|c| c.color_rgb)
            .unwrap_or(UNKNOWN_CUBE_RGB);
    }
    if name.starts_with("table ") {
        TABLE_RGB
    } else if name == "floor" {
        FLOOR_RGB
    } else if pads.contains(&collider) {
        PAD_RGB
    } else {
        ROBOT_RGB
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use scene::ValidScene;
    use std::path::Path;

    fn default_cell() -> (ValidScene, Cell) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
        let scene = Scene::load(&path, &[]).expect("the default scene loads");
        let cell = Cell::new(&scene).expect("the cell builds");
        (scene, cell)
    }

    #[test]
    fn layout_names_every_body_and_colours_the_cubes() {
        let (scene, cell) = default_cell();
        let layout = cell.layout(&scene);
        for name in ["floor", "table front", "cube red", "link wrist_1_link"] {
            assert!(layout.body_index(name).is_some(), "no body {name}");
        }
        let red = layout
            .shapes
            .iter()
            .find(|s| s.name == "cube red")
            .expect("the red cube has a shape");
        assert_eq!(red.color_rgb, scene.cubes["red"].color_rgb);
        let h = scene.cubes["red"].size_m / 2.0;
        let Shape::Cuboid { half_extents_m } = red.shape else {
            panic!("a cube is a cuboid, got {:?}", red.shape)
        };
        for e in half_extents_m {
            assert!((e - h).abs() < 1e-6, "{e} vs {h}");
        }
        assert!(layout.shapes.iter().any(|s| s.color_rgb == PAD_RGB));
        // Before the first step the motors hold the start pose.
        for (target, q) in cell.arm_targets().iter().zip(cell.arm_q()) {
            assert!((target - q).abs() < 1e-6, "{target} vs {q}");
        }
        // Moving poses: None for the fixed bodies, the cube where the scene put it.
        let poses = layout.moving_poses(&cell);
        assert_eq!(poses.len(), layout.bodies.len());
        assert!(poses[layout.body_index("floor").expect("floor")].is_none());
        let red = poses[layout.body_index("cube red").expect("red")].expect("red moves");
        let expect = Vector3::from(scene.cubes["red"].position_m);
        assert!((red.translation.vector - expect).norm() < 1e-6);
    }

    #[test]
    fn a_urdf_cylinder_keeps_its_axis_on_z() {
        // The base's cylinders stand upright (URDF z); rapier3d-urdf made
        // them parry cylinders along y, and the snapshot turns the frame back.
        let (scene, cell) = default_cell();
        let layout = cell.layout(&scene);
        // The robot's fixed root (named for whichever link the loader kept).
        let base = layout
            .bodies
            .iter()
            .position(|b| b.fixed && b.name.starts_with("link "))
            .expect("the robot has a fixed root body");
        let cylinder = layout
            .shapes
            .iter()
            .find(|s| s.body == base && matches!(s.shape, Shape::Cylinder { .. }))
            .expect("the base link has a cylinder");
        let world_z = layout.bodies[base].world_from_body.rotation
            * cylinder.body_from_shape.rotation
            * Vector3::z();
        assert!((world_z - Vector3::z()).norm() < 1e-6, "{world_z}");
    }
}
