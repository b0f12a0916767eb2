"""simulate, identify, workspace, export_mjcf and tune: what the matching commands write."""

import csv
import json
import math
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import parakin
from conftest import ROOT, SPECS

REFERENCE = ROOT / "model" / "specs" / "three_platform.toml"


@pytest.mark.parametrize(
    "scenario, strategy",
    [("mismatch", "synchronous_coordination"), ("faults", "active_internal_force")],
)
def test_simulate_is_simulate_json_with_series(cli, tmp_path, scenario, strategy):
    m = parakin.Mechanism.reference()
    out = m.simulate(scenario, strategy)
    cli("simulate", "--scenario", scenario, "--strategy", strategy, "--out", tmp_path)
    expected = json.loads((tmp_path / "simulate.json").read_text())
    summary = {k: out[k] for k in expected}
    assert _plain(summary) == expected
    assert list(out["strategies"]) == [strategy]
    series = out["series"][strategy]
    assert ("faults" in out["strategies"][strategy]) == (scenario == "faults")
    rows = np.loadtxt(tmp_path / f"{scenario}_{strategy}.csv", delimiter=",", skiprows=1)
    a = m.n_actuators
    np.testing.assert_array_equal(series["t"], rows[:, 0])
    np.testing.assert_array_equal(series["desired"], rows[:, 1 : 1 + a])
    np.testing.assert_array_equal(series["error"], rows[:, 1 + a :])
    assert series["desired"].shape == (len(series["t"]), a)
    assert out["trajectory"] == "the swing" and out["force_drives"] == [5, 6]


def test_simulate_several_strategies_and_all():
    m = parakin.Mechanism.reference()
    two = m.simulate("nominal", ["force_position_hybrid", "active_internal_force"], noise=False)
    assert set(two["strategies"]) == {"force_position_hybrid", "active_internal_force"}
    assert set(two["series"]) == set(two["strategies"])
    with pytest.raises(ValueError, match="unknown strategy `bogus`"):
        m.simulate(strategies="bogus")
    with pytest.raises(ValueError, match="unknown scenario"):
        m.simulate("stormy")
    with pytest.raises(ValueError, match="unknown integrator `euler`"):
        m.simulate(integrator="euler")
    with pytest.raises(ValueError, match="substeps"):
        m.simulate(integrator="rk4", substeps=0)


def test_simulate_with_the_reference_integrator():
    m = parakin.Mechanism.reference()
    run = lambda **plant: m.simulate("nominal", "force_position_hybrid", noise=False, **plant)
    default, reference = run(), run(integrator="rk4", substeps=10)
    a = default["strategies"]["force_position_hybrid"]
    b = reference["strategies"]["force_position_hybrid"]
    # The multirate default within the accuracy contract of the reference (0.5 %), and
    # not the same run.
    for figure in ["internal_force_error_peak", "drive_error_peak", "drive_error_rms"]:
        assert abs(a[figure] - b[figure]) <= 0.005 * abs(b[figure]), figure
    assert a != b


def test_simulate_along_a_trajectory_file():
    m = parakin.Mechanism.reference()
    path = ROOT / "model" / "trajectories" / "three_platform_lift.toml"
    out = m.simulate("nominal", "force_position_hybrid", trajectory=path, noise=False)
    assert out["trajectory"] == f"trajectory {path}"
    assert out["series"]["force_position_hybrid"]["t"][-1] <= out["duration"] + 1e-9


def test_a_bad_trajectory_file_is_a_located_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[trajectory]\nwhat = 1\n")
    with pytest.raises(parakin.SpecError) as caught:
        parakin.Mechanism.reference().simulate(trajectory=bad)
    assert caught.value.path == str(bad)


def test_simulate_with_a_payload_and_the_papers_gains(cli, tmp_path):
    m = parakin.Mechanism.reference()
    args = ["--scenario", "mismatch", "--strategy", "active_internal_force", "--no-noise"]
    out = m.simulate("mismatch", "active_internal_force", payload=0.5, gains="paper", noise=False)
    cli("simulate", *args, "--payload", 0.5, "--gains", "paper", "--out", tmp_path)
    expected = json.loads((tmp_path / "simulate.json").read_text())
    assert _plain({k: out[k] for k in expected}) == expected
    assert out["payload_kg"] == 0.5 and not out["specialised"] and out["diverged"] == []
    run = out["strategies"]["active_internal_force"]
    assert run["tracking_error_peak"].shape == run["tracking_error_rms"].shape == (m.dof,)
    assert np.all(run["tracking_error_rms"] <= run["tracking_error_peak"])
    with pytest.raises(ValueError, match="--payload is the mismatch scenario's payload"):
        m.simulate("nominal", payload=1.0)
    with pytest.raises(ValueError, match="unknown gains `tuned`"):
        m.simulate(gains="tuned")


def test_identify_is_identification_json(cli, tmp_path):
    m = parakin.Mechanism.reference()
    out = m.identify("mismatch", payload=1.0)
    cli("identify", "--scenario", "mismatch", "--payload", 1.0, "--out", tmp_path)
    expected = json.loads((tmp_path / "identification.json").read_text())
    timing = {"identification_seconds", "design_seconds"}
    assert set(out) == set(expected) | {"validation_forces", "specialised"}
    assert not out["specialised"]
    for key in set(expected) - timing:
        want, got = expected[key], out[key]
        if isinstance(want, list) and want and isinstance(want[0], (int, float)):
            np.testing.assert_array_equal(got, want, err_msg=key)
        else:
            assert _plain(got) == want, key
    forces = out["validation_forces"]
    assert forces["measured"].shape == forces["identified"].shape == (len(forces["drives"]), len(forces["t"]))
    with pytest.raises(ValueError, match="unknown scenario"):
        m.identify("faults")


def _csv_value(cell: str) -> float:
    return math.nan if cell == "" else float(cell)


def test_workspace_is_workspace_csv(cli, tmp_path):
    spec = next(p for p in SPECS if p.stem == "planar_3rpr")
    m = parakin.Mechanism.from_spec(spec)
    out = m.workspace(grid=9, payload=1.0, pair=("x", "phi"))
    cli("workspace", "--spec", spec, "--grid", 9, "--payload", 1.0, "--pair", "x,phi", "--out", tmp_path)
    with open(tmp_path / "workspace.csv") as f:
        rows = list(csv.DictReader(f))
    assert out["coordinates"] == m.coordinates and out["grid"] == 9 and out["body"] == "platform"
    (s,) = out["slices"]
    assert (s["first"], s["second"]) == ("x", "phi")
    assert s["reachable"].shape == (9, 9) and s["reachable"].dtype == bool
    assert len(rows) == 81
    for i, row in enumerate(rows):
        iy, ix = divmod(i, 9)
        assert float(row["first_value"]) == s["x"][ix] and float(row["second_value"]) == s["y"][iy]
        assert (row["reachable"] == "true") == s["reachable"][iy, ix]
        assert row["why_not"] == ";".join(s["why_not"][i])
        for key in ["sigma_min_J_nr", "condition_J_nr", "sigma_min_J_r", "condition_J_r",
                    "max_force", "max_force_actuator", "force_utilisation"]:
            want, got = _csv_value(row[key]), s[key][iy, ix]
            assert (math.isnan(want) and math.isnan(got)) or want == got, (i, key)
    assert 0 < s["summary"]["reachable_fraction"] <= 1
    assert out["warnings"] == [] and out["unreachable"] is None


def test_workspace_warns_of_a_payload_over_the_limits(cli, tmp_path):
    spec = next(p for p in SPECS if p.stem == "planar_3rpr")
    m = parakin.Mechanism.from_spec(spec)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = m.workspace(grid=5, payload=1e4, pair="x,phi")
    said = [str(w.message) for w in caught if w.category is RuntimeWarning]
    assert out["warnings"] and "holding still at home" in out["warnings"][0]
    assert said == [f"planar_3rpr: {w}" for w in out["warnings"]] + [f"planar_3rpr: {out['unreachable']}"]
    assert out["unreachable"].startswith("no reachable point in slice x × phi")
    assert not out["slices"][0]["reachable"].any()
    done = subprocess.run(
        [cli.path, "workspace", "--spec", spec, "--grid", "5", "--payload", "1e4",
         "--pair", "x,phi", "--out", tmp_path],
        capture_output=True, text=True,
    )
    assert done.returncode == 2 and out["unreachable"] in done.stderr
    for warning in out["warnings"]:
        assert warning in done.stderr


def test_workspace_default_pairs_and_errors():
    m = parakin.Mechanism.reference()
    out = m.workspace(grid=5)
    assert len(out["slices"]) == 10  # every pair of 5 coordinates
    with pytest.raises(ValueError, match="--grid"):
        m.workspace(grid=1)
    with pytest.raises(ValueError, match="no body `wing`"):
        m.workspace(grid=5, body="wing")
    with pytest.raises(ValueError, match="payload"):
        m.workspace(grid=5, payload=-1)


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_export_mjcf_is_the_commands(spec, cli):
    m = parakin.Mechanism.from_spec(spec)
    assert m.export_mjcf() == cli("export", "mjcf", "--spec", spec)
    assert m.export_mjcf(1e-3) == cli("export", "mjcf", "--spec", spec, "--timestep", "0.001")


def _plain(x):
    """ndarrays as lists, for comparing with JSON."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_plain(v) for v in x]
    return x


def test_tune_is_the_commands(cli_json):
    m = parakin.Mechanism.reference()
    assert _plain(m.tune()) == cli_json("tune")
    assert _plain(m.tune(period=2e-3, delay=1.0)) == cli_json("tune", "--period", "0.002", "--delay", "1")
    with pytest.raises(ValueError, match="--period"):
        m.tune(period=0)
    # A copy that is not built in: the same report, from its kernels specialised at run time.
    edited = parakin.Mechanism.from_text(m.text + "\n#\n")
    assert not edited.compiled
    assert _plain(edited.tune()) == _plain(m.tune())
