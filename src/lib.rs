//! The root package: the command-line plumbing every binary (`mission`, `sweep`, `kin`,
//! `quality`) shares.
//!
//! It owns the `--scene FILE` / `--set KEY=VALUE` arguments ([`SceneArgs`]), the exit codes
//! (0 pass, 1 mission failed, 2 could not run, as ripgrep's 0/1/2), the way a could-not-run
//! error is printed (one line per cause on stderr, each prefixed with the program's name), the
//! log set-up ([`init_logging`]: `RUST_LOG`, colour only on a terminal and never with
//! `NO_COLOR`) and the version string with the git commit ([`VERSION`]).
//! It knows nothing of what the binaries do with a scene: that is the crates below it
//! (`cellrun`, `viz`, `sweep`, `quality`), re-exported here under their old paths.

/// The run of a whole scene, now the `cellrun` crate: `ur5cell::run::run_scene` and the other
/// old paths keep working.
pub use cellrun as run;
/// The recording and its readers, now the `viz` crate: `ur5cell::record`, `ur5cell::replay`
/// and `ur5cell::plots` keep working.
pub use viz::{plots, record, replay};
/// The sweeps and the quality suite, now crates of their own: `ur5cell::sweep` and
/// `ur5cell::quality` keep working.
pub use {::quality, ::sweep};

use std::ffi::OsStr;
use std::io::IsTerminal as _;
use std::path::PathBuf;

use scene::{Scene, SceneError, ValidScene};

/// The version every binary prints for `--version`: the package's version and the git commit
/// it was built from, `0.1.0 (934c0e2)`; `-dirty` after the hash when the work tree had
/// changes, `unknown` when the build had no git or no `.git` (see `build.rs`).
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("UR5CELL_GIT_COMMIT"),
    ")"
);

/// Why the log could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// `RUST_LOG` is not a filter `tracing_subscriber::EnvFilter` accepts.
    #[error(
        "RUST_LOG={value:?}: not a log filter ({reason}); use a level (error, warn, info, debug, trace) or target=level directives separated by commas"
    )]
    BadFilter {
        /// The variable's value.
        value: String,
        /// The parser's reason.
        reason: String,
    },
    /// `RUST_LOG` is not valid UTF-8.
    #[error("RUST_LOG is not valid UTF-8")]
    NotUnicode,
}

/// Whether the log is coloured: only when stderr is a terminal, and never when `NO_COLOR` is
/// set to anything but the empty string (<https://no-color.org>).
pub fn log_colour(stderr_is_terminal: bool, no_color: Option<&OsStr>) -> bool {
    stderr_is_terminal && no_color.is_none_or(OsStr::is_empty)
}

/// The log filter: `RUST_LOG` when it is set and not empty, else `default` (`info`, `error`).
/// A `RUST_LOG` that does not parse is an error, not a silent fallback.
pub fn log_filter(
    rust_log: Option<&OsStr>,
    default: &str,
) -> Result<tracing_subscriber::EnvFilter, LogError> {
    let given = match rust_log {
        Some(value) if !value.is_empty() => Some(value.to_str().ok_or(LogError::NotUnicode)?),
        _ => None,
    };
    match given {
        Some(value) => {
            tracing_subscriber::EnvFilter::try_new(value).map_err(|e| LogError::BadFilter {
                value: value.to_string(),
                reason: e.to_string(),
            })
        }
        None => Ok(tracing_subscriber::EnvFilter::new(default)),
    }
}

/// Sets up every binary's log on stderr: the filter of [`log_filter`] (`RUST_LOG`, else
/// `default`), no timestamps or targets, colour as [`log_colour`] says. Call it once, right
/// after parsing the arguments; a bad `RUST_LOG` is an error for [`exit_could_not_run`].
/// A second call keeps the first set-up.
pub fn init_logging(default: &str) -> Result<(), LogError> {
    let filter = log_filter(std::env::var_os("RUST_LOG").as_deref(), default)?;
    let colour = log_colour(
        std::io::stderr().is_terminal(),
        std::env::var_os("NO_COLOR").as_deref(),
    );
    // Err only when a subscriber is already set: that one stays.
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(colour)
        .with_target(false)
        .without_time()
        .try_init();
    Ok(())
}

/// Exit code: the run passed (every mission's verdict is a pass).
pub const EXIT_PASS: i32 = 0;
/// Exit code: the run happened, and some mission failed its verdict.
pub const EXIT_FAIL: i32 = 1;
/// Exit code: the run could not happen (bad arguments or scene, missing asset, ...).
pub const EXIT_COULD_NOT_RUN: i32 = 2;

/// The scene arguments of every binary: flatten into a clap parser with
/// `#[command(flatten)] scene: SceneArgs`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct SceneArgs {
    /// The scene file (TOML)
    #[arg(long, value_name = "FILE", default_value = "scenes/default.toml")]
    pub scene: PathBuf,

    /// Override a scene value, VALUE in TOML syntax: --set gripper.force_n=5,
    /// --set 'cubes.red.position_m=[-0.12,0.48,0.725]', --set 'robot.flange_link="tool0"'
    /// (repeatable; later ones win)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl SceneArgs {
    /// Loads and validates the scene with the overrides applied.
    pub fn load(&self) -> Result<ValidScene, SceneError> {
        Scene::load(&self.scene, &self.set)
    }
}

/// The scene with only the missions named (in scene order), as `mission --mission NAME`
/// runs it; a name the scene does not have is an error naming `path` and the scene's missions.
pub fn keep_missions(
    scene: ValidScene,
    path: &std::path::Path,
    names: &[String],
) -> anyhow::Result<ValidScene> {
    let unknown: Vec<&str> = names
        .iter()
        .filter(|name| !scene.missions.iter().any(|m| &m.name == *name))
        .map(String::as_str)
        .collect();
    if !unknown.is_empty() {
        let known: Vec<&str> = scene.missions.iter().map(|m| m.name.as_str()).collect();
        anyhow::bail!(
            "{}: --mission {}: no such mission (the scene has: {})",
            path.display(),
            unknown.join(", "),
            known.join(", ")
        );
    }
    let mut filtered = scene.into_scene();
    filtered.missions.retain(|m| names.contains(&m.name));
    Ok(filtered.validated()?)
}

/// The lines [`exit_could_not_run`] prints: the causes of a plain error on one line, outermost
/// first and joined by `: ` (`--report x/y.json: cannot be written: No such file or
/// directory`), and one line per problem of a [`SceneError`] (each naming the file and the
/// key path) after the context above it.
pub fn error_lines(err: &anyhow::Error) -> Vec<String> {
    let mut lines = Vec::new();
    // The plain causes seen since the last scene error, joined into one line.
    let mut current = String::new();
    for cause in err.chain() {
        match cause.downcast_ref::<SceneError>() {
            Some(scene_error) => {
                if !current.is_empty() {
                    lines.push(std::mem::take(&mut current));
                }
                lines.extend(scene_error.lines());
                // `SceneError::lines` already includes an `Io` error's reason.
                if matches!(scene_error, SceneError::Io { .. }) {
                    break;
                }
            }
            None => {
                let text = cause.to_string();
                // An error that prints its source (`mission X: <source>`) and also chains it
                // would show the source twice: keep the part that already says it.
                if current.contains(text.as_str())
                    || lines
                        .last()
                        .is_some_and(|l: &String| l.contains(text.as_str()))
                {
                    continue;
                }
                let text = text.lines().collect::<Vec<_>>().join(" ");
                if current.is_empty() {
                    current = text;
                } else {
                    current = format!("{current}: {text}");
                }
            }
        }
    }
    if !current.is_empty() {
        lines.push(current);
    }
    if lines.is_empty() {
        lines.push("could not run".to_string());
    }
    lines
}

/// The name this program was started as (`mission`, `kin`, ...), for message prefixes.
pub fn program_name() -> String {
    std::env::args_os()
        .next()
        .map(PathBuf::from)
        .and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_else(|| env!("CARGO_PKG_NAME").to_string())
}

/// Prints `err` on stderr, one line per cause or scene problem, each prefixed with the
/// program's name (`mission: scenes/x.toml: cubes.red.size_m: must be positive, got -0.05`),
/// and exits with [`EXIT_COULD_NOT_RUN`].
///
/// Takes a [`SceneError`], any other `std` error or an [`anyhow::Error`] (with its context).
pub fn exit_could_not_run(err: impl Into<anyhow::Error>) -> ! {
    let err = err.into();
    let name = program_name();
    for line in error_lines(&err) {
        eprintln!("{name}: {line}");
    }
    std::process::exit(EXIT_COULD_NOT_RUN)
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context as _;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        scene: SceneArgs,
    }

    #[test]
    fn scene_args_default_and_repeat() {
        let cli = Cli::parse_from(["prog"]);
        assert_eq!(cli.scene.scene, PathBuf::from("scenes/default.toml"));
        assert!(cli.scene.set.is_empty());
        let cli = Cli::parse_from([
            "prog",
            "--scene",
            "scenes/stack-drop.toml",
            "--set",
            "gripper.force_n=5",
            "--set=cubes.red.position_m=[-0.12,0.48,0.725]",
        ]);
        assert_eq!(cli.scene.scene, PathBuf::from("scenes/stack-drop.toml"));
        assert_eq!(
            cli.scene.set,
            [
                "gripper.force_n=5",
                "cubes.red.position_m=[-0.12,0.48,0.725]"
            ]
        );
    }

    #[test]
    fn error_lines_give_one_line_per_problem_under_the_context() {
        let err = SceneError::Problems {
            file: PathBuf::from("s.toml"),
            problems: vec![
                scene::Problem::new("cubes.red.size_m", "must be positive, got -0.05"),
                scene::Problem::new("robot", "missing key"),
            ],
        };
        let err = Err::<(), _>(err).context("loading the scene").err();
        let lines = err.as_ref().map(error_lines).unwrap_or_default();
        assert_eq!(
            lines,
            [
                "loading the scene",
                "s.toml: cubes.red.size_m: must be positive, got -0.05",
                "s.toml: robot: missing key",
            ]
        );
    }

    #[test]
    fn colour_only_on_a_terminal_and_never_with_no_color() {
        assert!(log_colour(true, None));
        assert!(!log_colour(false, None));
        assert!(!log_colour(true, Some(OsStr::new("1"))));
        assert!(!log_colour(false, Some(OsStr::new("1"))));
        // no-color.org: an empty NO_COLOR does not count.
        assert!(log_colour(true, Some(OsStr::new(""))));
    }

    #[test]
    fn a_malformed_rust_log_is_an_error_naming_it() {
        for bad in ["[[[", "info,runner=loud", "=debug"] {
            let err = log_filter(Some(OsStr::new(bad)), "info").err();
            let text = err.map(|e| e.to_string()).unwrap_or_default();
            assert!(text.starts_with("RUST_LOG="), "{bad}: {text:?}");
            assert!(text.contains(bad), "{bad}: {text:?}");
        }
        for good in ["debug", "runner=debug,sim=warn", "error", "off"] {
            assert!(log_filter(Some(OsStr::new(good)), "info").is_ok(), "{good}");
        }
        assert!(log_filter(None, "info").is_ok());
        assert!(log_filter(Some(OsStr::new("")), "error").is_ok());
    }

    #[test]
    fn the_version_names_the_commit() {
        let (number, commit) = VERSION.split_once(' ').unwrap_or_default();
        assert_eq!(number, env!("CARGO_PKG_VERSION"));
        let commit = commit.trim_start_matches('(').trim_end_matches(')');
        let hash = commit.trim_end_matches("-dirty");
        assert!(
            commit == "unknown" || (hash.len() >= 7 && hash.chars().all(|c| c.is_ascii_hexdigit())),
            "{VERSION}"
        );
    }

    #[test]
    fn error_lines_put_a_plain_chain_on_one_line() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory");
        let err = Err::<(), _>(io)
            .context("--report x/y.json: cannot be written")
            .err();
        let lines = err.as_ref().map(error_lines).unwrap_or_default();
        assert_eq!(
            lines,
            ["--report x/y.json: cannot be written: No such file or directory"]
        );
    }

    #[test]
    fn error_lines_of_a_missing_file_name_it_once() {
        let args = SceneArgs {
            scene: PathBuf::from("no/such/scene.toml"),
            set: Vec::new(),
        };
        let err = args.load().map(|_| ()).map_err(anyhow::Error::from).err();
        let lines = err.as_ref().map(error_lines).unwrap_or_default();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].starts_with("no/such/scene.toml: cannot read the scene file: "));
    }
}
