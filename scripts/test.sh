#!/usr/bin/env bash
# The README's test command. Installs what the tests need from the
# project's own files, then runs the suite:
#   - Debian's chromium and chromium-driver, for the walkthrough viewer's
#     test in a real browser (software WebGL through SwiftShader);
#   - the npm packages of tests/npm (the Khronos glTF validator, three.js), from its
#     package-lock.json.
# It then requires those tests to run (TWOPASS_REQUIRE_TOOLS=1): without this
# script, `cargo test --release` skips them with a message instead. Last,
# scripts/test-python.sh installs the Python module into a fresh virtual
# environment and runs its pytest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    echo "scripts/test.sh: installing Debian's chromium and chromium-driver" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium chromium-driver >/dev/null
fi
echo "scripts/test.sh: installing tests/npm (npm ci)" >&2
(cd tests/npm && npm ci --no-audit --no-fund --loglevel=error)
export TWOPASS_REQUIRE_TOOLS=1
cargo test --release "$@"
# The Python module (python/): its own suite, in a fresh virtual
# environment. Only for the whole run: arguments select Rust tests.
if [ $# -eq 0 ]; then
    scripts/test-python.sh
fi
