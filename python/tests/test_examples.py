"""The scripts of examples/python run and write what they say."""

import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def run(script: str, *args) -> str:
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *map(str, args)],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )
    assert done.returncode == 0, f"{script} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def test_quickstart():
    out = run("quickstart.py")
    assert "three_platform" in out and "converged" in out and "internal force error peak" in out


def test_workspace_map(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("workspace_map.py", ROOT / "model" / "specs" / "planar_3rpr.toml", tmp_path)
    png = tmp_path / "planar_3rpr_x_z.png"
    assert png.is_file() and png.stat().st_size > 10_000
    assert "reachable" in out


def test_design_sweep(tmp_path):
    out = run("design_sweep.py", tmp_path)
    result = json.loads((tmp_path / "design_sweep.json").read_text())
    assert len(result["rp"]) == len(result["dexterity"]) == 9
    assert all(0 < d <= 1 for d in result["dexterity"])
    assert len(set(result["dexterity"])) == 9  # the radius changes the figure
    try:
        import dask  # noqa: F401
        assert result["dask"] and "identical" in out
    except ImportError:
        assert not result["dask"] and "skipped" in out
