use imitate::progress::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::Mutex;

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
