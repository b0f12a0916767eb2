"""`parakin.Mechanism`: one mechanism from its spec, and everything parakin computes for
it, with NumPy arrays in and out."""

from __future__ import annotations

import os
import warnings
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _parakin

__all__ = ["COMPILED", "STRATEGIES", "Mechanism"]

COMPILED: tuple[str, ...] = tuple(_parakin.COMPILED)
"""The specs whose compiled kernels this parakin holds (those of ``model/specs/``)."""

STRATEGIES: tuple[str, ...] = (
    "force_position_hybrid",
    "active_internal_force",
    "nn_active_internal_force",
    "synchronous_coordination",
    "nn_synchronous_coordination",
    "identified_model",
)
"""The strategies ``simulate`` runs (``parakin simulate --strategy``)."""

ArrayLike = npt.ArrayLike
PathLike = Union[str, "os.PathLike[str]"]

_EVALUATE_KEYS = ("actuators", "J_r", "M", "c", "G", "tau_req", "f_nr", "f_r", "Kc", "Ksync")


def _restore(text: str, path: str) -> "Mechanism":
    """Unpickling: the mechanism of its spec text."""
    return Mechanism.from_text(text, path)


class Mechanism:
    """A mechanism described by a parakin spec.

    Make one with :meth:`from_spec`, :meth:`from_text` or :meth:`reference`. Specs built
    into this parakin (:data:`parakin.COMPILED`, matched by the hash of the exact text) use
    the compiled kernels (``compiled`` is True); any other spec is interpreted from the
    same expression graph, and its ``simulate`` and ``identify`` run on its kernels
    specialised at run time (:meth:`specialise`). A Mechanism pickles through its spec text, so
    ``multiprocessing``, Dask and Ray can ship it.
    """

    __slots__ = ("_core",)

    def __init__(self, core: _parakin.Core) -> None:
        if not isinstance(core, _parakin.Core):
            raise TypeError(
                "make a Mechanism with Mechanism.from_spec(path), Mechanism.from_text(text) "
                "or Mechanism.reference()"
            )
        self._core = core

    # Loading -----------------------------------------------------------------------

    @classmethod
    def from_spec(cls, path: PathLike) -> "Mechanism":
        """The mechanism of the spec file ``path`` (str or os.PathLike).

        Raises :class:`parakin.SpecError` for a spec that is not valid and OSError for a
        file that cannot be read.
        """
        return cls(_parakin.Core.from_file(os.fspath(path)))

    @classmethod
    def from_text(cls, text: str, path: str = "<string>") -> "Mechanism":
        """The mechanism of spec ``text``; errors are reported under ``path``."""
        if not isinstance(text, str):
            raise TypeError(f"text must be a str (the spec's TOML), got {type(text).__name__}")
        return cls(_parakin.Core.from_text(text, os.fspath(path)))

    @classmethod
    def reference(cls) -> "Mechanism":
        """The paper's three-platform robot (7 actuators, 5 coordinates)."""
        return cls(_parakin.Core.reference())

    def __reduce__(self) -> tuple[Any, tuple[str, str]]:
        return (_restore, (self._core.text, self._core.path))

    def __repr__(self) -> str:
        kind = "compiled" if self.compiled else "interpreted"
        return (
            f"<parakin.Mechanism {self.name!r}: {self.dof} coordinates, "
            f"{self.n_actuators} actuators ({self.n_redundant} redundant), {kind}, "
            f"from {self.path}>"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mechanism):
            return NotImplemented
        return self._core.text == other._core.text

    def __hash__(self) -> int:
        return hash(self._core.text)

    # Attributes --------------------------------------------------------------------

    @property
    def name(self) -> str:
        """The mechanism's name in the spec."""
        return self._core.name

    @property
    def dof(self) -> int:
        """N, the number of generalised coordinates."""
        return self._core.dof

    @property
    def n_actuators(self) -> int:
        """A, the number of actuators."""
        return self._core.n_actuators

    @property
    def n_redundant(self) -> int:
        """R = A − N, the number of redundant (force-controlled) actuators."""
        return self._core.n_redundant

    @property
    def coordinates(self) -> list[str]:
        """The coordinates' names, in order."""
        return self._core.coordinates

    @property
    def actuator_names(self) -> list[str]:
        """The actuators' names, in order."""
        return self._core.actuator_names

    @property
    def names(self) -> dict[str, list[str]]:
        """``parakin eval``'s ``names``: ``q`` and ``q_units`` (the coordinates),
        ``actuators`` (every actuator by number and name, ``#1 name``), ``actuator_units``
        and ``force_units``, ``f_nr`` (the position actuators, the entries of
        ``evaluate``'s ``f_nr``) and ``redundant`` (the force-controlled ones, the columns
        of ``Kc``)."""
        return self._core.names

    @property
    def home(self) -> np.ndarray:
        """The home configuration, shape (N,)."""
        return self._core.home

    @property
    def compiled(self) -> bool:
        """True where compiled kernels serve the spec, False where it is interpreted."""
        return self._core.compiled

    @property
    def text(self) -> str:
        """The spec's text."""
        return self._core.text

    @property
    def path(self) -> str:
        """The name the spec was read under."""
        return self._core.path

    # Kernels -----------------------------------------------------------------------

    def _states(self, what: str, x: ArrayLike, width: Optional[int] = None) -> tuple[np.ndarray, bool]:
        """``x`` as a C-contiguous float64 array (K, width) and whether it was one state."""
        width = self.dof if width is None else width
        try:
            a = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{what} must be numbers, shape ({width},) or (K, {width}): {e}") from None
        if a.ndim == 1 and a.shape[0] == width:
            single = True
        elif a.ndim == 2 and a.shape[1] == width:
            single = False
        else:
            raise ValueError(
                f"{what} must have shape ({width},) or (K, {width}) for `{self.name}`, "
                f"got shape {a.shape}"
            )
        bad = ~np.isfinite(a)
        if bad.any():
            where = tuple(int(i) for i in np.argwhere(bad)[0])
            value = a[where]
            at = f"index {where[0]}" if single else f"state {where[0]}, index {where[1]}"
            raise ValueError(f"{what} must be finite: {value} at {at}")
        return np.ascontiguousarray(a.reshape(-1, width)), single

    def _rates(self, what: str, x: Optional[ArrayLike], q: np.ndarray, single: bool) -> np.ndarray:
        """qd or qdd: zeros when omitted, else of q's shape."""
        if x is None:
            return np.zeros_like(q)
        a, one = self._states(what, x)
        if one != single or a.shape != q.shape:
            shape = (self.dof,) if single else q.shape
            raise ValueError(f"{what} must have the shape of q, {shape}, got {np.shape(x)}")
        return a

    def evaluate(
        self, q: ArrayLike, qd: Optional[ArrayLike] = None, qdd: Optional[ArrayLike] = None
    ) -> dict[str, np.ndarray]:
        """Everything ``parakin eval`` reports at a state (q, q̇, q̈), omitted rates zero.

        Keys, as ``parakin eval``: ``q``, ``qd``, ``qdd``, ``actuators`` (L, (A,)), ``J_r``
        (A, N), ``M`` (N, N), ``c``, ``G``, ``tau_req`` = M·q̈ + c + G, ``f_nr`` =
        J_nr⁻ᵀ·τ_req (N,), ``f_r`` = J_r·(J_rᵀ·J_r)⁻¹·τ_req (A,), ``Kc`` (N, R) and
        ``Ksync`` (R, N) with We = I, Wu = 1e-3·I; at the spec's nominal parameters.

        A batch, q of shape (K, N) (qd, qdd of the same shape or None), adds a leading K
        axis to every value; it runs on every core with the GIL released.

        Raises ValueError for a wrong shape or a non-finite input,
        :class:`parakin.SingularPoseError` where the distribution is singular and
        :class:`parakin.PoseError` where a kernel is not finite (out of reach).
        """
        qs, single = self._states("q", q)
        qds = self._rates("qd", qd, qs, single)
        qdds = self._rates("qdd", qdd, qs, single)
        values = self._core.evaluate(qs, qds, qdds)
        out: dict[str, np.ndarray] = {"q": qs, "qd": qds, "qdd": qdds}
        out.update((key, values[key]) for key in _EVALUATE_KEYS)
        if single:
            return {key: value[0] for key, value in out.items()}
        return out

    def _kernel(self, which: str, q: ArrayLike) -> np.ndarray:
        qs, single = self._states("q", q)
        value = self._core.kernel(which, qs)
        return value[0] if single else value

    def actuators(self, q: ArrayLike) -> np.ndarray:
        """L(q), the actuator coordinates: (A,), or (K, A) for a batch (``evaluate``'s
        ``actuators``)."""
        return self._kernel("actuators", q)

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """J_r(q) = ∂L/∂q: (A, N), or (K, A, N) for a batch (``evaluate``'s ``J_r``)."""
        return self._kernel("J_r", q)

    def mass_matrix(self, q: ArrayLike) -> np.ndarray:
        """M(q) at the nominal parameters: (N, N), or (K, N, N) for a batch (``evaluate``'s
        ``M``)."""
        return self._kernel("M", q)

    def fk(
        self,
        actuators: ArrayLike,
        guess: Optional[ArrayLike] = None,
        max_iterations: Optional[int] = None,
    ) -> dict[str, Any]:
        """Forward kinematics, as ``parakin fk``: q from the coordinates of every actuator
        (A,), starting at ``guess`` (home by default).

        Returns ``q`` (N,), ``residual`` (the largest |L(q) − L_measured|), ``iterations``
        and ``converged``.
        """
        measured, single = self._states("actuators", actuators, self.n_actuators)
        if not single:
            raise ValueError(f"actuators must have shape ({self.n_actuators},), got {np.shape(actuators)}")
        start = self.home if guess is None else self._states("guess", guess)[0][0]
        if guess is not None and np.ndim(guess) != 1:
            raise ValueError(f"guess must have shape ({self.dof},), got {np.shape(guess)}")
        if max_iterations is not None and (int(max_iterations) != max_iterations or max_iterations < 1):
            raise ValueError(f"max_iterations must be a positive integer, got {max_iterations}")
        return self._core.fk(
            measured[0].tolist(),
            np.asarray(start, dtype=np.float64).tolist(),
            None if max_iterations is None else int(max_iterations),
        )

    # Longer work (the GIL released) ------------------------------------------------

    def simulate(
        self,
        scenario: str = "nominal",
        strategies: Union[None, str, Sequence[str]] = None,
        trajectory: Optional[PathLike] = None,
        *,
        payload: Optional[float] = None,
        integrator: str = "multirate",
        substeps: Optional[int] = None,
        noise: bool = True,
        gains: str = "synthesised",
    ) -> dict[str, Any]:
        """The closed loop, as ``parakin simulate``: the plant with the spec's drives and
        sensors under each strategy along ``trajectory`` (a trajectory TOML file; by
        default the swing for the reference robot's coordinates, else the spec's default
        trajectory).

        ``scenario``: ``nominal``, ``mismatch`` or ``faults``; ``strategies``: a key of
        :data:`parakin.STRATEGIES`, a list of them, or None for all; ``payload``: the
        mismatch scenario's payload on the end effector, kg (default a quarter of its
        mass: 1.5 kg on the reference robot); ``gains``: ``synthesised`` from the spec
        (``parakin tune``'s) or ``paper`` (the rule tuned once on the reference robot);
        ``integrator``: the plant's, ``multirate`` (the default) or ``rk4`` (the reference
        at 10 substeps); ``substeps``: RK4 steps per 1 ms period, None for the
        integrator's default (4 for ``multirate``, 10 for ``rk4``).

        Returns simulate.json's structure — ``mechanism``, ``scenario``, ``payload_kg``,
        ``names`` (coordinates and drives by number and name), ``warnings`` (the plan
        against the actuators' limits and strokes), ``strategies`` (per strategy its
        metrics, ``tracking_error_peak`` and ``tracking_error_rms`` per coordinate,
        ``guards``, ``faults`` in that scenario, and ``diverged`` — ``t`` and ``reason``
        — for a run that diverged, whose figures are then None) — and ``series``: per
        strategy ``t`` (T,), ``desired`` (T, A) forces and ``error`` (T, A) true minus
        desired; also ``trajectory``, ``duration``, ``force_drives`` (0-based indices of
        the redundant drives), ``specialised``, ``diverged`` (one line per diverged
        strategy; a :class:`RuntimeWarning` says so, where the command line exits with
        status 3) and ``over_at_start``.

        A spec that is not built in runs on its kernels specialised at run time, as
        ``parakin simulate`` does: built once per spec text with cargo into the cache
        (``$PARAKIN_CACHE_DIR``, else ``~/.cache/parakin``), then loaded; raises
        :class:`parakin.NotCompiledError` where that cannot be done (no Rust toolchain, a
        failed build).
        """
        if strategies is None:
            names = ["all"]
        elif isinstance(strategies, str):
            names = [strategies]
        else:
            names = [str(s) for s in strategies]
            if not names:
                raise ValueError("strategies is empty: give None for all of them")
        if substeps is not None and (
            isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1
        ):
            raise ValueError(f"substeps must be a positive integer, got {substeps}")
        path = None if trajectory is None else os.fspath(trajectory)
        out = self._core.simulate(
            scenario,
            names,
            path,
            None if payload is None else float(payload),
            str(integrator),
            None if substeps is None else int(substeps),
            bool(noise),
            gains,
        )
        if out["diverged"]:
            warnings.warn(
                f"{self.name}: {'; '.join(out['diverged'])} diverged (its figures are None)",
                RuntimeWarning,
                stacklevel=2,
            )
        return out

    def identify(
        self, scenario: str = "mismatch", *, payload: Optional[float] = None, noise: bool = True
    ) -> dict[str, Any]:
        """Identification of the plant's inertial parameters and drive friction from its
        sensors, as ``parakin identify`` (identification.json's structure), with the
        validation trajectory's position-drive forces under ``validation_forces`` and
        ``specialised``.

        ``scenario``: ``mismatch`` (masses +15 %, a payload of ``payload`` kg on the end
        effector, by default a quarter of its mass) or ``nominal``. A spec that is not
        built in is specialised at run time, as for :meth:`simulate`.
        """
        return self._core.identify(scenario, None if payload is None else float(payload), bool(noise))

    def specialise(self) -> Optional[str]:
        """Specialises the kernels of a spec that is not built in now (loads them from
        the cache, or builds them once per spec text), as :meth:`simulate` and
        :meth:`identify` do on first use; returns the library's path, None for a built-in
        spec. Call it before shipping the mechanism to a process pool, so that the
        workers find it cached. Raises :class:`parakin.NotCompiledError` where it cannot
        be built."""
        return self._core.specialise()

    def workspace(
        self,
        grid: int = 51,
        payload: float = 0.0,
        body: Optional[str] = None,
        pair: Union[None, str, Sequence[Union[str, int]]] = None,
        threads: Optional[int] = None,
    ) -> dict[str, Any]:
        """The workspace maps of ``parakin workspace``: over slices of two coordinates
        (the others at home) on a ``grid``×``grid`` grid, whether each point is reachable
        (strokes, singularities, force limits holding ``payload`` kg on ``body``).

        Returns ``mechanism``, ``coordinates``, ``payload``, ``body``, ``grid`` and
        ``slices``: per slice ``first``, ``second`` (coordinate names), ``x`` and ``y``
        (grid values), and per point arrays of shape (len(y), len(x)): ``reachable``,
        ``sigma_min_J_nr``, ``condition_J_nr``, ``sigma_min_J_r``, ``condition_J_r``,
        ``max_force``, ``max_force_actuator`` (1-based), ``force_utilisation`` (NaN where
        a value cannot be computed, as workspace.csv's empty cells), ``why_not`` (per
        point the reasons, as workspace.csv's tokens) and ``summary``.

        ``pair``: two coordinates (names or 1-based numbers, ``"beta,phi"`` or
        ``("beta", "phi")``); default every pair for up to 6 coordinates, else neighbours.

        Also ``warnings`` (where holding still at home already needs more than an
        actuator's limit) and ``unreachable``: None, or why the slices without a reachable
        point have none (where the command line exits with an error after writing its
        files; here a :class:`RuntimeWarning`).
        """
        if pair is not None and not isinstance(pair, str):
            pair = ",".join(str(p) for p in pair)
        if isinstance(grid, bool) or int(grid) != grid:
            raise ValueError(f"grid must be an integer, got {grid!r}")
        if threads is not None and (int(threads) != threads or threads < 1):
            raise ValueError(f"threads must be a positive integer, got {threads!r}")
        out = self._core.workspace(
            int(grid), float(payload), body, pair, None if threads is None else int(threads)
        )
        for warning in out["warnings"]:
            warnings.warn(f"{self.name}: {warning}", RuntimeWarning, stacklevel=2)
        if out["unreachable"] is not None:
            warnings.warn(
                f"{self.name}: {out['unreachable']}",
                RuntimeWarning,
                stacklevel=2,
            )
        return out

    def tune(self, period: float = 1e-3, delay: float = 0.0) -> dict[str, Any]:
        """The gains synthesised from the spec for every actuator, with the bandwidths,
        the drivetrain mode, the reflected inertia and the margins of each drive's sampled
        loops, as ``parakin tune`` prints them (``period``: the control period, s;
        ``delay``: the drives' computation delay in periods). On a spec that is not built
        in, on its kernels specialised at run time, as ``simulate`` does (raises
        :class:`parakin.NotCompiledError` where that cannot be done)."""
        return self._core.tune(float(period), float(delay))

    def export_mjcf(self, timestep: float = _parakin.MJCF_TIMESTEP) -> str:
        """The MuJoCo MJCF model ``parakin export mjcf`` writes (tree joints with qpos = q,
        limbs closed by connect equalities, a motor per actuator)."""
        return self._core.export_mjcf(float(timestep))
