//! `kin`: forward and inverse kinematics of a UR arm over JSON Lines, for checking the
//! `kinematics` crate (and a URDF) from the shell or another program.
//!
//! ```text
//! kin [--robot ur5] fk [--urdf FILE [--base LINK] [--tip LINK]]   {"q": [6 numbers]} -> {"T": 4x4}
//! kin [--robot ur5] ik [--q6-reference RAD]                      a pose             -> solutions
//! ```
//!
//! Each input line gives exactly one output line, in order (blank lines are skipped and get no
//! answer). `T` is the row-major 4x4 transform `base_from_tool0` in the DH base frame (`base`),
//! metres. With `--urdf`, `fk` evaluates the URDF's chain from `--base` (default `base`) to
//! `--tip` (default `tool0`) instead, the values going to its movable joints in chain order.
//!
//! `ik` reads the pose `base_from_tool0` in exactly one of three forms (a line with two is an
//! error naming both):
//! - `{"T": [[4 numbers], x 4]}`: the row-major 4x4 matrix, as `fk` prints it;
//! - `{"xyz": [x, y, z], "quat_xyzw": [qx, qy, qz, qw]}`: metres and a unit quaternion, scalar
//!   last (normalised when its norm is within [`QUATERNION_NORM_TOLERANCE`] of 1, else an error);
//! - `{"xyz": [x, y, z], "rpy": [r, p, y]}`: metres and URDF/ROS fixed-axis roll, pitch, yaw
//!   (rad), `R = Rz(y) Ry(p) Rx(r)`.
//!
//! It answers `{"status": "ok" | "degenerate" | "unreachable", "reason": ..., "reason_code":
//! ..., "solutions": [[6 numbers], ...], "branches": ["left/up/down", ...], "degenerate": bool}`
//! with every solution wrapped to (-pi, pi]; `reason` and `reason_code` only when unreachable;
//! `degenerate` (and `status: "degenerate"`) when the wrist is singular (`sin theta5 = 0`, theta6
//! free, taken from the reference). Each distinct joint vector is listed once: where branches
//! meet (the wrist, elbow or shoulder singularity) two or more branches give the same joints
//! (within [`SAME_SOLUTION_TOLERANCE_RAD`] on every joint, after wrapping the difference); that
//! solution appears once in `solutions`, `branches` names the first of them, and the answer adds
//! `"merged": [{"branches": [every branch label], "degenerate": bool}, ...]`, one entry per
//! solution, `degenerate` true for a solution that stands for more than one branch or lies at
//! the wrist singularity. `merged` is absent when every solution stands for one branch and the
//! wrist is not singular, so the answer to a regular pose is what it always was.
//!
//! `q_reference` (optional, per line): `"q_reference": [6 numbers]`, joint values in rad (the
//! arm's current joints, say). Its sixth value is the theta6 reference at the wrist singularity
//! in place of `--q6-reference` (default 0 rad), and the answer adds `"nearest"`: the solution
//! nearest `q_reference` in Euclidean joint distance, each joint shifted by a multiple of 2 pi
//! into the joint limits (+-2 pi, the elbow +-pi) and then no longer wrapped, or null when none
//! fits; and `"nearest_branch"`, its label (the first branch of its merged solution). Without it
//! the theta6 reference is `--q6-reference` and there is no `nearest`.
//!
//! A line that cannot be answered (not UTF-8, not JSON, the wrong shape, a non-finite number, an
//! unknown key, two poses, a non-unit quaternion, a 4x4 that is not a rigid transform) gets
//! `{"line": N, "error": "..."}` in its place (`N` counts every stdin line from 1, blank ones
//! too), the same on stderr as `kin: stdin line N: ...`, and the lines after it are still
//! answered. An unreachable pose is an answer (`status: "unreachable"`), not an error.
//!
//! Exit codes: 0 when every line was answered; 2 when some line got an error line (after all of
//! them were read), or when nothing could be run (a bad command line or an unreadable URDF: one
//! line on stderr, stdin not read).

use std::io::{BufRead, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Parser, Subcommand};
use kinematics::{Branch, IkResult, IkSolution, Joints, MODEL_NAMES, Unreachable, UrModel};
use nalgebra::{
    Isometry3, Matrix3, Matrix4, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use serde::{Deserialize, Serialize};
use sim::urdf_chain::UrdfChain;

/// How far the last row of an input `T` may be from `[0, 0, 0, 1]`.
const LAST_ROW_TOLERANCE: f64 = 1e-9;
/// How far an input rotation may be from orthonormal (max element of `R^T R - I`).
const ORTHONORMAL_TOLERANCE: f64 = 1e-6;
/// How far the norm of an input `quat_xyzw` may be from 1 (it is then normalised).
const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;
/// Two IK solutions whose joints all differ by at most this (rad, after wrapping the
/// difference to (-pi, pi]) are one solution standing for several branches.
const SAME_SOLUTION_TOLERANCE_RAD: f64 = 1e-9;

/// The `ik` input and answer, shared by `kin --help` and `kin ik --help`.
macro_rules! ik_help {
    () => {
        "\
ik input, one pose per line in exactly one form (two forms on a line is an error):
  {\"T\": [[r00, r01, r02, x], [r10, r11, r12, y], [r20, r21, r22, z], [0, 0, 0, 1]]}
        row-major base_from_tool0 in the DH base frame, metres (what fk prints)
  {\"xyz\": [x, y, z], \"quat_xyzw\": [qx, qy, qz, qw]}
        metres; a unit quaternion, scalar last, normalised if its norm is within 1e-6 of 1
  {\"xyz\": [x, y, z], \"rpy\": [r, p, y]}
        metres; URDF/ROS fixed-axis roll, pitch, yaw in rad: R = Rz(y) Ry(p) Rx(r)
and optionally \"q_reference\": [6 numbers], joint values in rad (the arm's current joints):
  - its 6th value is the theta6 reference (rad) used at the wrist singularity, where theta6
    is free, in place of --q6-reference (default 0 rad);
  - the answer adds \"nearest\": the solution nearest q_reference in Euclidean joint distance,
    each joint shifted by a multiple of 2 pi into the joint limits (+-2 pi, elbow +-pi), or
    null if none fits (its joints are the shifted values, not wrapped), and
    \"nearest_branch\", its label.
  Default (no q_reference): theta6 reference from --q6-reference, no \"nearest\".

ik answer: {\"status\": \"ok\" | \"degenerate\" | \"unreachable\", \"solutions\": [[6 numbers,
rad, each in (-pi, pi]], ...], \"branches\": [\"shoulder/elbow/wrist\", ...], \"degenerate\": bool}
(\"reason\" and \"reason_code\" when unreachable; \"degenerate\" when the wrist is singular).
Each distinct joint vector is listed once (within 1e-9 rad per joint after wrapping): where
branches meet at a singularity, \"branches\" names the first one and \"merged\" is added,
one entry per solution: [{\"branches\": [every branch it stands for], \"degenerate\": bool},
...], degenerate true when it stands for several branches or the wrist is singular there
(\"merged\" is absent for a regular pose, so its answer is unchanged).
"
    };
}

/// Bad lines and exit codes, shared by `kin --help` and the subcommands' help.
macro_rules! lines_help {
    () => {
        "\
A line that cannot be answered (not JSON, wrong shape, non-finite number, unknown key, ...)
gets {\"line\": N, \"error\": \"...\"} in its place (N counts stdin lines from 1), also on
stderr; the other lines are still answered. Blank lines are skipped.

Exit codes: 0 every line answered; 2 some line got an error line, or could not run (bad
arguments, unreadable URDF)."
    };
}

#[derive(Parser)]
#[command(
    name = "kin",
    version,
    about = "Forward and inverse kinematics of a UR arm over JSON Lines on stdin/stdout",
    after_help = concat!(
        "fk input: {\"q\": [6 numbers, rad]}; answer: {\"T\": row-major 4x4 base_from_tool0, m}\n\n",
        ik_help!(),
        "\n",
        lines_help!()
    )
)]
struct Cli {
    /// DH parameters of this UR model.
    #[arg(
        long,
        global = true,
        default_value = "ur5",
        value_parser = clap::builder::PossibleValuesParser::new(MODEL_NAMES)
    )]
    robot: String,

    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Forward kinematics: {"q": [6 numbers, rad]} -> {"T": row-major 4x4 base -> tool0}.
    #[command(after_help = lines_help!())]
    Fk {
        /// Evaluate this URDF's kinematic chain instead of the DH model.
        #[arg(long, value_name = "FILE")]
        urdf: Option<PathBuf>,
        /// Base link of the URDF chain (default: base).
        #[arg(long, value_name = "LINK", requires = "urdf")]
        base: Option<String>,
        /// Tip link of the URDF chain (default: tool0).
        #[arg(long, value_name = "LINK", requires = "urdf")]
        tip: Option<String>,
    },
    /// Inverse kinematics: a pose ("T", "xyz"+"quat_xyzw" or "xyz"+"rpy") -> every solution.
    #[command(after_help = concat!(ik_help!(), "\n", lines_help!()))]
    Ik {
        /// Theta6 (rad) to use at the wrist singularity, unless a line gives "q_reference".
        #[arg(
            long,
            value_name = "RAD",
            default_value_t = 0.0,
            allow_hyphen_values = true
        )]
        q6_reference: f64,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "an object {\"q\": [numbers]}")]
struct FkInput {
    q: Vec<f64>,
}

#[derive(Serialize)]
struct FkOutput {
    #[serde(rename = "T")]
    t: [[f64; 4]; 4],
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an object with \"T\", or \"xyz\" and \"quat_xyzw\" or \"rpy\""
)]
struct IkInput {
    #[serde(rename = "T", default)]
    t: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    xyz: Option<Vec<f64>>,
    #[serde(default)]
    quat_xyzw: Option<Vec<f64>>,
    #[serde(default)]
    rpy: Option<Vec<f64>>,
    #[serde(default)]
    q_reference: Option<Vec<f64>>,
}

#[derive(Serialize)]
struct IkOutput {
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason_code: Option<&'static str>,
    solutions: Vec<Joints>,
    branches: Vec<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    merged: Option<Vec<MergedOutput>>,
    degenerate: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest: Option<Option<Joints>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest_branch: Option<Option<&'static str>>,
}

/// One entry of `merged`: the branches one listed solution stands for.
#[derive(Serialize)]
struct MergedOutput {
    branches: Vec<&'static str>,
    degenerate: bool,
}

/// The answer to a line that could not be answered.
#[derive(Serialize)]
struct ErrorLine {
    line: usize,
    error: String,
}

/// One distinct joint vector of an IK result and every branch that gave it (no heap: this
/// runs on every line).
struct Distinct {
    /// The joints of the first branch that gave it (rad, wrapped).
    q: Joints,
    /// `branches[..len]`: every branch whose solution is within
    /// [`SAME_SOLUTION_TOLERANCE_RAD`] of `q`, in the result's order (the first is the one `q`
    /// comes from).
    branches: [Branch; 8],
    len: usize,
    /// It stands for more than one branch, or its shoulder branch is at the wrist singularity.
    degenerate: bool,
}

impl Distinct {
    fn new(solution: &IkSolution, wrist_singular: bool) -> Self {
        Self {
            q: solution.q,
            branches: [solution.branch; 8],
            len: 1,
            degenerate: wrist_singular,
        }
    }

    fn add(&mut self, branch: Branch) {
        if let Some(slot) = self.branches.get_mut(self.len) {
            *slot = branch;
            self.len += 1;
        }
        self.degenerate = true;
    }

    fn branches(&self) -> &[Branch] {
        &self.branches[..self.len]
    }

    fn label(&self) -> &'static str {
        label(self.branches[0])
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(0) => ExitCode::SUCCESS,
        Ok(_) => ExitCode::from(2),
        Err(e) => {
            eprintln!("kin: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// Answers stdin; returns how many lines got an error line.
fn run(cli: &Cli) -> Result<usize> {
    let model =
        UrModel::by_name(&cli.robot).ok_or_else(|| anyhow!("unknown robot '{}'", cli.robot))?;
    match &cli.command {
        Command::Fk { urdf: None, .. } => each_line(|line| {
            let input: FkInput = parse_json(line)?;
            let q = joints(&input.q, "joint value")?;
            Ok(serde_json::to_string(&FkOutput {
                t: matrix_rows(&model.base_from_tool0_matrix(&q)),
            })?)
        }),
        Command::Fk {
            urdf: Some(path),
            base,
            tip,
        } => {
            let base = base.as_deref().unwrap_or("base");
            let tip = tip.as_deref().unwrap_or("tool0");
            let chain = UrdfChain::from_file(path, base, tip)?;
            each_line(|line| {
                let input: FkInput = parse_json(line)?;
                finite(&input.q, "joint value")?;
                if input.q.len() != chain.dof() {
                    bail!(
                        "expected {} joint values, got {}",
                        chain.dof(),
                        input.q.len()
                    );
                }
                let base_from_tip = chain.base_from_tip(&input.q)?;
                Ok(serde_json::to_string(&FkOutput {
                    t: rows(&base_from_tip),
                })?)
            })
        }
        Command::Ik { q6_reference } => {
            if !q6_reference.is_finite() {
                bail!("--q6-reference must be a finite number, got {q6_reference}");
            }
            each_line(|line| ik_line(&model, line, *q6_reference))
        }
    }
}

fn ik_line(model: &UrModel, line: &str, default_q6_reference: f64) -> Result<String> {
    let input: IkInput = parse_json(line)?;
    let base_from_tool0 = input_pose(&input)?;
    let q_reference = input
        .q_reference
        .as_deref()
        .map(|q| joints(q, "q_reference value"))
        .transpose()?;
    let q6_reference = q_reference.map_or(default_q6_reference, |q| q[5]);
    let result = model.ik_tool0(&base_from_tool0, q6_reference);
    let nearest = q_reference.map(|q| model.nearest_within_limits(&result, &q));
    Ok(serde_json::to_string(&ik_output(&result, nearest))?)
}

/// The input's pose, from whichever one of the three forms it gives.
fn input_pose(input: &IkInput) -> Result<Isometry3<f64>> {
    let forms = [
        ("\"T\"", input.t.is_some()),
        ("\"quat_xyzw\"", input.quat_xyzw.is_some()),
        ("\"rpy\"", input.rpy.is_some()),
    ];
    if forms.iter().filter(|(_, given)| *given).count() > 1 {
        let forms: Vec<&str> = forms
            .into_iter()
            .filter_map(|(name, given)| given.then_some(name))
            .collect();
        let (last, others) = forms.split_last().unwrap_or((&"", &[]));
        bail!(
            "more than one pose: {} and {last}; give exactly one of \"T\", \"xyz\" with \
             \"quat_xyzw\", or \"xyz\" with \"rpy\"",
            others.join(", ")
        );
    }
    match (&input.t, &input.xyz, &input.quat_xyzw, &input.rpy) {
        (Some(t), None, _, _) => isometry(t),
        (Some(_), Some(_), _, _) => {
            bail!("\"xyz\" goes with \"quat_xyzw\" or \"rpy\", not with \"T\"")
        }
        (None, Some(xyz), Some(quat), _) => {
            let translation = Translation3::from(Vector3::from(fixed::<3>(xyz, "xyz")?));
            Ok(Isometry3::from_parts(translation, unit_quaternion(quat)?))
        }
        (None, Some(xyz), None, Some(rpy)) => {
            let translation = Translation3::from(Vector3::from(fixed::<3>(xyz, "xyz")?));
            let [roll, pitch, yaw] = fixed::<3>(rpy, "rpy")?;
            Ok(Isometry3::from_parts(
                translation,
                rotation_from_rpy(roll, pitch, yaw),
            ))
        }
        (None, Some(_), None, None) => {
            bail!("\"xyz\" needs an orientation: \"quat_xyzw\" or \"rpy\"")
        }
        (None, None, Some(_), _) => bail!("\"quat_xyzw\" needs a position: \"xyz\""),
        (None, None, None, Some(_)) => bail!("\"rpy\" needs a position: \"xyz\""),
        (None, None, None, None) => {
            bail!("no pose: give \"T\", or \"xyz\" with \"quat_xyzw\" or \"rpy\"")
        }
    }
}

/// `[qx, qy, qz, qw]` as a unit quaternion: normalised when its norm is within
/// [`QUATERNION_NORM_TOLERANCE`] of 1, an error otherwise.
fn unit_quaternion(values: &[f64]) -> Result<UnitQuaternion<f64>> {
    let [x, y, z, w] = fixed::<4>(values, "quat_xyzw")?;
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        bail!(
            "\"quat_xyzw\" must be a unit quaternion (norm within {QUATERNION_NORM_TOLERANCE:e} \
             of 1), got norm {norm}"
        );
    }
    Ok(UnitQuaternion::new_normalize(q))
}

/// URDF/ROS fixed-axis roll-pitch-yaw (rad): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), roll);
    UnitQuaternion::from_rotation_matrix(&r)
}

/// The result's solutions with equal joint vectors (within [`SAME_SOLUTION_TOLERANCE_RAD`])
/// merged, in the result's order.
fn distinct_solutions(result: &IkResult) -> Vec<Distinct> {
    let mut out: Vec<Distinct> = Vec::with_capacity(result.len());
    for solution in result {
        let wrist_singular = result.is_degenerate_for(solution.branch.shoulder);
        match out.iter_mut().find(|d| same_joints(&d.q, &solution.q)) {
            Some(distinct) => distinct.add(solution.branch),
            None => out.push(Distinct::new(solution, wrist_singular)),
        }
    }
    out
}

fn same_joints(a: &Joints, b: &Joints) -> bool {
    a.iter()
        .zip(b)
        .all(|(a, b)| kinematics::wrap_to_pi(a - b).abs() <= SAME_SOLUTION_TOLERANCE_RAD)
}

fn ik_output(result: &IkResult, nearest: Option<Option<IkSolution>>) -> IkOutput {
    let unreachable = result.unreachable();
    let status = if unreachable.is_some() {
        "unreachable"
    } else if result.is_degenerate() {
        "degenerate"
    } else {
        "ok"
    };
    let distinct = distinct_solutions(result);
    let merged = distinct.iter().any(|d| d.degenerate).then(|| {
        distinct
            .iter()
            .map(|d| MergedOutput {
                branches: d.branches().iter().copied().map(label).collect(),
                degenerate: d.degenerate,
            })
            .collect()
    });
    // The nearest solution's label is the one its listed (merged) solution is listed under.
    let nearest_branch = nearest.map(|n| {
        n.and_then(|s| {
            distinct
                .iter()
                .find(|d| d.branches().contains(&s.branch))
                .map(Distinct::label)
        })
    });
    IkOutput {
        status,
        reason: unreachable.map(|u| u.to_string()),
        reason_code: unreachable.map(reason_code),
        solutions: distinct.iter().map(|d| d.q).collect(),
        branches: distinct.iter().map(Distinct::label).collect(),
        merged,
        degenerate: result.is_degenerate(),
        nearest: nearest.map(|n| n.map(|s| s.q)),
        nearest_branch,
    }
}

/// The branch's label, as its `Display` prints it (`left/up/down`), without allocating.
fn label(branch: Branch) -> &'static str {
    use kinematics::{Elbow as E, Shoulder as S, Wrist as W};
    match (branch.shoulder, branch.elbow, branch.wrist) {
        (S::Left, E::Up, W::Up) => "left/up/up",
        (S::Left, E::Up, W::Down) => "left/up/down",
        (S::Left, E::Down, W::Up) => "left/down/up",
        (S::Left, E::Down, W::Down) => "left/down/down",
        (S::Right, E::Up, W::Up) => "right/up/up",
        (S::Right, E::Up, W::Down) => "right/up/down",
        (S::Right, E::Down, W::Up) => "right/down/up",
        (S::Right, E::Down, W::Down) => "right/down/down",
    }
}

fn reason_code(u: Unreachable) -> &'static str {
    match u {
        Unreachable::BeyondReach => "beyond_reach",
        Unreachable::TooCloseToShoulder => "too_close_to_shoulder",
        Unreachable::InsideShoulderCylinder => "inside_shoulder_cylinder",
        Unreachable::WristOrientation => "wrist_orientation",
        Unreachable::NonFinite => "non_finite",
    }
}

/// Answers every non-blank stdin line with `answer`, one output line each, flushed as it goes
/// (so a program can talk to `kin` line by line). A line `answer` (or UTF-8 decoding) rejects
/// gets an [`ErrorLine`] on stdout and a `kin: stdin line N: ...` line on stderr, and the
/// lines after it are still answered. Returns how many lines were rejected; an error only when
/// stdin cannot be read or stdout written.
fn each_line(mut answer: impl FnMut(&str) -> Result<String>) -> Result<usize> {
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut out = BufWriter::new(std::io::stdout().lock());
    let mut bytes = Vec::new();
    let mut rejected = 0;
    let mut number = 0;
    loop {
        number += 1;
        bytes.clear();
        let read = input
            .read_until(b'\n', &mut bytes)
            .with_context(|| format!("stdin line {number}: cannot read"))?;
        if read == 0 {
            return Ok(rejected);
        }
        let reply = match line_text(&bytes) {
            Ok(line) if line.trim().is_empty() => continue,
            Ok(line) => answer(line),
            Err(e) => Err(e),
        };
        let reply = match reply {
            Ok(reply) => reply,
            Err(e) => {
                rejected += 1;
                let error = format!("{e:#}");
                eprintln!("kin: stdin line {number}: {error}");
                serde_json::to_string(&ErrorLine {
                    line: number,
                    error,
                })?
            }
        };
        writeln!(out, "{reply}")
            .and_then(|()| out.flush())
            .context("writing stdout")?;
    }
}

/// One line read by `read_until`, without its `\n` or `\r\n`, as UTF-8.
fn line_text(bytes: &[u8]) -> Result<&str> {
    let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
    std::str::from_utf8(bytes)
        .map_err(|e| anyhow!("not valid UTF-8 (byte {} of the line)", e.valid_up_to() + 1))
}

/// Parses one JSON line; serde_json's "at line 1 column N" becomes "at column N".
///
/// Only an object is accepted: serde would also read a struct from an array of its fields.
fn parse_json<T: for<'de> Deserialize<'de>>(line: &str) -> Result<T> {
    if line.trim_start().starts_with('[') {
        bail!("expected a JSON object {{...}}, got an array");
    }
    serde_json::from_str(line).map_err(|e| {
        let text = e.to_string();
        let message = text
            .rfind(" at line ")
            .map_or(text.as_str(), |i| &text[..i]);
        let kind = match e.classify() {
            serde_json::error::Category::Data => "",
            _ => "not valid JSON: ",
        };
        anyhow!("{kind}{message} (column {})", e.column())
    })
}

fn finite(values: &[f64], what: &str) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => bail!("{what} {i} is not a finite number"),
        None => Ok(()),
    }
}

/// Exactly six finite values; `what` names one of them (`joint value`).
fn joints(values: &[f64], what: &str) -> Result<Joints> {
    let q: Joints = values
        .try_into()
        .map_err(|_| anyhow!("expected 6 {what}s, got {}", values.len()))?;
    finite(&q, what)?;
    Ok(q)
}

/// Exactly `N` finite values of the input key `key`.
fn fixed<const N: usize>(values: &[f64], key: &str) -> Result<[f64; N]> {
    let v: [f64; N] = values
        .try_into()
        .map_err(|_| anyhow!("\"{key}\" must be {N} numbers, got {}", values.len()))?;
    finite(&v, &format!("\"{key}\" value"))?;
    Ok(v)
}

fn rows(pose: &Isometry3<f64>) -> [[f64; 4]; 4] {
    matrix_rows(&pose.to_homogeneous())
}

fn matrix_rows(m: &Matrix4<f64>) -> [[f64; 4]; 4] {
    // `+ 0.0` turns -0.0 into 0.0, so the output reads like the golden tables.
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)] + 0.0))
}

/// A row-major 4x4 rigid transform as an isometry: last row `[0, 0, 0, 1]`, rotation part
/// orthonormal with determinant +1 (within the tolerances), all numbers finite.
fn isometry(t: &[Vec<f64>]) -> Result<Isometry3<f64>> {
    if t.len() != 4 || t.iter().any(|row| row.len() != 4) {
        let shape: Vec<usize> = t.iter().map(Vec::len).collect();
        bail!("\"T\" must be 4 rows of 4 numbers, got rows of lengths {shape:?}");
    }
    let m = Matrix4::from_fn(|r, c| t[r][c]);
    if m.iter().any(|v| !v.is_finite()) {
        bail!("\"T\" contains a number that is not finite");
    }
    let last_row_error = (0..4)
        .map(|c| (m[(3, c)] - if c == 3 { 1.0 } else { 0.0 }).abs())
        .fold(0.0, f64::max);
    if last_row_error > LAST_ROW_TOLERANCE {
        bail!("the last row of \"T\" must be [0, 0, 0, 1]");
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let orthonormal_error = (r.transpose() * r - Matrix3::identity()).abs().max();
    if orthonormal_error > ORTHONORMAL_TOLERANCE || r.determinant() <= 0.0 {
        bail!(
            "the rotation part of \"T\" is not a rotation (max |R^T R - I| = {orthonormal_error:.3e}, det = {:.6})",
            r.determinant()
        );
    }
    // Exact for an orthonormal matrix; within the tolerance of it otherwise.
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let translation = Translation3::from(Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]));
    Ok(Isometry3::from_parts(translation, rotation))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_the_display_of_every_branch() {
        for branch in Branch::ALL {
            assert_eq!(label(branch), branch.to_string());
        }
    }
}
