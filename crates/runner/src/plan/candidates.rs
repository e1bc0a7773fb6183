//! IK candidates: every solution of a key pose within the limits, and what reaching each
//! costs (joint travel, and a penalty for changing the IK branch).

use std::f64::consts::TAU;

use control::Joints;
use kinematics::Branch;
use nalgebra::Isometry3;

use super::Planner;

/// Cost of changing IK branch, in radians of joint travel (see [`travel_cost`]).
const SHOULDER_CHANGE_COST: f64 = 6.0;
const ELBOW_CHANGE_COST: f64 = 3.0;
const WRIST_CHANGE_COST: f64 = 1.5;

/// A candidate IK solution and what reaching it costs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    pub q: Joints,
    pub branch: Option<Branch>,
    pub cost: f64,
}

impl Planner<'_> {
    /// Every IK solution of `world_from_tcp` within the limits, each joint shifted by 2 pi
    /// nearest `q_ref`, plus the other 2 pi alternatives of the pan and wrist 3.
    pub(super) fn ik_all(
        &self,
        world_from_tcp: &Isometry3<f64>,
        q_ref: &Joints,
    ) -> Vec<(Joints, Branch)> {
        let result = self.model.ik_tcp(&self.base_from(world_from_tcp), q_ref[5]);
        let mut out: Vec<(Joints, Branch)> = Vec::new();
        let limits = &self.model.limits;
        for solution in &result {
            let Some(q) = limits.shift_into_limits(&solution.q, q_ref) else {
                continue;
            };
            for pan in [0.0, TAU, -TAU] {
                for wrist in [0.0, TAU, -TAU] {
                    let mut v = q;
                    v[0] += pan;
                    v[5] += wrist;
                    if limits.contains(&v)
                        && !out
                            .iter()
                            .any(|(w, _)| (0..6).all(|i| (w[i] - v[i]).abs() < 1e-9))
                    {
                        out.push((v, solution.branch));
                    }
                }
            }
        }
        out
    }

    /// The IK branch of configuration `q` (`None` near a singularity, where branches meet).
    pub fn branch_of(&self, q: &Joints) -> Option<Branch> {
        let result = self.model.ik_tcp(&self.model.base_from_tcp(q), q[5]);
        let same = |a: f64, b: f64| kinematics::wrap_to_pi(a - b).abs() < 1e-6;
        let mut found = result
            .iter()
            .filter(|s| (0..6).all(|i| same(s.q[i], q[i])))
            .map(|s| s.branch);
        let first = found.next()?;
        // Two branches at the same joints: a singular configuration, no branch to keep.
        if found.next().is_some() {
            return None;
        }
        Some(first)
    }

    pub(super) fn candidates(
        &self,
        world_from_tcp: &Isometry3<f64>,
        q_from: &Joints,
        branch_from: Option<Branch>,
    ) -> Vec<Candidate> {
        self.ik_all(world_from_tcp, q_from)
            .into_iter()
            .map(|(q, branch)| Candidate {
                q,
                branch: Some(branch),
                cost: travel_cost(q_from, &q) + branch_cost(branch_from, Some(branch)),
            })
            .collect()
    }
}

/// Joint travel cost: the largest joint change (the move's duration at a common speed) plus
/// a fifth of the summed changes (how much of the arm swings).
fn travel_cost(a: &Joints, b: &Joints) -> f64 {
    let d: Vec<f64> = (0..6).map(|i| (b[i] - a[i]).abs()).collect();
    d.iter().copied().fold(0.0, f64::max) + 0.2 * d.iter().sum::<f64>()
}

fn branch_cost(from: Option<Branch>, to: Option<Branch>) -> f64 {
    let (Some(a), Some(b)) = (from, to) else {
        return 0.0;
    };
    let mut cost = 0.0;
    if a.shoulder != b.shoulder {
        cost += SHOULDER_CHANGE_COST;
    }
    if a.elbow != b.elbow {
        cost += ELBOW_CHANGE_COST;
    }
    if a.wrist != b.wrist {
        cost += WRIST_CHANGE_COST;
    }
    cost
}
