//! How far a check may step: the displacement bounds at a path's start ([`Reach`]), how much
//! a step closes each pair ([`Closing`]), the farthest step every pair's slack allows
//! ([`farthest_fit`]), and how a path leaves a start within the clearance ([`leave_start`]).

use nalgebra::Isometry3;

use super::{Checker, Pair, Scan};

/// The displacement bounds per radian of each joint at a path's start
/// ([`super::Checker::reach`]).
#[derive(Clone, Copy)]
pub(super) struct Reach {
    /// Of any point of the robot (and what it carries): the knots' spacing.
    pub rho: [f64; 6],
    /// `by_frame[f][j]`: of any point riding on frame `f`, relative to the frames before
    /// joint `j + 1` ([`geometry::RobotShapes::reach_bounds_by_frame_m`]): a pair's closing.
    pub by_frame: [[f64; 6]; 7],
}

/// How much a pair's gap can close between two knots, for every range of joints `lo..hi`
/// that can move a pair (computed once per step rather than once per pair: a check has a few
/// hundred pairs and only 21 ranges).
pub(super) struct Closing(pub [[f64; 7]; 7]);

impl Closing {
    /// Between two knots whose joints have travelled `from` and `to` (cumulative |dq| per
    /// joint): `sum(by_frame[hi][j] (to[j] - from[j]))` over `j` in `lo..hi`. A pair's
    /// joints `lo..hi` end at its mover's frame `hi` (the frame of the part that moves
    /// against the world, the later of two robot parts, frame 6 for the held cube), so only
    /// what rides on that frame counts, not the whole robot beyond joint `j + 1`.
    pub fn between(reach: &Reach, from: &[f64; 6], to: &[f64; 6]) -> Closing {
        let mut table = [[0.0; 7]; 7];
        for (hi, rho) in reach.by_frame.iter().enumerate().skip(1) {
            let mut sum = 0.0;
            for lo in (0..hi).rev() {
                sum += rho[lo] * (to[lo] - from[lo]);
                table[lo][hi] = sum;
            }
        }
        Closing(table)
    }

    /// How much `pair`'s gap can close, m.
    pub fn of(&self, pair: &Pair<'_>) -> f64 {
        self.0[pair.joints.0][pair.joints.1]
    }
}

/// The farthest knot after `k`, up to `limit`, that every pair's slack reaches: a step is
/// safe when every range of joints `lo..hi` closes the pairs it moves by no more than their
/// least slack `slack[lo][hi]`. At least the next knot: knots are at most
/// [`KNOT_SPACING_M`](super::KNOT_SPACING_M) of bound apart, so that much is the check's resolution.
pub(super) fn farthest_fit(
    reach: &Reach,
    travel: &[[f64; 6]],
    k: usize,
    limit: usize,
    slack: &[[f64; 7]; 6],
) -> usize {
    let fits = |n: usize| {
        let closing = Closing::between(reach, &travel[k], &travel[n]);
        (0..6).all(|lo| (lo + 1..=6).all(|hi| closing.0[lo][hi] <= slack[lo][hi]))
    };
    let (mut next, mut hi) = (k + 1, limit);
    while next < hi {
        let mid = (next + hi).div_ceil(2);
        if fits(mid) {
            next = mid;
        } else {
            hi = mid - 1;
        }
    }
    next
}

/// Lets a path leave a start that is already within the clearance of something (the
/// UR10e's home pose 4 mm from a pillar, `wide` seed 8: every move from it was refused at 0 %):
/// each such pair, measured exactly at the first knot, keeps half the distance it starts at
/// instead. A pair that starts touching (0 m) stays blocked. Only a real state of the robot
/// starts a path this way; the search's nodes are all clear. Whether any pair was eased.
fn leave_start(pairs: &mut [Pair<'_>], clearance_m: f64) -> bool {
    let mut eased = false;
    for pair in pairs.iter_mut() {
        if pair.bound_m > 0.0 && pair.bound_m < pair.clearance_m(clearance_m) {
            pair.floor_m = pair.bound_m / 2.0;
            eased = true;
        }
    }
    eased
}

impl Checker<'_> {
    /// [`Self::scan`], and at a path's `first` knot scanned again when a pair starts within
    /// its clearance ([`leave_start`]).
    pub(super) fn scan_knot(
        &self,
        pairs: &mut [Pair<'_>],
        world_from_frames: &[Isometry3<f64>; 7],
        clearance_m: f64,
        refresh: bool,
        first: bool,
        closing_m: impl Fn(&Pair<'_>) -> f64,
    ) -> Option<Scan> {
        let scan = self.scan(pairs, world_from_frames, clearance_m, refresh, &closing_m)?;
        if first && leave_start(pairs, clearance_m) {
            self.scan(pairs, world_from_frames, clearance_m, false, &closing_m)
        } else {
            Some(scan)
        }
    }
}
