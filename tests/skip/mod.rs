#![allow(dead_code)]
//! Tests that need a tool the machine may lack (node and the Khronos
//! validator, chromium, python3) report a skip here, visibly: libtest
//! captures what the `print!`/`eprint!` macros write (and shows it only for
//! failures), not what is written to the process's stderr handle, so this
//! line reaches the terminal under a plain `cargo test`, numbered so that
//! the skips of a run can be counted (`grep -c '^SKIPPED'`). With
//! `TWOPASS_REQUIRE_TOOLS=1` (`scripts/test.sh`) a missing tool fails the
//! test instead.

use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

static SKIPS: AtomicUsize = AtomicUsize::new(0);

/// Reports `test` skipped for `why`, or panics when tools are required.
pub fn skipped(test: &str, why: &str) {
    if std::env::var("TWOPASS_REQUIRE_TOOLS").is_ok_and(|v| v == "1") {
        panic!("{test}: TWOPASS_REQUIRE_TOOLS=1 but {why}");
    }
    let n = SKIPS.fetch_add(1, Ordering::Relaxed) + 1;
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED {test} (skip {n} of this test binary): {why}"
    );
}
