"""Shared fixtures of the Python module's tests: the repository, the CLI
binary (built by `cargo test --release` before pytest runs, as
scripts/test.sh does) and a solved Cornell box."""

import os
import pathlib
import subprocess

import pytest

import twopass

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORNELL = ROOT / "examples" / "cornell-box" / "scene.toml"


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    exe = pathlib.Path(os.environ.get("TWOPASS_BIN", ROOT / "target" / "release" / "twopass"))
    if not exe.is_file():
        subprocess.run(["cargo", "build", "--release", "--bin", "twopass"], cwd=ROOT, check=True)
    return exe


@pytest.fixture(scope="session")
def cornell() -> twopass.Solution:
    return twopass.load(CORNELL).solve(quiet=True)


@pytest.fixture(scope="session")
def cornell_tpsol(cornell, tmp_path_factory) -> pathlib.Path:
    path = tmp_path_factory.mktemp("solutions") / "cornell.tpsol"
    cornell.save(path)
    return path
