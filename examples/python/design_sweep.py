"""A design sweep: the planar 3-RPR's platform radius `rp` varied over a range, and per
design a dexterity figure — the mean inverse condition number of J_r over a grid of the
workspace (1 is isotropic, 0 singular) — computed on a process pool, then the same sweep on
Dask where Dask is installed.

    python3 examples/python/design_sweep.py [OUT_DIR]

Each design is a spec of its own (its text edited), so its kernels are interpreted; a
Mechanism pickles through its spec text, which is how the pool and Dask ship it.
"""

import concurrent.futures as futures
import json
import re
import sys
from pathlib import Path

import numpy as np

import parakin

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "model" / "specs" / "planar_3rpr.toml"
RADII = np.linspace(0.06, 0.30, 9)


def design(rp: float) -> parakin.Mechanism:
    """The planar 3-RPR with platform circumradius `rp` (m)."""
    text, count = re.subn(r"(?m)^rp = [0-9.]+", f"rp = {float(rp)!r}", SPEC.read_text())
    if count != 1:
        raise ValueError("the spec has no line `rp = …` to vary")
    return parakin.Mechanism.from_text(text, f"planar_3rpr(rp={rp:.3f})")


def dexterity(m: parakin.Mechanism) -> float:
    """Mean of σ_min/σ_max of J_r over a 15³ grid of the coordinate ranges."""
    lo = np.array([-0.08, -0.08, -0.3])
    hi = -lo
    axes = [np.linspace(a, b, 15) for a, b in zip(lo, hi)]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, m.dof)
    s = np.linalg.svd(m.jacobian(q), compute_uv=False)
    return float(np.mean(s[:, -1] / s[:, 0]))


def sweep_on_pool(designs):
    with futures.ProcessPoolExecutor(max_workers=2) as pool:
        return list(pool.map(dexterity, designs))


def sweep_on_dask(designs):
    try:
        import dask
    except ImportError:
        return None
    return list(dask.compute(*[dask.delayed(dexterity)(m) for m in designs], scheduler="processes"))


def main() -> None:
    out_dir = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "python"
    out_dir.mkdir(parents=True, exist_ok=True)
    designs = [design(rp) for rp in RADII]
    pool = sweep_on_pool(designs)
    for rp, d in zip(RADII, pool):
        print(f"rp = {rp:.3f} m: dexterity {d:.4f}")
    best = RADII[int(np.argmax(pool))]
    print(f"most dexterous platform radius: {best:.3f} m")
    on_dask = sweep_on_dask(designs)
    if on_dask is None:
        print("dask is not installed: the Dask sweep was skipped (pip install 'dask[distributed]')")
    else:
        assert on_dask == pool, "Dask and the process pool disagree"
        print("the same sweep on Dask: identical")
    result = {"rp": RADII.tolist(), "dexterity": pool, "dask": on_dask is not None}
    (out_dir / "design_sweep.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
