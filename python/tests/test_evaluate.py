"""evaluate, actuators, jacobian and mass_matrix: equal to `parakin eval` on every spec,
batches equal to single calls, and the errors of bad input and singular poses."""

import math
from pathlib import Path

import numpy as np
import pytest

import parakin
from conftest import SPECS, assert_close, vector_arg

KEYS = ["q", "qd", "qdd", "actuators", "J_r", "M", "c", "G", "tau_req", "f_nr", "f_r", "Kc", "Ksync"]


def states(m: parakin.Mechanism, k: int, seed: int = 7):
    """k seeded states near home, inside the coordinate ranges' middle."""
    rng = np.random.default_rng(seed)
    q = m.home + 0.02 * rng.standard_normal((k, m.dof))
    qd = 0.3 * rng.standard_normal((k, m.dof))
    qdd = 0.5 * rng.standard_normal((k, m.dof))
    return q, qd, qdd


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_equal_to_parakin_eval(spec: Path, cli_json):
    m = parakin.Mechanism.from_spec(spec)
    q, qd, qdd = states(m, 1)
    for args, (qi, qdi, qddi) in [
        ((), (m.home, None, None)),
        (
            ("--q", vector_arg(q[0]), "--qd", vector_arg(qd[0]), "--qdd", vector_arg(qdd[0])),
            (q[0], qd[0], qdd[0]),
        ),
    ]:
        expected = cli_json("eval", "--spec", spec, *args)
        actual = m.evaluate(qi, qdi, qddi)
        assert list(actual) == KEYS and set(expected) == set(KEYS) | {"names", "warnings"}
        assert m.names == expected["names"]
        for key in KEYS:
            value = actual[key]
            assert isinstance(value, np.ndarray) and value.dtype == np.float64, key
            want = np.asarray(expected[key], dtype=np.float64)
            if want.size == 0:
                assert value.size == 0, key
                continue
            assert_close(value, want, f"{spec.stem} {key}")


def test_interpreted_equals_compiled():
    for spec in SPECS:
        compiled = parakin.Mechanism.from_spec(spec)
        interpreted = parakin.Mechanism.from_text(spec.read_text() + "\n# edited\n", str(spec))
        assert compiled.compiled and not interpreted.compiled
        q, qd, qdd = states(compiled, 3)
        a, b = compiled.evaluate(q, qd, qdd), interpreted.evaluate(q, qd, qdd)
        for key in KEYS:
            assert_close(b[key], a[key], f"{spec.stem} {key}", tol=1e-11)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "interpreted"])
def test_batch_equals_single_calls(compiled):
    text = parakin.Mechanism.reference().text
    m = parakin.Mechanism.from_text(text if compiled else text + "\n#\n")
    assert m.compiled == compiled
    k = 1500 if compiled else 40  # several chunks, on several threads, when compiled
    q, qd, qdd = states(m, k)
    batch = m.evaluate(q, qd, qdd)
    n, a, r = m.dof, m.n_actuators, m.n_redundant
    shapes = {
        "q": (n,), "qd": (n,), "qdd": (n,), "actuators": (a,), "J_r": (a, n), "M": (n, n),
        "c": (n,), "G": (n,), "tau_req": (n,), "f_nr": (n,), "f_r": (a,), "Kc": (n, r),
        "Ksync": (r, n),
    }
    for key, shape in shapes.items():
        assert batch[key].shape == (k, *shape), key
    for i in [0, 1, k // 2, k - 1]:
        one = m.evaluate(q[i], qd[i], qdd[i])
        for key in KEYS:
            np.testing.assert_array_equal(batch[key][i], one[key], err_msg=key)
    np.testing.assert_array_equal(m.actuators(q), batch["actuators"])
    np.testing.assert_array_equal(m.jacobian(q), batch["J_r"])
    np.testing.assert_array_equal(m.mass_matrix(q), batch["M"])
    np.testing.assert_array_equal(m.jacobian(q[3]), batch["J_r"][3])
    np.testing.assert_array_equal(m.actuators(q[3]), batch["actuators"][3])
    np.testing.assert_array_equal(m.mass_matrix(q[3]), batch["M"][3])


def test_omitted_rates_are_zero():
    m = parakin.Mechanism.reference()
    q, _, _ = states(m, 4)
    a = m.evaluate(q)
    b = m.evaluate(q, np.zeros_like(q), np.zeros_like(q))
    for key in KEYS:
        np.testing.assert_array_equal(a[key], b[key])
    assert not a["qd"].any() and not a["qdd"].any()
    # τ_req = M·q̈ + c + G
    _, qd, qdd = states(m, 4, seed=3)
    e = m.evaluate(q, qd, qdd)
    assert_close(e["tau_req"], np.einsum("kij,kj->ki", e["M"], qdd) + e["c"] + e["G"], "tau", 1e-10)
    # J_rᵀ·f_r = τ_req, the distribution's defining equation
    assert_close(np.einsum("kai,ka->ki", e["J_r"], e["f_r"]), e["tau_req"], "J_r^T f_r", 1e-9)


def test_empty_batch():
    m = parakin.Mechanism.reference()
    out = m.evaluate(np.zeros((0, m.dof)))
    assert out["J_r"].shape == (0, 7, 5)
    assert m.jacobian(np.zeros((0, m.dof))).shape == (0, 7, 5)


def test_lists_and_integer_arrays_are_accepted():
    m = parakin.Mechanism.reference()
    np.testing.assert_array_equal(m.jacobian([0, 0, 0.3, 0, 0]), m.jacobian(m.home))
    q = np.asfortranarray(np.tile(m.home, (3, 1)))
    np.testing.assert_array_equal(m.jacobian(q)[2], m.jacobian(m.home))


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.evaluate(np.zeros(4)),
        lambda m: m.evaluate(np.zeros((3, 6))),
        lambda m: m.evaluate(np.zeros((2, 2, 5))),
        lambda m: m.evaluate(np.zeros(5), qd=np.zeros(4)),
        lambda m: m.evaluate(np.zeros((3, 5)), qd=np.zeros((2, 5))),
        lambda m: m.evaluate(np.zeros((3, 5)), qdd=np.zeros(5)),
        lambda m: m.jacobian(np.zeros(7)),
        lambda m: m.actuators("beta"),
        lambda m: m.mass_matrix(np.zeros((1, 1))),
    ],
)
def test_wrong_shapes_say_what_is_expected(call):
    m = parakin.Mechanism.reference()
    with pytest.raises(ValueError, match=r"shape \(5,\)|shape of q, \(\d, 5\)|must be numbers"):
        call(m)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_refused(bad):
    m = parakin.Mechanism.reference()
    q = np.tile(m.home, (4, 1))
    q[2, 3] = bad
    with pytest.raises(ValueError, match=r"q must be finite: .* state 2, index 3"):
        m.evaluate(q)
    with pytest.raises(ValueError, match="qdd must be finite"):
        m.evaluate(m.home, qdd=[0, 0, bad, 0, 0])
    with pytest.raises(ValueError, match="must be finite"):
        m.jacobian(q)


PLANAR = next(p for p in SPECS if p.stem == "planar_3rpr")
# The three position limbs of the planar 3-RPR meet in one point at φ = −π/3 (x = z = 0):
# J_nr is singular there.
SINGULAR = [0.0, 0.0, -math.pi / 3]


def test_a_singular_pose_raises_an_error_naming_it():
    m = parakin.Mechanism.from_spec(PLANAR)
    sigma = np.linalg.svd(m.jacobian(SINGULAR)[:3], compute_uv=False)
    assert sigma.min() < 1e-12 * sigma.max()  # the pose is singular
    with pytest.raises(parakin.SingularPoseError, match="singular pose at q = ") as caught:
        m.evaluate(SINGULAR)
    assert caught.value.index == 0 and caught.value.q == SINGULAR
    assert "J_nr" in str(caught.value)
    batch = np.array([m.home, m.home, SINGULAR, m.home])
    with pytest.raises(parakin.SingularPoseError, match="state 2 of the batch of 4") as caught:
        m.evaluate(batch)
    assert caught.value.index == 2
    # In a large batch split over threads, the lowest singular state is the one reported.
    big = np.tile(m.home, (3000, 1))
    big[2100] = SINGULAR
    big[2900] = SINGULAR
    with pytest.raises(parakin.SingularPoseError) as caught:
        m.evaluate(big)
    assert caught.value.index == 2100
    interpreted = parakin.Mechanism.from_text(PLANAR.read_text() + "\n#\n")
    with pytest.raises(parakin.SingularPoseError):
        interpreted.evaluate(SINGULAR)


def test_a_pose_out_of_reach_raises_not_nan():
    spec = next(p for p in SPECS if p.stem == "planar_4rrr")
    for m in [parakin.Mechanism.from_spec(spec), parakin.Mechanism.from_text(spec.read_text() + "#\n")]:
        far = m.home.copy()
        far[0] = 5.0  # metres away: no arm reaches
        for call in (m.evaluate, m.jacobian, m.actuators):
            with pytest.raises(parakin.PoseError, match="not finite at q = .*out of the mechanism's reach"):
                call(far)
