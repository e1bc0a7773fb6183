//! The `placement` check: the default scene passes with every attempted cube within
//! [`PLACEMENT_M`] of its target in xy. A pure judge of one run's report; it does not run it.

use cellrun::RunReport;
use runner::Verdict;

use crate::{Check, Status};

/// Placement bound, m.
pub const PLACEMENT_M: f64 = 0.001;

/// The worst xy placement error over the attempted cubes of `report`, m.
pub fn worst_xy(report: &RunReport) -> f64 {
    report
        .missions
        .iter()
        .flat_map(|m| m.cubes.iter().filter(|c| c.attempted))
        .map(|c| c.error_xy_m)
        .fold(0.0, f64::max)
}

/// Judges the default scene's run.
pub fn judge(default: &RunReport) -> Check {
    let worst = worst_xy(default);
    Check::new(
        "placement",
        Status::of(default.verdict == Verdict::Pass && worst <= PLACEMENT_M),
        format!(
            "default scene {:?}, worst placement {:.3} mm",
            default.verdict,
            worst * 1e3
        ),
        format!("passes, within {} mm", PLACEMENT_M * 1e3),
        worst / PLACEMENT_M,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{cube, failure, report};
    use runner::FailureKind;

    #[test]
    fn a_cube_past_the_bound_or_a_failed_run_misses() {
        let good = report(
            vec![cube("red", true, 4e-4), cube("blue", true, 2e-4)],
            vec![],
            vec![],
        );
        let check = judge(&good);
        assert_eq!(check.status, Status::Pass, "{check:?}");
        assert!((check.ratio - 0.4).abs() < 1e-12);

        let far = report(vec![cube("red", true, 1.2e-3)], vec![], vec![]);
        assert_eq!(judge(&far).status, Status::Miss);

        let failed = report(
            vec![cube("red", false, 1e-4)],
            vec![],
            vec![failure(FailureKind::Slip, "red", 3.0)],
        );
        assert_eq!(judge(&failed).status, Status::Miss);
    }
}
