//! `kin`: forward and inverse kinematics of a UR arm over JSON Lines, for checking the
//! `kinematics` crate (and a URDF) from the shell or another program.
//!
//! ```text
//! kin [--robot ur5] fk [--urdf FILE [--base LINK] [--tip LINK]]   {"q": [6 numbers]} -> {"T": 4x4}
//! kin [--robot ur5] ik [--q6-reference RAD]                      {"T": 4x4}         -> solutions
//! ```
//!
//! Each input line gives one output line, in order (blank lines are skipped). `T` is the
//! row-major 4x4 transform `base_from_tool0` in the DH base frame (`base`), metres. With
//! `--urdf`, `fk` evaluates the URDF's chain from `--base` (default `base`) to `--tip` (default
//! `tool0`) instead, the values going to its movable joints in chain order.
//!
//! `ik` answers `{"status": "ok" | "degenerate" | "unreachable", "reason": ..., "reason_code":
//! ..., "solutions": [[6 numbers], ...], "branches": ["left/up/down", ...], "degenerate": bool}`
//! with every solution wrapped to (-pi, pi]; `reason` and `reason_code` only when unreachable.
//! An input line may add `"q_reference": [6 numbers]`: its sixth value is then the theta6
//! reference, and the answer adds `"nearest"` (the solution nearest the reference within the
//! joint limits, or null) and `"nearest_branch"`.
//!
//! Exit codes: 0 when every line was answered, 2 when something could not be read (a bad
//! command line, an unreadable URDF, or a malformed line: the error names its line number, and
//! the lines before it have been answered).

use std::io::{BufRead, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Parser, Subcommand};
use kinematics::{IkResult, Joints, MODEL_NAMES, Unreachable, UrModel};
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use sim::urdf_chain::UrdfChain;

/// How far the last row of an input `T` may be from `[0, 0, 0, 1]`.
const LAST_ROW_TOLERANCE: f64 = 1e-9;
/// How far an input rotation may be from orthonormal (max element of `R^T R - I`).
const ORTHONORMAL_TOLERANCE: f64 = 1e-6;

#[derive(Parser)]
#[command(
    name = "kin",
    version,
    about = "Forward and inverse kinematics of a UR arm over JSON Lines on stdin/stdout",
    after_help = "Exit codes: 0 every line answered; 2 could not run (bad arguments, unreadable \
                  URDF, malformed input line)."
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
    /// Inverse kinematics: {"T": row-major 4x4 base -> tool0} -> every solution and its branch.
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
#[serde(deny_unknown_fields)]
struct FkInput {
    q: Vec<f64>,
}

#[derive(Serialize)]
struct FkOutput {
    #[serde(rename = "T")]
    t: [[f64; 4]; 4],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IkInput {
    #[serde(rename = "T")]
    t: Vec<Vec<f64>>,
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
    branches: Vec<String>,
    degenerate: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest: Option<Option<Joints>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest_branch: Option<Option<String>>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("kin: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: &Cli) -> Result<()> {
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
    let base_from_tool0 = isometry(&input.t)?;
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

fn ik_output(result: &IkResult, nearest: Option<Option<kinematics::IkSolution>>) -> IkOutput {
    let unreachable = result.unreachable();
    let status = if unreachable.is_some() {
        "unreachable"
    } else if result.is_degenerate() {
        "degenerate"
    } else {
        "ok"
    };
    IkOutput {
        status,
        reason: unreachable.map(|u| u.to_string()),
        reason_code: unreachable.map(reason_code),
        solutions: result.iter().map(|s| s.q).collect(),
        branches: result.iter().map(|s| s.branch.to_string()).collect(),
        degenerate: result.is_degenerate(),
        nearest: nearest.map(|n| n.map(|s| s.q)),
        nearest_branch: nearest.map(|n| n.map(|s| s.branch.to_string())),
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
/// (so a program can talk to `kin` line by line). Stops at the first bad line.
fn each_line(mut answer: impl FnMut(&str) -> Result<String>) -> Result<()> {
    let stdin = std::io::stdin();
    let mut out = BufWriter::new(std::io::stdout().lock());
    for (index, line) in stdin.lock().lines().enumerate() {
        let number = index + 1;
        let line = line.with_context(|| format!("stdin line {number}: cannot read"))?;
        if line.trim().is_empty() {
            continue;
        }
        let reply = answer(&line).with_context(|| format!("stdin line {number}"))?;
        writeln!(out, "{reply}")
            .and_then(|()| out.flush())
            .context("writing stdout")?;
    }
    Ok(())
}

/// Parses one JSON line; serde_json's "at line 1 column N" becomes "at column N".
fn parse_json<T: for<'de> Deserialize<'de>>(line: &str) -> Result<T> {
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
