//! Progress of long relaxations through the minimisers' observer hook.

use epiflex::minimize::{Iterate, Observer};
use indicatif::{ProgressBar, ProgressStyle};
use std::time::Duration;

/// A spinner on stderr (hidden when stderr is not a terminal).
pub struct Spinner {
    bar: ProgressBar,
    name: &'static str,
}

impl Spinner {
    pub fn new(name: &'static str) -> Self {
        let bar = ProgressBar::new_spinner();
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} [{elapsed}]").expect("template"),
        );
        bar.enable_steady_tick(Duration::from_millis(200));
        Spinner { bar, name }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Spinner {
    fn observe(&mut self, it: &Iterate) {
        // formatting is costly next to a gradient step: update every 1024 iterations
        if it.iteration.is_multiple_of(1024) {
            self.bar.set_message(format!(
                "{} iteration {} energy {:.10} max force {:.2e}",
                self.name, it.iteration, it.energy, it.max_force
            ));
        }
    }
}
