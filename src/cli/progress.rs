use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// An indicatif bar on stderr (hidden with `--quiet`) that the library reports into.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar labelled `stage`; hidden when `quiet`.
    pub fn new(stage: &str, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(0),
            if quiet {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>12} [{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(stage.to_string());
        Self(bar)
    }

    /// A spinner for work of unknown length, labelled `stage`.
    pub fn spinner(stage: &str, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            None,
            if quiet {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{prefix:>12} {spinner} {elapsed_precise} {msg}")
                .expect("valid template"),
        );
        bar.set_prefix(stage.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(100));
        Self(bar)
    }

    /// Sets the message shown after the bar.
    pub fn message(&self, message: &str) {
        self.0.set_message(message.to_string());
    }

    /// Finishes the bar, leaving a line with `message`.
    pub fn finish(&self, message: &str) {
        self.0.finish_with_message(message.to_string());
    }
}

impl imitate::learn::Progress for Bar {
    fn start(&self, total: u64) {
        self.0.set_length(total);
        self.0.set_position(0);
    }
    fn advance(&self) {
        self.0.inc(1);
    }
}
