//! The sampling-based fallback: bidirectional RRT-Connect in joint space (Kuffner and LaValle,
//! 2000; the default planner of OMPL and MoveIt), then shortcutting.
//!
//! It is written here rather than taken from the `rrt` crate for two measured reasons: that
//! crate checks points (`is_free(&[f64])`) at its extension step, while every edge here is
//! checked by the planner's swept clearance check (conservative advancement: no 2 cm obstacle
//! can hide between two checked states, whatever the step); and it draws its shortcuts from
//! the thread's random generator, while a run here must be bit-identical on a rerun. The
//! trees are small (hundreds of nodes), so the nearest neighbour is a linear scan.
//!
//! Deterministic: the random numbers come from a SplitMix64 stream seeded from the query (the
//! task and the two configurations), and the sample budget ends a search before the
//! wall-clock budget on the machines this project targets; the report says which ended it.

use std::time::Instant;

use control::Joints;

use crate::clearance::Blocked;

/// The largest joint change of one tree extension, rad (max norm).
const STEP_RAD: f64 = 0.35;
/// Shortcut attempts after a path is found.
const SHORTCUTS: usize = 24;
/// How far beyond the start and goal each joint is sampled, rad (within the joint limits):
/// the pan may go round an obstacle, the rest fold and unfold.
const SAMPLE_MARGIN_RAD: [f64; 6] = [std::f64::consts::PI, 1.5, 1.5, 1.5, 1.5, 1.5];
/// Weights of the joints in the nearest-neighbour metric: a proximal joint moves more of the
/// arm per radian.
const WEIGHTS: [f64; 6] = [1.0, 1.0, 0.8, 0.4, 0.4, 0.2];

/// What a search may spend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Budget {
    /// Random samples (`motion.plan_max_samples`).
    pub max_samples: usize,
    /// Wall-clock time, s (`motion.plan_budget_s`).
    pub max_time_s: f64,
}

/// What a search spent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Spent {
    /// Random samples drawn.
    pub samples: usize,
    /// Nodes in both trees.
    pub nodes: usize,
    /// Edges checked (tree extensions and shortcuts).
    pub edges: usize,
    /// Wall-clock time, s.
    pub wall_time_s: f64,
    /// Whether the wall-clock budget ended it (the sample budget did otherwise).
    pub out_of_time: bool,
}

/// A failed search: what it spent, and the obstruction met most often.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NotFound {
    pub spent: Spent,
    /// The blocked edge whose (part, body) pair blocked most extensions, and how many.
    /// (Boxed: a `Blocked` is large, and the error travels by value.)
    pub most_blocked: Option<Box<(Blocked, usize)>>,
}

/// A box of joint space to sample: the joint limits, narrowed around the query.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Space {
    pub low: Joints,
    pub high: Joints,
}

impl Space {
    /// The box spanned by `a` and `b` widened by [`SAMPLE_MARGIN_RAD`], within `low..high`.
    pub fn around(a: &Joints, b: &Joints, low: &Joints, high: &Joints) -> Space {
        Space {
            low: std::array::from_fn(|i| (a[i].min(b[i]) - SAMPLE_MARGIN_RAD[i]).max(low[i])),
            high: std::array::from_fn(|i| (a[i].max(b[i]) + SAMPLE_MARGIN_RAD[i]).min(high[i])),
        }
    }
}

/// SplitMix64 (Steele, Lea and Flood, 2014): a small portable generator, the same stream on
/// every machine.
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n - 1)
    }
}

/// FNV-1a over `bytes`: the seed of a query, from what defines it.
pub(crate) fn seed_of(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The bytes of a configuration, for [`seed_of`].
pub(crate) fn q_bytes(q: &Joints) -> impl Iterator<Item = u8> + '_ {
    q.iter().flat_map(|x| x.to_le_bytes())
}

struct Tree {
    q: Vec<Joints>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: Joints) -> Tree {
        Tree {
            q: vec![root],
            parent: vec![0],
        }
    }
    fn nearest(&self, q: &Joints) -> usize {
        let d = |p: &Joints| -> f64 { (0..6).map(|i| WEIGHTS[i] * (p[i] - q[i]).powi(2)).sum() };
        let mut best = (0, f64::INFINITY);
        for (i, p) in self.q.iter().enumerate() {
            let di = d(p);
            if di < best.1 {
                best = (i, di);
            }
        }
        best.0
    }
    /// The configurations from the root to node `i`.
    fn path_to(&self, mut i: usize) -> Vec<Joints> {
        let mut out = vec![self.q[i]];
        while i != 0 {
            i = self.parent[i];
            out.push(self.q[i]);
        }
        out.reverse();
        out
    }
}

#[derive(PartialEq)]
enum Extend {
    Reached,
    Advanced,
    Trapped,
}

/// `from` moved toward `to` by at most [`STEP_RAD`] in every joint.
fn steer(from: &Joints, to: &Joints) -> Joints {
    let far = (0..6).map(|i| (to[i] - from[i]).abs()).fold(0.0, f64::max);
    if far <= STEP_RAD {
        return *to;
    }
    let s = STEP_RAD / far;
    std::array::from_fn(|i| from[i] + (to[i] - from[i]) * s)
}

/// One search: its edge check, budget and bookkeeping.
struct Search<'f, F> {
    edge: &'f mut F,
    budget: Budget,
    started: Instant,
    spent: Spent,
    blocks: Vec<(Blocked, usize)>,
}

impl<F: FnMut(&Joints, &Joints) -> Result<(), Blocked>> Search<'_, F> {
    fn free(&mut self, a: &Joints, b: &Joints) -> bool {
        self.clear_to(a, b).is_ok()
    }

    /// Checks the edge `a` to `b`: clear, or the fraction of it verified clear from `a`.
    fn clear_to(&mut self, a: &Joints, b: &Joints) -> Result<(), f64> {
        self.spent.edges += 1;
        match (self.edge)(a, b) {
            Ok(()) => Ok(()),
            Err(blocked) => {
                let clear = blocked.clear_fraction;
                let same = |x: &Blocked| x.part == blocked.part && x.body == blocked.body;
                match self.blocks.iter_mut().find(|(x, _)| same(x)) {
                    Some((_, n)) => *n += 1,
                    None => self.blocks.push((blocked, 1)),
                }
                Err(clear)
            }
        }
    }

    fn extend(&mut self, tree: &mut Tree, q: &Joints) -> Extend {
        let near = tree.nearest(q);
        let q_new = steer(&tree.q[near], q);
        // The step's end alone first (a zero-length edge): most trapped steps end inside
        // something, and one configuration costs less than the sweep up to it. The outcome
        // is the sweep's either way (a blocked end blocks the edge).
        if !self.free(&q_new, &q_new) || !self.free(&tree.q[near].clone(), &q_new) {
            return Extend::Trapped;
        }
        tree.q.push(q_new);
        tree.parent.push(near);
        self.spent.nodes += 1;
        if q_new == *q {
            Extend::Reached
        } else {
            Extend::Advanced
        }
    }

    /// Grows `tree` straight toward `q` as far as it is clear, one node per [`STEP_RAD`] as
    /// RRT-Connect's repeated extensions would, but with one edge check: the swept check says
    /// how far along the edge it verified every clearance, so the nodes within that part need
    /// no check of their own (each extension's check would measure every pair again).
    fn connect(&mut self, tree: &mut Tree, q: &Joints) -> Extend {
        let near = tree.nearest(q);
        let from = tree.q[near];
        let far = (0..6).map(|i| (q[i] - from[i]).abs()).fold(0.0, f64::max);
        let (steps, reached) = match self.clear_to(&from, q) {
            Ok(()) => ((far / STEP_RAD).ceil().max(1.0) as usize, true),
            Err(clear) => ((clear * far / STEP_RAD).floor() as usize, false),
        };
        let mut parent = near;
        for k in 1..=steps {
            let q_k: Joints = if reached && k == steps {
                *q
            } else {
                let s = k as f64 * STEP_RAD / far;
                std::array::from_fn(|i| from[i] + (q[i] - from[i]) * s)
            };
            tree.q.push(q_k);
            tree.parent.push(parent);
            parent = tree.q.len() - 1;
            self.spent.nodes += 1;
        }
        if reached {
            Extend::Reached
        } else {
            Extend::Trapped
        }
    }

    fn out_of_budget(&mut self) -> bool {
        if self.spent.samples >= self.budget.max_samples {
            return true;
        }
        if self.started.elapsed().as_secs_f64() >= self.budget.max_time_s {
            self.spent.out_of_time = true;
            return true;
        }
        false
    }

    /// Shortens `path` by joining random pairs of its waypoints that see each other, then
    /// greedily from the start.
    ///
    /// The check is deterministic, so a pair found blocked once is not checked again: once
    /// the path is three waypoints long every random draw is the same pair, and the greedy
    /// pass meets the random pass's failures again.
    fn shortcut(&mut self, path: &mut Vec<Joints>, rng: &mut SplitMix64) {
        let mut blocked: Vec<(Joints, Joints)> = Vec::new();
        let mut free = |search: &mut Self, a: Joints, b: Joints| {
            if blocked.contains(&(a, b)) {
                return false;
            }
            let clear = search.free(&a, &b);
            if !clear {
                blocked.push((a, b));
            }
            clear
        };
        for _ in 0..SHORTCUTS {
            if path.len() < 3 {
                return;
            }
            let i = rng.below(path.len() - 2);
            let j = i + 2 + rng.below(path.len() - i - 2);
            if free(self, path[i], path[j]) {
                path.drain(i + 1..j);
            }
        }
        let mut out = vec![path[0]];
        let mut i = 0;
        while i + 1 < path.len() {
            let mut j = path.len() - 1;
            while j > i + 1 && !free(self, path[i], path[j]) {
                j -= 1;
            }
            out.push(path[j]);
            i = j;
        }
        *path = out;
    }
}

/// Searches a path from `start` to `goal` in `space` whose every edge `edge` finds clear,
/// within `budget`, seeded by `seed`. The path's waypoints (start and goal included) and
/// what the search spent, or why it found none.
pub(crate) fn rrt_connect<F>(
    start: &Joints,
    goal: &Joints,
    space: &Space,
    budget: Budget,
    seed: u64,
    mut edge: F,
) -> Result<(Vec<Joints>, Spent), NotFound>
where
    F: FnMut(&Joints, &Joints) -> Result<(), Blocked>,
{
    let mut search = Search {
        edge: &mut edge,
        budget,
        started: Instant::now(),
        spent: Spent::default(),
        blocks: Vec::new(),
    };
    let mut rng = SplitMix64::new(seed);
    let mut trees = [Tree::new(*start), Tree::new(*goal)];
    search.spent.nodes = 2;
    // Tree 0 grows from the start; `a` is the tree extended toward the sample this round.
    let mut a = 0;
    let found = loop {
        if search.out_of_budget() {
            break None;
        }
        search.spent.samples += 1;
        let sample: Joints =
            std::array::from_fn(|i| space.low[i] + (space.high[i] - space.low[i]) * rng.unit());
        let [t0, t1] = &mut trees;
        let (ta, tb) = if a == 0 { (t0, t1) } else { (t1, t0) };
        if search.extend(ta, &sample) != Extend::Trapped {
            let q_new = *ta.q.last().expect("a tree has its root");
            if search.connect(tb, &q_new) == Extend::Reached {
                let mut from_a = ta.path_to(ta.q.len() - 1);
                let mut from_b = tb.path_to(tb.q.len() - 1);
                from_b.pop(); // q_new, already the last of from_a
                from_b.reverse();
                from_a.extend(from_b);
                if a == 1 {
                    from_a.reverse();
                }
                break Some(from_a);
            }
        }
        a = 1 - a;
    };
    match found {
        Some(mut path) => {
            let before = (search.spent.edges, search.started.elapsed().as_secs_f64());
            search.shortcut(&mut path, &mut rng);
            tracing::debug!(
                samples = search.spent.samples,
                nodes = search.spent.nodes,
                edges = before.0,
                search_ms = before.1 * 1e3,
                shortcut_edges = search.spent.edges - before.0,
                "RRT-Connect found a path"
            );
            search.spent.wall_time_s = search.started.elapsed().as_secs_f64();
            Ok((path, search.spent))
        }
        None => {
            search.spent.wall_time_s = search.started.elapsed().as_secs_f64();
            let most_blocked = search
                .blocks
                .iter()
                .max_by_key(|(_, n)| *n)
                .cloned()
                .map(Box::new);
            Err(NotFound {
                spent: search.spent,
                most_blocked,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use control::BodyRef;

    use super::*;

    const BIG: Budget = Budget {
        max_samples: 20_000,
        max_time_s: 60.0,
    };

    /// A wall in joint space: joint 1 may not pass 0 while joint 2 is below 1.
    fn wall(a: &Joints, b: &Joints) -> Result<(), Blocked> {
        for k in 0..=100 {
            let s = f64::from(k) / 100.0;
            let q: Joints = std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s);
            if q[0].abs() < 0.1 && q[1] < 1.0 {
                return Err(Blocked {
                    part: "link".into(),
                    body: BodyRef::Floor,
                    distance_m: 0.0,
                    at_fraction: s,
                    clear_fraction: (s - 0.01).max(0.0),
                });
            }
        }
        Ok(())
    }

    fn space() -> Space {
        Space {
            low: [-2.0; 6],
            high: [2.0; 6],
        }
    }

    #[test]
    fn finds_a_way_around_a_wall_and_every_edge_is_clear() {
        let (a, b) = (
            [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert!(wall(&a, &b).is_err());
        let (path, spent) = rrt_connect(&a, &b, &space(), BIG, 7, wall).expect("a path");
        assert_eq!(path.first(), Some(&a));
        assert_eq!(path.last(), Some(&b));
        for e in path.windows(2) {
            assert!(wall(&e[0], &e[1]).is_ok(), "{e:?}");
        }
        assert!(spent.nodes >= 3 && spent.samples >= 1);
    }

    #[test]
    fn the_same_seed_gives_the_same_path_and_another_seed_another() {
        let (a, b) = (
            [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        let one = rrt_connect(&a, &b, &space(), BIG, 7, wall)
            .expect("a path")
            .0;
        let two = rrt_connect(&a, &b, &space(), BIG, 7, wall)
            .expect("a path")
            .0;
        assert_eq!(one, two);
        let other = rrt_connect(&a, &b, &space(), BIG, 8, wall)
            .expect("a path")
            .0;
        assert_ne!(one, other);
    }

    #[test]
    fn a_closed_space_ends_at_the_sample_budget_naming_what_blocked() {
        let (a, b) = (
            [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        let budget = Budget {
            max_samples: 300,
            max_time_s: 60.0,
        };
        // Joint 2 cannot reach 1 in this space: the wall is complete.
        let closed = Space {
            low: [-2.0; 6],
            high: [2.0, 0.9, 2.0, 2.0, 2.0, 2.0],
        };
        let e = rrt_connect(&a, &b, &closed, budget, 7, wall).expect_err("no path");
        assert_eq!(e.spent.samples, 300);
        assert!(!e.spent.out_of_time);
        let (blocked, n) = *e.most_blocked.expect("blocked");
        assert_eq!(blocked.part, "link");
        assert!(n > 10);
    }

    #[test]
    fn a_clear_straight_move_shortcuts_to_one_edge() {
        let (a, b) = (
            [-1.0, 1.5, 0.0, 0.0, 0.0, 0.0],
            [1.0, 1.5, 0.0, 0.0, 0.0, 0.0],
        );
        let (path, _) = rrt_connect(&a, &b, &space(), BIG, 3, wall).expect("a path");
        assert_eq!(path, vec![a, b]);
    }

    #[test]
    fn splitmix_is_the_published_stream() {
        // The first output for seed 0 (the reference value of SplitMix64).
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }
}
