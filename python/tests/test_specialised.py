"""simulate, identify and tune on a spec that is not built in: its kernels specialised at run time,
as the command line does (`parakin::jit`), into the cache of ``$PARAKIN_CACHE_DIR`` (else
the user's cache). The first run of a spec text builds its library with cargo (minutes
from an empty cache); ``.ci/run`` points the cache at the Rust tests' one, which holds this
spec text already (``tools/cli/tests/cli_jit.rs``'s copy of the planar 3-RPR).

The spec is a copy of a built-in one with a comment added: not built in (the hash of the
text differs), the same mechanism, so its figures must be the built-in kernels'.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import parakin
from conftest import ROOT

PLANAR = ROOT / "model" / "specs" / "planar_3rpr.toml"
# The text of cli_jit.rs's `variant(dir, "copy", …)`.
COPY = PLANAR.read_text() + "\n# copy: a copy\n"


def assert_close(a, b, at, skip=()):
    """Every number of ``a`` within 1e-9 (relative, absolute below 1) of ``b``'s, the rest
    equal; keys in ``skip`` ignored."""
    if isinstance(b, dict):
        assert set(a) == set(b), at
        for key in b:
            if key not in skip:
                assert_close(a[key], b[key], f"{at}.{key}", skip)
    elif isinstance(b, np.ndarray) or isinstance(a, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape, at
        if a.dtype.kind == "f":
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, err_msg=at)
        else:
            np.testing.assert_array_equal(a, b, err_msg=at)
    elif isinstance(b, list):
        assert len(a) == len(b), at
        for i, (x, y) in enumerate(zip(a, b)):
            assert_close(x, y, f"{at}[{i}]", skip)
    elif isinstance(b, float) and not isinstance(b, bool):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9) or (math.isnan(a) and math.isnan(b)), at
    else:
        assert a == b, at


@pytest.fixture(scope="module")
def copy():
    m = parakin.Mechanism.from_text(COPY, "copy.toml")
    assert not m.compiled
    path = m.specialise()  # built here once, or loaded from the cache
    assert path is not None and os.path.isfile(path)
    assert parakin.Mechanism.from_spec(PLANAR).specialise() is None
    return m


def test_simulate_on_a_new_spec_is_the_built_in_kernels(copy):
    builtin = parakin.Mechanism.from_spec(PLANAR)
    args = dict(scenario="mismatch", strategies="synchronous_coordination")
    specialised = copy.simulate(**args)
    compiled = builtin.simulate(**args)
    assert specialised["specialised"] and not compiled["specialised"]
    assert_close(specialised, compiled, "simulate", skip=("specialised",))
    assert specialised["series"]["synchronous_coordination"]["error"].shape[1] == copy.n_actuators


def test_simulate_on_a_new_spec_is_the_commands(copy, cli, tmp_path):
    spec = tmp_path / "copy.toml"
    spec.write_text(COPY)
    out = copy.simulate("faults", "active_internal_force")
    cli("simulate", "--spec", spec, "--scenario", "faults", "--strategy", "active_internal_force",
        "--out", tmp_path)
    expected = json.loads((tmp_path / "simulate.json").read_text())
    assert_close({k: out[k] for k in expected}, expected, "simulate.json")


def test_identify_on_a_new_spec_is_the_built_in_kernels(copy):
    builtin = parakin.Mechanism.from_spec(PLANAR)
    specialised = copy.identify("mismatch")
    compiled = builtin.identify("mismatch")
    assert specialised["specialised"] and not compiled["specialised"]
    assert_close(
        specialised,
        compiled,
        "identify",
        skip=("specialised", "identification_seconds", "design_seconds"),
    )


def test_without_a_toolchain_the_error_says_what_is_missing(tmp_path):
    """A fresh cache and no cargo: NotCompiledError naming the toolchain (in a process of
    its own, since $CARGO is read when the spec is specialised)."""
    script = (
        "import parakin, sys\n"
        "m = parakin.Mechanism.from_text(sys.argv[1], 'mine.toml')\n"
        "try:\n"
        "    m.simulate(strategies='force_position_hybrid')\n"
        "except parakin.NotCompiledError as e:\n"
        "    print('NotCompiledError:', e)\n"
        "    print('compiled:', e.compiled)\n"
    )
    env = dict(os.environ, PARAKIN_CACHE_DIR=str(tmp_path / "cache"), CARGO=str(tmp_path / "no-cargo"))
    done = subprocess.run(
        [sys.executable, "-c", script, COPY], capture_output=True, text=True, env=env
    )
    assert done.returncode == 0, done.stderr
    assert "NotCompiledError: mechanism `planar_3rpr` is not built into this parakin" in done.stdout
    assert "needs a Rust toolchain" in done.stdout and "no-cargo" in done.stdout
    assert "planar_3rpr" in done.stdout.split("compiled:")[1]


def test_tune_on_a_new_spec_is_the_built_in_ones(copy):
    built_in = parakin.Mechanism.from_spec(PLANAR)
    for period, delay in [(1e-3, 0.0), (5e-4, 1.0)]:
        assert_close(copy.tune(period, delay), built_in.tune(period, delay), f"tune({period}, {delay})")