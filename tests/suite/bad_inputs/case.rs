//! What a case is: the bad input (a scene, a URDF, a command line) and what it must produce,
//! and the texts cases are derived from.

use std::path::PathBuf;

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The folder one test of this process writes its scenes, URDFs and reports to.
pub fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bad-inputs-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `scenes/default.toml` with its relative URDF paths made absolute, so that it can be
/// written anywhere.
pub fn default_scene_text() -> String {
    let text = std::fs::read_to_string(repo().join("scenes/default.toml")).expect("default scene");
    let assets = repo().join("assets");
    let out = text.replace("\"../assets/", &format!("\"{}/", assets.display()));
    assert_ne!(
        out, text,
        "the default scene names its URDFs relative to scenes/"
    );
    out
}

/// The default scene with only its first mission (a shorter run for the exit-1 cases).
pub fn one_mission(text: &str) -> String {
    let first = text.find("[[missions]]").expect("a mission");
    let second = text[first + 1..]
        .find("[[missions]]")
        .map_or(text.len(), |i| first + 1 + i);
    text[..second].to_string()
}

/// `text` with `from` replaced (once) by `to`; the case is broken if `from` is not there.
pub fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the base text has no {from:?}");
    text.replacen(from, to, 1)
}

/// The UR5 URDF's text.
pub fn ur5_text() -> String {
    std::fs::read_to_string(repo().join("assets/ur5/ur5.urdf")).expect("ur5 urdf")
}

/// The scene a case runs.
pub enum SceneText {
    /// `scenes/default.toml` itself (relative paths, run from the repository root).
    Repo,
    /// The default scene's text (absolute URDF paths), edited, written to `<case>.toml`.
    Edited(fn(String) -> String),
}

/// One bad input and what it must produce.
pub struct Case {
    /// Unique; also the name of the files written for it.
    pub name: &'static str,
    pub scene: SceneText,
    /// If set: the UR5 URDF's text edited by this, written to `<case>.urdf` and used as the
    /// robot's URDF.
    pub urdf: Option<fn(String) -> String>,
    /// More arguments (`--set ...`).
    pub args: &'static [&'static str],
    /// 2: could not run; 1: ran and failed.
    pub code: i32,
    /// Substrings one stderr line must all contain (for exit 2). `{scene}` and `{urdf}` stand
    /// for the case's scene and URDF file names.
    pub needles: &'static [&'static str],
    /// For exit 1: the kind of the first failure of the first mission in the report.
    pub kind: Option<&'static str>,
    /// The command line itself is malformed: clap's message (a first `error:` line naming the
    /// argument, then a usage hint) instead of one line per problem.
    pub usage_error: bool,
}

pub const fn scene_case(
    name: &'static str,
    edit: fn(String) -> String,
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(edit),
        urdf: None,
        args: &[],
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

pub const fn set_case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| t),
        urdf: None,
        args,
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

pub const fn urdf_case(
    name: &'static str,
    edit: fn(String) -> String,
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| t),
        urdf: Some(edit),
        args: &[],
        code: 2,
        needles,
        kind: None,
        usage_error: false,
    }
}

/// A scene that loads but cannot run: the error comes while running (exit 2). The same case
/// as [`set_case`]; the name says when the error comes.
pub const fn run_error_case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    set_case(name, args, needles)
}

pub const fn failing_case(
    name: &'static str,
    args: &'static [&'static str],
    kind: &'static str,
) -> Case {
    Case {
        name,
        scene: SceneText::Edited(|t| one_mission(&t)),
        urdf: None,
        args,
        code: 1,
        needles: &[],
        kind: Some(kind),
        usage_error: false,
    }
}

pub const fn usage_case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        scene: SceneText::Repo,
        urdf: None,
        args,
        code: 2,
        needles,
        kind: None,
        usage_error: true,
    }
}
