"""Work shipped to other processes by test_parallel (a module of its own, so that a
spawned worker can import it)."""

import numpy as np

import parakin


def dexterity(m: parakin.Mechanism, seed: int) -> tuple[str, bool, float]:
    """The mean inverse condition number of J_r at seeded states near home."""
    q = m.home + 0.02 * np.random.default_rng(seed).standard_normal((200, m.dof))
    s = np.linalg.svd(m.jacobian(q), compute_uv=False)
    return m.name, m.compiled, float(np.mean(s[:, -1] / s[:, 0]))
