//! Progress of long relaxations through the minimisers' observer hook.

use epiflex::minimize::{Iterate, Observer};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A spinner on stderr for relaxations that take a while: it appears after half a
/// second, and only when stderr is a terminal (a short run pays nothing for it,
/// not even the ticking thread).
pub struct Spinner {
    bar: Option<ProgressBar>,
    name: &'static str,
    started: Instant,
    tty: bool,
}

impl Spinner {
    pub fn new(name: &'static str) -> Self {
        Spinner {
            bar: None,
            name,
            started: Instant::now(),
            tty: std::io::stderr().is_terminal(),
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Observer for Spinner {
    fn observe(&mut self, it: &Iterate) {
        // formatting is costly next to a gradient step: look every 64 iterations
        if !self.tty || !it.iteration.is_multiple_of(64) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() > Duration::from_millis(500) {
            let bar = ProgressBar::new_spinner();
            bar.set_style(
                ProgressStyle::with_template("{spinner} {msg} [{elapsed}]").expect("template"),
            );
            bar.enable_steady_tick(Duration::from_millis(200));
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_message(format!(
                "{} iteration {} energy {:.10} max force {:.2e}",
                self.name, it.iteration, it.energy, it.max_force
            ));
        }
    }
}
