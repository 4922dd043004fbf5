//! Progress of long work, reported by the library and shown by the CLI (indicatif bars); `()`
//! reports nothing. The one progress trait of the crate: every stage and every parallel loop
//! that takes over a second reports through it.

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
