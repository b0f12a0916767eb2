"""parakin from Python in a minute: load a mechanism, evaluate its kernels at one state and
at a batch of states, invert the actuator coordinates, and simulate the closed loop.

    python3 examples/python/quickstart.py
"""

import numpy as np

import parakin

# The paper's robot; Mechanism.from_spec("my_robot.toml") loads any spec.
m = parakin.Mechanism.reference()
print(m)
print("coordinates:", m.coordinates, "home:", m.home)

# Everything `parakin eval` reports, at a state (q, q̇, q̈); omitted rates are zero.
out = m.evaluate(m.home, qd=[0.1, 0, 0, 0, 0], qdd=[0, 0, 0, 0, 0.5])
print("actuator coordinates L:", out["actuators"])
print("J_r:", out["J_r"].shape, " M:", out["M"].shape)
print("minimum-norm forces f_r:", np.round(out["f_r"], 3))
print("K_sync:", out["Ksync"].shape)

# A batch: 10 000 states near home, on every core.
rng = np.random.default_rng(0)
q = m.home + 0.02 * rng.standard_normal((10_000, m.dof))
J = m.jacobian(q)
sigma = np.linalg.svd(J, compute_uv=False)
print(f"J_r over 10 000 states: condition number {np.median(sigma[:, 0] / sigma[:, -1]):.2f} (median)")

# Forward kinematics: q from the coordinates of all seven actuators.
target = m.home + np.array([0.01, -0.02, 0.005, 0.01, 0.02])
fk = m.fk(m.actuators(target))
print("fk:", fk["q"], "converged" if fk["converged"] else "not converged", f"in {fk['iterations']} iterations")
assert np.allclose(fk["q"], target, atol=1e-9)

# The closed loop under one strategy over the swing (simulate.json's structure, plus series).
sim = m.simulate("nominal", "synchronous_coordination", noise=False)
metrics = sim["strategies"]["synchronous_coordination"]
print("internal force error peak:", round(metrics["internal_force_error_peak"], 4), "N")
print("tracking error peak per coordinate:", dict(zip(m.coordinates, np.round(metrics["tracking_error_peak"], 6))))
print("samples recorded:", sim["series"]["synchronous_coordination"]["t"].shape[0])
