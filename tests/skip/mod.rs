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

/// The Khronos glTF validator (tests/npm/validate.mjs over npm
/// `gltf-validator`), if node and tests/npm/node_modules are here; else
/// `test` is reported skipped ([`skipped`]) and `None` returned.
pub fn gltf_validator(test: &str) -> Option<std::path::PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let node = std::process::Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let why = match (
        node,
        root.join("tests/npm/node_modules/gltf-validator").exists(),
    ) {
        (true, true) => return Some(root.join("tests/npm/validate.mjs")),
        (true, false) => {
            "tests/npm/node_modules/gltf-validator is missing (cd tests/npm && npm ci)"
        }
        (false, _) => "node is not installed",
    };
    skipped(test, why);
    None
}

/// The validator's report on `path`, asserted to hold no error and no
/// warning.
pub fn assert_valid_gltf(validator: &std::path::Path, path: &std::path::Path) {
    let out = std::process::Command::new("node")
        .arg(validator)
        .arg(path)
        .output()
        .expect("node runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let name = path.display();
    eprintln!("{name}: {text}{}", String::from_utf8_lossy(&out.stderr));
    let counts = text.lines().next().unwrap_or_default();
    assert!(
        counts.starts_with("numErrors=0 numWarnings=0 "),
        "{name}: {text}"
    );
    assert!(out.status.success(), "{name}: {text}");
}
