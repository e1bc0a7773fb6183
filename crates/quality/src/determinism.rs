//! The `determinism` check: the default scene run again in a second process, as a user's
//! rerun is, gives the same state hash as the suite's own run. Running it twice in one process
//! would share everything a process can leak from one run to the next (allocations, lazily
//! built tables, thread pools), which is what the check is for.
//!
//! The second process is [`Options::rerun`] given [`RERUN_FLAG`], `--root` and the suite's
//! overrides; it runs [`default_state_hash`] and prints `state_hash HEX` (the `quality`
//! binary does, with its own path). [`judge`] compares the hashes.

use std::process::Command;

use crate::options::load;
use crate::{Check, Options, QualityError, Status};

/// The flag that makes the program of [`Options::rerun`] run the default scene and print its
/// state hash.
pub const RERUN_FLAG: &str = "--rerun-default-scene";

/// What the second process prints before the hash.
const PREFIX: &str = "state_hash ";

/// The state hash of the default scene's run (seed 0) with the options' overrides.
pub fn default_state_hash(options: &Options) -> Result<String, QualityError> {
    Ok(cellrun::run_scene(&load(options, "default.toml", &[])?, 0)?.state_hash)
}

/// The line the second process prints for `hash`.
pub fn rerun_line(hash: &str) -> String {
    format!("{PREFIX}{hash}")
}

/// Runs the default scene in a second process; its state hash, or why there is none.
pub fn second_process(options: &Options) -> Result<String, String> {
    let program = options
        .rerun
        .as_ref()
        .ok_or("no program to rerun the default scene in a second process")?;
    let mut command = Command::new(program);
    command.arg(RERUN_FLAG).arg("--root").arg(&options.root);
    for set in &options.sets {
        command.arg("--set").arg(set);
    }
    let out = command
        .output()
        .map_err(|e| format!("{}: {e}", program.display()))?;
    parse(&out.status, &out.stdout, &out.stderr)
}

/// The hash in a second process's output, or why there is none.
fn parse(
    status: &std::process::ExitStatus,
    stdout: &[u8],
    stderr: &[u8],
) -> Result<String, String> {
    let stdout = String::from_utf8_lossy(stdout);
    let hash = stdout.lines().rev().find_map(|l| l.strip_prefix(PREFIX));
    match hash {
        Some(hash) if status.success() => Ok(hash.trim().to_string()),
        _ => Err(format!(
            "the second process ({status}) printed no state hash: {}",
            String::from_utf8_lossy(stderr).trim()
        )),
    }
}

/// Judges the suite's own hash of the default scene against the second process's.
pub fn judge(first: &str, second: &Result<String, String>) -> Check {
    let bound = "equal, in a second process";
    match second {
        Ok(second) => Check::new(
            "determinism",
            Status::of(first == second),
            format!("state hash {first}, then {second} in a second process"),
            bound,
            if first == second { 0.0 } else { f64::INFINITY },
        ),
        Err(why) => Check::error("determinism", format!("state hash {first}; {why}"), bound),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::process::ExitStatusExt;

    #[test]
    fn two_hashes_must_be_equal() {
        let same = judge("2f6c0a1b9d3e4f50", &Ok("2f6c0a1b9d3e4f50".into()));
        assert_eq!(same.status, Status::Pass, "{same:?}");
        let other = judge("2f6c0a1b9d3e4f50", &Ok("2f6c0a1b9d3e4f51".into()));
        assert_eq!(other.status, Status::Miss, "{other:?}");
        assert!(other.ratio.is_infinite());
        let none = judge("2f6c0a1b9d3e4f50", &Err("no second process".into()));
        assert_eq!(none.status, Status::Error);
        assert!(!none.pass);
    }

    #[test]
    fn the_second_process_must_succeed_and_print_the_hash() {
        let ok = std::process::ExitStatus::from_raw(0);
        let failed = std::process::ExitStatus::from_raw(2 << 8);
        let line = rerun_line("abc123");
        assert_eq!(parse(&ok, line.as_bytes(), b""), Ok("abc123".into()));
        assert!(parse(&failed, line.as_bytes(), b"bad --set").is_err());
        let err = parse(&ok, b"hello\n", b"").expect_err("no hash");
        assert!(err.contains("no state hash"), "{err}");
    }

    #[test]
    fn without_a_program_to_rerun_it_cannot_judge() {
        let options = Options::quick(std::path::PathBuf::from("/nonexistent"));
        let second = second_process(&options);
        assert!(second.is_err());
        assert_eq!(judge("abc", &second).status, Status::Error);
        let options = Options {
            rerun: Some("/nonexistent/quality".into()),
            ..options
        };
        assert!(second_process(&options).is_err());
    }
}
