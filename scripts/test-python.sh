#!/usr/bin/env bash
# The Python module's tests (python/tests), as scripts/test.sh runs them
# after the Rust suite: a fresh virtual environment (target/python-venv),
# the module installed into it by the README's `pip install .` (with the
# test extras: pytest, dask[distributed], OpenEXR), then pytest against
# the CLI binary that `cargo test --release` built.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/python-venv
rm -rf "$venv"
python3 -m venv "$venv"
echo "scripts/test-python.sh: pip install .[test] into $venv" >&2
"$venv/bin/pip" install --quiet --disable-pip-version-check ".[test]"
cargo build --release --bin twopass
TWOPASS_BIN="$PWD/target/release/twopass" exec "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests "$@"
