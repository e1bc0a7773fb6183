//! The stack checks, pure judges of the runs of `scenes/stack-offset.toml` and
//! `scenes/stack-drop.toml`: `stack_offset` (the cube released 3 cm off the stack falls off,
//! the others stay placed) and `stack_drop` (cubes dropped 15 cm knock the stack, and each
//! dropped cube lands on its level upright). They do not run the scenes.

use cellrun::RunReport;
use runner::FailureKind;

use crate::Check;
use crate::placement::worst_xy;

/// The cube `stack-offset.toml` releases off the stack.
const OFF_STACK: &str = "green";

/// Judges the stack-offset run: `green` failed `fell_off`, every other cube is placed.
pub fn judge_offset(offset: &RunReport) -> Check {
    let ok = !offset.missions.is_empty()
        && offset.missions.iter().all(|m| {
            m.cubes.iter().all(|c| c.ok == (c.name != OFF_STACK))
                && m.failures
                    .iter()
                    .any(|f| f.kind == FailureKind::FellOff && f.cube.as_deref() == Some(OFF_STACK))
        });
    Check::yes_no(
        "stack_offset",
        ok,
        format!("failures {:?}", offset.failure_kinds()),
        "green fell_off, the others placed",
    )
}

/// Judges the stack-drop run.
///
/// What the physics decides about a 15 cm drop onto a 5 cm cube is chaotic in its details:
/// the knock is charged to the cube beneath as `misplaced` when it shows at the end, as
/// `disturbed` when it moves that cube past its tolerance while the dropped one is let go
/// (then the mission stops there, and the next cube is `not_attempted`), and a dropped cube
/// that lands on a shoved cube falls a few millimetres farther (`drop`). What must hold: the
/// drops knock the stack, and nothing falls off it or over.
pub fn judge_drop(drop: &RunReport) -> Check {
    use FailureKind::{Disturbed, Drop, Misplaced, NotAttempted};
    let kinds = drop.failure_kinds();
    let stands = kinds
        .iter()
        .all(|k| matches!(k, Misplaced | Disturbed | Drop | NotAttempted))
        && kinds.iter().any(|k| matches!(k, Misplaced | Disturbed))
        && drop
            .missions
            .iter()
            .flat_map(|m| &m.cubes)
            .filter(|c| c.attempted)
            .all(|c| c.tilt_deg < 3.0 && c.error_z_m.abs() < 0.003);
    Check::yes_no(
        "stack_drop",
        stands,
        format!("failures {kinds:?}, worst {:.2} mm", worst_xy(drop) * 1e3),
        "knocks the stack (misplaced or disturbed), each dropped cube upright on its level",
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Status;
    use crate::fixtures::{cube, failure, report};
    use FailureKind::{FellOff, Misplaced, Topple};

    #[test]
    fn the_offset_cube_must_fall_off_and_only_it() {
        let fell = vec![failure(FellOff, "green", 9.0)];
        let cubes = vec![cube("red", true, 0.0), cube("green", false, 0.03)];
        assert_eq!(
            judge_offset(&report(cubes.clone(), vec![], fell)).status,
            Status::Pass
        );
        // Nothing fell off: the check goes red.
        assert_eq!(
            judge_offset(&report(cubes, vec![], vec![])).status,
            Status::Miss
        );
        // Red fell off as well.
        let both = vec![cube("red", false, 0.03), cube("green", false, 0.03)];
        let fell = vec![failure(FellOff, "green", 9.0), failure(FellOff, "red", 9.0)];
        assert_eq!(
            judge_offset(&report(both, vec![], fell)).status,
            Status::Miss
        );
    }

    #[test]
    fn the_drop_must_knock_the_stack_without_toppling_it() {
        let cubes = vec![cube("red", false, 0.004), cube("blue", true, 0.0)];
        let knocked = vec![failure(Misplaced, "red", 20.0)];
        assert_eq!(
            judge_drop(&report(cubes.clone(), vec![], knocked)).status,
            Status::Pass
        );
        // No knock at all.
        let calm = vec![cube("red", true, 0.0), cube("blue", true, 0.0)];
        assert_eq!(
            judge_drop(&report(calm, vec![], vec![])).status,
            Status::Miss
        );
        // A topple beside the knock.
        let toppled = vec![
            failure(Misplaced, "red", 20.0),
            failure(Topple, "blue", 20.0),
        ];
        assert_eq!(
            judge_drop(&report(cubes, vec![], toppled)).status,
            Status::Miss
        );
    }
}
