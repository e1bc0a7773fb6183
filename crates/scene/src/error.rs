//! The crate's one error enum and the per-key [`Problem`] it collects.

use std::fmt;
use std::path::{Path, PathBuf};

/// Why a scene could not be loaded. Every variant names the scene file.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read (missing, unreadable, not UTF-8).
    #[error("{}: cannot read the scene file", path.display())]
    Io {
        /// The scene file as given.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The text is not valid TOML. Nothing else is checked until it is.
    #[error("{}:{line}:{column}: TOML syntax error: {message}", file.display())]
    Syntax {
        /// The scene file (or the origin given to [`crate::Scene::from_toml_str`]).
        file: PathBuf,
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column (in characters) of the offending text.
        column: usize,
        /// The parser's description, on one line.
        message: String,
    },
    /// The TOML parsed but the scene is invalid: every problem found, each with its key path.
    #[error("{}", render_problems(file, problems))]
    Problems {
        /// The scene file (or the origin given to [`crate::Scene::from_toml_str`]).
        file: PathBuf,
        /// All problems, in the order they were found (never empty when built by this crate).
        problems: Vec<Problem>,
    },
}

impl SceneError {
    /// One line per problem, each starting with the file name: what a binary prints on stderr.
    ///
    /// `Io` gives one line that includes the operating system's reason.
    pub fn lines(&self) -> Vec<String> {
        match self {
            Self::Io { path, source } => {
                vec![format!(
                    "{}: cannot read the scene file: {source}",
                    path.display()
                )]
            }
            Self::Syntax { .. } => vec![self.to_string()],
            Self::Problems { file, problems } => {
                if problems.is_empty() {
                    vec![format!("{}: invalid scene", file.display())]
                } else {
                    problems
                        .iter()
                        .map(|p| format!("{}: {p}", file.display()))
                        .collect()
                }
            }
        }
    }

    /// The problems of a `Problems` error; empty for the other variants.
    pub fn problems(&self) -> &[Problem] {
        match self {
            Self::Problems { problems, .. } => problems,
            _ => &[],
        }
    }
}

fn render_problems(file: &Path, problems: &[Problem]) -> String {
    if problems.is_empty() {
        return format!("{}: invalid scene", file.display());
    }
    let lines: Vec<String> = problems
        .iter()
        .map(|p| format!("{}: {p}", file.display()))
        .collect();
    lines.join("\n")
}

/// One thing wrong with a scene, at one key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Dotted key path in the scene file, e.g. `cubes.red.size_m`, `missions[1].tasks[0]`.
    /// Keys that are not bare TOML keys are quoted: `cubes."my cube".size_m`.
    pub path: String,
    /// What is wrong, e.g. `must be positive, got -0.05`.
    pub message: String,
}

impl Problem {
    /// A problem at `path`.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

/// 1-based line and column (in characters) of byte offset `offset` in `text`.
/// Offsets past the end, or inside a character, are clamped; never panics.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    let before = bytes.get(..end).unwrap_or(bytes);
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let in_line = before.get(line_start..).unwrap_or(&[]);
    let column = String::from_utf8_lossy(in_line).chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        // 'b' 'é'(2 bytes) ' ' -> byte 10 is the '=' in column 4
        assert_eq!(line_column(text, 10), (2, 4));
        assert_eq!(line_column(text, 10_000), (3, 1));
    }

    #[test]
    fn problems_display_one_line_each_with_file() {
        let err = SceneError::Problems {
            file: PathBuf::from("s.toml"),
            problems: vec![
                Problem::new("cubes.red.size_m", "must be positive, got -0.05"),
                Problem::new("robot", "missing key"),
            ],
        };
        assert_eq!(
            err.to_string(),
            "s.toml: cubes.red.size_m: must be positive, got -0.05\ns.toml: robot: missing key"
        );
        assert_eq!(err.lines().len(), 2);
    }

    #[test]
    fn empty_problems_still_say_something() {
        let err = SceneError::Problems {
            file: PathBuf::from("s.toml"),
            problems: vec![],
        };
        assert!(!err.to_string().is_empty());
        assert_eq!(err.lines().len(), 1);
    }
}
