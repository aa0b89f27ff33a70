//! The progress bar of long runs: simulated time, damage and steps per second;
//! hidden with `--quiet` or when standard error is not a terminal.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    max_time: f64,
}

impl Progress {
    /// A bar filled in proportion to `max_time`, for runs that usually go
    /// that far.
    pub fn new(quiet: bool, max_time: f64, label: &str) -> Progress {
        Progress::with_style(
            quiet,
            max_time,
            label,
            "{prefix} [{elapsed_precise}] {wide_bar} {msg}",
        )
    }

    /// A spinner with the simulated time, for runs that stop by a rule long
    /// before their `max_time` (an impact stops when breaking has ceased),
    /// where a bar towards `max_time` would stay almost empty.
    pub fn open_ended(quiet: bool, label: &str) -> Progress {
        Progress::with_style(
            quiet,
            f64::INFINITY,
            label,
            "{prefix} [{elapsed_precise}] {spinner} {msg}",
        )
    }

    fn with_style(quiet: bool, max_time: f64, label: &str, template: &str) -> Progress {
        let bar = ProgressBar::new(1000);
        if quiet || !std::io::stderr().is_terminal() {
            bar.set_draw_target(ProgressDrawTarget::hidden());
        }
        bar.set_style(ProgressStyle::with_template(template).expect("a valid template"));
        bar.set_prefix(label.to_string());
        Progress {
            bar,
            started: Instant::now(),
            max_time,
        }
    }

    pub fn update(&self, time: f64, step: u64, damage: f64) {
        let rate = step as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        if self.max_time.is_finite() {
            self.bar
                .set_position(((time / self.max_time) * 1000.0).min(1000.0) as u64);
        } else {
            self.bar.tick();
        }
        self.bar.set_message(format!(
            "t = {:.2} µs  D = {:.4}  {:.0} steps/s",
            time * 1e6,
            damage,
            rate
        ));
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
