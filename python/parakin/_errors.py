"""parakin's exceptions: located spec errors, poses the kernels cannot serve, and commands
that need compiled kernels."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

__all__ = [
    "Diagnostic",
    "SpecError",
    "PoseError",
    "SingularPoseError",
    "NotCompiledError",
]


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in a spec (or a trajectory file): where and what."""

    path: str
    """The file name the spec was read under (``<string>`` for text)."""
    line: int
    """Line of the problem, 1-based."""
    column: int
    """Column (in characters), 1-based."""
    message: str
    """What is wrong."""
    hint: Optional[str]
    """How to fix it, where there is something to say."""
    one_line: str
    """``path:line:column: error: message — hint: hint``, as the command line prints it."""

    def __str__(self) -> str:
        return self.one_line


class SpecError(ValueError):
    """A spec that does not parse, resolve or validate.

    ``path``, ``line``, ``column``, ``message`` and ``hint`` are the first problem's;
    ``diagnostics`` holds every problem found, in source order. ``str()`` is the command
    line's one-line form (one line per problem).
    """

    path: str
    line: int
    column: int
    message: str
    hint: Optional[str]
    diagnostics: list[Diagnostic]

    def __init__(self, text: str, diagnostics: Sequence[Diagnostic]) -> None:
        super().__init__(text)
        self.diagnostics = list(diagnostics)
        first = self.diagnostics[0] if self.diagnostics else None
        self.path = first.path if first else "<unknown>"
        self.line = first.line if first else 0
        self.column = first.column if first else 0
        self.message = first.message if first else text
        self.hint = first.hint if first else None

    def __reduce__(self):  # pickles across processes
        return (type(self), (str(self), self.diagnostics))


class PoseError(ValueError):
    """The kernels give no finite value at a pose (out of the mechanism's reach).

    ``index`` is the state's index in the batch (0 for a single state), ``q`` its
    coordinates.
    """

    index: int
    q: list[float]

    def __init__(self, text: str, index: int, q: Sequence[float]) -> None:
        super().__init__(text)
        self.index = index
        self.q = list(q)

    def __reduce__(self):
        return (type(self), (str(self), self.index, self.q))


class SingularPoseError(PoseError):
    """The force distribution is singular at a pose (J_nr or J_r loses rank there)."""


class NotCompiledError(RuntimeError):
    """The kernels a command needs compiled cannot be had.

    ``simulate``, ``identify`` and ``tune`` on a spec that is not built in specialise its
    kernels at run time (as the command line does): this is raised when that cannot be
    done — no Rust toolchain (``cargo`` on PATH, or ``$CARGO``), a failed build (``log`` is
    its output's file) or an unusable library. ``compiled`` names the specs this parakin
    has built in.
    """

    compiled: list[str]
    log: Optional[str]

    def __init__(self, text: str, compiled: Sequence[str], log: Optional[str] = None) -> None:
        super().__init__(text)
        self.compiled = list(compiled)
        self.log = log

    def __reduce__(self):
        return (type(self), (str(self), self.compiled, self.log))
