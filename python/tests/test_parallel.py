"""Pickling, and sweeps over processes (ProcessPoolExecutor) and threads."""

import concurrent.futures as futures
import multiprocessing
import pickle

import numpy as np
import pytest

import parakin
from conftest import ROOT, SPECS
from sweep_worker import dexterity


def test_pickle_round_trip():
    for m in [
        parakin.Mechanism.reference(),
        parakin.Mechanism.from_spec(SPECS[0]),
        parakin.Mechanism.from_text(SPECS[1].read_text() + "\n#\n", "edited.toml"),
    ]:
        back = pickle.loads(pickle.dumps(m))
        assert back == m and back is not m
        assert (back.name, back.path, back.compiled, back.text) == (m.name, m.path, m.compiled, m.text)
        np.testing.assert_array_equal(back.evaluate(m.home)["f_r"], m.evaluate(m.home)["f_r"])


def test_errors_pickle():
    with pytest.raises(parakin.SpecError) as caught:
        parakin.Mechanism.from_text("[mechanism]\nname = 1\n", "x.toml")
    back = pickle.loads(pickle.dumps(caught.value))
    assert str(back) == str(caught.value) and back.line == caught.value.line
    assert back.diagnostics == caught.value.diagnostics


def test_sweep_on_a_process_pool():
    mechanisms = [parakin.Mechanism.from_spec(p) for p in SPECS]
    mechanisms.append(parakin.Mechanism.from_text(SPECS[0].read_text() + "\n#\n"))
    serial = [dexterity(m, i) for i, m in enumerate(mechanisms)]
    context = multiprocessing.get_context("spawn")
    with futures.ProcessPoolExecutor(max_workers=2, mp_context=context) as pool:
        parallel = list(pool.map(dexterity, mechanisms, range(len(mechanisms))))
    assert parallel == serial
    assert [c for _, c, _ in parallel] == [True] * len(SPECS) + [False]


def test_threads_share_a_mechanism():
    m = parakin.Mechanism.reference()
    q = m.home + 0.01 * np.random.default_rng(5).standard_normal((4000, m.dof))
    expected = m.evaluate(q)["f_r"]
    with futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda _: m.evaluate(q)["f_r"], range(4)))
    for r in results:
        np.testing.assert_array_equal(r, expected)


def test_thread_count_does_not_change_results():
    m = parakin.Mechanism.reference()
    q = m.home + 0.01 * np.random.default_rng(9).standard_normal((3000, m.dof))
    try:
        parakin.set_threads(1)
        assert parakin.get_threads() == 1
        one = m.evaluate(q)
        parakin.set_threads(3)
        assert parakin.get_threads() == 3
        three = m.evaluate(q)
    finally:
        parakin.set_threads(None)
    assert parakin.get_threads() >= 1
    for key in one:
        np.testing.assert_array_equal(one[key], three[key])
    with pytest.raises(ValueError, match="at least 1"):
        parakin.set_threads(0)
