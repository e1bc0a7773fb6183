//! RG2 gripper commands and grasp detection from the measured finger width.
//!
//! The RG2 is commanded like the vendor's URCap does: a target width between the pads and a
//! force limit. Closing is "go to width 0 with force F": the fingers stop on the object and
//! squeeze with at most F; they stop at 0 if there is nothing between them. The controller
//! sees only the width, so a grasp is detected as a stall: the width stops changing above a
//! minimum width.

/// RG2 stroke: the widest opening between the pads, 0.110 m (Modbus `rGWD` 0-1100 in 0.1 mm,
/// `shared/robot-facts.md` 4.1).
pub const RG2_MAX_WIDTH_M: f64 = 0.110;

/// Lowest RG2 force limit of the datasheet, 3 N (the vendor's URCap script clamps to 4 N).
/// Lower values are allowed in a [`GripperCommand`] for experiments; see
/// [`GripperCommand::is_within_rg2_range`].
pub const RG2_MIN_FORCE_N: f64 = 3.0;

/// Highest RG2 force limit, 40 N (Modbus `rGFR` 0-400 in 0.1 N).
pub const RG2_MAX_FORCE_N: f64 = 40.0;

/// Finger speed used unless a scene says otherwise: 0.05 m/s, the CoppeliaSim stock RG2
/// model's (the RG2 datasheet speed is not confirmed, `shared/robot-facts.md` 8).
pub const DEFAULT_GRIPPER_SPEED_M_S: f64 = 0.05;

/// Force limit for opening (nothing is squeezed when opening): 20 N, the CoppeliaSim RG2's.
pub const DEFAULT_GRIPPER_OPEN_FORCE_N: f64 = 20.0;

/// Target for the gripper: move the pads to `width_m` at `speed_m_s`, pushing with at most
/// `force_n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperCommand {
    /// Target width between the pads (0 = closed, at most [`RG2_MAX_WIDTH_M`]).
    pub width_m: f64,
    /// Force limit of the fingers.
    pub force_n: f64,
    /// Finger (width) speed.
    pub speed_m_s: f64,
}

impl GripperCommand {
    /// Open to `width_m` (clamped to the RG2 stroke) at `speed_m_s`, with
    /// [`DEFAULT_GRIPPER_OPEN_FORCE_N`].
    pub fn open(width_m: f64, speed_m_s: f64) -> Self {
        Self {
            width_m: width_m.clamp(0.0, RG2_MAX_WIDTH_M),
            force_n: DEFAULT_GRIPPER_OPEN_FORCE_N,
            speed_m_s,
        }
    }

    /// Close (target width 0) at `speed_m_s`, squeezing with at most `force_n` (the scene's
    /// `gripper.force_n`).
    pub fn close(force_n: f64, speed_m_s: f64) -> Self {
        Self {
            width_m: 0.0,
            force_n,
            speed_m_s,
        }
    }

    /// True when the command is something a real RG2 accepts: width in the stroke, force in
    /// [`RG2_MIN_FORCE_N`, `RG2_MAX_FORCE_N`], a positive finite speed.
    pub fn is_within_rg2_range(&self) -> bool {
        (0.0..=RG2_MAX_WIDTH_M).contains(&self.width_m)
            && (RG2_MIN_FORCE_N..=RG2_MAX_FORCE_N).contains(&self.force_n)
            && self.speed_m_s.is_finite()
            && self.speed_m_s > 0.0
    }
}

/// What the fingers are doing, as far as the width tells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GraspState {
    /// The width is changing, or has not been still for the debounce time since the last
    /// change of command.
    Moving,
    /// Stopped short of the commanded width, above the minimum grasp width: something is
    /// between the pads (a grasp, after a close command).
    Stalled {
        /// Width at which the fingers stopped.
        width_m: f64,
    },
    /// Stopped at or below the minimum grasp width: closed on nothing (a missed grasp, after
    /// a close command).
    ClosedFully,
    /// Stopped at the commanded width (within tolerance), above the minimum grasp width.
    Open,
}

/// Options of the [`GripperMonitor`]. `Default` gives the values in the field comments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperMonitorOptions {
    /// Width rate below which the fingers count as still (default 0.001 m/s).
    pub still_rate_m_s: f64,
    /// How long the fingers must be still before a stop is reported (default 0.1 s).
    pub debounce_s: f64,
    /// A stop at or below this width is [`GraspState::ClosedFully`] (default 0.005 m: smaller
    /// than anything the cell grasps, larger than pad penetration at full force).
    pub min_grasp_width_m: f64,
    /// A stop this close to the commanded width is [`GraspState::Open`] (default 0.002 m).
    pub width_tolerance_m: f64,
}

impl Default for GripperMonitorOptions {
    fn default() -> Self {
        Self {
            still_rate_m_s: 0.001,
            debounce_s: 0.1,
            min_grasp_width_m: 0.005,
            width_tolerance_m: 0.002,
        }
    }
}

/// Debounced grasp detection, fed the measured width (and its rate) every step.
#[derive(Debug, Clone, PartialEq)]
pub struct GripperMonitor {
    options: GripperMonitorOptions,
    still_for_s: f64,
    last_command_width_m: Option<f64>,
    last_width_m: Option<f64>,
    /// The width the step before `last_width_m`, for [`Self::update_from_width`]'s rate.
    before_last_width_m: Option<f64>,
    state: GraspState,
}

impl GripperMonitor {
    /// A monitor in state [`GraspState::Moving`] with no history.
    pub fn new(options: GripperMonitorOptions) -> Self {
        Self {
            options,
            still_for_s: 0.0,
            last_command_width_m: None,
            last_width_m: None,
            before_last_width_m: None,
            state: GraspState::Moving,
        }
    }

    /// Update with the command in force, the measured width, its rate and the step length.
    /// A change of commanded width restarts the debounce. Non-finite measurements count as
    /// motion.
    pub fn update(
        &mut self,
        command: &GripperCommand,
        width_m: f64,
        width_rate_m_s: f64,
        dt_s: f64,
    ) -> GraspState {
        self.last_width_m = Some(width_m);
        if self.last_command_width_m != Some(command.width_m) {
            self.last_command_width_m = Some(command.width_m);
            self.still_for_s = 0.0;
            self.state = GraspState::Moving;
            return self.state;
        }
        let still = width_m.is_finite()
            && width_rate_m_s.is_finite()
            && width_rate_m_s.abs() < self.options.still_rate_m_s;
        if !still {
            self.still_for_s = 0.0;
            self.state = GraspState::Moving;
            return self.state;
        }
        if dt_s.is_finite() && dt_s > 0.0 {
            self.still_for_s += dt_s;
        }
        self.state = if self.still_for_s + 1e-12 < self.options.debounce_s {
            GraspState::Moving
        } else if width_m <= self.options.min_grasp_width_m {
            GraspState::ClosedFully
        } else if (width_m - command.width_m).abs() <= self.options.width_tolerance_m {
            GraspState::Open
        } else {
            GraspState::Stalled { width_m }
        };
        self.state
    }

    /// [`GripperMonitor::update`] with the rate estimated from the widths (the
    /// [`crate::Plant`] reports the width only): over the last two steps, or over one at the
    /// second call. The first call has no rate and counts as motion.
    ///
    /// Why two steps: a squeeze can chatter at half the step rate, the width alternating
    /// between two values 0.06 mm apart while the fingers stand still on the cube (the vendor
    /// RG2 in `wide` seed 150, the UR10e in seeds 56 and 154 at two sweeps per substep). A
    /// one-step difference read that as 7 mm/s forever and timed out; over two steps it is 0,
    /// as a real gripper's filtered encoder would report. A steady motion reads the same.
    pub fn update_from_width(
        &mut self,
        command: &GripperCommand,
        width_m: f64,
        dt_s: f64,
    ) -> GraspState {
        let rate = match (self.before_last_width_m, self.last_width_m) {
            _ if dt_s <= 0.0 => f64::INFINITY,
            (Some(before), Some(_)) => (width_m - before) / (2.0 * dt_s),
            (None, Some(previous)) => (width_m - previous) / dt_s,
            _ => f64::INFINITY,
        };
        self.before_last_width_m = self.last_width_m;
        self.update(command, width_m, rate, dt_s)
    }

    /// The last state reported.
    pub fn state(&self) -> GraspState {
        self.state
    }

    /// Forget the history (state [`GraspState::Moving`]).
    pub fn reset(&mut self) {
        *self = Self::new(self.options);
    }
}

impl Default for GripperMonitor {
    fn default() -> Self {
        Self::new(GripperMonitorOptions::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT_S: f64 = 1.0 / 240.0;

    /// Drives a width at `speed` toward the command, stopping at `obstacle_m` when closing,
    /// and feeds the monitor; returns the states seen (deduplicated) and the time of the first
    /// non-Moving state.
    fn run(
        command: GripperCommand,
        start_width_m: f64,
        obstacle_m: Option<f64>,
        seconds: f64,
    ) -> (Vec<GraspState>, Option<f64>) {
        let mut monitor = GripperMonitor::default();
        let mut width = start_width_m;
        let mut states: Vec<GraspState> = Vec::new();
        let mut settled_at = None;
        for i in 0..(seconds / DT_S) as usize {
            let floor = obstacle_m.filter(|o| *o < width + 1e-12).unwrap_or(0.0);
            let target = command.width_m.max(floor);
            let step = (target - width).clamp(-command.speed_m_s * DT_S, command.speed_m_s * DT_S);
            width += step;
            let state = monitor.update(&command, width, step / DT_S, DT_S);
            if states.last() != Some(&state) {
                states.push(state);
            }
            if state != GraspState::Moving && settled_at.is_none() {
                settled_at = Some(i as f64 * DT_S);
            }
        }
        (states, settled_at)
    }

    #[test]
    fn closing_on_a_cube_stalls_at_its_width() {
        let (states, at) = run(GripperCommand::close(20.0, 0.05), 0.07, Some(0.05), 1.5);
        assert_eq!(
            states,
            vec![GraspState::Moving, GraspState::Stalled { width_m: 0.05 }]
        );
        // 0.02 m at 0.05 m/s = 0.4 s of motion, then the 0.1 s debounce.
        let at = at.unwrap_or(f64::NAN);
        assert!((at - 0.5).abs() < 2.0 * DT_S, "{at}");
    }

    #[test]
    fn closing_on_nothing_is_closed_fully() {
        let (states, _) = run(GripperCommand::close(20.0, 0.05), 0.07, None, 2.5);
        assert_eq!(states, vec![GraspState::Moving, GraspState::ClosedFully]);
    }

    #[test]
    fn opening_reaches_open() {
        let (states, _) = run(GripperCommand::open(0.08, 0.05), 0.05, None, 1.5);
        assert_eq!(states, vec![GraspState::Moving, GraspState::Open]);
    }

    #[test]
    fn a_short_pause_is_not_a_stall_and_a_new_command_restarts() {
        let mut m = GripperMonitor::default();
        let close = GripperCommand::close(20.0, 0.05);
        m.update(&close, 0.07, -0.05, DT_S);
        for _ in 0..20 {
            // 20 steps = 83 ms of stillness, less than the 100 ms debounce
            assert_eq!(m.update(&close, 0.06, 0.0, DT_S), GraspState::Moving);
        }
        assert_eq!(m.update(&close, 0.06, -0.05, DT_S), GraspState::Moving);
        for _ in 0..30 {
            m.update(&close, 0.055, 0.0, DT_S);
        }
        assert_eq!(m.state(), GraspState::Stalled { width_m: 0.055 });
        // A new command: Moving again until the debounce has passed.
        let open = GripperCommand::open(0.055, 0.05);
        assert_eq!(m.update(&open, 0.055, 0.0, DT_S), GraspState::Moving);
        for _ in 0..30 {
            m.update(&open, 0.055, 0.0, DT_S);
        }
        assert_eq!(m.state(), GraspState::Open);
        assert_eq!(m.update(&open, f64::NAN, 0.0, DT_S), GraspState::Moving);
        m.reset();
        assert_eq!(m.state(), GraspState::Moving);
    }

    #[test]
    fn rate_from_width_differences() {
        let mut m = GripperMonitor::default();
        let close = GripperCommand::close(20.0, 0.05);
        assert_eq!(m.update_from_width(&close, 0.05, DT_S), GraspState::Moving);
        for _ in 0..40 {
            m.update_from_width(&close, 0.05, DT_S);
        }
        assert_eq!(m.state(), GraspState::Stalled { width_m: 0.05 });
    }

    #[test]
    fn a_squeeze_chattering_at_half_the_step_rate_is_still_a_stall() {
        // The width alternates 0.06 mm each step (vendor RG2, wide seed 150): still over two
        // steps, 14 mm/s over one.
        let close = GripperCommand::close(20.0, 0.05);
        let mut m = GripperMonitor::default();
        for i in 0..60 {
            let width = if i % 2 == 0 { 0.05732 } else { 0.05738 };
            m.update_from_width(&close, width, DT_S);
        }
        assert!(
            matches!(m.state(), GraspState::Stalled { .. }),
            "{:?}",
            m.state()
        );
        // A steady closing at 5 mm/s is motion over two steps as over one.
        let mut m = GripperMonitor::default();
        for i in 0..60 {
            m.update_from_width(&close, 0.07 - 0.005 * DT_S * f64::from(i), DT_S);
        }
        assert_eq!(m.state(), GraspState::Moving);
    }

    #[test]
    fn commands_and_rg2_ranges() {
        let c = GripperCommand::close(20.0, 0.05);
        assert_eq!(c.width_m, 0.0);
        assert!(c.is_within_rg2_range());
        assert!(!GripperCommand::close(1.0, 0.05).is_within_rg2_range());
        assert!(!GripperCommand::close(50.0, 0.05).is_within_rg2_range());
        assert_eq!(GripperCommand::open(0.5, 0.05).width_m, RG2_MAX_WIDTH_M);
        assert!(!GripperCommand::open(0.07, 0.0).is_within_rg2_range());
    }
}
