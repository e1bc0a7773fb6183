//! `mission`: run a scene's missions headless and end in PASS or FAIL with a report.
//!
//! Exit 0 when every mission passes, 1 when one fails, 2 when the run could not happen.
//! `--record`, `--replay` and `--plots` record the run at 30 Hz of simulated time and write
//! it as JSON Lines, a self-contained HTML replay and plots; without them nothing is recorded.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use cellrun::{RunReport, run_scene, run_scene_observed};
use clap::Parser;
use runner::Verdict;
use ur5cell::{EXIT_FAIL, EXIT_PASS, SceneArgs, exit_could_not_run, init_logging};
use viz::record::{DEFAULT_RATE_HZ, Recorder};

/// The most runs `--bench` takes (a bound clap can print).
const MAX_BENCH_RUNS: u64 = 100_000;

/// Exit codes and environment variables, after the options in `--help`.
const AFTER_HELP: &str = "\
Exit codes:
  0  every mission passed (--plan: every mission can be planned; --bench: every run passed)
  1  a mission failed its verdict (--plan: a mission was refused)
  2  the run could not happen: bad argument, scene, URDF, output path or environment
     variable; one line per problem on stderr, naming the file and key

Environment:
  RUST_LOG      log filter on stderr (tracing EnvFilter: a level such as debug, or
                target=level,...); default info, error with --quiet; a malformed value is exit 2
  NO_COLOR      set and not empty: no colour in the log (colour only when stderr is a terminal)
  UR5CELL_FONT  TrueType font file for the text of --plots (default: DejaVu Sans, Liberation
                Sans or another font under /usr/share/fonts); set but missing or unreadable is
                exit 2 before anything runs";

/// Run the pick-and-place missions of a scene in the rapier3d cell.
#[derive(Debug, Parser)]
#[command(name = "mission", version = ur5cell::VERSION, about, after_help = AFTER_HELP)]
struct Args {
    #[command(flatten)]
    scene: SceneArgs,

    /// Write the JSON report to this file (`-`: to stdout; the table and verdict then go to
    /// stderr)
    #[arg(long, value_name = "FILE.json")]
    report: Option<PathBuf>,

    /// Seed of the start-pose perturbation and the perception noise
    #[arg(long, default_value_t = 0)]
    seed: u64,

    /// Print only the verdict line (and errors)
    #[arg(long)]
    quiet: bool,

    /// Run only this mission of the scene (repeatable; default: every mission)
    #[arg(long = "mission", value_name = "NAME")]
    missions: Vec<String>,

    /// Record the run (30 Hz of simulated time) to this file as JSON Lines
    #[arg(long, value_name = "FILE.jsonl")]
    record: Option<PathBuf>,

    /// Write a self-contained HTML page that replays the run in 3D
    #[arg(long, value_name = "FILE.html")]
    replay: Option<PathBuf>,

    /// Write plots of the run (PNG and SVG) into this folder
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,

    /// Write every camera capture into this folder as PNGs (RGB; depth as 16-bit mm; the
    /// perception camera's segmentation), and print what a capture costs
    #[arg(long, value_name = "DIR")]
    camera_images: Option<PathBuf>,

    /// Run a random scene instead: generated from SEED in the cell of --scene (its tables,
    /// robot, gripper, physics; its cubes and missions are replaced), see `scene::random`
    #[arg(long, value_name = "SEED")]
    random: Option<u64>,

    /// With --random: the distribution, a TOML file of `scene::random::RandomSpec` keys
    /// (default: the broad default distribution)
    #[arg(long, value_name = "FILE.toml", requires = "random")]
    random_spec: Option<PathBuf>,

    /// Write the scene that runs (resolved, with every default; a --random scene) as TOML
    #[arg(long, value_name = "FILE.toml")]
    save_scene: Option<PathBuf>,

    /// Print every task's plan (grasp and place, IK branches, each motion's joint waypoints
    /// and clearance), computed as the run would before anything moves, and exit: 0 if every
    /// mission can be planned, 1 if one is refused (with the reason)
    #[arg(long, conflicts_with_all = ["bench", "record", "replay", "plots", "report"])]
    plan: bool,

    /// Benchmark: run the scene N times (N >= 1; one core, nothing recorded or written) and
    /// print the median wall time, real-time factor and steps per second; exit 0 if every
    /// run passed
    #[arg(
        long,
        value_name = "N",
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_BENCH_RUNS),
        conflicts_with_all = ["record", "replay", "plots", "report", "plan"]
    )]
    bench: Option<usize>,
}

fn main() {
    let args = Args::parse();
    if let Err(e) = init_logging(if args.quiet { "error" } else { "info" }) {
        exit_could_not_run(e);
    }
    if args.plan {
        match plan(&args) {
            Ok(pass) => std::process::exit(if pass { EXIT_PASS } else { EXIT_FAIL }),
            Err(e) => exit_could_not_run(e),
        }
    }
    if let Some(runs) = args.bench {
        match bench(&args, runs) {
            Ok(pass) => std::process::exit(if pass { EXIT_PASS } else { EXIT_FAIL }),
            Err(e) => exit_could_not_run(e),
        }
    }
    if let Err(e) = check_outputs(&args) {
        exit_could_not_run(e);
    }
    match run(&args) {
        Ok(report) => {
            let to_stdout = args.report.as_deref() == Some(std::path::Path::new("-"));
            let mut out: Box<dyn Write> = if to_stdout {
                Box::new(std::io::stderr())
            } else {
                Box::new(std::io::stdout())
            };
            if !args.quiet {
                let _ = write!(out, "{}", cellrun::text::report_table(&report));
            }
            let pass = report.verdict == Verdict::Pass;
            let _ = writeln!(out, "{}", if pass { "PASS" } else { "FAIL" });
            std::process::exit(if pass { EXIT_PASS } else { EXIT_FAIL });
        }
        Err(e) => exit_could_not_run(e),
    }
}

/// Every output path is writable before anything runs: its folder exists (a `--plots`
/// folder is created), and the file can be created. A bad one is exit 2 with nothing run.
fn check_outputs(args: &Args) -> anyhow::Result<()> {
    let files = [
        ("--report", &args.report),
        ("--record", &args.record),
        ("--replay", &args.replay),
        ("--save-scene", &args.save_scene),
    ];
    for (flag, path) in files {
        let Some(path) = path else { continue };
        if path.as_os_str() == "-" && flag == "--report" {
            continue;
        }
        if path.is_dir() {
            anyhow::bail!("{flag} {}: is a folder, not a file", path.display());
        }
        let existed = path.exists();
        std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .with_context(|| format!("{flag} {}: cannot be written", path.display()))?;
        if !existed {
            // Created only to check: the run writes it when it ends.
            let _ = std::fs::remove_file(path);
        }
    }
    if let Some(dir) = &args.camera_images {
        std::fs::create_dir_all(dir).with_context(|| {
            format!(
                "--camera-images {}: cannot create the folder",
                dir.display()
            )
        })?;
    }
    if let Some(dir) = &args.plots {
        // The plots' font (a bad UR5CELL_FONT, or none at all) is checked before the run.
        viz::chart::register_font()?;
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--plots {}: cannot create the folder", dir.display()))?;
    }
    Ok(())
}

/// `--plan`: every mission planned on a freshly built cell, printed; true if all can be.
fn plan(args: &Args) -> anyhow::Result<bool> {
    let scene = load_scene(args)?;
    let scene = runner::perturbed(&scene, args.seed)?;
    let mut all = true;
    let mut printed_matrix = false;
    let mut out = std::io::stdout().lock();
    for mission in &scene.missions {
        if !args.missions.is_empty() && !args.missions.contains(&mission.name) {
            continue;
        }
        let cell = sim::Cell::new(&scene)?;
        let model = cellrun::controller_model(&scene, &cell)?;
        if !printed_matrix {
            let acm = cellrun::self_collision(&scene, &cell, &model);
            let _ = write!(out, "{}", cellrun::text::self_collision_text(&acm));
            printed_matrix = true;
        }
        let _ = writeln!(out, "mission {}:", mission.name);
        let planned = cellrun::plan_on_cell(cell, &scene, mission, &model, args.seed)?;
        all &= planned.is_ok();
        let _ = write!(out, "{}", cellrun::text::plan_text(&planned));
    }
    let _ = writeln!(out, "{}", if all { "PLANNED" } else { "REFUSED" });
    Ok(all)
}

/// `--bench N`: the medians of N identical runs (the machines are shared and noisy: medians,
/// not means or minima).
fn bench(args: &Args, runs: usize) -> anyhow::Result<bool> {
    let scene = load_scene(args)?;
    let runs = runs.max(1);
    let mut walls = Vec::with_capacity(runs);
    let mut all_pass = true;
    let mut last = None;
    for i in 0..runs {
        let report = run_scene(&scene, args.seed)?;
        all_pass &= report.verdict == Verdict::Pass;
        tracing::info!(run = i + 1, wall_s = report.wall_time_s, "bench run");
        walls.push(report.wall_time_s);
        last = Some(report);
    }
    walls.sort_by(f64::total_cmp);
    let median = if runs % 2 == 1 {
        walls[runs / 2]
    } else {
        (walls[runs / 2 - 1] + walls[runs / 2]) / 2.0
    };
    if let Some(report) = last {
        println!(
            "{} runs of {}: median wall {:.3} s (min {:.3}, max {:.3}); {:.1} s simulated; \
             real-time factor {:.1}x; {:.0} steps/s ({} steps of {:.4} s)",
            runs,
            args.scene.scene.display(),
            median,
            walls[0],
            walls[runs - 1],
            report.sim_time_s,
            report.sim_time_s / median,
            report.steps as f64 / median,
            report.steps,
            report.dt_s
        );
        let solver = report.solver;
        println!(
            "solver levels: {} free, {} contact, {} stack steps; {} substeps ({:.0} per simulated s)",
            solver.free,
            solver.contact,
            solver.stack,
            solver.substeps,
            solver.substeps as f64 / report.sim_time_s
        );
    }
    Ok(all_pass)
}

/// The scene the run is for: the file's, or a random one generated in its cell.
fn load_scene(args: &Args) -> anyhow::Result<scene::ValidScene> {
    let base = args.scene.load()?;
    let scene = match args.random {
        None => base,
        Some(seed) => {
            let spec = match &args.random_spec {
                Some(path) => {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("reading {}", path.display()))?;
                    scene::random::RandomSpec::from_toml_str(&text)
                        .with_context(|| path.display().to_string())?
                }
                None => scene::random::RandomSpec::default(),
            };
            scene::random::generate(&base, &spec, seed)
                .with_context(|| format!("--random {seed}"))?
        }
    };
    if let Some(path) = &args.save_scene {
        // Paths relative to where the file goes, so that it loads from there.
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        std::fs::write(path, scene.to_toml_string_relative_to(&folder))
            .with_context(|| format!("writing the scene {}", path.display()))?;
    }
    Ok(scene)
}

fn run(args: &Args) -> anyhow::Result<RunReport> {
    let mut scene = load_scene(args)?;
    if !args.missions.is_empty() {
        scene = ur5cell::keep_missions(scene, &args.scene.scene, &args.missions)?;
    }
    let recording = args.record.is_some() || args.replay.is_some() || args.plots.is_some();
    let mut recorder = recording.then(|| Recorder::new(&scene, args.seed, DEFAULT_RATE_HZ));
    let mut nothing = cellrun::NoObserver;
    let inner: &mut dyn cellrun::Observer = match recorder.as_mut() {
        Some(recorder) => recorder,
        None => &mut nothing,
    };
    let result = match &args.camera_images {
        Some(dir) => {
            let mut writer = viz::captures::CaptureWriter::new(dir, &scene, inner);
            let result = run_scene_observed(&scene, args.seed, &mut writer);
            let written = writer
                .finish()
                .map_err(|e| anyhow::anyhow!("--camera-images: {e}"))?;
            let mut ms: Vec<f64> = writer.wall_s().iter().map(|s| s * 1e3).collect();
            ms.sort_by(f64::total_cmp);
            let median = ms.get(ms.len() / 2).copied().unwrap_or(0.0);
            tracing::info!(
                "{} captures ({written} images in {}), {median:.2} ms each (median)",
                ms.len(),
                dir.display()
            );
            result
        }
        None if recording => run_scene_observed(&scene, args.seed, inner),
        None => run_scene(&scene, args.seed),
    };
    if let Some(recorder) = recorder {
        // A run that stopped with an error is still worth looking at: write what was recorded.
        let recording = recorder.finish(result.as_ref().ok());
        write_recording(args, &recording)?;
    }
    let report = result?;
    if let Some(path) = &args.report {
        let json = serde_json::to_string_pretty(&report).context("serialising the report")?;
        if path.as_os_str() == "-" {
            let mut out = std::io::stdout().lock();
            writeln!(out, "{json}").context("writing the report to stdout")?;
        } else {
            std::fs::write(path, json + "\n")
                .with_context(|| format!("writing the report {}", path.display()))?;
        }
    }
    Ok(report)
}

fn write_recording(args: &Args, recording: &viz::record::Recording) -> anyhow::Result<()> {
    if let Some(path) = &args.record {
        let file = std::fs::File::create(path)
            .with_context(|| format!("writing the recording {}", path.display()))?;
        let mut out = std::io::BufWriter::new(file);
        recording
            .write_jsonl(&mut out)
            .and_then(|()| out.flush())
            .with_context(|| format!("writing the recording {}", path.display()))?;
        tracing::info!("wrote the recording {}", path.display());
    }
    if let Some(path) = &args.replay {
        let title = args.scene.scene.display().to_string();
        let html = viz::replay::replay_html(recording, &title)
            .context("serialising the recording for the replay")?;
        std::fs::write(path, html)
            .with_context(|| format!("writing the replay {}", path.display()))?;
        tracing::info!("wrote the replay {}", path.display());
    }
    if let Some(dir) = &args.plots {
        let files = viz::plots::write_plots(recording, dir).context("writing the plots")?;
        tracing::info!("wrote {} plots into {}", files.len(), dir.display());
    }
    Ok(())
}
