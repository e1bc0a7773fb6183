//! `sweep`: run a scene's missions over a grid of parameter values and seeds, in parallel, and
//! write where the cell stops working (`runs.csv`, `summary.csv`, `success.svg`/`.png`);
//! `sweep merge` combines the outputs of `--shard I/N` runs; `--find-threshold` bisects one key.
//!
//! Exit 0 when the sweep ran (whatever its runs' verdicts) and, with `--find-threshold`, every
//! search found a threshold; 1 when a search's range did not bracket one; 2 when the sweep
//! could not run (bad argument, unknown key, scene that does not load, unwritable output).

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sweep::{
    Journal, Outcome, Param, RunRow, Shard, Stop, SweepError, SweepSpec, THRESHOLD_FILE,
    ThresholdSpec, ThresholdStatus, find_thresholds, format_number, merge, plan, signal_name,
    summarize, summary_table, threshold_json, write_outputs,
};
use ur5cell::{
    EXIT_COULD_NOT_RUN, EXIT_FAIL, EXIT_PASS, SceneArgs, exit_could_not_run, init_logging,
    program_name,
};

/// Exit codes and environment variables, after the options in `--help`.
const AFTER_HELP: &str = "\
Exit codes:
  0  the sweep ran (whatever its runs' verdicts; runs that could not run are `error` rows)
     and, with --find-threshold, every search found a threshold
  1  a --find-threshold range did not bracket a threshold
  2  the sweep could not run: bad argument, unknown key, scene that does not load,
     unwritable output, shards that do not merge, a --resume of a directory that holds
     another sweep, or a bad environment variable; one line per problem on stderr
  130, 143  stopped by SIGINT, SIGTERM: the runs done are in DIR, its sweep.json says
     partial; --resume runs the rest (a second signal ends the sweep at once)

Environment:
  RUST_LOG      log filter on stderr (tracing EnvFilter: a level such as debug, or
                target=level,...); default error; a malformed value is exit 2
  NO_COLOR      set and not empty: no colour in the log (colour only when stderr is a terminal)
  UR5CELL_FONT  TrueType font file for the text of success.png (default: DejaVu Sans,
                Liberation Sans or another font under /usr/share/fonts, else no text and a
                warning); set but missing or unreadable is exit 2 before anything runs";

/// Sweep scene parameters over a grid and seeds, and learn where the cell stops working.
///
/// Seed k of every grid point is k (0..N): the same seed gives the same start perturbation
/// (`[perturb]`) at every point. Writes DIR/runs.csv, DIR/summary.csv (Wilson 95% intervals),
/// DIR/success.svg and DIR/success.png and DIR/sweep.json; identical for any --jobs, for
/// shards merged and for a stopped sweep resumed, except the wall_time_s column. runs.csv
/// grows a line per finished run (rewritten in grid order at the end).
#[derive(Debug, Parser)]
#[command(
    name = "sweep",
    version = ur5cell::VERSION,
    about,
    after_help = AFTER_HELP,
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Combine the outputs of `sweep --shard I/N` runs (every I of N once) into the output of
    /// the whole grid, as one unsharded run would have written it
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// The shards' output directories
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,

    /// Where to write the merged output
    #[arg(long, value_name = "DIR", default_value = "sweep-out")]
    out: PathBuf,

    /// Print nothing but errors and warnings
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,

    /// A swept scene key and its values (repeat for a grid; the first is the plot's x axis):
    /// KEY=0.3,0.6,1 (TOML values), KEY=START:STOP:STEP (inclusive),
    /// KEY=log:START:STOP:COUNT (COUNT log-spaced values)
    #[arg(long = "param", value_name = "KEY=VALUES")]
    params: Vec<String>,

    /// Runs per grid point, with seeds 0..N
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,

    /// Runs in parallel [default: the number of cores]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=4096))]
    jobs: Option<u64>,

    /// The output directory
    #[arg(long, value_name = "DIR", default_value = "sweep-out")]
    out: PathBuf,

    /// Run only the I-th of N slices of the grid (point i when i % N == I - 1); combine the
    /// slices with `sweep merge`
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,

    /// Run only this mission (repeatable); default: every mission of the scene
    #[arg(long = "mission", value_name = "NAME")]
    missions: Vec<String>,

    /// Shortcut for --set perturb.position_m=M: cubes start up to ±M off in x and y
    #[arg(long, value_name = "M")]
    perturb_position_m: Option<f64>,

    /// Shortcut for --set perturb.yaw_rad=RAD: cubes start up to ±RAD off in yaw
    #[arg(long, value_name = "RAD")]
    perturb_yaw_rad: Option<f64>,

    /// Bisect KEY in [LO, HI] for the smallest value at which every seed passes (at each
    /// point of the --param grid, if any); writes DIR/threshold.json
    #[arg(long, value_name = "KEY=LO:HI", conflicts_with = "shard")]
    find_threshold: Option<String>,

    /// Bisection steps of --find-threshold, after checking that HI passes and LO fails
    #[arg(long, default_value_t = 8, requires = "find_threshold")]
    probes: usize,

    /// Run N random scenes per grid point instead of the scene's cubes and missions: seed k
    /// (0..N) generates scene k in the scene's cell (`scene::random`); sets --seeds N
    #[arg(long, value_name = "N", conflicts_with = "seeds", value_parser = clap::value_parser!(u64).range(1..))]
    random_scenes: Option<u64>,

    /// With --random-scenes: the distribution, a TOML file of `scene::random::RandomSpec`
    /// keys (default: the broad default distribution)
    #[arg(long, value_name = "FILE.toml", requires = "random_scenes")]
    random_spec: Option<PathBuf>,

    /// Finish the sweep in --out DIR that was stopped: run only its missing (point, seed)
    /// pairs; refused unless DIR holds this very sweep (scene, overrides, grid, seeds, shard)
    #[arg(long, conflicts_with = "find_threshold")]
    resume: bool,

    /// Print nothing but errors and warnings (no table, no progress bar)
    #[arg(long)]
    quiet: bool,
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = init_logging("error") {
        exit_could_not_run(e);
    }
    // Every sweep draws success.png: a UR5CELL_FONT that cannot be used stops it before
    // anything runs (no font at all only drops the PNG's text, with a warning).
    if let Err(e @ viz::PlotError::FontVariable { .. }) = viz::chart::register_font() {
        exit_could_not_run(e);
    }
    let code = match &cli.command {
        Some(Command::Merge(args)) => merge_shards(args),
        None => sweep(&cli.run),
    };
    match code {
        Ok(code) => std::process::exit(code),
        Err(e) => could_not_run(&e),
    }
}

/// Prints every line of `e` prefixed with the program's name and exits 2.
fn could_not_run(e: &SweepError) -> ! {
    let name = program_name();
    for line in e.lines() {
        eprintln!("{name}: {line}");
    }
    std::process::exit(EXIT_COULD_NOT_RUN)
}

fn warn(message: &str) {
    eprintln!("{}: warning: {message}", program_name());
}

fn sweep(args: &RunArgs) -> Result<i32, SweepError> {
    let params = args
        .params
        .iter()
        .map(|p| Param::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    let threshold = args
        .find_threshold
        .as_deref()
        .map(|t| ThresholdSpec::parse(t, args.probes))
        .transpose()?;
    if params.is_empty() && threshold.is_none() && args.random_scenes.is_none() {
        return Err(SweepError::Usage(
            "nothing to sweep: give --param KEY=VALUES or --find-threshold KEY=LO:HI".into(),
        ));
    }
    let mut set = args.scene.set.clone();
    if let Some(m) = args.perturb_position_m {
        set.push(format!("perturb.position_m={}", format_number(m)));
    }
    if let Some(r) = args.perturb_yaw_rad {
        set.push(format!("perturb.yaw_rad={}", format_number(r)));
    }
    let spec = SweepSpec {
        scene: args.scene.scene.clone(),
        set,
        missions: args.missions.clone(),
        params,
        seeds: args.random_scenes.unwrap_or(args.seeds),
        random: match (&args.random_scenes, &args.random_spec) {
            (None, _) => None,
            (Some(_), None) => Some(String::new()),
            (Some(_), Some(path)) => {
                Some(
                    std::fs::read_to_string(path).map_err(|source| SweepError::Io {
                        path: path.clone(),
                        source,
                    })?,
                )
            }
        },
    };
    let plan = plan(&spec, args.shard)?;
    if spec.seeds > 1 && plan.seeds_are_identical() {
        warn(&format!(
            "the scene has no [perturb] (and no perception noise), so the {} seeds only repeat the same run; \
             set [perturb] position_m / yaw_rad or --perturb-position-m / --perturb-yaw-rad",
            spec.seeds
        ));
    }
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    match threshold {
        Some(t) => search(args, &plan, &t, jobs),
        None => run_grid(args, &plan, jobs),
    }
}

fn progress(len: usize, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:30}] {pos}/{len} runs  {per_sec}  ETA {eta}  {msg}",
    )
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

fn run_grid(args: &RunArgs, plan: &sweep::Plan, jobs: usize) -> Result<i32, SweepError> {
    let journal = Journal::open(plan, &args.out, args.resume)?;
    let stop = Stop::on_signals()?;
    let bar = progress(plan.runs(), args.quiet);
    bar.set_position(journal.resumed() as u64);
    let passes = AtomicUsize::new(0);
    let wall = Instant::now();
    let done = journal.run(jobs, &stop, &|row: &RunRow| {
        if row.outcome == Outcome::Pass {
            passes.fetch_add(1, Ordering::Relaxed);
        }
        bar.set_message(format!("{} passed", passes.load(Ordering::Relaxed)));
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let wall_s = wall.elapsed().as_secs_f64();
    for w in &done.warnings {
        warn(w);
    }
    let ran = done.rows.len() - done.resumed;
    if !args.quiet {
        print!("{}", summary_table(&done.manifest, &summarize(&done.rows)));
        let shard = plan
            .shard
            .map(|s| format!(" (shard {s})"))
            .unwrap_or_default();
        let resumed = match done.resumed {
            0 => String::new(),
            n => format!(" (and {n} resumed)"),
        };
        println!(
            "{ran} runs{shard}{resumed} in {wall_s:.1} s wall on {jobs} job{}; wrote {}",
            if jobs == 1 { "" } else { "s" },
            done.files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(match done.stopped {
        None => EXIT_PASS,
        Some(signal) => {
            warn(&format!(
                "stopped by {}: partial sweep, {} of {} runs done, written to {} \
                 (its sweep.json says partial); finish it with --resume",
                signal_name(signal),
                done.rows.len(),
                plan.runs(),
                args.out.display()
            ));
            128 + signal
        }
    })
}

fn merge_shards(args: &MergeArgs) -> Result<i32, SweepError> {
    let (manifest, rows) = merge(&args.dirs)?;
    let (files, warnings) = write_outputs(&args.out, &manifest, &rows)?;
    for w in &warnings {
        warn(w);
    }
    if !args.quiet {
        print!("{}", summary_table(&manifest, &summarize(&rows)));
        println!(
            "merged {} shard{} ({} runs); wrote {}",
            args.dirs.len(),
            if args.dirs.len() == 1 { "" } else { "s" },
            rows.len(),
            files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(EXIT_PASS)
}

fn search(
    args: &RunArgs,
    plan: &sweep::Plan,
    spec: &ThresholdSpec,
    jobs: usize,
) -> Result<i32, SweepError> {
    let most = plan.points.len() * (spec.steps + 2) * plan.spec.seeds as usize;
    let bar = progress(most, args.quiet);
    let wall = Instant::now();
    let results = find_thresholds(plan, spec, jobs, &|_: &RunRow| bar.inc(1))?;
    bar.finish_and_clear();
    let wall_s = wall.elapsed().as_secs_f64();
    std::fs::create_dir_all(&args.out).map_err(|source| SweepError::Io {
        path: args.out.clone(),
        source,
    })?;
    let path = args.out.join(THRESHOLD_FILE);
    let json = threshold_json(&plan.spec, spec, &results).map_err(|e| SweepError::Io {
        path: path.clone(),
        source: std::io::Error::other(e),
    })?;
    std::fs::write(&path, json).map_err(|source| SweepError::Io {
        path: path.clone(),
        source,
    })?;
    let seeds = plan.spec.seeds;
    let mut all_found = true;
    let mut out = std::io::stdout().lock();
    for r in &results {
        let at = plan
            .spec
            .params
            .iter()
            .zip(&r.values)
            .map(|(p, v)| format!("{}={v}", p.key))
            .collect::<Vec<_>>()
            .join(", ");
        let at = if at.is_empty() {
            at
        } else {
            format!(" at {at}")
        };
        let probes = r.search.probes.len();
        let line = match (
            r.search.status,
            r.search.threshold,
            r.search.largest_failing,
        ) {
            (ThresholdStatus::Found, Some(t), Some(f)) => format!(
                "threshold{at}: {} = {} (passes all {seeds} seeds; {} fails; {probes} probes)",
                spec.key,
                format_number(t),
                format_number(f)
            ),
            (ThresholdStatus::LoPasses, _, _) => {
                all_found = false;
                format!(
                    "no threshold{at}: {} = {} (LO) already passes all {seeds} seeds: lower LO",
                    spec.key,
                    format_number(spec.lo)
                )
            }
            _ => {
                all_found = false;
                format!(
                    "no threshold{at}: {} = {} (HI) does not pass all {seeds} seeds: raise HI",
                    spec.key,
                    format_number(spec.hi)
                )
            }
        };
        let _ = writeln!(out, "{line}");
    }
    if !args.quiet {
        let runs: usize = results
            .iter()
            .flat_map(|r| r.search.probes.iter().map(|p| p.runs))
            .sum();
        let _ = writeln!(
            out,
            "{runs} runs in {wall_s:.1} s wall on {jobs} job{}; wrote {}",
            if jobs == 1 { "" } else { "s" },
            path.display()
        );
    }
    Ok(if all_found { EXIT_PASS } else { EXIT_FAIL })
}
