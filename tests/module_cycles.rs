//! No import circles between the crate's modules (issue 18): runs
//! `scripts/module_cycles.py`, which prints every strongly connected
//! component of the module graph and fails if there is one.

#[path = "skip/mod.rs"]
mod skip;

use std::path::Path;
use std::process::Command;

#[test]
fn no_module_imports_itself_through_others() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = match Command::new("python3")
        .arg(root.join("scripts/module_cycles.py"))
        .arg(root.join("src"))
        .output()
    {
        Ok(out) => out,
        Err(e) => {
            skip::skipped(
                "no_module_imports_itself_through_others",
                &format!("python3 cannot be run ({e})"),
            );
            return;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "module_cycles.py failed:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
