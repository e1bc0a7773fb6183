//! Collision shapes and clearance queries for motion planning: the shapes of the robot's
//! parts and of the cell, placed by `f64` nalgebra poses, and the distance between them.
//!
//! This crate owns the plain description of a collision shape ([`Shape`]: boxes, cylinders,
//! spheres, capsules and convex hulls, in metres, serialisable), its compiled form for queries
//! ([`Solid`]), the distance query between two placed solids ([`distance`]), and the data a
//! planner needs to place a robot's collision shapes from its kinematic frames
//! ([`RobotShapes`]), and the robot's allowed-collision matrix ([`SelfCollision`]: which
//! pairs of its own links a planner must keep apart, from the tree and sampled
//! configurations). It wraps parry3d (the collision library rapier is built on) behind that
//! API, so that planning code can check clearances without naming the simulator: besides
//! `sim`, it is the only crate that names parry3d, and no parry type appears in its API.
//!
//! It knows nothing of kinematics (a [`RobotPart`] says which frame it rides on; the caller
//! computes where that frame is), of scenes, of rapier or of time.
//!
//! ```
//! use geometry::{Shape, Solid, distance};
//! use nalgebra::Isometry3;
//!
//! let table = Solid::new(&Shape::Cuboid { half_extents_m: [0.2, 0.2, 0.35] });
//! let ball = Solid::new(&Shape::Ball { radius_m: 0.05 });
//! let gap = distance(
//!     &Isometry3::translation(0.0, 0.0, 0.35),
//!     &table,
//!     &Isometry3::translation(0.0, 0.0, 0.8),
//!     &ball,
//! );
//! assert!((gap - 0.05).abs() < 1e-6);
//! ```
//!
//! Precision: queries run in `f32` (parry's build in this workspace), so distances carry an
//! error of about 1e-6 m over the cell's extent; planners use clearances of millimetres.

mod robot;
mod self_collision;
mod shape;

pub use robot::{PartKind, RobotPart, RobotShapes};
pub use self_collision::{
    DEFAULT_SAMPLES, DEFAULT_SEED, HELD_CUBE, LinkPair, PairRule, SELF_CLEARANCE_M, SelfCollision,
    SelfCollisionInput,
};
pub use shape::{Shape, Solid, distance, distance_at_least, intersects};
