"""The batch benchmark of issue 19: 100 000 states on the compiled reference robot,
`jacobian` and `evaluate` (also `actuators` and `mass_matrix`), per state, against the
Rust kernels' single-call times from `parakin bench --json` (target: at most 2×).

    python3 python/benchmarks/batch.py                 # runs target/release/parakin bench too
    python3 python/benchmarks/batch.py --bench none    # the Python side only
    python3 python/benchmarks/batch.py --states 20000 --repeats 5 --bench path/to/parakin

Each figure is the median over `--repeats` calls of the wall time of one batch call
divided by the number of states (the batch runs on every core, the GIL released; the Rust
figures are one call on one core). Inputs: seeded states near home. A benchmark, not a
test: the figures depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import parakin

ROOT = Path(__file__).resolve().parents[2]


def per_state_ns(call, q, repeats: int) -> float:
    call(q[:1000])  # warm up: pages, caches, threads
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call(q)
        times.append(time.perf_counter() - start)
    return statistics.median(times) / len(q) * 1e9


def rust_bench(path: str) -> dict | None:
    if path == "none":
        return None
    done = subprocess.run([path, "bench", "--json"], capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        sys.exit(f"{path} bench failed: {done.stderr}")
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--bench", default=str(ROOT / "target" / "release" / "parakin"),
                        help="the parakin binary for `parakin bench --json`, or `none`")
    args = parser.parse_args()

    load = os.getloadavg()[0]
    m = parakin.Mechanism.reference()
    assert m.compiled
    rng = np.random.default_rng(19)
    q = m.home + 0.02 * rng.standard_normal((args.states, m.dof))
    qd = 0.3 * rng.standard_normal((args.states, m.dof))
    qdd = 0.5 * rng.standard_normal((args.states, m.dof))

    calls = {
        "J_r": m.jacobian,
        "evaluate": lambda x: m.evaluate(x, qd[: len(x)], qdd[: len(x)]),
        "L": m.actuators,
        "M": m.mass_matrix,
    }
    python = {key: per_state_ns(call, q, args.repeats) for key, call in calls.items()}
    parakin.set_threads(1)
    one_thread = {key: per_state_ns(call, q, args.repeats) for key, call in calls.items()}
    parakin.set_threads(None)
    single = []
    for _ in range(2000):
        start = time.perf_counter()
        m.evaluate(q[0], qd[0], qdd[0])
        single.append(time.perf_counter() - start)
    rust = rust_bench(args.bench)

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"parakin Python batch benchmark — {m.name}, compiled, {args.states} states, "
          f"median of {args.repeats}, {parakin.get_threads()} threads on {cores} cores, "
          f"load average {load:.1f} at the start")
    print()
    print("| call | Python batch, per state | the same on 1 thread | Rust single call (`parakin bench`) | ratio | target ≤ 2× |")
    print("|---|---:|---:|---:|---:|---|")
    rows = [
        ("jacobian (J_r)", "J_r", lambda r: r["kernels"]["J_r"], "J_r — actuator_jacobian"),
        ("evaluate (kernel cycle)", "evaluate", lambda r: r["kernel_cycle_ns"], "kernel cycle"),
        ("actuators (L)", "L", lambda r: r["kernels"]["L"], "L — actuator_coordinates"),
        ("mass_matrix (M)", "M", lambda r: r["kernels"]["M"], "M — mass_matrix"),
    ]
    for label, key, pick, _ in rows:
        ns, ns1 = python[key], one_thread[key]
        if rust is None:
            print(f"| {label} | {ns:.0f} ns | {ns1:.0f} ns | — | — | — |")
            continue
        reference = pick(rust)
        ratio = ns / reference
        verdict = ("met" if ratio <= 2 else "missed") if key in ("J_r", "evaluate") else "(not a target)"
        print(f"| {label} | {ns:.0f} ns | {ns1:.0f} ns | {reference:.0f} ns | {ratio:.2f}× | {verdict} |")
    print()
    print(f"one state through evaluate (Python call overhead included): "
          f"{statistics.median(single) * 1e6:.1f} µs")


if __name__ == "__main__":
    main()
