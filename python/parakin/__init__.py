"""parakin for Python: the kinematics, dynamics, redundant force distribution, forward
kinematics, closed-loop simulation, identification, workspace maps and MuJoCo export of
any redundantly actuated parallel mechanism described by a parakin spec (TOML).

>>> import parakin
>>> m = parakin.Mechanism.reference()
>>> out = m.evaluate(m.home)
>>> out["J_r"].shape
(7, 5)

Batches run on every core with the GIL released; ``parakin.set_threads(n)`` (or the
environment variable ``PARAKIN_THREADS``) limits them, ``set_threads(None)`` restores all
cores.

Specs built into this parakin (``parakin.COMPILED``, the specs of ``model/specs/``,
matched by the exact text) run on compiled kernels; any other spec is interpreted, and its
``simulate`` and ``identify`` run on its kernels specialised at run time (built once per
spec text with cargo into ``$PARAKIN_CACHE_DIR``, else ``~/.cache/parakin``), as the
command line's do.
"""

import os as _os

from ._errors import (
    Diagnostic,
    NotCompiledError,
    PoseError,
    SingularPoseError,
    SpecError,
)
from ._mechanism import COMPILED, STRATEGIES, Mechanism
from ._parakin import __version__, get_threads, set_threads

# The threads of a batch: $PARAKIN_THREADS (a process pool's workers may want 1), else
# every core.
if _os.environ.get("PARAKIN_THREADS"):
    set_threads(int(_os.environ["PARAKIN_THREADS"]))

__all__ = [
    "COMPILED",
    "STRATEGIES",
    "Diagnostic",
    "Mechanism",
    "NotCompiledError",
    "PoseError",
    "SingularPoseError",
    "SpecError",
    "__version__",
    "get_threads",
    "set_threads",
]
