//! A progress bar for long runs, as a [`Sink`] that counts ticks. Hidden when stdout is not a
//! terminal (indicatif draws to stderr only when it is one).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadctl_sim::{LogError, RunInfo, Sink, TickRecord};
use std::io::IsTerminal;

/// Counts ticks into an indicatif bar.
pub struct Progress {
    bar: ProgressBar,
    /// Ticks recorded (the bar's own position jumps to its length when it is finished).
    ticks: u64,
}

impl Progress {
    /// A bar of `ticks` steps labelled `label`; hidden unless stdout is a terminal.
    pub fn new(label: &str, ticks: u64) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(ticks),
            if std::io::stdout().is_terminal() {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        if let Ok(style) =
            ProgressStyle::with_template("{prefix:>14} [{bar:40}] {percent:>3}% {elapsed}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(label.to_owned());
        Self { bar, ticks: 0 }
    }

    /// A spinner for work without a tick count (a Monte Carlo batch).
    pub fn spinner(label: &str) -> Self {
        let this = Self::new(label, 0);
        this.bar.set_length(0);
        this.bar
            .enable_steady_tick(std::time::Duration::from_millis(200));
        this
    }

    /// Ticks recorded so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Ends the bar.
    pub fn done(&self) {
        self.bar.finish_and_clear();
    }
}

impl Sink for Progress {
    fn begin(&mut self, _info: &RunInfo<'_>) -> Result<(), LogError> {
        Ok(())
    }
    fn record(&mut self, _rec: &TickRecord<'_>) -> Result<(), LogError> {
        self.bar.inc(1);
        self.ticks += 1;
        Ok(())
    }
    fn finish(&mut self) -> Result<(), LogError> {
        self.done();
        Ok(())
    }
}
