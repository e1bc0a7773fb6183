//! The run and its plans as the text the `mission` binary prints: the report's table (each
//! mission's cubes, grasps and failures, then the run's totals) and each mission's plan
//! (`--plan`: every task's grasp and place, each motion's goal and clearance, or the refusal).
//! Strings only: the caller decides where they go.

use std::fmt::Write as _;

use runner::{Failure, MissionPlan};

use crate::RunReport;

/// An inspection's counts, then one line per piece: what it was, what the camera saw, where
/// it went and where it ended.
fn inspection_lines(out: &mut String, line: &runner::InspectionReport) {
    let _ = writeln!(
        out,
        "  inspection {}: {} pieces, {} fed: {} sorted right, {} sorted wrong, {} missed",
        line.feeder, line.pieces, line.fed, line.sorted_right, line.sorted_wrong, line.missed
    );
    for r in &line.results {
        let truth = r
            .defect
            .as_deref()
            .map_or("good".to_string(), |d| format!("defective ({d})"));
        let seen = match (&r.seen_as, &r.seen_class, r.seen_size_m) {
            (Some(as_), Some(class), Some(size)) => {
                format!("seen {as_} ({class}, {:.1} mm)", size * 1e3)
            }
            _ => "not judged".to_string(),
        };
        let _ = writeln!(
            out,
            "  piece {}: {truth}, {seen}, sent to {}, ended on {}: {}",
            r.name,
            r.sent_to.as_deref().unwrap_or("-"),
            r.ended_on.as_deref().unwrap_or("none"),
            r.outcome
        );
    }
}

/// The report as the table `mission` prints before its verdict: per mission its verdict,
/// one row per cube, one line per grasp and per failure; then the simulated and wall times.
pub fn report_table(report: &RunReport) -> String {
    let mut out = String::new();
    for m in &report.missions {
        let _ = writeln!(out, "\nmission {}: {:?}", m.name, m.verdict);
        let _ = writeln!(
            out,
            "  {:<8} {:>26} {:>26} {:>8} {:>8} {:>7} {:>5} {:>3}",
            "cube", "target [m]", "final [m]", "xy [mm]", "z [mm]", "tilt", "rest", "ok"
        );
        for c in &m.cubes {
            let v = |p: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", p[0], p[1], p[2]);
            let _ = writeln!(
                out,
                "  {:<8} {:>26} {:>26} {:>8.2} {:>+8.2} {:>6.2}° {:>5} {:>3}",
                c.name,
                v(c.target_m),
                v(c.final_m),
                c.error_xy_m * 1e3,
                c.error_z_m * 1e3,
                c.tilt_deg,
                if c.at_rest { "yes" } else { "no" },
                if c.ok { "ok" } else { "NO" }
            );
        }
        for t in &m.tasks {
            let Some(g) = &t.grasp else { continue };
            let used: Vec<String> = g
                .peak_friction_utilisation
                .iter()
                .map(|u| format!("{:.0} %", u * 100.0))
                .collect();
            let _ = writeln!(
                out,
                "  task {} {}: grip {} N = {:.1}x Coulomb's {:.2} N; pad friction used at most {}; in the hand it moved {:.2} mm, {:.2}°; peak acceleration {:.2} m/s² (planned {:.2}{}{})",
                t.task,
                t.cube,
                runner::short_number(g.force_n),
                g.force_margin,
                g.coulomb_bound_n,
                used.join(" / "),
                g.in_hand_slip_m * 1e3,
                g.in_hand_rotation_deg,
                g.peak_accel_m_s2,
                g.planned_peak_accel_m_s2,
                if g.held_slowdown > 1.0 {
                    format!(", moves slowed {:.2}x", g.held_slowdown)
                } else {
                    String::new()
                },
                if g.within_budget {
                    ""
                } else {
                    ", over the grip's budget even at the slowest"
                }
            );
        }
        if let Some(line) = &m.inspection {
            inspection_lines(&mut out, line);
        }
        for f in &m.failures {
            let _ = writeln!(
                out,
                "  failure {} at {:.2} s{}: {}",
                f.kind,
                f.time_s,
                f.cube
                    .as_deref()
                    .map(|c| format!(" ({c})"))
                    .unwrap_or_default(),
                f.detail
            );
        }
    }
    let _ = writeln!(
        out,
        "\nsimulated {:.1} s in {:.2} s wall ({:.0}x real time, {} steps of {:.4} s)",
        report.sim_time_s, report.wall_time_s, report.real_time_factor, report.steps, report.dt_s
    );
    out
}

/// One mission's plan as `mission --plan` prints it under the mission's name: the order the
/// tasks are done in; per task its grasp, place, carry height, target, IK branches and
/// planning time, then one line per motion (its waypoints, goal and clearance, and for a
/// joint move how it was found); or the one line of the refusal.
pub fn plan_text(planned: &Result<MissionPlan, Failure>) -> String {
    let mut out = String::new();
    match planned {
        Ok(plan) => {
            let order: Vec<String> = plan.order.iter().map(usize::to_string).collect();
            let reordered = plan.order.windows(2).any(|w| w[0] > w[1]);
            let _ = writeln!(
                out,
                "  order: {}{}",
                order.join(", "),
                if reordered {
                    " (reordered: a task waited for a later one)"
                } else {
                    ""
                }
            );
            for p in &plan.plans {
                let _ = writeln!(
                    out,
                    "  task {} {}: grasp yaw {:.1}°{}, place yaw {:.1}°, carry at z {:.3} m, target ({:.4}, {:.4}, {:.4}) m, branches {} / {}",
                    p.task,
                    p.cube,
                    p.grasp_yaw_rad.to_degrees(),
                    if p.grasp_tilt_rad == 0.0 {
                        String::new()
                    } else {
                        format!(" tilted {:.1}°", p.grasp_tilt_rad.to_degrees())
                    },
                    p.place_yaw_rad.to_degrees(),
                    p.carry_z_m,
                    p.target_m[0],
                    p.target_m[1],
                    p.target_m[2],
                    p.branches[0],
                    p.branches[1]
                );
                let _ = writeln!(out, "    planned in {:.1} ms", p.wall_time_s * 1e3);
                let mut queries = p.queries.iter();
                for s in &p.segments {
                    let q = |q: &[f64; 6]| {
                        q.iter()
                            .map(|x| format!("{x:.3}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    let clear = match (&s.clearance_m, &s.closest) {
                        (Some(d), Some(c)) => format!(", clearance {:.1} mm ({c})", d * 1e3),
                        _ => String::new(),
                    };
                    let goal = s.waypoints_q.last().map(q).unwrap_or_default();
                    let how = match s.motion {
                        runner::plan::Motion::Joint => queries.next().map_or(String::new(), |q| {
                            if q.method == "template" {
                                format!(", template ({:.2} ms)", q.wall_time_s * 1e3)
                            } else {
                                format!(
                                    ", {} ({} samples, {} nodes, {:.1} ms)",
                                    q.method,
                                    q.samples,
                                    q.nodes,
                                    q.wall_time_s * 1e3
                                )
                            }
                        }),
                        _ => String::new(),
                    };
                    let _ = writeln!(
                        out,
                        "    {:<8} {:<7} {} waypoint(s), to [{goal}] rad{clear}{how}",
                        s.phase.as_str(),
                        format!("{:?}", s.motion).to_lowercase(),
                        s.waypoints_q.len()
                    );
                }
            }
        }
        Err(f) => {
            let _ = writeln!(
                out,
                "  refused: {} (task {}{}): {}",
                f.kind,
                f.task.unwrap_or(0),
                f.cube
                    .as_deref()
                    .map(|c| format!(", {c}"))
                    .unwrap_or_default(),
                f.detail
            );
        }
    }
    out
}

/// The `self_collision` section of `mission --plan`: the matrix's counts, then every pair a
/// planner checks and every pair it does not, with why.
pub fn self_collision_text(acm: &geometry::SelfCollision) -> String {
    let mut out = format!(
        "self_collision: {} pairs from {} samples (never = {:.0} mm apart): {} adjacent, {} always, {} never, {} checked\n",
        acm.pairs.len(),
        acm.samples,
        acm.never_m * 1e3,
        acm.count(geometry::PairRule::Adjacent),
        acm.count(geometry::PairRule::Always),
        acm.count(geometry::PairRule::Never),
        acm.count(geometry::PairRule::Checked)
    );
    for (rule, pairs) in acm.by_rule() {
        let _ = writeln!(out, "  {}: {}", rule.as_str(), pairs.join(", "));
    }
    out
}
