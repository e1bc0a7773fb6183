//! Range checks: every number of the scene against its rule, section by section, and the
//! limits those rules use. Each number on its own: the layout and the references are checked
//! in the parent module.

use crate::keys;
use crate::read::number;
use crate::{Problem, Scene};

use Rule::{Between, NonNegative, NonNegativeAtMost, Positive, PositiveAtMost, Within};

/// The largest physics step accepted, 0.02 s (50 Hz); contacts and motors need finer steps.
pub const MAX_DT_S: f64 = 0.02;

/// The smallest physics step accepted, 1e-4 s (10 kHz). The simulator steps in `f32`: a step
/// of 1e-50 s rounds to zero there and the simulated clock never advances (a run hung), and
/// a mission at 1e-5 s would take about a million steps per simulated ten seconds.
pub const MIN_DT_S: f64 = 1e-4;

/// The largest magnitude of each gravity component, 1000 m/s² (about 100 g). The simulator
/// runs in `f32`: gravity of 1e30 m/s² turned the state non-finite within one step and
/// panicked inside rapier's joint-motor solver before the state check could stop the run.
pub const MAX_GRAVITY_M_S2: f64 = 1000.0;

/// The highest contact natural frequency accepted, 10 kHz (the default is 120 Hz).
/// 1e39 Hz overflowed `f32` and panicked inside rapier.
pub const MAX_CONTACT_FREQUENCY_HZ: f64 = 1e4;

/// The largest contact damping ratio accepted, 1000 (the default is 5).
/// 1e30 made rapier's contact constants non-finite and panicked inside its solver.
pub const MAX_CONTACT_DAMPING_RATIO: f64 = 1e3;

/// The largest contact prediction distance accepted, 0.1 m: farther, every body near another
/// makes contact rows that carry nothing.
pub const MAX_PREDICTION_DISTANCE_M: f64 = 0.1;

/// The largest joint-motor stiffness (N·m/rad) and damping (N·m·s/rad) accepted, 1e12
/// (the default stiffness is 1e4). Beyond it the motor's `f32` constants lose all meaning.
pub const MAX_JOINT_GAIN: f64 = 1e12;

/// The largest grip force accepted, 100 N. The RG2 is rated 3-40 N (robot-facts §4);
/// sweeps may go past the rating, but not to where the model stops meaning anything: the
/// pads' contacts are soft (`physics.contact_natural_frequency_hz`), and at the default
/// 120 Hz a 150 N grip pushed the pads through the cube in every run (a `missed_grasp`),
/// while 120 N still placed within 1.1 mm. 1e19 N reported a `slip`.
pub const MAX_GRIP_FORCE_N: f64 = 100.0;

/// The largest finger drive inertia accepted (`gripper.drive_inertia_kg`), 10 kg per pad:
/// two hundred times the project's RG2 finger link, far past any gripper drive.
pub const MAX_DRIVE_INERTIA_KG: f64 = 10.0;

/// The largest TCP offset component accepted (`gripper.tcp_offset_m`), 1 m: no gripper's
/// tool centre point is a metre from the link it is given on.
pub const MAX_TCP_OFFSET_M: f64 = 1.0;

/// The longest time budget accepted for a task or a mission, 3600 s of simulated time.
/// The mission budget is what bounds every run (a settle or a move of any length ends in a
/// `timeout` failure), so it must itself be bounded.
pub const MAX_TIMEOUT_S: f64 = 3600.0;

/// A range rule for one number.
#[derive(Clone, Copy)]
pub(crate) enum Rule {
    Positive,
    NonNegative,
    /// 0 < x <= hi
    PositiveAtMost(f64),
    /// 0 <= x <= hi
    NonNegativeAtMost(f64),
    /// lo < x < hi
    Between(f64, f64),
    /// lo <= x <= hi
    Within(f64, f64),
    /// lo <= x
    AtLeast(f64),
}

/// Reports `x` at `path` if it breaks `rule` (or is not finite).
pub(crate) fn rule(out: &mut Vec<Problem>, path: String, x: f64, rule: Rule) {
    let message = match rule {
        Rule::Positive if x <= 0.0 => "must be positive".to_string(),
        Rule::NonNegative if x < 0.0 => "must not be negative".to_string(),
        Rule::PositiveAtMost(_) if x <= 0.0 => "must be positive".to_string(),
        Rule::NonNegativeAtMost(_) if x < 0.0 => "must not be negative".to_string(),
        Rule::PositiveAtMost(hi) | Rule::NonNegativeAtMost(hi) if x > hi => {
            format!("must be at most {}", number(hi))
        }
        Rule::Between(lo, hi) if x <= lo || x >= hi => {
            format!(
                "must be between {} and {} (exclusive)",
                number(lo),
                number(hi)
            )
        }
        Rule::Within(lo, hi) if x < lo || x > hi => {
            format!("must be between {} and {}", number(lo), number(hi))
        }
        Rule::AtLeast(lo) if x < lo => format!("must be at least {}", number(lo)),
        // Non-finite numbers are rejected when read; this catches any that get here.
        _ if !x.is_finite() => "must be a finite number".to_string(),
        _ => return,
    };
    out.push(Problem::new(path, format!("{message}, got {}", number(x))));
}

/// Every number of the scene against its range, section by section.
pub(super) fn ranges(scene: &Scene, out: &mut Vec<Problem>) {
    physics_ranges(scene, out);
    robot_ranges(scene, out);
    gripper_ranges(scene, out);
    motion_ranges(scene, out);
    verdict_ranges(scene, out);
    cell_ranges(scene, out);
}

/// `[physics]`: the step, gravity and the contact parameters.
fn physics_ranges(scene: &Scene, out: &mut Vec<Problem>) {
    let p = &scene.physics;
    rule(
        out,
        "physics.dt_s".into(),
        p.dt_s,
        Within(MIN_DT_S, MAX_DT_S),
    );
    for (i, g) in p.gravity_m_s2.iter().enumerate() {
        let path = keys::index("physics.gravity_m_s2", i);
        rule(out, path, *g, Within(-MAX_GRAVITY_M_S2, MAX_GRAVITY_M_S2));
    }
    let f = p.contact_natural_frequency_hz;
    rule(
        out,
        "physics.contact_natural_frequency_hz".into(),
        f,
        PositiveAtMost(MAX_CONTACT_FREQUENCY_HZ),
    );
    let z = p.contact_damping_ratio;
    rule(
        out,
        "physics.contact_damping_ratio".into(),
        z,
        PositiveAtMost(MAX_CONTACT_DAMPING_RATIO),
    );

    rule(
        out,
        "physics.prediction_distance_m".into(),
        p.prediction_distance_m,
        PositiveAtMost(MAX_PREDICTION_DISTANCE_M),
    );
}

/// `[robot]`: the arm's model, joint gains and protective-stop thresholds.
fn robot_ranges(scene: &Scene, out: &mut Vec<Problem>) {
    let r = &scene.robot;
    if !crate::ROBOT_MODELS.contains(&r.model.as_str()) {
        let hint = match crate::read::closest(&r.model.to_ascii_lowercase(), &crate::ROBOT_MODELS) {
            Some(near) => format!(" (did you mean `{near}`?)"),
            None => String::new(),
        };
        out.push(Problem::new(
            "robot.model",
            format!(
                "unknown arm `{}`: one of {}{hint}",
                r.model,
                crate::ROBOT_MODELS.join(", ")
            ),
        ));
    }
    let k = r.joint_stiffness_nm_rad;
    rule(
        out,
        "robot.joint_stiffness_nm_rad".into(),
        k,
        PositiveAtMost(MAX_JOINT_GAIN),
    );
    let c = r.joint_damping_nms_rad;
    rule(
        out,
        "robot.joint_damping_nms_rad".into(),
        c,
        NonNegativeAtMost(MAX_JOINT_GAIN),
    );
    for (i, t) in r.protective_stop_torque_nm.iter().enumerate() {
        let path = keys::index("robot.protective_stop_torque_nm", i);
        rule(out, path, *t, Positive);
    }
    rule(
        out,
        "robot.following_error_rad".into(),
        r.following_error_rad,
        Positive,
    );
    rule(
        out,
        "robot.following_error_time_s".into(),
        r.following_error_time_s,
        Positive,
    );
}

/// `[gripper]`: force, speed, friction, width, TCP offset and pad links.
fn gripper_ranges(scene: &Scene, out: &mut Vec<Problem>) {
    let g = &scene.gripper;
    rule(
        out,
        "gripper.force_n".into(),
        g.force_n,
        PositiveAtMost(MAX_GRIP_FORCE_N),
    );
    rule(out, "gripper.speed_m_s".into(), g.speed_m_s, Positive);
    rule(
        out,
        "gripper.pad_friction".into(),
        g.pad_friction,
        NonNegative,
    );
    rule(
        out,
        "gripper.drive_inertia_kg".into(),
        g.drive_inertia_kg,
        Within(0.0, MAX_DRIVE_INERTIA_KG),
    );
    rule(out, "gripper.open_width_m".into(), g.open_width_m, Positive);
    for (i, x) in g.tcp_offset_m.iter().enumerate() {
        let path = keys::index("gripper.tcp_offset_m", i);
        rule(out, path, *x, Within(-MAX_TCP_OFFSET_M, MAX_TCP_OFFSET_M));
    }
    for (i, link) in g.pad_links.iter().enumerate() {
        if g.pad_links[..i].contains(link) {
            out.push(Problem::new(
                keys::index("gripper.pad_links", i),
                format!("names link {link:?} twice"),
            ));
        }
    }
}

/// `[motion]` and `[limits]`: speeds, clearances and time budgets.
fn motion_ranges(scene: &Scene, out: &mut Vec<Problem>) {
    let m = &scene.motion;
    rule(
        out,
        "motion.joint_speed_rad_s".into(),
        m.joint_speed_rad_s,
        Positive,
    );
    rule(
        out,
        "motion.joint_accel_rad_s2".into(),
        m.joint_accel_rad_s2,
        Positive,
    );
    rule(
        out,
        "motion.cartesian_speed_m_s".into(),
        m.cartesian_speed_m_s,
        Positive,
    );
    rule(
        out,
        "motion.approach_height_m".into(),
        m.approach_height_m,
        NonNegative,
    );
    rule(
        out,
        "motion.carry_clearance_m".into(),
        m.carry_clearance_m,
        NonNegative,
    );
    rule(out, "motion.clearance_m".into(), m.clearance_m, NonNegative);
    rule(
        out,
        "motion.approach_clearance_m".into(),
        m.approach_clearance_m,
        NonNegative,
    );
    rule(
        out,
        "motion.plan_budget_s".into(),
        m.plan_budget_s,
        PositiveAtMost(crate::MAX_PLAN_BUDGET_S),
    );

    let l = &scene.limits;
    rule(
        out,
        "limits.task_timeout_s".into(),
        l.task_timeout_s,
        PositiveAtMost(MAX_TIMEOUT_S),
    );
    rule(
        out,
        "limits.mission_timeout_s".into(),
        l.mission_timeout_s,
        PositiveAtMost(MAX_TIMEOUT_S),
    );
}

/// `[verdict]`, `[perception]` and `[perturb]`: tolerances and noise.
fn verdict_ranges(scene: &Scene, out: &mut Vec<Problem>) {
    let v = &scene.verdict;
    rule(
        out,
        "verdict.tolerance_xy_m".into(),
        v.tolerance_xy_m,
        Positive,
    );
    rule(
        out,
        "verdict.tolerance_z_m".into(),
        v.tolerance_z_m,
        Positive,
    );
    let tilt = v.tilt_tolerance_deg;
    rule(
        out,
        "verdict.tilt_tolerance_deg".into(),
        tilt,
        Between(0.0, 90.0),
    );
    rule(out, "verdict.settle_s".into(), v.settle_s, NonNegative);
    rule(
        out,
        "verdict.rest_speed_m_s".into(),
        v.rest_speed_m_s,
        Positive,
    );
    let d = v.disturb_tolerance_m;
    rule(out, "verdict.disturb_tolerance_m".into(), d, Positive);

    let n = &scene.perception;
    let pos = n.position_noise_m;
    rule(out, "perception.position_noise_m".into(), pos, NonNegative);
    rule(
        out,
        "perception.yaw_noise_rad".into(),
        n.yaw_noise_rad,
        NonNegative,
    );

    let t = &scene.perturb;
    rule(out, "perturb.position_m".into(), t.position_m, NonNegative);
    rule(out, "perturb.yaw_rad".into(), t.yaw_rad, NonNegative);
}

/// The tables, the cubes and the missions' tasks.
fn cell_ranges(scene: &Scene, out: &mut Vec<Problem>) {
    for (name, table) in &scene.tables {
        let path = keys::join("tables", name);
        rule(out, keys::join(&path, "top_z_m"), table.top_z_m, Positive);
        for (i, s) in table.size_m.iter().enumerate() {
            rule(
                out,
                keys::index(&keys::join(&path, "size_m"), i),
                *s,
                Positive,
            );
        }
        rule(
            out,
            keys::join(&path, "friction"),
            table.friction,
            NonNegative,
        );
    }

    for (name, cube) in &scene.cubes {
        let path = keys::join("cubes", name);
        rule(out, keys::join(&path, "size_m"), cube.size_m, Positive);
        rule(out, keys::join(&path, "mass_kg"), cube.mass_kg, Positive);
        rule(
            out,
            keys::join(&path, "friction"),
            cube.friction,
            NonNegative,
        );
        for (i, c) in cube.color_rgb.iter().enumerate() {
            let color_path = keys::index(&keys::join(&path, "color_rgb"), i);
            rule(out, color_path, *c, Within(0.0, 1.0));
        }
    }

    for (m, mission) in scene.missions.iter().enumerate() {
        for (t, task) in mission.tasks.iter().enumerate() {
            let path = keys::index(&keys::join(&keys::index("missions", m), "tasks"), t);
            let h = task.release_height_m;
            rule(out, keys::join(&path, "release_height_m"), h, NonNegative);
        }
    }
}
