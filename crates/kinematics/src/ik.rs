//! Analytic inverse kinematics of the UR family: every real solution (up to eight), labelled by
//! branch, wrapped to (-pi, pi], with singular and unreachable poses reported as values. Owns
//! the solver and its tolerances; knows nothing of joint limits, tools or `base_link` (those
//! live in [`crate::UrModel`]).
//!
//! The derivation follows the seed report (theta1 from the wrist centre seen from above,
//! theta5 and theta6 from the orientation, then a planar 3R arm for theta2..theta4), with every
//! `acos`/`asin` replaced by an `atan2` of a sine and cosine that are computed separately, so the
//! solution keeps full precision at the singularities where those functions lose half the digits:
//! - shoulder: `phi = atan2(sqrt(r^2 - d4^2), d4)` (`r` is the wrist-centre distance from the
//!   base axis) instead of `acos(d4 / r)`;
//! - wrist: `sin theta5 = +-|(zx, zy)|`, `cos theta5 = zz`, where `(zx, zy, zz)` is `z1` seen in
//!   the flange frame, instead of `acos((P61z - d4) / d6)` (the two are equal for any rigid pose);
//! - elbow: `sin theta3` from the factored law of cosines
//!   `(l_max^2 - n^2)(n^2 - l_min^2)`, `theta2` from two `atan2`s instead of an `asin`.
//!
//! Frames of the DH model, in frame-1 coordinates (`x1 = (c1, s1, 0)`, `y1 = z0`,
//! `z1 = (s1, -c1, 0)`): joints 2, 3, 4 turn about `z1`, and frame 4 has `y4 = z1`.

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt;

use crate::Joints;
use crate::angles::wrap_to_pi;
use crate::dh::DhParams;

/// How far (m) a pose may lie outside a workspace boundary (the reach sphere, the inner fold
/// limit, the shoulder cylinder) and still be solved, by clamping onto the boundary.
///
/// The clamped solution misses the target by at most this distance.
pub const BOUNDARY_TOLERANCE_M: f64 = 1e-9;

/// Below this `|sin theta5|` the wrist is singular: theta6 is taken from the caller's reference
/// (or, if the arm cannot reach with that theta6, the nearest one it can) and the result is
/// marked degenerate. Treating such a pose as singular moves the flange by
/// at most about this fraction of a radian times the wrist lengths, far below 1e-9 m.
pub const WRIST_SINGULARITY_TOLERANCE: f64 = 1e-10;

/// Which way the shoulder is turned (the two theta1 solutions).
///
/// `Left` is `theta1 = psi + phi + pi/2` in the seed's notation (`phi >= 0`): seen from the base
/// axis looking horizontally towards the wrist, the wrist offset `d4` lies to the left of the
/// arm plane, and the arm reaches along `-x1`. `q = 0` is `Left`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Shoulder {
    /// `theta1 = psi + phi + pi/2`; contains `q = 0`.
    Left,
    /// `theta1 = psi - phi + pi/2`.
    Right,
}

/// Which of the two planar-arm solutions (the sign of theta3 relative to the shoulder branch).
///
/// `Up`: the elbow is above the line from the shoulder to wrist 1 when the arm reaches
/// forward (`a2 * a3 * sin theta3 > 0` on the left shoulder, `< 0` on the right).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Elbow {
    /// Elbow above the shoulder-wrist line (UR's usual posture).
    Up,
    /// Elbow below the shoulder-wrist line.
    Down,
}

/// Which of the two theta5 solutions (the sign of theta5 relative to the shoulder branch).
///
/// `Down`: `sin theta5 < 0` on the left shoulder, `> 0` on the right. With the tool pointing
/// down this is the posture with wrist 2 beyond wrist 1 as seen from the base, as in UR's
/// usual ready pose `[0, -pi/2, pi/2, -pi/2, -pi/2, 0]` (left / up / down).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Wrist {
    /// `sin theta5 > 0` on the left shoulder, `< 0` on the right.
    Up,
    /// `sin theta5 < 0` on the left shoulder, `> 0` on the right.
    Down,
}

/// The analytic branch of one IK solution. Labels name branches of the closed-form solution,
/// so a branch varies continuously with the pose away from singularities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Branch {
    /// Theta1 branch.
    pub shoulder: Shoulder,
    /// Theta3 branch.
    pub elbow: Elbow,
    /// Theta5 branch.
    pub wrist: Wrist,
}

impl Branch {
    /// All eight branches, shoulder-major, in the order [`IkResult::solutions`] uses.
    pub const ALL: [Branch; 8] = {
        use Elbow as E;
        use Shoulder as S;
        use Wrist as W;
        const fn b(shoulder: S, wrist: W, elbow: E) -> Branch {
            Branch {
                shoulder,
                elbow,
                wrist,
            }
        }
        [
            b(S::Left, W::Up, E::Up),
            b(S::Left, W::Up, E::Down),
            b(S::Left, W::Down, E::Up),
            b(S::Left, W::Down, E::Down),
            b(S::Right, W::Down, E::Down),
            b(S::Right, W::Down, E::Up),
            b(S::Right, W::Up, E::Down),
            b(S::Right, W::Up, E::Up),
        ]
    };
}

impl fmt::Display for Shoulder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Shoulder::Left => "left",
            Shoulder::Right => "right",
        })
    }
}

impl fmt::Display for Elbow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Elbow::Up => "up",
            Elbow::Down => "down",
        })
    }
}

impl fmt::Display for Wrist {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Wrist::Up => "up",
            Wrist::Down => "down",
        })
    }
}

/// `shoulder/elbow/wrist`, e.g. `left/up/down`.
impl fmt::Display for Branch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}/{}", self.shoulder, self.elbow, self.wrist)
    }
}

/// One IK solution: joint values (rad), each wrapped to (-pi, pi], and its branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint values (rad), `shoulder_pan_joint` ..= `wrist_3_joint`.
    pub q: Joints,
    /// The analytic branch this solution belongs to.
    pub branch: Branch,
}

/// Why a pose has no IK solution. An outcome, not an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unreachable {
    /// Wrist 1 would have to be farther from the shoulder than the stretched arm (`|a2| + |a3|`).
    BeyondReach,
    /// Wrist 1 would have to be nearer the shoulder than the folded arm (`||a2| - |a3||`).
    TooCloseToShoulder,
    /// The wrist centre (DH frame 5) is inside the cylinder of radius `d4` around the base axis.
    InsideShoulderCylinder,
    /// The flange cannot be at this distance from the arm plane (`|P61z - d4| > d6`). For a
    /// rigid pose this only happens through rounding; it is kept for completeness.
    WristOrientation,
    /// The pose, the q6 reference or the model contains a NaN or an infinity.
    NonFinite,
}

impl fmt::Display for Unreachable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Unreachable::BeyondReach => {
                "the pose is beyond the arm's reach: wrist 1 would be farther from the shoulder \
                 than the stretched arm (|a2| + |a3|)"
            }
            Unreachable::TooCloseToShoulder => {
                "the pose is too close to the shoulder: wrist 1 would be nearer the shoulder than \
                 the folded arm (||a2| - |a3||)"
            }
            Unreachable::InsideShoulderCylinder => {
                "the wrist centre is inside the unreachable cylinder of radius d4 around the base axis"
            }
            Unreachable::WristOrientation => {
                "the tool orientation cannot be reached with the wrist centre where it is \
                 (|P61z - d4| > d6)"
            }
            Unreachable::NonFinite => "the pose, the q6 reference or the model contains a non-finite number",
        })
    }
}

/// All IK solutions of one pose, in a fixed array (no heap allocation).
///
/// Solutions are ordered shoulder left before right, then by wrist, then by elbow (the order of
/// [`Branch::ALL`], with missing branches left out). At a singularity where two branches meet
/// (shoulder: wrist centre exactly `d4` from the base axis; elbow: arm stretched or folded;
/// wrist: `sin theta5 = 0`) both labels are kept, with equal joint values, so a caller that
/// follows one branch still finds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkResult {
    solutions: [IkSolution; 8],
    len: usize,
    /// Wrist singularity per shoulder branch (left, right).
    degenerate: [bool; 2],
    shoulder_singular: bool,
    elbow_singular: bool,
    unreachable: Option<Unreachable>,
}

const PLACEHOLDER: IkSolution = IkSolution {
    q: [0.0; 6],
    branch: Branch::ALL[0],
};

impl IkResult {
    fn empty() -> Self {
        Self {
            solutions: [PLACEHOLDER; 8],
            len: 0,
            degenerate: [false; 2],
            shoulder_singular: false,
            elbow_singular: false,
            unreachable: None,
        }
    }

    fn unreachable_because(reason: Unreachable) -> Self {
        Self {
            unreachable: Some(reason),
            ..Self::empty()
        }
    }

    fn push(&mut self, solution: IkSolution) {
        if let Some(slot) = self.solutions.get_mut(self.len) {
            *slot = solution;
            self.len += 1;
        }
    }

    /// The solutions found, at most eight.
    pub fn solutions(&self) -> &[IkSolution] {
        &self.solutions[..self.len]
    }

    /// Iterator over the solutions.
    pub fn iter(&self) -> std::slice::Iter<'_, IkSolution> {
        self.solutions().iter()
    }

    /// Number of solutions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there is no solution (then [`IkResult::unreachable`] says why).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// True at the wrist singularity (`|sin theta5| <` [`WRIST_SINGULARITY_TOLERANCE`]) of some
    /// shoulder branch: that branch has infinitely many solutions, and the ones returned take
    /// theta6 from the reference (or, when the arm cannot reach wrist 1 with that theta6, the
    /// nearest theta6 it can; those solutions then have the arm stretched or folded). Use [`IkResult::is_degenerate_for`] to tell the branches apart
    /// (the other shoulder branch of the same pose is normally not singular).
    pub fn is_degenerate(&self) -> bool {
        self.degenerate[0] || self.degenerate[1]
    }

    /// True when the solutions of this shoulder branch are at the wrist singularity and take
    /// theta6 from the reference.
    pub fn is_degenerate_for(&self, shoulder: Shoulder) -> bool {
        match shoulder {
            Shoulder::Left => self.degenerate[0],
            Shoulder::Right => self.degenerate[1],
        }
    }

    /// True when the wrist centre is within [`BOUNDARY_TOLERANCE_M`] of the shoulder cylinder:
    /// the left and right solutions coincide.
    pub fn is_shoulder_singular(&self) -> bool {
        self.shoulder_singular
    }

    /// True when some branch has the arm within [`BOUNDARY_TOLERANCE_M`] of fully stretched or
    /// fully folded: its elbow up and down solutions coincide.
    pub fn is_elbow_singular(&self) -> bool {
        self.elbow_singular
    }

    /// Why there is no solution; `None` whenever there is at least one.
    pub fn unreachable(&self) -> Option<Unreachable> {
        if self.len == 0 {
            self.unreachable
        } else {
            None
        }
    }

    /// The solution of one branch, if that branch exists for this pose.
    pub fn get(&self, branch: Branch) -> Option<&IkSolution> {
        self.iter().find(|s| s.branch == branch)
    }
}

impl<'a> IntoIterator for &'a IkResult {
    type Item = &'a IkSolution;
    type IntoIter = std::slice::Iter<'a, IkSolution>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Positions farther than this from the base (m) are beyond reach without further ado.
const FAR_AWAY_M: f64 = 1e6;

/// Keeps the most telling reason among the branches that failed.
fn worse(current: Option<Unreachable>, new: Unreachable) -> Option<Unreachable> {
    fn rank(u: Unreachable) -> u8 {
        match u {
            Unreachable::NonFinite => 4,
            Unreachable::BeyondReach => 3,
            Unreachable::TooCloseToShoulder => 2,
            Unreachable::InsideShoulderCylinder => 1,
            Unreachable::WristOrientation => 0,
        }
    }
    match current {
        Some(c) if rank(c) >= rank(new) => Some(c),
        _ => Some(new),
    }
}

/// Theta6 at the wrist singularity: the reference, or, when the planar arm cannot reach wrist 1
/// with it, the nearest theta6 that it can reach.
///
/// At `sin theta5 = 0` the flange x/y axes lie in the arm plane and `z4 = -(s6 x6 + c6 y6)`
/// turns with theta6, so wrist 1 (`p4 = p5 - d5 z4`) runs round a circle of radius `d5` about
/// the wrist centre. With `w` the wrist centre relative to the shoulder in frame-1 coordinates,
/// `|p4|^2 = |w|^2 + d5^2 + 2 d5 rho cos(theta6 - beta)`, where `rho cos beta = w.Y`,
/// `rho sin beta = w.X` (`X`, `Y` the in-plane flange axes). Requiring
/// `l_min <= |p4| <= l_max` bounds `|theta6 - beta|` to `[delta_a, delta_b]`.
fn singular_theta6(
    dh: &DhParams,
    x6: &Vector3<f64>,
    y6: &Vector3<f64>,
    p05: &Vector3<f64>,
    c1: f64,
    s1: f64,
    q6_reference: f64,
) -> f64 {
    let in_plane = |v: &Vector3<f64>| (v.x * c1 + v.y * s1, v.z);
    let (xx, xy) = in_plane(x6);
    let (yx, yy) = in_plane(y6);
    let (wx, wy) = (p05.x * c1 + p05.y * s1, p05.z - dh.d1);
    let a = wx * xx + wy * xy;
    let b = wx * yx + wy * yy;
    let rho = a.hypot(b);
    let scale = 2.0 * dh.d5 * rho;
    if scale <= f64::MIN_POSITIVE {
        return q6_reference;
    }
    let k = wx * wx + wy * wy + dh.d5 * dh.d5;
    let l_max = dh.max_elbow_reach_m();
    let l_min = dh.min_elbow_reach_m();
    let hi = (l_max * l_max - k) / scale;
    let lo = (l_min * l_min - k) / scale;
    if hi < -1.0 || lo > 1.0 || lo > hi {
        // No theta6 reaches: the branch is reported unreachable by the caller.
        return q6_reference;
    }
    let delta_a = hi.clamp(-1.0, 1.0).acos();
    let delta_b = lo.clamp(-1.0, 1.0).acos();
    let beta = a.atan2(b);
    let delta_ref = wrap_to_pi(q6_reference - beta);
    let magnitude = delta_ref.abs();
    if magnitude >= delta_a && magnitude <= delta_b {
        return q6_reference;
    }
    let clamped = magnitude.clamp(delta_a, delta_b);
    beta + if delta_ref < 0.0 { -clamped } else { clamped }
}

/// Solves `base_from_tool0 = (rotation, position)` for every branch.
///
/// `rotation` must be a rotation matrix (columns: the flange axes in the DH base frame).
pub(crate) fn solve_tool0(
    dh: &DhParams,
    rotation: &Matrix3<f64>,
    position: &Vector3<f64>,
    q6_reference: f64,
) -> IkResult {
    if !(rotation.iter().all(|v| v.is_finite())
        && position.iter().all(|v| v.is_finite())
        && q6_reference.is_finite()
        && dh.is_finite())
    {
        return IkResult::unreachable_because(Unreachable::NonFinite);
    }
    let x6: Vector3<f64> = rotation.column(0).into_owned();
    let y6: Vector3<f64> = rotation.column(1).into_owned();
    let z6: Vector3<f64> = rotation.column(2).into_owned();

    // theta1: the wrist centre (frame 5 origin) seen from above lies d4 off the arm plane.
    if position.amax() > FAR_AWAY_M {
        // Keeps every square below overflow; no UR reaches this far.
        return IkResult::unreachable_because(Unreachable::BeyondReach);
    }
    let p05 = position - z6 * dh.d6;
    let r = (p05.x * p05.x + p05.y * p05.y).sqrt();
    if r < dh.d4 - BOUNDARY_TOLERANCE_M || r <= f64::MIN_POSITIVE {
        return IkResult::unreachable_because(Unreachable::InsideShoulderCylinder);
    }
    // Horizontal reach of the wrist centre along x1, |u| = sqrt(r^2 - d4^2), clamped at the cylinder.
    let u_abs = if r > dh.d4 {
        ((r - dh.d4) * (r + dh.d4)).sqrt()
    } else {
        0.0
    };
    // |(u vx - d4 vy, d4 vx + u vy)| = r * hypot(u, d4); equal to r^2 unless clamped.
    let norm1 = r * (u_abs * u_abs + dh.d4 * dh.d4).sqrt();

    let l_max = dh.max_elbow_reach_m();
    let l_min = dh.min_elbow_reach_m();
    let a2a3 = dh.a2 * dh.a3;
    let (a2_sq, a3_sq) = (dh.a2 * dh.a2, dh.a3 * dh.a3);
    let two_a2a3 = 2.0 * a2a3;
    let s3_scale = 1.0 / two_a2a3.abs();
    let degenerate_sin5 = WRIST_SINGULARITY_TOLERANCE;

    let mut out = IkResult::empty();
    out.shoulder_singular = (r - dh.d4).abs() <= BOUNDARY_TOLERANCE_M;
    let mut reason = None;

    for shoulder in [Shoulder::Left, Shoulder::Right] {
        let left = shoulder == Shoulder::Left;
        // Wrist centre horizontally: v = u x1 + d4 z1, with u <= 0 on the left branch.
        let u = if left { -u_abs } else { u_abs };
        let c1 = (u * p05.x - dh.d4 * p05.y) / norm1;
        let s1 = (dh.d4 * p05.x + u * p05.y) / norm1;
        let theta1 = wrap_to_pi(s1.atan2(c1));

        // z1 seen from the flange: (cos q6 sin q5, -sin q6 sin q5, cos q5).
        let zx = x6.x * s1 - x6.y * c1;
        let zy = y6.x * s1 - y6.y * c1;
        let zz = z6.x * s1 - z6.y * c1;
        // The flange's distance from the arm plane, d4 + d6 cos q5 (the seed's P61z).
        let p61z = position.x * s1 - position.y * c1;
        if (p61z - dh.d4).abs() > dh.d6 + BOUNDARY_TOLERANCE_M {
            reason = worse(reason, Unreachable::WristOrientation);
            continue;
        }
        let s5_abs = (zx * zx + zy * zy).sqrt();
        let degenerate = s5_abs < degenerate_sin5;
        out.degenerate[usize::from(!left)] = degenerate;
        let theta6_singular = if degenerate {
            singular_theta6(dh, &x6, &y6, &p05, c1, s1, q6_reference)
        } else {
            q6_reference
        };

        // Wrist branch +1 (sin theta5 >= 0). Away from the singularity the other branch is its
        // mirror: theta5 -> -theta5, theta6 -> theta6 + pi, x4 -> -x4, z4 -> -z4 (so
        // theta234 -> theta234 + pi), which saves half the atan2 calls.
        let c5 = zz;
        let theta5 = s5_abs.atan2(c5);
        let (s6, c6, theta6) = if degenerate {
            let (s, c) = theta6_singular.sin_cos();
            (s, c, theta6_singular)
        } else {
            let s = -zy / s5_abs;
            let c = zx / s5_abs;
            (s, c, s.atan2(c))
        };
        // Frame 4 axes in the base frame: x4 = c5 c6 x6 - c5 s6 y6 - s5 z6, z4 = -(s6 x6 + c6 y6).
        let x4_without_s5 = x6 * (c5 * c6) - y6 * (c5 * s6);
        let x4 = x4_without_s5 - z6 * s5_abs;
        let z4 = -(x6 * s6 + y6 * c6);
        let theta234 = x4.z.atan2(x4.x * c1 + x4.y * s1);
        let mirrored = if degenerate {
            // Same theta6 on both branches; only the (negligible) s5 term of x4 changes sign.
            let x4 = x4_without_s5 + z6 * s5_abs;
            (
                (-s5_abs).atan2(c5),
                theta6,
                x4.z.atan2(x4.x * c1 + x4.y * s1),
                z4,
            )
        } else {
            (-theta5, theta6 + PI, theta234 + PI, -z4)
        };

        for (wrist_sign, (theta5, theta6, theta234, z4)) in
            [(1.0_f64, (theta5, theta6, theta234, z4)), (-1.0, mirrored)]
        {
            // Planar arm: wrist 1 (frame 3 origin) in frame-1 coordinates (x1, y1 = z0).
            let p04 = p05 - z4 * dh.d5;
            let px = p04.x * c1 + p04.y * s1;
            let py = p04.z - dh.d1;
            let n2 = px * px + py * py;
            let n = n2.sqrt();
            if n > l_max + BOUNDARY_TOLERANCE_M {
                reason = worse(reason, Unreachable::BeyondReach);
                continue;
            }
            if n < l_min - BOUNDARY_TOLERANCE_M {
                reason = worse(reason, Unreachable::TooCloseToShoulder);
                continue;
            }
            out.elbow_singular |=
                n >= l_max - BOUNDARY_TOLERANCE_M || n <= l_min + BOUNDARY_TOLERANCE_M;
            let c3 = ((n2 - a2_sq - a3_sq) / two_a2a3).clamp(-1.0, 1.0);
            let s3_sq = (l_max - n) * (l_max + n) * (n - l_min) * (n + l_min);
            let s3_abs = s3_sq.max(0.0).sqrt() * s3_scale;
            // theta3 = +-atan2(s3, c3). theta2 = angle(P13) - angle(v) with
            // v = (a2 + a3 c3, +-a3 s3), i.e. atan2(v x P13, v . P13).
            let theta3 = s3_abs.atan2(c3);
            let (va, vb) = (dh.a2 + dh.a3 * c3, dh.a3 * s3_abs);

            let wrist = if (wrist_sign < 0.0) == left {
                Wrist::Down
            } else {
                Wrist::Up
            };
            for elbow_sign in [1.0_f64, -1.0] {
                let vb = elbow_sign * vb;
                let theta3 = elbow_sign * theta3;
                let theta2 = (va * py - vb * px).atan2(va * px + vb * py);
                let theta4 = theta234 - theta2 - theta3;
                let elbow = if (elbow_sign * a2a3 > 0.0) == left {
                    Elbow::Up
                } else {
                    Elbow::Down
                };
                out.push(IkSolution {
                    q: [
                        theta1,
                        wrap_to_pi(theta2),
                        wrap_to_pi(theta3),
                        wrap_to_pi(theta4),
                        wrap_to_pi(theta5),
                        wrap_to_pi(theta6),
                    ],
                    branch: Branch {
                        shoulder,
                        elbow,
                        wrist,
                    },
                });
            }
        }
    }
    if out.len == 0 {
        out.unreachable = reason;
        out.degenerate = [false; 2];
        out.shoulder_singular = false;
        out.elbow_singular = false;
    }
    out
}
