#!/usr/bin/env python3
"""CasADi baselines of the kernel cycle: graph (from `parakin bench --casadi-graph`) → CasADi
SX → C → shared libraries, compiled with gcc -O3 -march=native.

    parakin bench --casadi-graph target/casadi/graph.json
    python3 tools/bench-casadi/cycle.py target/casadi/graph.json target/casadi
    parakin bench --casadi target/casadi/lagrange.so --casadi target/casadi/graph.so [--json]

The set is L, J_r, J̇_r·q̇, M, c, G, τ_req, f_nr, f_r, K_c, K_sync of the reference robot.
Two functions are built:

* `lagrange.so` — a CasADi model as a CasADi user writes one: the spec's expressions for
  the actuator coordinates L(q), the kinetic energy T(q, q̇, π) and the potential energy
  V(q, π) (parakin's graph of those three, nothing derived), and everything else by
  CasADi's automatic differentiation: J_r = ∂L/∂q, J̇_r·q̇ = ∂(J_r·q̇)/∂q·q̇,
  M = ∂²T/∂q̇², c = ∂(∂T/∂q̇)/∂q·q̇ − ∂T/∂q, G = ∂V/∂q, τ = M·q̈ + c + G.
* `graph.so` — every kernel output taken node for node from parakin's graph (after its
  folding and CSE): both sides then evaluate the same expressions, and the comparison is
  of code generation and compiler alone (plus the distribution).

The distribution is written the way a CasADi user writes it, with CasADi's `solve` (for SX:
a symbolic QR factorisation) on the same formulas as parakin's:

    f_nr   = J_nr⁻ᵀ·τ_req                     solve(J_nrᵀ, τ_req)
    f_r    = J_r·(J_rᵀ·J_r)⁻¹·τ_req            J_r @ solve(J_rᵀ·J_r, τ_req)
    K_c    = J_nr⁻ᵀ·J_Rᵀ                       solve(J_nrᵀ, J_Rᵀ)
    K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We      solve(K_cᵀ·We·K_c + Wu, K_cᵀ·We)

CasADi does no singularity checks (parakin's distribution does: LU pivots, σ_min bounds),
so the baseline does less work than parakin for the distribution. `casadi.cse` runs on the
outputs before code generation. The rebuilt function is checked against parakin's values
at every benchmark state (relative 1e-9) before the C is written.
"""

import json
import os
import subprocess
import sys

import casadi as ca


def build(graph, derivation):
    n, a = graph["dof"], graph["actuators"]
    q, qd, qdd = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("qdd", n)
    p = ca.SX.sym("p", len(graph["parameters"]))
    inputs = {"q": q, "qd": qd, "qdd": qdd, "p": p}
    unary = {"neg": lambda x: -x, "sin": ca.sin, "cos": ca.cos, "sqrt": ca.sqrt}
    binary = {
        "add": lambda x, y: x + y,
        "sub": lambda x, y: x - y,
        "mul": lambda x, y: x * y,
        "div": lambda x, y: x / y,
        "atan2": ca.atan2,
    }
    value = {}
    for node in graph["nodes"]:
        i, op = node[0], node[1]
        if op == "const":
            value[i] = ca.SX(node[2])
        elif op in inputs:
            value[i] = inputs[op][node[2]]
        elif op in unary:
            value[i] = unary[op](value[node[2]])
        else:
            value[i] = binary[op](value[node[2]], value[node[3]])
    out = graph["outputs"]

    def matrix(name, rows, cols):
        ids = out[name]
        return ca.vertcat(*[ca.horzcat(*[value[ids[r * cols + c]] for c in range(cols)]) for r in range(rows)])

    L = matrix("coordinates", a, 1)
    if derivation == "graph":
        J = matrix("jacobian", a, n)
        Jdq = matrix("rate", a, 1)
        M = matrix("mass_matrix", n, n)
        c = matrix("coriolis", n, 1)
        G = matrix("gravity", n, 1)
        tau = matrix("tau", n, 1)
    else:
        T = matrix("kinetic_energy", 1, 1)
        V = matrix("potential_energy", 1, 1)
        J = ca.jacobian(L, q)
        Jdq = ca.jtimes(J @ qd, q, qd)
        M, dT_dqd = ca.hessian(T, qd)
        c = ca.jtimes(dT_dqd, q, qd) - ca.gradient(T, q)
        G = ca.gradient(V, q)
        tau = M @ qdd + c + G
    position, force = graph["position"], graph["force"]
    Jnr = J[position, :]
    JR = J[force, :]
    We = ca.diag(ca.DM(graph["we"]))
    Wu = ca.diag(ca.DM(graph["wu"]))
    f_nr = ca.solve(Jnr.T, tau)
    f_r = J @ ca.solve(J.T @ J, tau)
    Kc = ca.solve(Jnr.T, JR.T)
    Ksync = ca.solve(Kc.T @ We @ Kc + Wu, Kc.T @ We)
    outputs = [L, J, Jdq, M, c, G, tau, f_nr, f_r, Kc, Ksync]
    outputs = ca.cse(outputs) if hasattr(ca, "cse") else outputs
    # Dense outputs (structural zeros written too), column-major, as the loader reads them.
    outputs = [ca.densify(o) for o in outputs]
    return ca.Function("cycle", [q, qd, qdd, p], outputs)


def check(f, graph):
    worst = 0.0
    for state, expected in zip(graph["states"], graph["expected"]):
        got = f(state["q"], state["qd"], state["qdd"], graph["parameters"])
        for (name, rows, cols), g, want in zip(graph["output_order"], got, expected):
            g = g.full()
            scale = max([1.0] + [abs(v) for v in want])
            for r in range(rows):
                for col in range(cols):
                    worst = max(worst, abs(g[r, col] - want[r * cols + col]) / scale)
    return worst


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    graph_path, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    with open(graph_path) as fh:
        graph = json.load(fh)
    flags = ["-O3", "-march=native", "-fPIC", "-shared"]
    for derivation in ["lagrange", "graph"]:
        f = build(graph, derivation)
        worst = check(f, graph)
        print(
            f"{derivation}: CasADi {ca.__version__}, {f.n_instructions()} instructions, "
            f"largest relative deviation from parakin's kernel cycle {worst:.1e}"
        )
        if not worst <= 1e-9:
            sys.exit(f"{derivation}: the CasADi function does not reproduce parakin's kernel cycle")
        source = os.path.join(out, f"{derivation}.c")
        library = os.path.join(out, f"{derivation}.so")
        # CasADi writes into the working directory.
        cwd = os.getcwd()
        os.chdir(out)
        try:
            f.generate(f"{derivation}.c", {"with_header": False})
        finally:
            os.chdir(cwd)
        subprocess.run(["gcc", *flags, source, "-o", library, "-lm"], check=True)
        print(f"wrote {source} and {library} (gcc {' '.join(flags)})")


if __name__ == "__main__":
    main()
