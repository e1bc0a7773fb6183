//! Perception: the only way the controller reads cube poses.
//!
//! An [`Observation`] is what a camera pipeline would report for one cube: its pose in the
//! world and its size. [`Perception`] wraps the plant's ground truth with optional noise
//! drawn from a seeded [`SplitMix64`] generator, so a noisy run is reproducible from its seed.
//! With the default (zero) noise it returns the truth exactly and draws nothing. Perception
//! never writes cube state.
//!
//! Noise model: the horizontal position (world x and y) gets independent Gaussian noise of
//! standard deviation `position_noise_m`, the yaw (rotation about world z, through the cube's
//! centre) Gaussian noise of `yaw_noise_rad`. The height is left exact: a cube resting on a
//! table has a known height, and vertical noise would drive the fingers into the table.
//! Each observation draws the next numbers of one stream, so the noise depends on the seed
//! and on the order of observations (both deterministic in a mission).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::plant::Plant;

/// A cube as perceived.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Pose of the cube's centre in the world (`world_from_cube`).
    pub world_from_cube: Isometry3<f64>,
    /// Edge length of the cube.
    pub size_m: f64,
}

/// Options of [`Perception`]. `Default` gives the values in the field comments (exact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionOptions {
    /// Standard deviation of the horizontal position noise, per axis (default 0 m: exact).
    pub position_noise_m: f64,
    /// Standard deviation of the yaw noise (default 0 rad: exact).
    pub yaw_noise_rad: f64,
    /// Seed of the noise generator (default 0).
    pub seed: u64,
}

impl Default for PerceptionOptions {
    fn default() -> Self {
        Self {
            position_noise_m: 0.0,
            yaw_noise_rad: 0.0,
            seed: 0,
        }
    }
}

/// SplitMix64 (Steele, Lea and Flood 2014; the seeding generator of `xoshiro`): a tiny
/// deterministic 64-bit generator, good enough for sensor noise. Not cryptographic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box-Muller; one of the pair is discarded to keep the stream simple).
    pub fn next_gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64(); // (0, 1]: ln is finite
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The perception model: ground truth plus optional seeded noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Perception {
    options: PerceptionOptions,
    rng: SplitMix64,
}

impl Default for Perception {
    fn default() -> Self {
        Self::new(PerceptionOptions::default())
    }
}

impl Perception {
    /// A perception model with `options`. Non-finite or negative noise levels are treated
    /// as 0.
    pub fn new(options: PerceptionOptions) -> Self {
        let sane = |x: f64| if x.is_finite() && x > 0.0 { x } else { 0.0 };
        Self {
            options: PerceptionOptions {
                position_noise_m: sane(options.position_noise_m),
                yaw_noise_rad: sane(options.yaw_noise_rad),
                seed: options.seed,
            },
            rng: SplitMix64::new(options.seed),
        }
    }

    /// The options in force (after sanitising).
    pub fn options(&self) -> PerceptionOptions {
        self.options
    }

    /// Observe a cube whose true pose is `world_from_cube_true`.
    pub fn observe_pose(
        &mut self,
        world_from_cube_true: &Isometry3<f64>,
        size_m: f64,
    ) -> Observation {
        let o = self.options;
        if o.position_noise_m == 0.0 && o.yaw_noise_rad == 0.0 {
            return Observation {
                world_from_cube: *world_from_cube_true,
                size_m,
            };
        }
        let dx = o.position_noise_m * self.rng.next_gaussian();
        let dy = o.position_noise_m * self.rng.next_gaussian();
        let dyaw = o.yaw_noise_rad * self.rng.next_gaussian();
        let world_from_cube = Isometry3::from_parts(
            Translation3::from(world_from_cube_true.translation.vector + Vector3::new(dx, dy, 0.0)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), dyaw)
                * world_from_cube_true.rotation,
        );
        Observation {
            world_from_cube,
            size_m,
        }
    }

    /// Observe the cube `name` of edge `size_m` in `plant` (`None` if the plant has no such
    /// cube).
    pub fn observe<P: Plant + ?Sized>(
        &mut self,
        plant: &P,
        name: &str,
        size_m: f64,
    ) -> Option<Observation> {
        plant
            .cube_pose(name)
            .map(|world_from_cube| self.observe_pose(&world_from_cube, size_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::FakePlant;

    fn cube() -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.5, -0.2, 0.825),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3),
        )
    }

    #[test]
    fn zero_noise_is_exact() {
        let mut p = Perception::default();
        for _ in 0..3 {
            assert_eq!(p.observe_pose(&cube(), 0.05).world_from_cube, cube());
        }
    }

    #[test]
    fn noise_is_deterministic_for_a_seed() {
        let options = PerceptionOptions {
            position_noise_m: 0.002,
            yaw_noise_rad: 0.02,
            seed: 42,
        };
        let mut a = Perception::new(options);
        let mut b = Perception::new(options);
        let mut c = Perception::new(PerceptionOptions {
            seed: 43,
            ..options
        });
        let mut differs = false;
        for _ in 0..10 {
            let (oa, ob, oc) = (
                a.observe_pose(&cube(), 0.05),
                b.observe_pose(&cube(), 0.05),
                c.observe_pose(&cube(), 0.05),
            );
            assert_eq!(oa, ob);
            differs |= oa != oc;
            assert_ne!(oa.world_from_cube, cube());
            // Height exact, rotation only about world z.
            assert_eq!(oa.world_from_cube.translation.z, cube().translation.z);
            let tilt = (oa.world_from_cube.rotation * Vector3::z()).angle(&Vector3::z());
            assert!(tilt < 1e-12);
        }
        assert!(differs);
    }

    #[test]
    fn noise_has_the_configured_spread() {
        let mut p = Perception::new(PerceptionOptions {
            position_noise_m: 0.003,
            yaw_noise_rad: 0.0,
            seed: 7,
        });
        let n = 4000;
        let xs: Vec<f64> = (0..n)
            .map(|_| p.observe_pose(&cube(), 0.05).world_from_cube.translation.x - 0.5)
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let std = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(mean.abs() < 0.0003, "{mean}");
        assert!((std - 0.003).abs() < 0.0003, "{std}");
    }

    #[test]
    fn splitmix64_reference_values() {
        // First outputs for seed 0 of the reference implementation (Vigna's splitmix64.c).
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let u = SplitMix64::new(1).next_f64();
        assert!((0.0..1.0).contains(&u));
    }

    #[test]
    fn observes_through_the_plant() {
        let plant = FakePlant::new([0.0; 6], 1.0 / 240.0).with_cube("red", cube());
        let mut p = Perception::default();
        let o = p.observe(&plant, "red", 0.05);
        assert_eq!(o.map(|o| o.world_from_cube), Some(cube()));
        assert!(p.observe(&plant, "blue", 0.05).is_none());
    }

    #[test]
    fn bad_noise_levels_mean_exact() {
        let p = Perception::new(PerceptionOptions {
            position_noise_m: f64::NAN,
            yaw_noise_rad: -1.0,
            seed: 1,
        });
        assert_eq!(p.options().position_noise_m, 0.0);
        assert_eq!(p.options().yaw_noise_rad, 0.0);
    }
}
