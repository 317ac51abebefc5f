//! Ctrl-C (SIGINT) in the CLI: stop the simulation at the next tick so that its MCAP file is
//! finished (summary, indexes and footer), then exit with 130, the shell's code for SIGINT.
//!
//! The handler comes from the `ctrlc` crate: it runs on a thread of its own (not inside the signal
//! handler), so it may do anything, and it also catches Ctrl-C on Windows consoles.
//!
//! - While a run can stop ([`Stoppable`] is alive, i.e. inside `simulate` or `reproduce`), the
//!   first Ctrl-C only sets a flag; the [`StopSink`] in the run's sink chain sees it at the next
//!   tick and fails, the runner then finishes every sink and returns.
//! - A second Ctrl-C, or one at any other time (a Monte Carlo batch, which has no sink), exits at
//!   once with 130, as the default action would.
//!
//! A SIGKILL cannot be caught: the file then lacks its summary and footer. See
//! `crates/quadctl-sim/foxglove/README.md` for reading and recovering such a file.

use quadctl_sim::{LogError, RunInfo, Sink, TickRecord};
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit code after Ctrl-C: 128 + SIGINT (2).
pub const EXIT_CODE: u8 = 130;

/// Set by the first Ctrl-C.
static REQUESTED: AtomicBool = AtomicBool::new(false);
/// True while a run can stop at its next tick.
static STOPPABLE: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once, at start-up).
pub fn install() -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(|| {
        let again = REQUESTED.swap(true, Ordering::SeqCst);
        if again || !STOPPABLE.load(Ordering::SeqCst) {
            eprintln!("quadctl: interrupted");
            std::process::exit(i32::from(EXIT_CODE));
        }
        eprintln!("quadctl: interrupted, finishing the output files (Ctrl-C again to quit now)");
    })
}

/// True once Ctrl-C was pressed.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Marks the time during which Ctrl-C stops the run instead of the process (until dropped).
pub struct Stoppable(());

impl Stoppable {
    /// From now until the drop, the first Ctrl-C only sets the flag.
    pub fn begin() -> Self {
        STOPPABLE.store(true, Ordering::SeqCst);
        Self(())
    }
}

impl Drop for Stoppable {
    fn drop(&mut self) {
        STOPPABLE.store(false, Ordering::SeqCst);
    }
}

/// A sink that fails the tick after Ctrl-C, which stops the run; the runner then calls
/// `finish` on every sink. Put it after the file sinks so that they record the last tick.
#[derive(Debug, Default, Clone, Copy)]
pub struct StopSink;

impl StopSink {
    fn check() -> Result<(), LogError> {
        if requested() {
            Err(LogError::Io(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "interrupted by Ctrl-C (SIGINT)",
            )))
        } else {
            Ok(())
        }
    }
}

impl Sink for StopSink {
    fn begin(&mut self, _info: &RunInfo<'_>) -> Result<(), LogError> {
        Self::check()
    }
    fn record(&mut self, _rec: &TickRecord<'_>) -> Result<(), LogError> {
        Self::check()
    }
    fn finish(&mut self) -> Result<(), LogError> {
        Ok(())
    }
}
