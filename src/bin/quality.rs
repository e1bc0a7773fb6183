//! `quality`: the quality suite. Runs every check of the `quality` crate with the given scene
//! overrides, prints each figure against its bound, writes the outcome as JSON, and exits 0
//! when every check passes, 1 when one misses or could not judge, 2 when the suite could not
//! run. With `--rerun-default-scene` (hidden: the suite's `determinism` check gives it to this
//! same program, to rerun the default scene in a second process) it only prints the default
//! scene's state hash.

use std::path::PathBuf;

use clap::Parser;
use quality::{Options, default_root, determinism, run, seeds_note};
use ur5cell::{EXIT_FAIL, EXIT_PASS, exit_could_not_run, init_logging};

/// Exit codes and environment variables, after the options in `--help`.
const AFTER_HELP: &str = "\
Exit codes:
  0  every check passed
  1  a check missed its bound, or could not judge (ERROR: no grasp to judge, a threshold
     search stopped by a failure other than a slip or a drop, no second process)
  2  the suite could not run: bad argument, a scene that does not load, unwritable --json,
     or a bad environment variable; one line per problem on stderr

Environment:
  RUST_LOG  log filter on stderr (tracing EnvFilter: a level such as debug, or
            target=level,...); default error; a malformed value is exit 2
  NO_COLOR  set and not empty: no colour in the log (colour only when stderr is a terminal)";

/// Run the quality suite: placement, grip thresholds against Coulomb, in-hand motion, body
/// order, stack outcomes, the random-scene pass rate and determinism.
#[derive(Debug, Parser)]
#[command(name = "quality", version = ur5cell::VERSION, about, after_help = AFTER_HELP)]
struct Args {
    /// Override a value in every scene of the suite (repeatable): --set physics.dt_s=0.004
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,

    /// The full suite: 1000 random scenes and a 4 x 3 threshold grid (default: the quick
    /// form, 200 scenes and 2 x 2)
    #[arg(long)]
    full: bool,

    /// Random scenes (overrides the form's count)
    #[arg(long, value_name = "N")]
    random_scenes: Option<u64>,

    /// The first seed of the random scenes [default: 10000, past the seeds 0-199 the physics
    /// defaults and the pad friction anchors were tuned on]
    #[arg(long, value_name = "SEED")]
    first_seed: Option<u64>,

    /// Worker threads [default: the number of cores]
    #[arg(long)]
    jobs: Option<usize>,

    /// Write the outcome (every check, and the settings) as JSON
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,

    /// The repository root (its `scenes/` are run) [default: where this binary was built]
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,

    /// Only run the default scene and print `state_hash HEX` (the determinism check's second
    /// process)
    #[arg(long = "rerun-default-scene", hide = true)]
    rerun_default_scene: bool,
}

fn main() {
    let args = Args::parse();
    if let Err(e) = init_logging("error") {
        exit_could_not_run(e);
    }
    let root = args.root.clone().unwrap_or_else(default_root);
    let mut options = if args.full {
        Options::full(root)
    } else {
        Options::quick(root)
    };
    options.sets = args.set.clone();
    if args.rerun_default_scene {
        match determinism::default_state_hash(&options) {
            Ok(hash) => println!("{}", determinism::rerun_line(&hash)),
            Err(e) => exit_could_not_run(e),
        }
        std::process::exit(EXIT_PASS);
    }
    if let Some(n) = args.random_scenes {
        options.random_scenes = n;
    }
    if let Some(seed) = args.first_seed {
        options.first_seed = seed;
    }
    options.rerun = match std::env::current_exe() {
        Ok(path) => Some(path),
        Err(e) => exit_could_not_run(anyhow::anyhow!("the path of this program: {e}")),
    };
    options.jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let outcome = match run(&options) {
        Ok(o) => o,
        Err(e) => exit_could_not_run(e),
    };
    println!(
        "random scenes: {} ({})",
        options.random_scenes,
        seeds_note(&options.seeds())
    );
    for c in &outcome.checks {
        println!(
            "{:<5} {:<13} {}  [{}]",
            c.status.word(),
            c.name,
            c.figure,
            c.bound
        );
    }
    println!(
        "default scene: {:.2} s wall ({:.1}x real time); settings: {}",
        outcome.default_wall_s,
        1.0 / outcome.wall_per_sim_s,
        if outcome.sets.is_empty() {
            "the scenes' own".to_string()
        } else {
            outcome.sets.join(" ")
        }
    );
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&outcome).unwrap_or_default();
        if let Err(e) = std::fs::write(path, json + "\n") {
            exit_could_not_run(anyhow::anyhow!("{}: {e}", path.display()));
        }
    }
    println!("{}", if outcome.pass { "PASS" } else { "FAIL" });
    std::process::exit(if outcome.pass { EXIT_PASS } else { EXIT_FAIL });
}
