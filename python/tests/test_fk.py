"""Forward kinematics: as `parakin fk`, and L(fk(L)) = L."""

import numpy as np
import pytest

import parakin
from conftest import SPECS, assert_close, vector_arg


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_fk_inverts_the_actuator_coordinates(spec, cli_json):
    m = parakin.Mechanism.from_spec(spec)
    rng = np.random.default_rng(11)
    q = m.home + 0.01 * rng.standard_normal(m.dof)
    measured = m.actuators(q)
    out = m.fk(measured)
    assert set(out) == {"q", "residual", "iterations", "converged"}
    assert out["converged"] is True
    assert isinstance(out["iterations"], int) and out["iterations"] >= 1
    assert out["q"].shape == (m.dof,)
    assert_close(m.actuators(out["q"]), measured, "L(fk(L))", 1e-9)
    assert_close(out["q"], q, "q", 1e-7)
    expected = cli_json("fk", "--spec", spec, "--actuators", vector_arg(measured))
    assert expected["converged"] and expected["iterations"] == out["iterations"]
    assert_close(out["q"], expected["q"], "q against parakin fk", 1e-10)


def test_fk_from_a_guess_and_its_errors():
    m = parakin.Mechanism.reference()
    measured = m.actuators(m.home)
    out = m.fk(measured, guess=m.home)
    assert out["iterations"] == 0 and out["residual"] == 0.0
    with pytest.raises(ValueError, match="did not converge in 1 iterations"):
        m.fk(m.actuators(m.home + 0.05), guess=m.home, max_iterations=1)
    with pytest.raises(ValueError, match=r"shape \(7,\)"):
        m.fk(measured[:5])
    with pytest.raises(ValueError, match=r"shape \(5,\)"):
        m.fk(measured, guess=[0, 0])
    with pytest.raises(ValueError, match="finite"):
        m.fk(np.full(7, np.nan))
    with pytest.raises(ValueError, match="max_iterations"):
        m.fk(measured, max_iterations=0)
