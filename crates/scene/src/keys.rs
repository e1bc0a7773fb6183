//! Key paths as they appear in messages and in `--set`: `cubes.red.size_m`,
//! `missions[1].tasks[0]`, `cubes."my cube".mass_kg`.

use std::fmt::Write as _;

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Segment {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// `key` as written in a path: bare if it is a non-empty bare TOML key, else quoted.
pub(crate) fn key(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        return key.to_string();
    }
    let mut out = String::from("\"");
    for c in key.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `parent.key` (or `key` at the root).
pub(crate) fn join(parent: &str, child: &str) -> String {
    if parent.is_empty() {
        key(child)
    } else {
        format!("{parent}.{}", key(child))
    }
}

/// `parent[index]`.
pub(crate) fn index(parent: &str, index: usize) -> String {
    format!("{parent}[{index}]")
}

/// The path text of `segments`.
pub(crate) fn render(segments: &[Segment]) -> String {
    let mut out = String::new();
    for segment in segments {
        out = match segment {
            Segment::Key(k) => join(&out, k),
            Segment::Index(i) => index(&out, *i),
        };
    }
    out
}

/// Parses a key path: keys (bare `[A-Za-z0-9_-]+` or `"quoted"` with `\"` and `\\`
/// escapes) separated by `.`, each optionally followed by `[N]` indices.
pub(crate) fn parse(text: &str) -> Result<Vec<Segment>, String> {
    let mut segments = Vec::new();
    let mut chars = text.trim().chars().peekable();
    if chars.peek().is_none() {
        return Err("the key is empty".to_string());
    }
    loop {
        // One key.
        let mut name = String::new();
        match chars.peek() {
            Some('"') => {
                chars.next();
                let mut closed = false;
                while let Some(c) = chars.next() {
                    match c {
                        '"' => {
                            closed = true;
                            break;
                        }
                        '\\' => match chars.next() {
                            Some(e @ ('"' | '\\')) => name.push(e),
                            _ => {
                                return Err(
                                    "only \\\" and \\\\ escapes are allowed in a quoted key"
                                        .to_string(),
                                );
                            }
                        },
                        c => name.push(c),
                    }
                }
                if !closed {
                    return Err("unterminated quoted key".to_string());
                }
            }
            _ => {
                while let Some(&c) = chars.peek() {
                    if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                        name.push(c);
                        chars.next();
                    } else {
                        break;
                    }
                }
                if name.is_empty() {
                    return Err(match chars.peek() {
                        Some(c) => format!("unexpected `{c}` where a key should start"),
                        None => "a key is missing after `.`".to_string(),
                    });
                }
            }
        }
        segments.push(Segment::Key(name));
        // Its indices.
        while chars.peek() == Some(&'[') {
            chars.next();
            let mut digits = String::new();
            while let Some(&c) = chars.peek() {
                if c.is_ascii_digit() {
                    digits.push(c);
                    chars.next();
                } else {
                    break;
                }
            }
            if chars.next() != Some(']') || digits.is_empty() {
                return Err("an index must be written [N] with N a number".to_string());
            }
            let i = digits
                .parse::<usize>()
                .map_err(|_| format!("index {digits} is too large"))?;
            segments.push(Segment::Index(i));
        }
        match chars.next() {
            None => return Ok(segments),
            Some('.') => {}
            Some(c) => return Err(format!("unexpected `{c}` after a key")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_only_what_needs_it() {
        assert_eq!(key("size_m"), "size_m");
        assert_eq!(key("my cube"), "\"my cube\"");
        assert_eq!(key(""), "\"\"");
        assert_eq!(key("a\"b"), "\"a\\\"b\"");
        assert_eq!(join("cubes", "red"), "cubes.red");
        assert_eq!(join("", "robot"), "robot");
    }

    #[test]
    fn parses_what_it_renders() {
        for text in [
            "gripper.force_n",
            "cubes.\"my cube\".size_m",
            "missions[1].tasks[0].release_height_m",
            "a.\"b.c\"[2][3].d",
        ] {
            let segments = parse(text);
            assert!(segments.is_ok(), "{text}: {segments:?}");
            assert_eq!(render(&segments.unwrap_or_default()), text);
        }
    }

    #[test]
    fn rejects_malformed_paths() {
        for text in ["", "a..b", ".a", "a.", "a[x]", "a[1", "\"a", "a b", "a[]"] {
            assert!(parse(text).is_err(), "{text:?} should not parse");
        }
    }
}
