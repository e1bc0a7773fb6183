//! Helpers shared by the end-to-end tests that read third-party robot descriptions.

use std::path::{Path, PathBuf};

/// The repository root.
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/third_party/<relative>`, or None (with a line saying what is missing) when the
/// checkout has no `../shared` beside it.
pub fn third_party(relative: &str) -> Option<PathBuf> {
    let path = repo().join("../shared/third_party").join(relative);
    if path.exists() {
        Some(path)
    } else {
        eprintln!(
            "skipped: {} is missing: the third-party robot descriptions live in ../shared/third_party beside the checkout (never copied into it)",
            path.display()
        );
        None
    }
}
