//! Progress of long work, reported by the library and shown as indicatif bars ([`Bars`], the
//! CLI's and the Python package's); `()` reports nothing. The one progress trait of the crate:
//! every stage and every parallel loop that takes over a second reports through it.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::Mutex;

/// Where progress goes. A caller that owns a stage calls [`Progress::begin`] and
/// [`Progress::end`]; the work inside it only calls [`Progress::advance`], once per unit.
pub trait Progress: Sync {
    /// A stage starts, with `total` units if known.
    fn begin(&self, _stage: &str, _total: Option<u64>) {}
    /// One unit of the current stage finished.
    fn advance(&self) {}
    /// The current stage ended; `message` sums it up.
    fn end(&self, _message: &str) {}
}

impl Progress for () {}

/// indicatif bars on stderr (hidden with `--quiet`) that the library reports into: one bar per
/// stage, a spinner when the stage's length is unknown.
pub struct Bars {
    quiet: bool,
    current: Mutex<Option<ProgressBar>>,
}

impl Bars {
    /// No bar yet; [`Progress::begin`] starts one.
    pub fn new(quiet: bool) -> Self {
        Self {
            quiet,
            current: Mutex::new(None),
        }
    }

    /// Bars with the stage `stage` begun, of `total` units if known.
    pub fn begun(stage: &str, total: Option<u64>, quiet: bool) -> Self {
        let bars = Self::new(quiet);
        bars.begin(stage, total);
        bars
    }

    /// Sets the message shown after the current bar.
    pub fn message(&self, message: &str) {
        if let Some(b) = self.current.lock().expect("not poisoned").as_ref() {
            b.set_message(message.to_string());
        }
    }
}

impl Progress for Bars {
    fn begin(&self, stage: &str, total: Option<u64>) {
        let target = if self.quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        let bar = ProgressBar::with_draw_target(total, target);
        let style = match total {
            Some(_) => ProgressStyle::with_template(
                "{prefix:>12} [{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
            None => ProgressStyle::with_template("{prefix:>12} {spinner} {elapsed_precise} {msg}")
                .expect("valid template"),
        };
        bar.set_style(style);
        bar.set_prefix(stage.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        *self.current.lock().expect("not poisoned") = Some(bar);
    }

    fn advance(&self) {
        if let Some(b) = self.current.lock().expect("not poisoned").as_ref() {
            b.inc(1);
        }
    }

    fn end(&self, message: &str) {
        if let Some(b) = self.current.lock().expect("not poisoned").take() {
            b.finish_with_message(message.to_string());
        }
    }
}
