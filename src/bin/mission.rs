//! `mission`: run a scene's missions headless and end in PASS or FAIL with a report.
//!
//! Exit 0 when every mission passes, 1 when one fails, 2 when the run could not happen.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Parser;
use kinematics::UrModel;
use runner::{MissionReport, RunOptions, Verdict};
use serde::Serialize;
use sim::Cell;
use ur5cell::{EXIT_FAIL, EXIT_PASS, SceneArgs, exit_could_not_run};

/// Run the pick-and-place missions of a scene in the rapier3d cell.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    #[command(flatten)]
    scene: SceneArgs,

    /// Write the JSON report to this file
    #[arg(long, value_name = "FILE.json")]
    report: Option<PathBuf>,

    /// Seed of the start-pose perturbation and the perception noise
    #[arg(long, default_value_t = 0)]
    seed: u64,

    /// Print only the verdict line (and errors)
    #[arg(long)]
    quiet: bool,
}

/// The JSON report.
#[derive(Debug, Serialize)]
struct Report {
    verdict: Verdict,
    missions: Vec<MissionReport>,
    sim_time_s: f64,
    wall_time_s: f64,
    real_time_factor: f64,
    steps: u64,
    dt_s: f64,
    seed: u64,
    state_hash: String,
    warnings: Vec<String>,
    scene: String,
}

/// The DH model must describe the URDF that is simulated: their flange poses must agree.
const MODEL_MISMATCH_M: f64 = 1e-3;

fn main() {
    let args = Args::parse();
    let filter = if args.quiet { "error" } else { "info" };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(filter)),
        )
        .with_writer(std::io::stderr)
        .with_target(false)
        .without_time()
        .init();
    match run(&args) {
        Ok(report) => {
            if !args.quiet {
                print_table(&report);
            }
            let pass = report.verdict == Verdict::Pass;
            println!("{}", if pass { "PASS" } else { "FAIL" });
            std::process::exit(if pass { EXIT_PASS } else { EXIT_FAIL });
        }
        Err(e) => exit_could_not_run(e),
    }
}

fn run(args: &Args) -> anyhow::Result<Report> {
    let base_scene = args.scene.load()?;
    let scene = runner::perturbed(&base_scene, args.seed);
    let wall = Instant::now();
    let mut missions = Vec::new();
    let mut steps = 0;
    let mut sim_time_s = 0.0;
    let mut state_hash = 0u64;
    let mut warnings = Vec::new();
    for mission in &scene.missions {
        // Each mission starts from the scene's start state (the reset between sequences).
        // A SimError names its file and element already: one line, no extra context.
        let mut cell = Cell::new(&scene)?;
        if warnings.is_empty() {
            warnings = cell.warnings().to_vec();
            for w in &warnings {
                tracing::debug!("{w}");
            }
        }
        let model = UrModel::ur5().with_tool(cell.tool0_from_tcp());
        let q = cell.arm_q();
        let dh = cell.world_from_base() * model.base_from_tool0(&q);
        let mismatch = (dh.translation.vector - cell.world_from_tool0().translation.vector).norm();
        if mismatch > MODEL_MISMATCH_M {
            anyhow::bail!(
                "{}: robot.urdf: its flange is {:.1} mm from the UR5 DH model's: the controller only knows the UR5",
                args.scene.scene.display(),
                mismatch * 1e3
            );
        }
        tracing::info!(mission = %mission.name, tasks = mission.tasks.len(), "mission start");
        let report = runner::run_mission(
            &mut cell,
            &scene,
            mission,
            &model,
            &RunOptions { seed: args.seed },
        )
        .map_err(|e| anyhow::anyhow!("mission {}: {e}", mission.name))?;
        tracing::info!(mission = %mission.name, verdict = ?report.verdict, sim_time_s = report.sim_time_s, "mission end");
        steps += cell.steps();
        sim_time_s += cell.time_s();
        state_hash = state_hash.rotate_left(5) ^ cell.state_hash();
        missions.push(report);
    }
    let wall_time_s = wall.elapsed().as_secs_f64();
    let verdict = if missions.iter().all(|m| m.verdict == Verdict::Pass) {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    let report = Report {
        verdict,
        missions,
        sim_time_s,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            0.0
        },
        steps,
        dt_s: scene.physics.dt_s,
        seed: args.seed,
        state_hash: format!("{state_hash:016x}"),
        warnings,
        scene: scene.to_toml_string(),
    };
    if let Some(path) = &args.report {
        let json = serde_json::to_string_pretty(&report).context("serialising the report")?;
        std::fs::write(path, json + "\n")
            .with_context(|| format!("writing the report {}", path.display()))?;
    }
    Ok(report)
}

fn print_table(report: &Report) {
    let mut out = std::io::stdout().lock();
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
}
