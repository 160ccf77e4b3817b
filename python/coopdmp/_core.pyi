"""Type stubs of the Rust extension ``coopdmp._core``."""

from typing import Literal, Sequence, TypedDict, Union, overload

from typing_extensions import Unpack  # typing.Unpack from Python 3.11 on

import numpy as np
import numpy.typing as npt

__version__: str
MAX_STATE: float  # 1e12: bound of every DMP/team state entry (m, rad); beyond it DivergenceError
TIME_CONSTANT_RANGE: tuple[float, float]  # (1e-6, 1e6): tau in s, Omega in rad/s
MASS_RANGE: tuple[float, float]  # (1e-6, 1e6) kg: a scene's end-effector and beam masses
GAIN_RANGE: tuple[float, float]  # (1e-9, 1e9): alpha, beta, kappa of equilibria()
MAX_DOCUMENT_BYTES: int  # 64 MiB: the largest text from_json and load read unless max_bytes is given
MAX_RECORD_VALUES: int  # 2**28: most float64 values one rollout (or rollout_many) records (2 GiB)
MAX_THREADS: int  # 1024: most worker threads rollout_many may use
SCHEMA_VERSION: int  # 2: the JSON schema version to_json writes (from_json reads 1 and 2)

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
Formulation = Literal["paper", "ijspeert2013", "pastor2009"]
PhaseMode = Literal["per_dof", "shared"]
Scheme = Literal["euler", "rk4"]
Regression = Literal["ridge", "lwr", "lwpr"]
PeriodicRegression = Literal["ridge", "lwr"]

class CoopDmpError(ValueError): ...
class InvalidArgumentError(CoopDmpError): ...
class RigidityError(CoopDmpError): ...
class ConfigError(CoopDmpError): ...

class DivergenceError(CoopDmpError):
    step: int
    agent: int
    what: str
    value: float
    record: "Rollout | TeamRollout"  # set by rollouts: the rows up to the last finite state
    index: int  # set by rollout_many: the failing item
    results: "list[Rollout | TeamRollout | CoopDmpError | RuntimeError]"  # set by rollout_many

class LwprParams(TypedDict, total=False):
    """LWPR meta-parameters (see :class:`Lwpr`); any subset."""

    w_gen: float
    w_prune: float
    penalty: float
    init_lambda: float
    final_lambda: float
    tau_lambda: float
    init_d: float
    init_alpha: float
    norm_in: float
    meta: bool

class LwprFields(TypedDict):
    centre: F64
    d: F64
    slope: F64
    offset: F64
    sum_w: F64
    n_data: F64

class Lwpr:
    """Incremental LWPR for a scalar input and output (Vijayakumar, D'Souza, Schaal 2005).

    Defaults: w_gen 0.1, w_prune 1.0 (never prunes), penalty 1e-6, forgetting 0.999 -> 0.99999
    with tau_lambda 0.99, init_d 1000 (1/norm_in^2), init_alpha 2, norm_in 1; meta learning off.
    Inputs and targets must be finite with ``|v| <= MAX_STATE``; a prediction that would not be
    finite is an InvalidArgumentError (an empty model predicts 0 with an infinite bound).
    """

    def __init__(
        self,
        *,
        w_gen: float = 0.1,
        w_prune: float = 1.0,
        penalty: float = 1e-6,
        init_lambda: float = 0.999,
        final_lambda: float = 0.99999,
        tau_lambda: float = 0.99,
        init_d: float = 1000.0,
        init_alpha: float = 2.0,
        norm_in: float = 1.0,
        capacity: int = 64,
    ) -> None: ...
    def update(self, x: float, y: float, rho: float = 1.0) -> None: ...
    def update_batch(self, x: ArrayLike, y: ArrayLike) -> None: ...
    @overload
    def predict(self, x: float) -> tuple[float, float]: ...
    @overload
    def predict(self, x: ArrayLike) -> tuple[F64, F64]: ...
    @property
    def n_fields(self) -> int: ...
    @property
    def n_updates(self) -> int: ...
    @property
    def fields(self) -> LwprFields: ...
    @property
    def params(self) -> LwprParams: ...

class FitReport(TypedDict):
    n_samples: int
    forcing_rms: F64
    spread: F64
    replay_error: F64
    """Per demonstration, relative RMS error of an open-loop replay (fraction of the demo's
    largest per-axis range); above 0.05 ``fit`` warns (UserWarning). Empty for streams and
    periodic DMPs."""

class Rollout:
    """Record of a rollout: t (T,), x, v, a, phase (T, n_dims)."""

    @property
    def t(self) -> F64: ...
    @property
    def x(self) -> F64: ...
    @property
    def v(self) -> F64: ...
    @property
    def a(self) -> F64: ...
    @property
    def phase(self) -> F64: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> dict[str, F64]:
        """The arrays keyed by attribute name (t, x, v, a, phase; the same arrays, not copies)."""

Demos = Union[ArrayLike, Sequence[ArrayLike]]

class _Dmp:
    @property
    def n_dims(self) -> int: ...
    @property
    def n_basis(self) -> int: ...
    @property
    def weights(self) -> F64: ...
    @weights.setter
    def weights(self, w: ArrayLike) -> None: ...
    @property
    def goal(self) -> F64: ...
    @goal.setter
    def goal(self, g: ArrayLike) -> None: ...
    @property
    def start(self) -> F64: ...
    @property
    def alpha(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def position(self) -> F64: ...
    @property
    def velocity(self) -> F64: ...
    @property
    def acceleration(self) -> F64: ...
    @property
    def phase(self) -> F64: ...
    @property
    def time(self) -> float: ...
    @property
    def phase_mode(self) -> PhaseMode: ...
    @property
    def scheme(self) -> Scheme: ...
    def reset(
        self,
        y0: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
    ) -> None: ...
    def step(self, dt: float = 0.001, measured: ArrayLike | None = None) -> tuple[F64, F64, F64]: ...
    def rollout(
        self, dt: float = 0.001, n_steps: int | None = None, duration: float | None = None
    ) -> Rollout: ...

class DiscreteDMP(_Dmp):
    """Discrete DMP over n_dims DoFs (eqs 1-4, feedback eqs 12-14)."""

    def __init__(
        self,
        n_dims: int = 1,
        n_basis: int = 50,
        *,
        alpha: float = 25.0,
        beta: float | None = None,
        gamma: float | None = None,
        tau: float | None = None,
        formulation: Formulation = "paper",
        overlap: float = 0.5,
        phase_mode: PhaseMode = "per_dof",
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        scheme: Scheme = "euler",
        substeps: int = 1,
    ) -> None: ...
    @staticmethod
    def paper(n_dims: int = 1, n_basis: int = 50) -> DiscreteDMP: ...
    def fit(
        self,
        t: Demos,
        y: Demos,
        yd: Demos | None = None,
        ydd: Demos | None = None,
        *,
        regression: Regression = "ridge",
        ridge: float = 1e-9,
        lwpr: LwprParams | None = None,
    ) -> FitReport: ...
    def begin_stream(
        self, duration: float | None = None, *, lwpr: LwprParams | None = None
    ) -> None:
        """Start learning by LWPR from a demonstration recorded now (DMP unchanged until end_stream)."""
    def stream_sample(
        self,
        t: float,
        y: ArrayLike,
        yd: ArrayLike | None = None,
        ydd: ArrayLike | None = None,
    ) -> None:
        """One recorded sample; yd and ydd both or neither (else online finite differences)."""
    def end_stream(self) -> FitReport:
        """Give the DMP the learned forcing term (start = first sample, goal = last)."""
    @property
    def forcing_model(self) -> Literal["rbf", "lwpr"]: ...
    @property
    def lwpr_models(self) -> list[Lwpr]: ...
    @property
    def tau(self) -> float: ...
    @tau.setter
    def tau(self, tau: float) -> None:
        """Time constant in s, within TIME_CONSTANT_RANGE (1e-6 to 1e6 s)."""
    @property
    def gamma(self) -> float: ...
    @property
    def formulation(self) -> Formulation: ...
    @property
    def centres(self) -> F64: ...
    @property
    def widths(self) -> F64: ...
    @property
    def duration(self) -> float: ...

class PeriodicDMP(_Dmp):
    """Periodic DMP over n_dims DoFs (eqs 5-8)."""

    def __init__(
        self,
        n_dims: int = 1,
        n_basis: int = 25,
        *,
        alpha: float = 25.0,
        beta: float | None = None,
        omega: float | None = None,
        overlap: float = 0.5,
        phase_mode: PhaseMode = "per_dof",
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        scheme: Scheme = "euler",
        substeps: int = 1,
    ) -> None: ...
    @staticmethod
    def paper(n_dims: int = 1, n_basis: int = 25) -> PeriodicDMP: ...
    def fit(
        self,
        t: Demos,
        y: Demos,
        yd: Demos | None = None,
        ydd: Demos | None = None,
        *,
        omega: float | None = None,
        regression: PeriodicRegression = "ridge",
        ridge: float = 1e-9,
    ) -> FitReport: ...
    @property
    def omega(self) -> float: ...
    @omega.setter
    def omega(self, omega: float) -> None:
        """Frequency in rad/s, within TIME_CONSTANT_RANGE (1e-6 to 1e6 rad/s)."""
    @property
    def period(self) -> float: ...
    @property
    def amplitude(self) -> F64: ...
    @amplitude.setter
    def amplitude(self, r: ArrayLike) -> None: ...
    @property
    def centres(self) -> F64: ...

RigidityPolicy = Literal["refuse", "warn", "ignore"]

class Formation:
    """Undirected neighbour graph with desired distances d_ij (m) and gains delta_ij (eqs 9-10)."""

    @staticmethod
    def from_edges(
        n_agents: int, n_dims: int, edges: Sequence[tuple[int, int, float, float]]
    ) -> Formation: ...
    @staticmethod
    def from_positions(
        positions: ArrayLike,
        edges: Sequence[tuple[int, int]] | None = None,
        gain: float = 1.0,
        rigidity: RigidityPolicy = "refuse",
    ) -> Formation: ...
    @property
    def n_agents(self) -> int: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def edges(self) -> list[tuple[int, int, float, float]]: ...
    def neighbours(self, i: int) -> list[int]: ...
    def coupling(self, x: ArrayLike) -> F64: ...
    def potential(self, x: ArrayLike) -> float: ...
    def formation_error(self, x: ArrayLike) -> float: ...
    def jacobian(self, x: ArrayLike) -> F64: ...
    def rigidity(self, positions: ArrayLike) -> dict[str, object]: ...
    def laman(self) -> dict[str, object]: ...

def henneberg_edges(positions: ArrayLike) -> list[tuple[int, int]]: ...

class EquilibriumDict(TypedDict):
    position: F64
    residual: float
    iterations: int
    is_desired: bool
    at_goal: bool
    formation_error: float
    eigenvalues: npt.NDArray[np.complex128]
    stability: Literal["stable", "marginal", "saddle", "unstable"]

def equilibria(
    formation: Formation,
    goals: ArrayLike,
    starts: ArrayLike | None = None,
    n_starts: int = 64,
    seed: int = 0,
    margin: float = 0.0,
    alpha: float = 5.0,
    beta: float = 1.0,
    kappa: float = 1.0,
    tau: float = 1.0,
    tol: float = 1e-11,
    max_iter: int = 100,
) -> list[EquilibriumDict]: ...

class TeamRollout:
    """Record of a team rollout: t (T,), x, v, a, phase, coupling (T, N, n)."""

    @property
    def t(self) -> F64: ...
    @property
    def x(self) -> F64: ...
    @property
    def v(self) -> F64: ...
    @property
    def a(self) -> F64: ...
    @property
    def phase(self) -> F64: ...
    @property
    def coupling(self) -> F64: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> dict[str, F64]:
        """The arrays keyed by attribute name (t, x, v, a, phase, coupling; not copies)."""

class CooperativeTeam:
    """N robots x n DoFs of DMPs coupled by a formation (eqs 15-17)."""

    def __init__(
        self,
        dmps: Sequence[DiscreteDMP] | Sequence[PeriodicDMP],
        formation: Formation,
        *,
        kappa: float | None = None,
        eta: float | None = None,
        sync: float = 0.0,
        phase_mode: PhaseMode = "per_dof",
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        scheme: Scheme = "euler",
        substeps: int = 1,
    ) -> None: ...
    @property
    def kind(self) -> Literal["discrete", "periodic"]: ...
    @property
    def dmps(self) -> list[DiscreteDMP] | list[PeriodicDMP]:
        """Copies of the agents' DMPs as they stand in the team (shape, tau, start, goal,
        state); the team copied the DMPs it was built from, and changing a copy changes nothing
        in the team."""
    @property
    def formation(self) -> Formation:
        """The formation graph (immutable)."""
    def local_agent(self, id: int) -> LocalAgent:
        """Agent ``id`` as a :class:`LocalAgent`, as it stands in the team (DMP, state, per-DoF
        gains, sync, execution, edges); N agents so made, stepped in lockstep, reproduce the
        team.

        Raises
        ------
        InvalidArgumentError
            ``id`` outside 0..N-1, or a team whose cooperation is switched off or ramping.
        """
    @property
    def n_agents(self) -> int: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def positions(self) -> F64: ...
    @property
    def velocities(self) -> F64: ...
    @property
    def accelerations(self) -> F64: ...
    @property
    def phases(self) -> F64: ...
    @phases.setter
    def phases(self, p: ArrayLike) -> None: ...
    @property
    def coupling(self) -> F64: ...
    @property
    def goals(self) -> F64: ...
    @goals.setter
    def goals(self, g: ArrayLike) -> None: ...
    @property
    def kappa(self) -> F64: ...
    @kappa.setter
    def kappa(self, k: float | ArrayLike) -> None: ...
    @property
    def eta(self) -> F64: ...
    @eta.setter
    def eta(self, e: float | ArrayLike) -> None: ...
    @property
    def sync(self) -> float: ...
    @property
    def cooperation(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def formation_error(self) -> float: ...
    def set_cooperation(self, on: bool, ramp: float = 0.0) -> None: ...
    def reset(self, starts: ArrayLike | None = None, goals: ArrayLike | None = None) -> None: ...
    def step(
        self, dt: float = 0.001, measured: ArrayLike | None = None
    ) -> tuple[F64, F64, F64]: ...
    def rollout(
        self,
        dt: float = 0.001,
        n_steps: int | None = None,
        duration: float | None = None,
        measured: ArrayLike | None = None,
    ) -> TeamRollout: ...

Rollable = Union[CooperativeTeam, DiscreteDMP, PeriodicDMP]

@overload
def rollout_many(
    items: Sequence[CooperativeTeam],
    *,
    dt: float = 0.001,
    n_steps: int | None = None,
    duration: float | None = None,
    threads: int | None = None,
    return_exceptions: Literal[False] = False,
) -> list[TeamRollout]: ...
@overload
def rollout_many(
    items: Sequence[DiscreteDMP | PeriodicDMP],
    *,
    dt: float = 0.001,
    n_steps: int | None = None,
    duration: float | None = None,
    threads: int | None = None,
    return_exceptions: Literal[False] = False,
) -> list[Rollout]: ...
@overload
def rollout_many(
    items: Sequence[Rollable],
    *,
    dt: float = 0.001,
    n_steps: int | None = None,
    duration: float | None = None,
    threads: int | None = None,
    return_exceptions: bool = False,
) -> list[TeamRollout | Rollout | CoopDmpError | RuntimeError]:
    """Roll out many independent teams or DMPs in one call, over threads, GIL released.

    Each item is rolled out from its current state exactly as its own ``rollout(dt=dt,
    n_steps=n_steps, duration=duration)`` would be, bit for bit whatever ``threads`` is, and is
    left at its end state.

    Parameters
    ----------
    items : sequence of CooperativeTeam, DiscreteDMP or PeriodicDMP
        M distinct objects (kinds may be mixed), each with its own parameters, start, goal and
        gains. The same object twice is refused (InvalidArgumentError naming both indices).
    dt : float
        Step (s), finite and > 0, the same for every item. Default 1 ms.
    n_steps : int, optional
        Steps per item; not with ``duration``.
    duration : float, optional
        Seconds per item (finite, >= 0), rounded to whole steps. With neither, each item runs its
        own default: the longest DMP's duration (discrete) or period (periodic).
    threads : int, optional
        Worker threads, 1 to MAX_THREADS; None (default) uses all cores.
    return_exceptions : bool
        False (default): every item still runs, then the first failure (lowest index) is raised,
        with ``index``, ``record`` (its rows up to the failure) and ``results`` (every outcome).
        True: a failing item's exception takes its place in the returned list.

    Returns
    -------
    list
        One TeamRollout (team) or Rollout (DMP) per item, in input order.

    Raises
    ------
    InvalidArgumentError
        A bad argument, before any item runs (no item changes).
    DivergenceError
        An item diverged (``return_exceptions=False``); the others ran to their end.
    RuntimeError
        An item is in use by another thread, or (a bug) an item's rollout panicked.
    """

Saveable = Union[
    DiscreteDMP,
    PeriodicDMP,
    Lwpr,
    Formation,
    CooperativeTeam,
    "LocalAgent",
    Rollout,
    TeamRollout,
]

def to_json(obj: Saveable) -> str:
    """Versioned JSON text of an object's live state.

    Parameters
    ----------
    obj : DiscreteDMP, PeriodicDMP, Lwpr, Formation, CooperativeTeam, LocalAgent, Rollout or TeamRollout
        A team or agent is saved as it stands: per-DoF kappa and eta, goals, starts, phases and
        state, the cooperation switch with any ramp in progress, its clock; a DMP with its state.

    Returns
    -------
    str
        ``{"format": "coopdmp", "kind": ..., "version": 2, ...}``; the loaded object's rollout
        equals this object's bit for bit.

    Raises
    ------
    InvalidArgumentError
        Another type.
    RuntimeError
        The object is in use by another thread.
    """

def from_json(text: str, *, max_bytes: int = ...) -> Saveable:
    """The object saved by to_json (schema version 1 or 2); its ``kind`` picks the class.

    Parameters
    ----------
    text : str
        The JSON document.
    max_bytes : int, optional
        The largest document read (default ``MAX_DOCUMENT_BYTES``, 64 MiB).

    Raises
    ------
    ConfigError
        An unknown version, a malformed, truncated or edited text; the message names the JSON
        path of the bad field, and every value is checked as its setter checks it. A key given
        twice in one object is refused, as is an edit that passes every check but not the
        document's ``checksum`` (a file without that field, e.g. of version 1, loads), and a
        text longer than ``max_bytes``.
    """

class LocalAgent:
    """One robot's cooperative DMP as a local controller (eqs 15-17 for its own n DoFs)."""

    def __init__(
        self,
        dmp: DiscreteDMP | PeriodicDMP,
        id: int,
        edges: Formation | Sequence[tuple[int, float] | tuple[int, float, float]],
        *,
        kappa: float | None = None,
        eta: float | None = None,
        sync: float = 0.0,
        phase_mode: PhaseMode = "per_dof",
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        scheme: Scheme = "euler",
        substeps: int = 1,
    ) -> None: ...
    @property
    def kind(self) -> Literal["discrete", "periodic"]: ...
    @property
    def id(self) -> int: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def neighbours(self) -> list[int]: ...
    @property
    def edges(self) -> list[tuple[int, float, float]]: ...
    @property
    def position(self) -> F64: ...
    @property
    def velocity(self) -> F64: ...
    @property
    def acceleration(self) -> F64: ...
    @property
    def z(self) -> F64: ...
    @property
    def phase(self) -> F64: ...
    @phase.setter
    def phase(self, p: ArrayLike) -> None: ...
    @property
    def coupling(self) -> F64: ...
    @property
    def goal(self) -> F64: ...
    @goal.setter
    def goal(self, g: ArrayLike) -> None: ...
    @property
    def start(self) -> F64: ...
    @property
    def kappa(self) -> F64: ...
    @kappa.setter
    def kappa(self, k: float | ArrayLike) -> None: ...
    @property
    def eta(self) -> F64: ...
    @eta.setter
    def eta(self, e: float | ArrayLike) -> None: ...
    @property
    def sync(self) -> float: ...
    @property
    def held(self) -> bool: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def held_steps(self) -> int: ...
    def hold(self) -> None: ...
    def resume(self) -> None: ...
    def reset(self, start: ArrayLike | None = None, goal: ArrayLike | None = None) -> None: ...
    def step(
        self, dt: float, neighbours: ArrayLike, measured: ArrayLike | None = None
    ) -> tuple[F64, F64, F64]: ...

class Timeline:
    """Pushes, holds and cooperation switches of one run (Section IV); intervals [t0, t1) in s,
    end-effectors 0 and 1. push, hold and cooperation return the timeline, so calls chain."""

    def __init__(self, cooperation: bool = True) -> None: ...
    def push(self, agent: int, t0: float, t1: float, force: ArrayLike) -> Timeline: ...
    def hold(self, agent: int, t0: float, t1: float) -> Timeline: ...
    def cooperation(self, t: float, on: bool) -> Timeline: ...
    def cooperation_on(self, t: float) -> bool: ...
    def is_held(self, agent: int, t: float) -> bool: ...
    @property
    def pushes(self) -> list[tuple[int, float, float, F64]]: ...
    @property
    def holds(self) -> list[tuple[int, float, float]]: ...
    @property
    def switches(self) -> list[tuple[float, bool]]: ...

class SceneRecords:
    """Every step of a scene: t (T,); x, v, xd, vd, command, grip_force (T, 2, 3);
    internal_force, formation_error (T,); held (T, 2) bool; from run_experiment also the team's
    phase and coupling (T, 2, n_dims), else None; with robot="lwr" the arms' joint_angles
    (T, 2, 7) rad and their symmetric joint_limits (7,) rad, else None."""

    @property
    def t(self) -> F64: ...
    @property
    def x(self) -> F64: ...
    @property
    def v(self) -> F64: ...
    @property
    def xd(self) -> F64: ...
    @property
    def vd(self) -> F64: ...
    @property
    def command(self) -> F64: ...
    @property
    def grip_force(self) -> F64: ...
    @property
    def internal_force(self) -> F64: ...
    @property
    def formation_error(self) -> F64: ...
    @property
    def held(self) -> npt.NDArray[np.bool_]: ...
    @property
    def phase(self) -> F64 | None: ...
    @property
    def coupling(self) -> F64 | None: ...
    @property
    def joint_angles(self) -> F64 | None: ...
    @property
    def joint_limits(self) -> F64 | None: ...
    def to_dict(self) -> dict[str, npt.NDArray[np.generic]]: ...
    def __len__(self) -> int: ...

BeamArg = Union[None, bool, dict[str, float]]
Gain = Union[float, ArrayLike]

class SceneKeywords(TypedDict, total=False):
    """The keyword-only arguments :class:`BeamScene` and :func:`run_experiment` share (one list
    in the Rust bindings, ``scene_keywords!``), each with its default when left out."""

    beam: BeamArg  # default True (a 1 kg beam spanning the start grips)
    gravity: bool | ArrayLike  # default False
    mass: Gain  # default 10.0 (Table I, kg); within MASS_RANGE (1e-6 to 1e6 kg)
    damping: Gain  # default 120.0 (Table I, N s/m)
    stiffness: Gain  # default 160.0 (Table I, N/m)
    dt: float  # default 0.001 (s)
    solver_iterations: int | None  # default None (4 with point masses, 2 with arms)
    desired_distance: float | None  # default None (the beam length or the start distance)
    end_effector_radius: float  # default 0.05 (m)
    robot: Literal["point", "lwr"]  # default "point"
    arm_bases: ArrayLike | None  # default None (outboard of the start grips)

class BeamScene:
    """Two impedance-controlled end-effectors (eq 11) in a rapier world, optionally carrying a
    beam on spherical grips (Section IV-D), with a Timeline's disturbances."""

    def __init__(
        self,
        start: ArrayLike | None = None,
        timeline: Timeline | None = None,
        **kwargs: Unpack[SceneKeywords],
    ) -> None: ...
    def step(
        self,
        desired_x: ArrayLike,
        desired_v: ArrayLike | None = None,
        desired_a: ArrayLike | None = None,
    ) -> F64: ...
    def run(
        self,
        desired_x: ArrayLike,
        desired_v: ArrayLike | None = None,
        desired_a: ArrayLike | None = None,
    ) -> None: ...
    @property
    def positions(self) -> F64: ...
    @property
    def velocities(self) -> F64: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def formation_distance(self) -> float: ...
    @property
    def has_beam(self) -> bool: ...
    @property
    def beam_center(self) -> F64 | None: ...
    @property
    def kinetic_energy(self) -> float: ...
    @property
    def timeline(self) -> Timeline: ...
    @property
    def records(self) -> SceneRecords: ...

def run_experiment(
    team: CooperativeTeam,
    timeline: Timeline | None = None,
    *,
    duration: float,
    coupling: Literal["measured", "planned"] = "measured",
    ramp: float = 0.0,
    start: ArrayLike | None = None,
    **kwargs: Unpack[SceneKeywords],
) -> SceneRecords: ...

def arm_bases_beside(start: ArrayLike, goal: ArrayLike) -> F64:
    """Base positions (2, 3) (m) for robot="lwr": each 0.48 m to the right of the middle of its
    grip's path from start[k] to goal[k] ((2, n) arrays, n = 1-3, m) and 0.5 m below it."""


# --- real-time loop (rust/src/py/realtime.rs) -----------------------------------------------

class SceneRobot:
    """The rapier scene in process as the robot of a RealtimeLoop, stepped once per tick."""

    def __init__(
        self,
        start: ArrayLike | None = None,
        *,
        beam: bool = True,
        robot: Literal["point", "lwr"] = "point",
        gravity: ArrayLike | None = None,
    ) -> None: ...

class UdpRobot:
    """A robot in another process over UDP (e.g. a SimRobot); a run connects first."""

    def __init__(self, port: int, *, host: str = "127.0.0.1", connect_timeout: float = 1.0) -> None: ...

class LoopResult:
    """Per-tick arrays and the timing summary of a RealtimeLoop run."""

    t: F64
    x: F64
    xd: F64
    fresh: npt.NDArray[np.bool_]
    holding: npt.NDArray[np.bool_]
    robot_holding: npt.NDArray[np.bool_]
    round_trip_us: F64
    lateness_us: F64
    period_error_us: F64
    compute_us: F64
    summary: dict[str, object]
    realtime: dict[str, str]
    def __len__(self) -> int: ...

class RealtimeLoop:
    """A cooperative team against a robot at a fixed rate, in a Rust thread without the GIL."""

    def __init__(
        self,
        team: CooperativeTeam,
        robot: SceneRobot | UdpRobot,
        rate: float = 1000.0,
        *,
        clocked_by: Literal["host", "robot"] = "host",
        sleep: Literal["sleep_spin", "sleep", "spin"] = "sleep_spin",
        spin_us: float = 100.0,
        catch_up: Literal["skip", "burst", "restart"] = "skip",
        watchdog: int = 20,
        coupling: Literal["measured", "planned"] = "measured",
        priority: int | None = None,
        cpu: int | None = None,
        lock_memory: bool = False,
    ) -> None: ...
    def run(self, duration: float) -> LoopResult: ...

class SimRobot:
    """The simulated UDP robot: the rapier scene at a fixed rate in a Rust thread."""

    def __init__(
        self,
        port: int = 0,
        *,
        host: str = "127.0.0.1",
        rate: float = 1000.0,
        watchdog: int = 20,
        max_command_age: int = 10,
        duration: float = 60.0,
        start: ArrayLike | None = None,
        beam: bool = True,
        robot: Literal["point", "lwr"] = "point",
        gravity: ArrayLike | None = None,
        sleep: Literal["sleep_spin", "sleep", "spin"] = "sleep_spin",
        spin_us: float = 100.0,
        priority: int | None = None,
        cpu: int | None = None,
        lock_memory: bool = False,
    ) -> None: ...
    @property
    def port(self) -> int: ...
    @property
    def running(self) -> bool: ...
    def stop(self) -> dict[str, object]: ...
