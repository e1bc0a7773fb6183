//! One joint move of a task (the approach, the carry): the fixed templates first, since they
//! are fast and look like what an integrator would teach, then, where none is clear and the
//! task's planning pass allows it, the sampling-based search (`search`), whose every edge is
//! checked as the templates are.

use std::time::Instant;

use control::Joints;

use super::search::{self, Budget, Space};
use super::task_plan::Query;
use super::{Phase, PlanFailure, Planner, no_path};
use crate::clearance::{Blocked, Carried, Clear, RobotGeometry, World};
use crate::failure::FailureKind;

/// A joint move found: its waypoints, what it came closest to, and how it was found.
#[derive(Debug, Clone)]
pub(crate) struct Route {
    pub path: Vec<Joints>,
    pub clear: Option<Clear>,
    pub query: Query,
}

/// What one joint move is: which robot shapes, carrying what, in which world.
#[derive(Clone, Copy)]
pub(super) struct MoveSpec<'a> {
    pub world: &'a World,
    pub robot: Option<&'a RobotGeometry>,
    pub carried: Option<&'a Carried>,
    pub phase: Phase,
    /// What the move is, for a failure's detail (`the carry`).
    pub what: &'a str,
    /// The task's cube (with `what` and the two ends, the search's seed).
    pub cube: &'a str,
}

impl Planner<'_> {
    /// A clear joint path from `a` to `b`: a template, or the search when the planning pass
    /// allows one more; `no_path` naming the budget, what was spent and what blocked.
    pub(super) fn route(
        &self,
        spec: &MoveSpec<'_>,
        a: &Joints,
        b: &Joints,
    ) -> Result<Route, PlanFailure> {
        let started = Instant::now();
        let blocked = match self.joint_path(spec.world, a, b, spec.robot, spec.carried) {
            Ok((path, clear)) => {
                return Ok(Route {
                    path,
                    clear,
                    query: Query {
                        phase: spec.phase,
                        method: "template",
                        samples: 0,
                        nodes: 0,
                        wall_time_s: started.elapsed().as_secs_f64(),
                    },
                });
            }
            Err(blocked) => blocked,
        };
        let left = self.searches_left.get();
        if left == 0 || spec.robot.is_none() {
            return Err(no_path(&blocked, spec.what));
        }
        self.searches_left.set(left - 1);
        self.search(spec, a, b, &blocked, started)
    }

    /// The search alone, without trying the templates first (for comparisons).
    pub(super) fn search_only(
        &self,
        spec: &MoveSpec<'_>,
        a: &Joints,
        b: &Joints,
    ) -> Result<Route, PlanFailure> {
        let none = Blocked {
            part: "nothing".into(),
            body: control::BodyRef::Floor,
            distance_m: f64::INFINITY,
            at_fraction: 0.0,
            clear_fraction: 0.0,
        };
        self.search(spec, a, b, &none, Instant::now())
    }

    fn search(
        &self,
        spec: &MoveSpec<'_>,
        a: &Joints,
        b: &Joints,
        straight: &Blocked,
        started: Instant,
    ) -> Result<Route, PlanFailure> {
        let allowed = self.allowed_shoulder();
        let clearance = self.scene.motion.clearance_m;
        // One checker for every edge: the pairs listed once, and what each edge found at its
        // start kept for the edges from there.
        let mut edges = spec.robot.map(|robot| {
            self.checker(spec.world)
                .edges(robot, spec.carried, &allowed, clearance)
        });
        // A zero-length edge (an extension's end alone) is its one configuration: the same
        // outcome as the edge, without measuring it a second time.
        let edge = |p: &Joints, q: &Joints| -> Result<(), Blocked> {
            let path: &[Joints] = if p == q { &[*p] } else { &[*p, *q] };
            edges.as_mut().map_or(Ok(()), |e| e.check(path).map(|_| ()))
        };
        let limits = &self.model.limits;
        let space = Space::around(a, b, &limits.lower_rad, &limits.upper_rad);
        let budget = Budget {
            max_samples: self.scene.motion.plan_max_samples,
            max_time_s: self.scene.motion.plan_budget_s,
        };
        let seed = search::seed_of(
            spec.what
                .bytes()
                .chain(spec.cube.bytes())
                .chain(search::q_bytes(a))
                .chain(search::q_bytes(b)),
        );
        match search::rrt_connect(a, b, &space, budget, seed, edge) {
            Ok((path, spent)) => {
                let clear = self
                    .check(
                        spec.world,
                        &path,
                        spec.robot,
                        spec.carried,
                        &allowed,
                        clearance,
                    )
                    .map_err(|b| no_path(&b, spec.what))?;
                tracing::debug!(
                    what = spec.what,
                    samples = spent.samples,
                    nodes = spent.nodes,
                    waypoints = path.len(),
                    "search found a path"
                );
                Ok(Route {
                    path,
                    clear,
                    query: Query {
                        phase: spec.phase,
                        method: "rrt_connect",
                        samples: spent.samples,
                        nodes: spent.nodes,
                        wall_time_s: started.elapsed().as_secs_f64(),
                    },
                })
            }
            Err(e) => {
                let s = &e.spent;
                let ended = if s.out_of_time {
                    format!("the time budget of {} s", budget.max_time_s)
                } else {
                    format!("the sample budget of {}", budget.max_samples)
                };
                let most = e.most_blocked.as_deref().map_or(String::new(), |(b, n)| {
                    format!("; most often blocked ({n} of {} edges): {b}", s.edges)
                });
                Err(PlanFailure {
                    kind: FailureKind::NoPath,
                    detail: format!(
                        "{}: no template is clear ({straight}) and RRT-Connect found no path \
                         within {ended} ({} samples, {} nodes, {:.0} ms){most}",
                        spec.what,
                        s.samples,
                        s.nodes,
                        s.wall_time_s * 1e3,
                    ),
                })
            }
        }
    }
}
