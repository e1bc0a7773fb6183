//! The crate's one error type: why the suite could not run (as opposed to running and
//! missing a bound, which is a [`crate::Check`]).

/// Why the suite could not run.
#[derive(Debug, thiserror::Error)]
pub enum QualityError {
    /// A scene did not load (or an override is wrong).
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    /// A run could not happen.
    #[error(transparent)]
    Run(#[from] cellrun::RunError),
    /// Something else.
    #[error("{0}")]
    Other(String),
}
