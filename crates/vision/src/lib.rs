//! The camera and what is seen through it: a pinhole RGB-D camera model (`camera`), its
//! images and their PNG files (`frame`), the lighting and the colours of the cell (`shade`),
//! and perception from pixels: segmentation by colour (`segment`) and a cube's pose fitted
//! to a region's colour and depth (`fit`, `detect`).
//!
//! It knows nothing of rapier, scenes or robots: the simulator renders a [`Frame`] for a
//! [`View`] (by ray casting its colliders), and the runner turns [`Detection`]s into the
//! poses it plans with. Every function here is a pure function of its inputs, and the depth
//! noise of a pixel depends only on the capture's seed and the pixel, so a capture is the same
//! on any number of threads.
//!
//! ```
//! use nalgebra::Point3;
//! use vision::{Intrinsics, look_at};
//!
//! let k = Intrinsics { width_px: 320, height_px: 240, fov_y_rad: 60f64.to_radians() };
//! let world_from_camera = look_at(Point3::new(0.0, 0.0, 1.7), Point3::new(0.0, 0.0, 0.7)).unwrap();
//! // The centre of the image looks straight down.
//! let ray = world_from_camera.rotation * k.ray_at_unit_depth(160.0, 120.0);
//! assert!((ray.normalize().z + 1.0).abs() < 1e-12);
//! ```

pub mod camera;
pub mod detect;
pub mod fit;
pub mod frame;
pub mod noise;
pub mod segment;
pub mod shade;

pub use camera::{Intrinsics, View, look_at};
pub use detect::{Detection, Detections, Rejected, detect};
pub use fit::{CubeFit, FitFailure};
pub use frame::{Capture, Frame};
pub use segment::ColorClass;
pub use shade::Palette;
