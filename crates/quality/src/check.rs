//! One check's outcome ([`Check`], [`Status`]) and the suite's ([`Outcome`]): the shapes every
//! check's judge returns and the binary prints and writes as JSON. It knows nothing of scenes,
//! runs or physics.

use serde::Serialize;

/// How a check came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The figure is within its bound.
    Pass,
    /// The figure misses its bound.
    Miss,
    /// The check could not judge: the runs it judges did not give it the figure it measures
    /// (no grasp to judge, a threshold rung that failed for another reason than the grip
    /// giving, no second process to compare with). Not a pass.
    Error,
}

impl Status {
    /// [`Status::Pass`] when `pass`, else [`Status::Miss`].
    pub fn of(pass: bool) -> Status {
        if pass { Status::Pass } else { Status::Miss }
    }

    /// The word the binary prints: `ok`, `MISS` or `ERROR`.
    pub fn word(self) -> &'static str {
        match self {
            Status::Pass => "ok",
            Status::Miss => "MISS",
            Status::Error => "ERROR",
        }
    }
}

/// One check's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Its name (`placement`, `thresholds`, ...).
    pub name: String,
    /// Whether it passed, missed or could not judge.
    pub status: Status,
    /// Whether it passed (`status` is `pass`; kept for the readers of the JSON).
    pub pass: bool,
    /// The figure, in words with its number.
    pub figure: String,
    /// The bound, in words.
    pub bound: String,
    /// The figure over its bound (below 1 passes for an upper bound), for plots of margins;
    /// infinite (`null` in JSON) for a check that missed without a figure or could not judge.
    pub ratio: f64,
}

impl Check {
    /// A check named `name` with its status, figure, bound and ratio.
    pub fn new(
        name: &str,
        status: Status,
        figure: impl Into<String>,
        bound: impl Into<String>,
        ratio: f64,
    ) -> Check {
        Check {
            name: name.to_string(),
            status,
            pass: status == Status::Pass,
            figure: figure.into(),
            bound: bound.into(),
            ratio,
        }
    }

    /// A check that passes or misses with no figure but yes or no: ratio 0 or infinite.
    pub fn yes_no(name: &str, pass: bool, figure: impl Into<String>, bound: &str) -> Check {
        let ratio = if pass { 0.0 } else { f64::INFINITY };
        Check::new(name, Status::of(pass), figure, bound, ratio)
    }

    /// A check that could not judge, and why.
    pub fn error(name: &str, why: impl Into<String>, bound: impl Into<String>) -> Check {
        Check::new(name, Status::Error, why, bound, f64::INFINITY)
    }
}

/// The suite's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// The overrides it ran with.
    pub sets: Vec<String>,
    /// The first seed of the random scenes it judged.
    pub first_seed: u64,
    /// Every check.
    pub checks: Vec<Check>,
    /// CPU-seconds of simulation per simulated second of the default scene (one core).
    pub wall_per_sim_s: f64,
    /// Wall time of the default scene's run, s.
    pub default_wall_s: f64,
    /// Whether every check passed.
    pub pass: bool,
}
