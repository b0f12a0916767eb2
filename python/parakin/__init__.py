"""parakin for Python: the kinematics, dynamics, redundant force distribution, forward
kinematics, closed-loop simulation, identification, workspace maps and MuJoCo export of
any redundantly actuated parallel mechanism described by a parakin spec (TOML).

>>> import parakin
>>> m = parakin.Mechanism.reference()
>>> out = m.evaluate(m.home)
>>> out["J_r"].shape
(7, 5)

Specs built into this parakin (``parakin.COMPILED``, the specs of ``model/specs/``,
matched by the exact text) run on compiled kernels; any other spec is interpreted.
"""

from ._errors import (
    Diagnostic,
    NotCompiledError,
    PoseError,
    SingularPoseError,
    SpecError,
)
from ._mechanism import COMPILED, STRATEGIES, Mechanism
from ._parakin import __version__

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
]
