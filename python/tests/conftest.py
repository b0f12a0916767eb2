"""Shared fixtures: the repository, its specs, and the `parakin` command line whose output
the bindings must reproduce.

The command line is `$PARAKIN_BIN`, else `target/release/parakin` of this repository
(`.ci/run` builds it before pytest), else `parakin` on PATH. Without one, the tests that
compare against it skip — unless `PARAKIN_CLI=require` (as in CI), where they fail.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SPECS = sorted((ROOT / "model" / "specs").glob("*.toml"))


def _find_cli() -> str | None:
    explicit = os.environ.get("PARAKIN_BIN")
    if explicit:
        return explicit
    built = ROOT / "target" / "release" / "parakin"
    if built.is_file() and os.access(built, os.X_OK):
        return str(built)
    return shutil.which("parakin")


@pytest.fixture(scope="session")
def cli():
    """Runs the `parakin` command line: cli(*args, cwd=None) -> stdout."""
    path = _find_cli()
    if path is None:
        message = (
            "no `parakin` command line to compare against: build it with "
            "`cargo build --release -p parakin` (target/release/parakin) or set PARAKIN_BIN"
        )
        if os.environ.get("PARAKIN_CLI") == "require":
            pytest.fail(message)
        pytest.skip(message)

    def run(*args: str, cwd: Path | None = None) -> str:
        done = subprocess.run(
            [path, *map(str, args)], cwd=cwd or ROOT, capture_output=True, text=True
        )
        if done.returncode != 0:
            raise AssertionError(f"parakin {' '.join(map(str, args))} failed: {done.stderr}")
        return done.stdout

    run.path = path
    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """cli_json(*args) -> the JSON the command printed."""
    return lambda *args: json.loads(cli(*args))


def assert_close(actual, expected, what: str = "", tol: float = 1e-12) -> None:
    """|actual − expected| ≤ tol·max(1, |expected|) everywhere, shapes equal."""
    a = np.asarray(actual, dtype=np.float64)
    e = np.asarray(expected, dtype=np.float64)
    assert a.shape == e.shape, f"{what}: shape {a.shape} against {e.shape}"
    bound = tol * np.maximum(1.0, np.abs(e))
    err = np.abs(a - e)
    assert np.all(err <= bound), f"{what}: largest difference {err.max()} (tolerance {tol})"


def vector_arg(values) -> str:
    """A vector for the command line: comma-separated, exact (repr of float)."""
    return ",".join(repr(float(x)) for x in values)
