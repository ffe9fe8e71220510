"""flextraj: trajectory planning for flexible-joint robot arms on floating bases.

The Python face of the flextraj library (Carabis & Wen, "Trajectory Generation for
Flexible-Joint Space Manipulators", Front. Robot. AI 2022): the same computations as the
``flextraj`` command line, with NumPy arrays in and out.

>>> import flextraj
>>> sc = flextraj.Scenario.load("scenarios/case1_free.toml")    # doctest: +SKIP
>>> sc["payload.body.cylinder.mass"]                             # doctest: +SKIP
2200.0
>>> flextraj.profile([0.04, 0.05, 0.02, 0.3]).duration           # doctest: +ELLIPSIS
27.89587935652...

Errors raise :class:`FlextrajError` (a ``ValueError``) with the message the command line
prints; an optimisation that no time law can satisfy raises :class:`InfeasibleError`.
"""

from __future__ import annotations

from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np

from . import _native
from ._native import (
    FlextrajError,
    InfeasibleError,
    Plan,
    Profile,
    Scenario,
    Simulation,
    identify,
    invert,
    measure,
    multisine,
    optimize,
    plan,
    profile,
    simulate,
    testbed,
)

__version__ = _native.__version__

__all__ = [
    "FlextrajError",
    "InfeasibleError",
    "Plan",
    "Profile",
    "Scenario",
    "Simulation",
    "Sweep",
    "compare",
    "identify",
    "inspect",
    "invert",
    "measure",
    "multisine",
    "optimize",
    "plan",
    "profile",
    "simulate",
    "table",
    "testbed",
]

# Keys of `inspect` whose values are matrices or vectors.
_INSPECT_SCALARS = {"scenario", "joints", "kinetic_energy", "warnings"}


def inspect(
    scenario: Scenario,
    q: Optional[Sequence[float]] = None,
    qd: Optional[Sequence[float]] = None,
    qdd: Optional[Sequence[float]] = None,
    tau: Optional[Sequence[float]] = None,
    base_twist: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """Rigid-body dynamics of the scenario's robot at one state (``flextraj inspect``).

    Zero where a state is omitted. Returns a dict with the keys of ``flextraj inspect``:
    ``mass_matrix`` (n×n), ``bias``, ``tau``, ``floating_mass_matrix`` ((6+n)×(6+n)),
    ``hold_wrench``, ``free_base_acc``, ``free_qdd``, ``free_tau_zero_momentum``,
    ``free_base_twist_zero_momentum``, ``free_base_acc_zero_momentum``, ``momentum`` (arrays)
    and ``kinetic_energy`` (float).
    """

    def vec(x: Optional[Sequence[float]]) -> Optional[List[float]]:
        return None if x is None else [float(v) for v in np.asarray(x, dtype=float).ravel()]

    out = _native._inspect(scenario, vec(q), vec(qd), vec(qdd), vec(tau), vec(base_twist))
    return {
        k: (v if k in _INSPECT_SCALARS else np.asarray(v, dtype=float)) for k, v in out.items()
    }


def compare(scenario: Scenario, settle: float = 30.0) -> Dict[str, Any]:
    """The two comparisons of the paper's section 6.1 at the scenario's η (``flextraj compare``).

    A fixed base under the naive command q_m = N q_d and under the feedforward of eq. 7; a free
    base under the base-unaware (fixed-base) feedforward and under the free-floating one of
    eq. 11; each simulated for ``settle`` s after the motion. Returns the dict of compare.json:
    ``scenario``, ``eta``, ``rate`` and ``rows`` (base, command, folder, max_error_during,
    max_error_after, residual_vibration, status; the errors after the motion are None when a
    run diverged before it), with each row's full simulation under ``"simulations"`` (by folder
    name). The library computes it, as for the command.
    """
    return _native.compare(scenario, settle)


def table(rows: Iterable[Dict[str, Any]], header: Optional[Sequence[str]] = None) -> Dict[str, np.ndarray]:
    """Rows of a sweep (dicts, in any order) as a table: a dict of columns in point order.

    Numeric columns are float arrays (NaN where a point has no plan), ``point`` an integer
    array, ``status``, ``binding`` and ``reason`` arrays of str. ``header`` fixes the column
    order (default: that of the first row).
    """
    rows = sorted(rows, key=lambda r: r["point"])
    if not rows:
        return {k: np.array([]) for k in (header or [])}
    keys = list(header) if header is not None else list(rows[0].keys())
    cols: Dict[str, np.ndarray] = {}
    for k in keys:
        values = [r[k] for r in rows]
        if k == "point":
            cols[k] = np.array(values, dtype=np.int64)
        elif k in ("status", "binding", "reason"):
            cols[k] = np.array(values, dtype=str)
        else:
            cols[k] = np.array(values, dtype=float)
    return cols


class Sweep:
    """A design sweep (``flextraj sweep``): many optimisations or plans of one scenario.

    ``Sweep.load("SWEEP.toml")`` reads a sweep file; ``Sweep(scenario, spec)`` builds one from
    a :class:`Scenario` and a dict with the keys of that file, e.g.::

        Sweep(sc, {"field": [{"path": "payload.body.cylinder.mass",
                              "from": 500.0, "to": 4000.0, "steps": 8}]})

    ``run()`` runs every point on all cores and returns the table (a dict of columns, see
    :func:`table`); ``run_points(ids)`` runs some points and returns their rows, the unit of
    work for Dask, Ray or a process pool (sweeps pickle).

    ``"optimize": {"time_law": "free", "intervals": 60}`` optimises a free-form law at every
    point (as :func:`optimize` with ``time_law="free"``): ``T_f`` is then the free-form law's
    and the column ``T_f_bounded_snap`` holds the bounded-snap optimum it started from.
    """

    __slots__ = ("_inner",)

    def __init__(self, scenario: Scenario, spec: Dict[str, Any]):
        self._inner = _native.Sweep(scenario, spec)

    @classmethod
    def _wrap(cls, inner: "_native.Sweep") -> "Sweep":
        s = cls.__new__(cls)
        s._inner = inner
        return s

    @classmethod
    def load(cls, path: str) -> "Sweep":
        """Reads a sweep file (TOML); its ``scenario`` is relative to the file."""
        return cls._wrap(_native.Sweep.load(str(path)))

    @property
    def fields(self) -> List[str]:
        """The swept fields' dotted paths, in order."""
        return self._inner.fields

    @property
    def points(self) -> np.ndarray:
        """Every point's inputs, shape (points, fields); row i is point i."""
        return self._inner.points

    @property
    def header(self) -> List[str]:
        """The columns of the table, in order."""
        return self._inner.header

    @property
    def scenario(self) -> Scenario:
        """The base scenario."""
        return self._inner.scenario

    def spec(self) -> Dict[str, Any]:
        """The sweep spec as a dict (the keys of a sweep file)."""
        return self._inner.spec()

    def scenario_of(self, point: int) -> Scenario:
        """The scenario of one point."""
        return self._inner.scenario_of(point)

    def __len__(self) -> int:
        return len(self._inner)

    def __repr__(self) -> str:
        return repr(self._inner)

    def run(
        self,
        table_file: Optional[str] = None,
        threads: Optional[int] = None,
        limit: Optional[int] = None,
    ) -> Dict[str, np.ndarray]:
        """Runs the points (all cores, or ``threads``) and returns the table in point order.

        With ``table_file`` (a CSV path) rows are appended as points finish and a run that was
        interrupted resumes from the rows already there (the format of ``flextraj sweep``);
        ``limit`` stops after that many new points.
        """
        rows, _resumed, _complete = self._inner._run(
            None if table_file is None else str(table_file), threads, limit
        )
        return table(rows, self.header)

    def run_points(self, ids: Iterable[int]) -> List[Dict[str, Any]]:
        """Runs the points ``ids`` one after the other in this process and returns their rows
        (dicts keyed by the table's columns)."""
        return self._inner.run_points([int(i) for i in ids])

    def __reduce__(self):
        return (Sweep._wrap, (self._inner,))
