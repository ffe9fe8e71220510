"""Type stubs of the native module flextraj._native (built from python/src with PyO3)."""

from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = Union[float, Sequence[float], npt.NDArray[np.float64]]
PathLike = Union[str, "os.PathLike[str]"]

class FlextrajError(ValueError):
    """Bad input or a computation that cannot be done; the message is the CLI's."""

class InfeasibleError(FlextrajError):
    """No time law satisfies the limits (a static term already exceeds one)."""

class Scenario:
    """A scenario file (robot, drives, base, payload, path, η, rate, limits), editable by
    dotted path, with its built model."""

    @staticmethod
    def load(path: Optional[PathLike] = None) -> Scenario:
        """Loads a TOML scenario; None or "builtin" for the built-in case study."""
    @staticmethod
    def builtin() -> Scenario:
        """The built-in case study (Baxter's left arm on a 6600 kg satellite)."""
    @staticmethod
    def from_toml(text: str, path: Optional[str] = None) -> Scenario:
        """Parses TOML text; `path` is where relative model files are looked up."""
    def to_toml(self) -> str:
        """The scenario file as TOML text."""
    def to_dict(self) -> Dict[str, Any]:
        """The scenario file as nested dicts."""
    def __getitem__(self, path: str) -> Any:
        """The value at a dotted path, e.g. "base.mount.xyz[0]" or "path.waypoints[-1]"."""
    def __setitem__(self, path: str, value: Any) -> None:
        """Same as set(path, value)."""
    def set(self, path: str, value: Any) -> None:
        """Sets a field in place; a bad path or value raises FlextrajError, changing nothing."""
    def with_field(self, path: str, value: Any) -> Scenario:
        """A copy with one field changed."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def origin(self) -> Optional[str]:
        """The file it was read from (None for the built-in one)."""
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def base_mode(self) -> str:
        """"fixed", "controlled" or "free"."""
    @property
    def eta(self) -> Tuple[float, float, float, float]:
        """Time-law limits η = (v, a, j, s)."""
    @property
    def profile_kind(self) -> str: ...
    @property
    def rate(self) -> float:
        """Motor control rate, Hz."""
    @property
    def limits(self) -> Dict[str, Any]:
        """Plan limits per joint, margin applied (as in summary.json)."""

class Profile:
    """A bounded-snap time law λ(t)."""

    @property
    def time_law(self) -> Dict[str, Any]:
        """The exact time law, as timelaw.json: kind, distance, duration, breakpoints, pieces."""
    @property
    def duration(self) -> float:
        """T_f, s."""
    @property
    def kind(self) -> str: ...
    @property
    def eta(self) -> Tuple[float, float, float, float]: ...
    @property
    def distance(self) -> float: ...
    @property
    def reached(self) -> Tuple[bool, bool, bool]:
        """Whether v, a, j are reached."""
    @property
    def peaks(self) -> Tuple[float, float, float, float]:
        """Peaks of |λ̇|, |λ̈|, |λ⃛|, |λ⁗|."""
    @property
    def phases(self) -> npt.NDArray[np.float64]:
        """Rows (t0, duration, snap), one per constant-snap phase."""
    def eval(self, t: ArrayLike) -> npt.NDArray[np.float64]:
        """[λ, λ̇, λ̈, λ⃛, λ⁗] at each time: shape (len(t), 5)."""
    def sample(self, rate: float = 400.0) -> npt.NDArray[np.float64]:
        """Rows (t, λ, λ̇, λ̈, λ⃛, λ⁗) at t_k = k / rate, as `flextraj profile --out`."""
    def summary(self) -> Dict[str, Any]:
        """The output of `flextraj profile --json`."""

def profile(eta: Sequence[float], distance: float = 1.0, kind: str = "recursive") -> Profile:
    """The bounded-snap time law for η = (v, a, j, s): "recursive" or "optimal"."""

class Plan:
    """A sampled plan: the columns of trajectory.csv as arrays and the summary.json entries."""

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """Sample times t_k = k / rate, s."""
    @property
    def lambda_(self) -> npt.NDArray[np.float64]:
        """λ(t_k)."""
    @property
    def q(self) -> npt.NDArray[np.float64]:
        """q_d(t_k), rad, shape (samples, joints)."""
    @property
    def qd(self) -> npt.NDArray[np.float64]:
        """q̇_d(t_k), rad/s."""
    @property
    def q_m(self) -> npt.NDArray[np.float64]:
        """Motor command held over [t_k, t_k + 1/rate), rad."""
    @property
    def tau_m(self) -> npt.NDArray[np.float64]:
        """Motor torque τ_m(t_k), N·m."""
    @property
    def tau_m_discrete(self) -> Optional[npt.NDArray[np.float64]]:
        """The paper's discrete motor torque per hold, N·m."""
    @property
    def q_m_naive(self) -> npt.NDArray[np.float64]:
        """Naive command N q_d, rad."""
    @property
    def f_b(self) -> Optional[npt.NDArray[np.float64]]:
        """Base wrench [n; f] (controlled base), shape (samples, 6); None otherwise."""
    @property
    def summary(self) -> Dict[str, Any]:
        """The entries of summary.json."""
    @property
    def time_law(self) -> Dict[str, Any]:
        """The exact time law, as timelaw.json: kind, distance, duration, breakpoints, pieces."""
    @property
    def duration(self) -> float:
        """T_f, s."""
    @property
    def status(self) -> str: ...
    @property
    def peaks(self) -> Dict[str, List[Dict[str, Any]]]: ...
    @property
    def binding(self) -> List[Dict[str, Any]]: ...
    def columns(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every column of trajectory.csv by header name (views, no copy)."""

def plan(
    scenario: Scenario,
    eta: Optional[Sequence[float]] = None,
    base: Optional[str] = None,
    rate: Optional[float] = None,
    kind: Optional[str] = None,
) -> Plan:
    """The feedforward plan at η (the scenario's by default), as `flextraj plan`."""

def optimize(
    scenario: Scenario,
    base: Optional[str] = None,
    rate: Optional[float] = None,
    margin: Optional[float] = None,
    kind: Optional[str] = None,
    starts: Optional[int] = None,
    seed: Optional[int] = None,
    time_law: Literal["bounded-snap", "free"] = "bounded-snap",
    intervals: Optional[int] = None,
    min_snap_periods: float = 0.0,
) -> Plan:
    """The shortest time law under the limits and its plan, as `flextraj optimize`.

    ``time_law="bounded-snap"``: the shortest η (eq. 19); the summary has T_f, η, the initial
    guess and the gain. ``time_law="free"``: piecewise-constant snap on ``intervals`` (300 by
    default; with the free law only) equal
    intervals (none shorter than a control period), warm-started from the bounded-snap
    optimum; the summary has T_f, ``gain_over_bounded_snap_percent``, the warm start and the
    bounded-snap summary under ``"bounded_snap"``, and ``Plan.time_law`` the law itself. Both
    have the peaks, the binding constraints, the status and the iterations.
    ``min_snap_periods``: shortest snap phase of the bounded-snap optimum, in control periods.
    """

class Simulation:
    """A forward simulation of a plan's command on the elastic system."""

    def columns(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every column of simulation.csv by header name."""
    @property
    def summary(self) -> Dict[str, Any]:
        """Settings, status, metrics and health, as in summary.json."""
    @property
    def metrics(self) -> Dict[str, Any]:
        """Link errors during and after the motion, end point, base motion."""

def simulate(
    scenario: Scenario,
    plan: Union[Plan, PathLike],
    command: str = "feedforward",
    drive: str = "position",
    hold: str = "zoh",
    settle: float = 30.0,
    base: Optional[str] = None,
    substeps: Optional[int] = None,
    integrator: str = "rk6",
) -> Simulation:
    """Simulates a plan's command (a Plan or a plan folder), as `flextraj simulate`;
    `drive` "position", "torque", "loop", "state-feedback", "torque-feedback" or
    "coupled-feedback";
    `integrator` "rk6" (sixth order while the command moves, the default), "rk4" or "modal"."""

def _inspect(
    scenario: Scenario,
    q: Optional[List[float]] = None,
    qd: Optional[List[float]] = None,
    qdd: Optional[List[float]] = None,
    tau: Optional[List[float]] = None,
    base_twist: Optional[List[float]] = None,
) -> Dict[str, Any]: ...
def multisine(
    f0: float = 0.01,
    band: Tuple[float, float] = (0.01, 0.4),
    peak: float = 0.3,
    periods: Optional[int] = None,
    rate: float = 20.0,
) -> npt.NDArray[np.float64]:
    """The identification command q_m (rad) of `flextraj multisine`."""

def measure(
    command: npt.NDArray[np.float64],
    rate: float = 20.0,
    noise: float = 0.0,
    seed: Optional[int] = None,
    omega_n: Optional[float] = None,
    zeta: Optional[float] = None,
    zero: float = 0.0,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """A virtual measurement (t, q_m, q) of a held command through G(s) (the paper's)."""

def identify(
    t: npt.NDArray[np.float64],
    q_m: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    band: Optional[Tuple[float, float]] = None,
    period: Optional[float] = None,
    discard: Optional[int] = None,
    zero: bool = False,
    hold: bool = True,
) -> Dict[str, Any]:
    """G(s) = q/q_m fitted to a record, as `flextraj identify --json`."""

def invert(
    duration: float,
    distance: float,
    rate: float = 20.0,
    start: float = 0.0,
    eta: Optional[Sequence[float]] = None,
    omega_n: Optional[float] = None,
    zeta: Optional[float] = None,
    zero: float = 0.0,
    naive: bool = False,
    hold: str = "midpoint-corrected",
    settle: float = 0.0,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(t, q_d, q_m): the inverse-model (or naive) command of a bounded-snap move."""

def testbed(
    scenario: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
    mismatch_grid: bool = False,
    omega_factors: Optional[Sequence[float]] = None,
    zeta_factors: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """The virtual testbed of `flextraj testbed` (report dict; writes the CLI's folder to `out`)."""

class Sweep:
    """A design sweep (native part; use flextraj.Sweep)."""

    def __init__(self, scenario: Scenario, spec: Dict[str, Any]) -> None: ...
    @staticmethod
    def load(path: PathLike) -> Sweep: ...
    @property
    def fields(self) -> List[str]: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def header(self) -> List[str]: ...
    def __len__(self) -> int: ...
    def _run(
        self, table: Optional[str] = None, threads: Optional[int] = None, limit: Optional[int] = None
    ) -> Tuple[List[Dict[str, Any]], int, bool]: ...
    def run_points(self, ids: List[int]) -> List[Dict[str, Any]]: ...
    def scenario_of(self, id: int) -> Scenario: ...
    def spec(self) -> Dict[str, Any]: ...
