//! The root package: the command-line plumbing every binary (`mission`, `sweep`, `kin`) shares.
//!
//! It owns the `--scene FILE` / `--set KEY=VALUE` arguments ([`SceneArgs`]), the exit codes
//! (0 pass, 1 mission failed, 2 could not run, as ripgrep's 0/1/2) and the way a could-not-run
//! error is printed: one line per cause on stderr, each prefixed with the program's name.
//! It knows nothing of what the binaries do with a scene.

pub mod plots;
pub mod quality;
pub mod record;
pub mod replay;
pub mod run;
pub mod sweep;

use std::path::PathBuf;

use scene::{Scene, SceneError};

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
    pub fn load(&self) -> Result<Scene, SceneError> {
        Scene::load(&self.scene, &self.set)
    }
}

/// The lines [`exit_could_not_run`] prints: one per cause, outermost first, and one per
/// problem of a [`SceneError`] (each naming the file and the key path).
pub fn error_lines(err: &anyhow::Error) -> Vec<String> {
    let mut lines = Vec::new();
    for cause in err.chain() {
        match cause.downcast_ref::<SceneError>() {
            Some(scene_error) => lines.extend(scene_error.lines()),
            None => {
                let text = cause.to_string();
                // An error that prints its source (`mission X: <source>`) and also chains it
                // would show the source twice: keep the line that already says it.
                if lines
                    .last()
                    .is_some_and(|l: &String| l.contains(text.as_str()))
                {
                    continue;
                }
                lines.extend(text.lines().map(str::to_string));
            }
        }
        // `SceneError::lines` already includes an `Io` error's reason.
        if matches!(
            cause.downcast_ref::<SceneError>(),
            Some(SceneError::Io { .. })
        ) {
            break;
        }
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
