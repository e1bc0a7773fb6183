//! Build script of the root package: records the git commit the binaries are built from.
//!
//! Sets `UR5CELL_GIT_COMMIT` for the compiler: the short hash of `HEAD`, with `-dirty` when
//! `git status --porcelain` listed any change (tracked or untracked), or `unknown` when git is
//! missing or the package is not the top of a git work tree (a tarball build, or an unpacked
//! crate inside someone else's repository). `ur5cell::VERSION` is built on it.
//!
//! It runs again when `HEAD`, the branch it points to, the packed refs or the index change, and
//! when a compiled source changes (`src/`, `crates/`, `Cargo.toml`, `Cargo.lock`, this file),
//! so the hash and the `-dirty` mark follow commits and edits without rebuilding on every run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// What the version says when the commit cannot be known.
const UNKNOWN: &str = "unknown";

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    for source in ["build.rs", "Cargo.toml", "Cargo.lock", "src", "crates"] {
        println!("cargo:rerun-if-changed={}", root.join(source).display());
    }
    let commit = match git_dirs(&root) {
        Some((git_dir, common_dir)) => {
            watch_git(&git_dir, &common_dir);
            describe(&root).unwrap_or_else(|| UNKNOWN.to_string())
        }
        None => UNKNOWN.to_string(),
    };
    println!("cargo:rustc-env=UR5CELL_GIT_COMMIT={commit}");
}

/// The output of `git ARGS` run in `dir`, trimmed; `None` when git is missing or fails.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        // Never take the index lock or rewrite the index from a build.
        .arg("--no-optional-locks")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    String::from_utf8(out.stdout)
        .ok()
        .map(|s| s.trim().to_string())
}

/// The repository's git folder and common folder (they differ in a linked worktree), when
/// `root` is the top of its work tree.
fn git_dirs(root: &Path) -> Option<(PathBuf, PathBuf)> {
    let top = git(root, &["rev-parse", "--show-toplevel"])?;
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same(Path::new(&top), root) {
        // An unpacked package inside another repository: that repository's commit is not ours.
        return None;
    }
    let absolute = |p: String| {
        let p = PathBuf::from(p);
        if p.is_absolute() { p } else { root.join(p) }
    };
    let git_dir = absolute(git(root, &["rev-parse", "--git-dir"])?);
    let common_dir = absolute(git(root, &["rev-parse", "--git-common-dir"])?);
    Some((git_dir, common_dir))
}

/// Reruns the script when the commit or the index moves.
fn watch_git(git_dir: &Path, common_dir: &Path) {
    let head = git_dir.join("HEAD");
    let mut watched = vec![
        head.clone(),
        git_dir.join("index"),
        common_dir.join("packed-refs"),
    ];
    let branch = std::fs::read_to_string(&head)
        .ok()
        .and_then(|text| text.trim().strip_prefix("ref: ").map(str::to_string));
    if let Some(branch) = branch {
        watched.push(common_dir.join(branch));
    }
    // A path that does not exist would rerun the script on every build.
    for path in watched.iter().filter(|p| p.exists()) {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

/// `934c0e2` or `934c0e2-dirty`.
fn describe(root: &Path) -> Option<String> {
    let hash = git(root, &["rev-parse", "--short", "HEAD"])?;
    if hash.is_empty() {
        return None;
    }
    let status = git(root, &["status", "--porcelain"])?;
    Some(if status.is_empty() {
        hash
    } else {
        format!("{hash}-dirty")
    })
}
