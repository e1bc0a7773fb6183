//! Denavit–Hartenberg parameters of the Universal Robots arms (CB3 and e-Series). Owns the
//! published numbers and their sources; knows nothing of joint limits, tools or frames other
//! than the DH ones.
//!
//! Convention: standard (distal) DH as UR publishes it. The transform from DH frame `i-1` to
//! frame `i` is `Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i)`; UR's "a" is Wikipedia's "r".
//! Every UR arm has the same structure: `d2 = d3 = 0`, `a1 = a4 = a5 = a6 = 0`, the twists
//! [`ALPHA_RAD`], and no joint-angle offsets (the joint values are the ones the pendant shows).

use std::f64::consts::FRAC_PI_2;

/// Link twists `alpha_1 ..= alpha_6` (rad), the same for every UR arm
/// (UR, "DH Parameters for calculations of kinematics and dynamics").
pub const ALPHA_RAD: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];

/// The six non-zero DH lengths of a UR arm, in metres (`a2`, `a3` are negative on every UR).
///
/// The field names follow the DH table rather than the project's `_m` suffix rule, so that
/// they read like the published table; every field is a length in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhParams {
    /// Offset along z0 from the base to the shoulder axis (m).
    pub d1: f64,
    /// Upper-arm length (shoulder to elbow), along x1 (m); negative.
    pub a2: f64,
    /// Forearm length (elbow to wrist 1), along x2 (m); negative.
    pub a3: f64,
    /// Offset along z3 from the arm plane to wrist 1 (the shoulder "cylinder" radius) (m).
    pub d4: f64,
    /// Offset along z4 from wrist 1 to wrist 2 (m).
    pub d5: f64,
    /// Offset along z5 from wrist 2 to the flange (tool0) (m).
    pub d6: f64,
}

// Sources of the numbers below:
// - UR5 (CB3): "UR5 serie 3" table of the UR CB3 manual appendix "Robot DH Parameter", the same
//   numbers as ros-industrial/universal_robot `config/ur5/physical_parameters.yaml`
//   (robot-facts.md section 1.1).
// - UR5e: UR's support article "DH Parameters for calculations of kinematics and dynamics"
//   (robot-facts.md section 1.1).
// - UR3, UR10 (CB3) and UR3e, UR10e: UR's published table in the same article
//   (values as UR publishes them; not re-checked against a stored copy).
impl DhParams {
    /// UR3 (CB3), from UR's published DH table.
    pub const fn ur3() -> Self {
        Self {
            d1: 0.1519,
            a2: -0.24365,
            a3: -0.21325,
            d4: 0.11235,
            d5: 0.08535,
            d6: 0.0819,
        }
    }

    /// UR5 (CB3, "serie 3"), from the UR CB3 manual's DH table (robot-facts.md section 1.1).
    pub const fn ur5() -> Self {
        Self {
            d1: 0.089159,
            a2: -0.425,
            a3: -0.39225,
            d4: 0.10915,
            d5: 0.09465,
            d6: 0.0823,
        }
    }

    /// UR10 (CB3), from UR's published DH table.
    pub const fn ur10() -> Self {
        Self {
            d1: 0.1273,
            a2: -0.612,
            a3: -0.5723,
            d4: 0.163941,
            d5: 0.1157,
            d6: 0.0922,
        }
    }

    /// UR3e, from UR's published DH table.
    pub const fn ur3e() -> Self {
        Self {
            d1: 0.15185,
            a2: -0.24355,
            a3: -0.2132,
            d4: 0.13105,
            d5: 0.08535,
            d6: 0.0921,
        }
    }

    /// UR5e, from UR's DH article (robot-facts.md section 1.1).
    pub const fn ur5e() -> Self {
        Self {
            d1: 0.1625,
            a2: -0.425,
            a3: -0.3922,
            d4: 0.1333,
            d5: 0.0997,
            d6: 0.0996,
        }
    }

    /// UR10e, from UR's published DH table.
    pub const fn ur10e() -> Self {
        Self {
            d1: 0.1807,
            a2: -0.6127,
            a3: -0.57155,
            d4: 0.17415,
            d5: 0.11985,
            d6: 0.11655,
        }
    }

    /// The DH `d` column `[d1, 0, 0, d4, d5, d6]` (m).
    pub const fn d_m(&self) -> [f64; 6] {
        [self.d1, 0.0, 0.0, self.d4, self.d5, self.d6]
    }

    /// The DH `a` column `[0, a2, a3, 0, 0, 0]` (m).
    pub const fn a_m(&self) -> [f64; 6] {
        [0.0, self.a2, self.a3, 0.0, 0.0, 0.0]
    }

    /// Largest distance from the shoulder (frame 1) to wrist 1 (frame 3 origin): `|a2| + |a3|` (m).
    pub fn max_elbow_reach_m(&self) -> f64 {
        self.a2.abs() + self.a3.abs()
    }

    /// Smallest distance from the shoulder to wrist 1, elbow folded: `||a2| - |a3||` (m).
    pub fn min_elbow_reach_m(&self) -> f64 {
        (self.a2.abs() - self.a3.abs()).abs()
    }

    /// True when every length is finite.
    pub fn is_finite(&self) -> bool {
        [self.d1, self.a2, self.a3, self.d4, self.d5, self.d6]
            .iter()
            .all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ur5_zero_pose_lengths_match_robot_facts() {
        // robot-facts.md 1.1: at q = 0 the flange is at (-(|a2|+|a3|), -(d4+d6), d1-d5).
        let dh = DhParams::ur5();
        assert!((dh.max_elbow_reach_m() - 0.81725).abs() < 1e-15);
        assert!((dh.d4 + dh.d6 - 0.19145).abs() < 1e-15);
        assert!((dh.d1 - dh.d5 + 0.005491).abs() < 1e-15);
    }

    #[test]
    fn every_model_has_the_ur_structure() {
        for dh in [
            DhParams::ur3(),
            DhParams::ur5(),
            DhParams::ur10(),
            DhParams::ur3e(),
            DhParams::ur5e(),
            DhParams::ur10e(),
        ] {
            assert!(dh.is_finite());
            assert!(dh.a2 < 0.0 && dh.a3 < 0.0);
            assert!(dh.d1 > 0.0 && dh.d4 > 0.0 && dh.d5 > 0.0 && dh.d6 > 0.0);
            assert!(dh.min_elbow_reach_m() > 0.0);
        }
    }
}
