"""A workspace map plotted with matplotlib: which poses of a slice of two coordinates are
reachable, and how well conditioned the position actuators' Jacobian J_nr is there.

    python3 examples/python/workspace_map.py [SPEC] [OUT_DIR]

SPEC defaults to model/specs/planar_3rpr.toml, OUT_DIR to out/python.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt
import numpy as np

import parakin

root = Path(__file__).resolve().parents[2]
spec = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "model" / "specs" / "planar_3rpr.toml"
out_dir = Path(sys.argv[2]) if len(sys.argv) > 2 else root / "out" / "python"
out_dir.mkdir(parents=True, exist_ok=True)

m = parakin.Mechanism.from_spec(spec)
maps = m.workspace(grid=41, payload=1.0)
first = maps["slices"][0]
x, y = first["x"], first["y"]

fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
sigma = np.where(first["reachable"], first["sigma_min_J_nr"], np.nan)
im = axes[0].pcolormesh(x, y, sigma, shading="nearest", cmap="viridis")
axes[0].set(title="σ_min(J_nr) where reachable", xlabel=first["first"], ylabel=first["second"])
fig.colorbar(im, ax=axes[0])
force = np.where(first["reachable"], first["max_force"], np.nan)
im = axes[1].pcolormesh(x, y, force, shading="nearest", cmap="magma")
axes[1].set(title=f"largest drive force holding {maps['payload']} kg", xlabel=first["first"])
fig.colorbar(im, ax=axes[1])
fig.suptitle(f"{m.name}: slice {first['first']} × {first['second']} (others at home)")
path = out_dir / f"{m.name}_{first['first']}_{first['second']}.png"
fig.savefig(path, dpi=100)
print(f"reachable: {100 * first['summary']['reachable_fraction']:.1f} % of the slice; wrote {path}")
