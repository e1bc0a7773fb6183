//! The allowed-collision matrix of a robot: which pairs of its links a planner must keep
//! apart, derived the way MoveIt's setup assistant does.
//!
//! Every pair of links (and the cube the hand holds, as the pseudo-link [`HELD_CUBE`]) gets
//! one [`PairRule`]:
//! - `adjacent`: joined by a joint in the robot's tree (after fixed joints are merged, so the
//!   gripper's body is part of the flange link), or the held cube and a link of the hand it
//!   rides on (the fingers holding it, the gripper's body);
//! - `always`: in contact at the start configuration and in every sampled one (a modelling
//!   overlap no motion can undo), or two links of the hand within the clearance of each other
//!   (their distance is set by the gripper's width alone: no arm motion changes it);
//! - `never`: never within the clearance at the start or in any of the sampled
//!   configurations (seeded, uniform within the joint limits, every gripper width given);
//! - `checked`: everything else. A planner checks these pairs, and only these.
//!
//! The sampling draws the joint vectors itself; where each frame then is comes from the
//! caller's forward kinematics (this crate knows nothing of kinematics). Each pair is first
//! bounded by the bounding spheres of its two links and measured exactly only when those are
//! within the clearance; a pair is measured no more once it is known to be `checked`.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3};
use serde::Serialize;

use crate::robot::RobotShapes;
use crate::shape::{Solid, distance_at_least};

/// The name the held cube goes by in the matrix.
pub const HELD_CUBE: &str = "held cube";
/// Sampled configurations, by default.
pub const DEFAULT_SAMPLES: usize = 10_000;
/// The clearance a robot keeps from itself, by default: a pair that never comes this close
/// is `never`, and a planner keeps the `checked` pairs this far apart, m. Smaller than a
/// cell's clearance because a robot's own links pass close to each other in ordinary poses
/// (the UR5's forearm and wrist 2 are 12.6 mm apart at the default scene's home pose, and
/// nearer at other turns of wrist 1) without ever touching.
pub const SELF_CLEARANCE_M: f64 = 0.005;
/// Seed of the sampled configurations, by default (the same seed gives the same matrix).
pub const DEFAULT_SEED: u64 = 0x5e1f_c011_1510_0001;

/// What a planner does with a pair of links.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PairRule {
    /// Joined by a joint (or the held cube and the hand): allowed to touch.
    Adjacent,
    /// Touching (or within the clearance) wherever the arm is: allowed.
    Always,
    /// Never within the clearance over the samples: not checked.
    Never,
    /// May come within the clearance: checked.
    Checked,
}

impl PairRule {
    /// `adjacent`, `always`, `never`, `checked`.
    pub fn as_str(self) -> &'static str {
        match self {
            PairRule::Adjacent => "adjacent",
            PairRule::Always => "always",
            PairRule::Never => "never",
            PairRule::Checked => "checked",
        }
    }
}

/// One pair of the matrix.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkPair {
    /// The first link (in the robot's order: base first; the held cube last).
    pub a: String,
    /// The second link.
    pub b: String,
    /// What a planner does with it.
    pub rule: PairRule,
    /// The smallest distance measured over the start and the samples, m (a bounding-sphere
    /// lower bound where that already cleared the clearance; for a `checked` pair, the
    /// smallest before it was decided; 0 for an `adjacent` pair, which is not measured).
    pub closest_m: f64,
}

/// What the matrix is derived from.
#[derive(Clone, Debug)]
pub struct SelfCollisionInput<'a> {
    /// The robot's shapes at every gripper width a plan uses (open, and each grasp width);
    /// the first one's [`RobotShapes::adjacent`] is the tree.
    pub variants: &'a [RobotShapes],
    /// The held cube (its pose in frame 6, `tool0`, and its shape), if the hand carries one.
    pub held: Option<(Isometry3<f64>, Solid)>,
    /// The start configuration.
    pub start_q: [f64; 6],
    /// The joint limits the samples are drawn within, rad.
    pub lower_rad: [f64; 6],
    /// Upper limits, rad.
    pub upper_rad: [f64; 6],
    /// How many configurations to sample.
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// A pair that never comes this close is `never`, m.
    pub never_m: f64,
}

/// The allowed-collision matrix: every pair of the robot's links with its rule.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SelfCollision {
    /// The pairs, in the robot's link order.
    pub pairs: Vec<LinkPair>,
    /// How many configurations were sampled.
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// The clearance a `never` pair keeps, m.
    pub never_m: f64,
}

/// One link of the robot for the sampling: its frame, its parts at each variant.
struct Link {
    name: String,
    frame: usize,
    /// Per variant: the parts (pose in the frame, solid).
    parts: Vec<Vec<(Isometry3<f64>, Solid)>>,
    /// Whether its parts differ between the variants (it moves with the gripper's width).
    with_width: bool,
    /// A sphere (in the frame) holding every part of every variant.
    center: Point3<f64>,
    radius_m: f64,
}

fn links_of(input: &SelfCollisionInput<'_>) -> Vec<Link> {
    let mut order: Vec<(String, usize)> = Vec::new();
    for v in input.variants {
        for p in &v.parts {
            if !order.iter().any(|(n, _)| *n == p.link) {
                order.push((p.link.clone(), p.frame));
            }
        }
    }
    let mut links: Vec<Link> = order
        .into_iter()
        .map(|(name, frame)| {
            let parts: Vec<Vec<(Isometry3<f64>, Solid)>> = input
                .variants
                .iter()
                .map(|v| {
                    v.parts
                        .iter()
                        .filter(|p| p.link == name)
                        .map(|p| (p.frame_from_part, p.solid.clone()))
                        .collect()
                })
                .collect();
            let with_width = parts.windows(2).any(|w| {
                w[0].len() != w[1].len()
                    || w[0].iter().zip(&w[1]).any(|(a, b)| {
                        (a.0.translation.vector - b.0.translation.vector).norm() > 1e-9
                            || a.0.rotation.angle_to(&b.0.rotation) > 1e-9
                    })
            });
            Link {
                name,
                frame,
                parts,
                with_width,
                center: Point3::origin(),
                radius_m: 0.0,
            }
        })
        .collect();
    if let Some((pose, solid)) = &input.held {
        let n = input.variants.len().max(1);
        links.push(Link {
            name: HELD_CUBE.to_string(),
            frame: 6,
            parts: vec![vec![(*pose, solid.clone())]; n],
            with_width: false,
            center: Point3::origin(),
            radius_m: 0.0,
        });
    }
    for link in &mut links {
        let spheres: Vec<(Point3<f64>, f64)> = link
            .parts
            .iter()
            .flatten()
            .map(|(pose, solid)| {
                let (c, r) = solid.bounding_sphere();
                (pose * c, r)
            })
            .collect();
        if spheres.is_empty() {
            continue;
        }
        let center = Point3::from(
            spheres
                .iter()
                .map(|(c, _)| c.coords)
                .sum::<nalgebra::Vector3<f64>>()
                / spheres.len() as f64,
        );
        link.center = center;
        link.radius_m = spheres
            .iter()
            .map(|(c, r)| (c - center).norm() + r)
            .fold(0.0, f64::max);
    }
    links
}

/// The distance of links `a` and `b` with their frames at `frames`, over every variant that
/// differs for them; a number of at least `enough_m` when they are at least that far.
fn link_distance(a: &Link, b: &Link, frames: &[Isometry3<f64>; 7], enough_m: f64) -> f64 {
    let fa = frames[a.frame];
    let fb = frames[b.frame];
    let spheres = (fa * a.center - fb * b.center).norm() - a.radius_m - b.radius_m;
    if spheres >= enough_m {
        return spheres;
    }
    let variants = if a.with_width || b.with_width {
        a.parts.len().min(b.parts.len())
    } else {
        1
    };
    let mut best = f64::INFINITY;
    for v in 0..variants {
        for (pa, sa) in &a.parts[v] {
            for (pb, sb) in &b.parts[v] {
                let d = distance_at_least(&(fa * pa), sa, &(fb * pb), sb, enough_m);
                best = best.min(d);
            }
        }
    }
    best
}

/// A pair while it is sampled.
struct Tally {
    a: usize,
    b: usize,
    adjacent: bool,
    closest_m: f64,
    start_touch: bool,
    /// Some sample (or the start) had it within the clearance.
    near: bool,
    /// Some sample had it apart (so it is not `always`).
    apart: bool,
}

impl SelfCollision {
    /// Derives the matrix from `input`, with `fk` the forward kinematics (the seven frames,
    /// base to `tool0`, of a configuration, in any common frame).
    pub fn derive(
        input: &SelfCollisionInput<'_>,
        fk: impl Fn(&[f64; 6]) -> [Isometry3<f64>; 7],
    ) -> SelfCollision {
        let links = links_of(input);
        let adjacent = |a: &Link, b: &Link| {
            input.variants.first().is_some_and(|v| {
                v.adjacent
                    .iter()
                    .any(|(x, y)| (*x == a.name && *y == b.name) || (*x == b.name && *y == a.name))
            }) || ((a.name == HELD_CUBE || b.name == HELD_CUBE) && a.frame == 6 && b.frame == 6)
        };
        let never = input.never_m;
        let mut tallies = Vec::new();
        for i in 0..links.len() {
            for j in i + 1..links.len() {
                tallies.push(Tally {
                    a: i,
                    b: j,
                    adjacent: adjacent(&links[i], &links[j]),
                    closest_m: f64::INFINITY,
                    start_touch: false,
                    near: false,
                    apart: false,
                });
            }
        }
        let start = fk(&input.start_q);
        for t in tallies.iter_mut().filter(|t| !t.adjacent) {
            let d = link_distance(&links[t.a], &links[t.b], &start, never);
            t.closest_m = d;
            t.start_touch = d <= 0.0;
            t.near = d < never;
            t.apart = d > 0.0;
        }
        let mut rng = SplitMix(input.seed);
        for _ in 0..input.samples {
            let q: [f64; 6] = std::array::from_fn(|i| {
                let (lo, hi) = (input.lower_rad[i], input.upper_rad[i]);
                lo + (hi - lo) * rng.unit()
            });
            let frames = fk(&q);
            for t in tallies.iter_mut() {
                let (a, b) = (&links[t.a], &links[t.b]);
                // Decided (`checked`), or rigid (one frame: the start said it all).
                if t.adjacent || (t.near && t.apart) || a.frame == b.frame {
                    continue;
                }
                let d = link_distance(a, b, &frames, never);
                t.closest_m = t.closest_m.min(d);
                t.near |= d < never;
                t.apart |= d > 0.0;
            }
        }
        let pairs = tallies
            .iter()
            .map(|t| {
                let (a, b) = (&links[t.a], &links[t.b]);
                let rule = if t.adjacent {
                    PairRule::Adjacent
                } else if !t.near {
                    PairRule::Never
                } else if a.frame == b.frame || (t.start_touch && !t.apart) {
                    PairRule::Always
                } else {
                    PairRule::Checked
                };
                LinkPair {
                    a: a.name.clone(),
                    b: b.name.clone(),
                    rule,
                    closest_m: if t.adjacent { 0.0 } else { t.closest_m },
                }
            })
            .collect();
        SelfCollision {
            pairs,
            samples: input.samples,
            seed: input.seed,
            never_m: never,
        }
    }

    /// The rule of the pair `a`, `b` (either order), if the matrix has it.
    pub fn rule(&self, a: &str, b: &str) -> Option<PairRule> {
        self.pairs
            .iter()
            .find(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a))
            .map(|p| p.rule)
    }

    /// Whether a planner checks the pair `a`, `b`: its rule is `checked`. A pair the matrix
    /// does not have (two parts of one link, a link it was not derived with) is not.
    pub fn checks(&self, a: &str, b: &str) -> bool {
        self.rule(a, b) == Some(PairRule::Checked)
    }

    /// How many pairs have `rule`.
    pub fn count(&self, rule: PairRule) -> usize {
        self.pairs.iter().filter(|p| p.rule == rule).count()
    }

    /// The pairs by rule, for a summary: `rule -> ["a / b", ...]`.
    pub fn by_rule(&self) -> BTreeMap<PairRule, Vec<String>> {
        let mut out: BTreeMap<PairRule, Vec<String>> = BTreeMap::new();
        for p in &self.pairs {
            out.entry(p.rule)
                .or_default()
                .push(format!("{} / {}", p.a, p.b));
        }
        out
    }
}

/// SplitMix64: a small portable generator, so a seed gives the same samples everywhere.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}
