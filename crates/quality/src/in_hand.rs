//! The `in_hand` check: in every task of the default scene and of the random scenes whose
//! grip is at least [`IN_HAND_MARGIN`] times Coulomb's bound, the cube moves less than
//! [`IN_HAND_M`] and [`IN_HAND_DEG`] in the hand from the grip to the release. A pure judge of
//! run reports; with no grasp to judge it cannot pass, and says so.

use cellrun::RunReport;

use crate::{Check, Status};

/// In-hand motion bound, m, at a grip of at least [`IN_HAND_MARGIN`] times Coulomb's.
pub const IN_HAND_M: f64 = 0.0005;
/// In-hand rotation bound, deg.
pub const IN_HAND_DEG: f64 = 0.5;
/// The force margin above which the in-hand bounds apply.
pub const IN_HAND_MARGIN: f64 = 1.5;

/// Whether a grasp at `margin` times Coulomb's bound is judged: at [`IN_HAND_MARGIN`] or
/// above, to a part in 10^9. The random scenes' generator raises a weak grip to exactly
/// 1.5 times the bound, and the report's margin, that force over the bound, can come out a
/// rounding under it (1.4999999999999998): those grasps are at the margin and are judged.
pub fn at_margin(margin: f64) -> bool {
    margin >= IN_HAND_MARGIN * (1.0 - 1e-9)
}

/// Judges the grasps of `reports`, each with the label the figure names it by (`default`,
/// `random 10007`).
pub fn judge<'a>(reports: impl IntoIterator<Item = (String, &'a RunReport)>) -> Check {
    let bound = format!(
        "under {} mm and {} deg at {}x Coulomb or more",
        IN_HAND_M * 1e3,
        IN_HAND_DEG,
        IN_HAND_MARGIN
    );
    let (mut slip, mut turn, mut n, mut below) = (0.0f64, 0.0f64, 0usize, 0usize);
    let mut worst_at = String::new();
    for (label, report) in reports {
        for m in &report.missions {
            for t in &m.tasks {
                let Some(g) = &t.grasp else { continue };
                if !at_margin(g.force_margin) {
                    below += 1;
                    continue;
                }
                n += 1;
                if n == 1
                    || g.in_hand_slip_m / IN_HAND_M + g.in_hand_rotation_deg / IN_HAND_DEG
                        > slip / IN_HAND_M + turn / IN_HAND_DEG
                {
                    worst_at = format!("{label} task {} ({})", t.task, t.cube);
                }
                slip = slip.max(g.in_hand_slip_m);
                turn = turn.max(g.in_hand_rotation_deg);
            }
        }
    }
    let below_note = if below > 0 {
        format!("; {below} grasps under {IN_HAND_MARGIN}x not judged")
    } else {
        String::new()
    };
    if n == 0 {
        return Check::error(
            "in_hand",
            format!("no grasp at {IN_HAND_MARGIN}x Coulomb or more to judge{below_note}"),
            bound,
        );
    }
    Check::new(
        "in_hand",
        Status::of(slip < IN_HAND_M && turn < IN_HAND_DEG),
        format!(
            "worst over {n} grasps: {:.3} mm, {:.3} deg (worst at {worst_at}){below_note}",
            slip * 1e3,
            turn
        ),
        bound,
        (slip / IN_HAND_M).max(turn / IN_HAND_DEG),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{cube, report, task};

    fn one(tasks: Vec<runner::TaskReport>) -> RunReport {
        report(vec![cube("red", true, 0.0)], tasks, vec![])
    }

    #[test]
    fn still_cubes_pass_and_a_moved_one_misses() {
        let still = one(vec![
            task(1, "red", 3.0, 1e-4, 0.1),
            task(2, "blue", 2.0, 2e-4, 0.2),
        ]);
        let check = judge([("default".to_string(), &still)]);
        assert_eq!(check.status, Status::Pass, "{check:?}");
        assert!(check.figure.contains("over 2 grasps"), "{}", check.figure);

        let turned = one(vec![task(1, "red", 3.0, 1e-4, 0.7)]);
        let check = judge([
            ("default".to_string(), &still),
            ("random 3".to_string(), &turned),
        ]);
        assert_eq!(check.status, Status::Miss, "{check:?}");
        assert!(check.figure.contains("random 3 task 1"), "{}", check.figure);
        let slid = one(vec![task(1, "red", 3.0, 6e-4, 0.0)]);
        assert_eq!(judge([("x".to_string(), &slid)]).status, Status::Miss);
    }

    #[test]
    fn with_no_grasp_to_judge_it_cannot_pass() {
        // No report at all, reports without grasps, and grasps all under the margin.
        assert_eq!(judge([]).status, Status::Error);
        let none = one(vec![]);
        let check = judge([("default".to_string(), &none)]);
        assert_eq!(check.status, Status::Error, "{check:?}");
        assert!(!check.pass);
        let weak = one(vec![task(1, "red", 1.2, 3e-3, 5.0)]);
        let check = judge([("default".to_string(), &weak)]);
        assert_eq!(check.status, Status::Error, "{check:?}");
        assert!(check.figure.contains("1 grasps under"), "{}", check.figure);
    }

    #[test]
    fn a_grasp_a_rounding_under_the_margin_is_judged() {
        let at = one(vec![task(1, "red", 1.5 * 0.3 / 0.3 - 2e-16, 6e-4, 0.0)]);
        let check = judge([("random 7".to_string(), &at)]);
        assert_eq!(check.status, Status::Miss, "{check:?}");
        assert!(!at_margin(1.499));
    }
}
