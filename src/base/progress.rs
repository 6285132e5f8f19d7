//! Progress reporting for long stages. The library reports through this
//! trait and never prints; the CLI supplies an indicatif bar.

/// A sink for progress of one stage at a time. Implementations must be cheap
/// to call from many threads.
pub trait Progress: Sync {
    /// A stage named `stage` begins, with `total` units of work.
    fn start(&self, stage: &str, total: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// The stage is over.
    fn finish(&self);
}

/// Reports nothing.
#[derive(Debug)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}
