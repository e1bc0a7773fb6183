//! Stopping a sweep early: a flag that SIGINT or SIGTERM sets (through `signal-hook`, no
//! unsafe code), which [`crate::Journal::run`] reads between runs. A second signal while the
//! sweep is writing what it has ends the process at once (with `128 + signal`, as a shell
//! reports a death by that signal).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use crate::SweepError;

/// SIGINT's number (Ctrl-C).
pub const SIGINT: i32 = signal_hook::consts::SIGINT;
/// SIGTERM's number (`kill`, Slurm's preemption, a container's stop).
pub const SIGTERM: i32 = signal_hook::consts::SIGTERM;

/// Whether (and by which signal) a sweep was asked to stop. Clones share the flag.
#[derive(Debug, Clone, Default)]
pub struct Stop {
    signal: Arc<AtomicUsize>,
}

impl Stop {
    /// A flag nothing sets but [`Stop::request`].
    pub fn new() -> Stop {
        Stop::default()
    }

    /// A flag that SIGINT and SIGTERM set from now on (instead of ending the process); a
    /// second one of them ends the process with `128 + signal`.
    pub fn on_signals() -> Result<Stop, SweepError> {
        let stop = Stop::new();
        let twice = Arc::new(AtomicBool::new(false));
        for signal in [SIGINT, SIGTERM] {
            let failed = |e: std::io::Error| SweepError::Signals {
                why: format!("{}: {e}", signal_name(signal)),
            };
            let code = 128 + signal;
            // Registered first, so it runs before the flag below is set: it ends the process
            // only when an earlier signal already set `twice`.
            signal_hook::flag::register_conditional_shutdown(signal, code, Arc::clone(&twice))
                .map_err(failed)?;
            signal_hook::flag::register(signal, Arc::clone(&twice)).map_err(failed)?;
            signal_hook::flag::register_usize(
                signal,
                Arc::clone(&stop.signal),
                usize::try_from(signal).unwrap_or(usize::MAX),
            )
            .map_err(failed)?;
        }
        Ok(stop)
    }

    /// Asks the sweep to stop as `signal` would.
    pub fn request(&self, signal: i32) {
        self.signal.store(
            usize::try_from(signal).unwrap_or(usize::MAX),
            Ordering::SeqCst,
        );
    }

    /// The signal that asked the sweep to stop, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            n => Some(i32::try_from(n).unwrap_or(i32::MAX)),
        }
    }
}

/// `SIGINT`, `SIGTERM`, or `signal N`.
pub fn signal_name(signal: i32) -> String {
    match signal {
        SIGINT => "SIGINT".to_string(),
        SIGTERM => "SIGTERM".to_string(),
        n => format!("signal {n}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_is_seen_by_every_clone() {
        let stop = Stop::new();
        let other = stop.clone();
        assert_eq!(other.signal(), None);
        stop.request(SIGTERM);
        assert_eq!(other.signal(), Some(SIGTERM));
        assert_eq!(signal_name(SIGTERM), "SIGTERM");
        assert_eq!(signal_name(SIGINT), "SIGINT");
    }
}
