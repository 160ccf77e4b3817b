"""Type stubs of the Rust extension ``coopdmp._core``."""

from typing import Callable, Literal, Sequence, Union, final, overload

from typing_extensions import Self, Unpack  # typing.Self, typing.Unpack from Python 3.11 on

import numpy as np
import numpy.typing as npt

from coopdmp.types import (
    ArrayLike,
    Demos,
    EquilibriumDict,
    F64,
    FitReport,
    Formulation,
    LwprFields,
    LwprParams,
    PeriodicRegression,
    PhaseMode,
    Regression,
    RigidityPolicy,
    SceneKeywords,
    Scheme,
)

__all__ = [
    "__version__",
    "MAX_STATE",
    "MAX_RECORD_VALUES",
    "CoopDmpError",
    "InvalidArgumentError",
    "RigidityError",
    "DivergenceError",
    "ConfigError",
    "NotFittedError",
    "CoopDmpWarning",
    "FormationWarning",
    "DiscreteDMP",
    "PeriodicDMP",
    "Rollout",
    "Formation",
    "henneberg_edges",
    "equilibria",
    "CooperativeTeam",
    "TeamRollout",
    "rollout_many",
    "MAX_THREADS",
    "Lwpr",
    "to_json",
    "from_json",
    "SCHEMA_VERSION",
    "LocalAgent",
    "Timeline",
    "BeamScene",
    "SceneRecords",
    "run_experiment",
    "arm_bases_beside",
    "RealtimeLoop",
    "LoopResult",
    "SceneRobot",
    "UdpRobot",
    "SimRobot",
]

__version__: str
MAX_STATE: float  # 1e12: bound of every DMP/team state entry (m, rad); beyond it DivergenceError
MAX_RECORD_VALUES: int  # 2**28: most float64 values one rollout (or rollout_many) records (2 GiB)
MAX_THREADS: int  # 1024: most worker threads rollout_many may use
SCHEMA_VERSION: int  # 2: the JSON schema version to_json writes (from_json reads 1 and 2)

class CoopDmpError(ValueError): ...
class InvalidArgumentError(CoopDmpError): ...
class NotFittedError(InvalidArgumentError): ...
class RigidityError(CoopDmpError): ...
class ConfigError(CoopDmpError): ...
class CoopDmpWarning(UserWarning): ...
class FormationWarning(CoopDmpWarning): ...

class DivergenceError(CoopDmpError):
    step: int
    agent: int
    what: str
    value: float
    record: "Rollout | TeamRollout"  # set by rollouts: the rows up to the last finite state
    index: int  # set by rollout_many: the failing item
    results: "list[Rollout | TeamRollout | CoopDmpError | RuntimeError]"  # set by rollout_many

@final
class Lwpr:
    """Incremental LWPR for a scalar input and output (Vijayakumar, D'Souza, Schaal 2005).

    Defaults: w_gen 0.1, w_prune 1.0 (never prunes), penalty 1e-6, forgetting 0.999 -> 0.99999
    with tau_lambda 0.99, init_d 1000 (1/norm_in^2), init_alpha 2, norm_in 1; meta learning off.
    """

    def __new__(
        cls,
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
    ) -> Self: ...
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

@final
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
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        *,
        y0: ArrayLike | None = None,
    ) -> None:
        """Restart at ``start`` towards ``goal`` with initial ``velocity``; phase and time reset.

        Parameters
        ----------
        start : array_like, shape (n_dims,), optional
            Start position (m); default the start of the last movement.
        goal : array_like, shape (n_dims,), optional
            Goal (m); default unchanged.
        velocity : array_like, shape (n_dims,), optional
            Initial velocity (m/s); default at rest.
        y0 : array_like, optional
            Deprecated alias of ``start`` (DeprecationWarning); not with ``start``.

        Raises
        ------
        InvalidArgumentError
            A wrong shape, a non-finite or out-of-range entry, or both ``start`` and ``y0``.
        """
    def step(self, dt: float = 0.001, measured: ArrayLike | None = None) -> tuple[F64, F64, F64]: ...
    def rollout(
        self, dt: float = 0.001, n_steps: int | None = None, duration: float | None = None
    ) -> Rollout: ...

@final
class DiscreteDMP(_Dmp):
    """Discrete DMP over n_dims DoFs (eqs 1-4, feedback eqs 12-14)."""

    def __new__(
        cls,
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
    ) -> Self: ...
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
    def tau(self, tau: float) -> None: ...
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

@final
class PeriodicDMP(_Dmp):
    """Periodic DMP over n_dims DoFs (eqs 5-8)."""

    def __new__(
        cls,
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
    ) -> Self: ...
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
    def omega(self, omega: float) -> None: ...
    @property
    def period(self) -> float: ...
    @property
    def amplitude(self) -> F64: ...
    @amplitude.setter
    def amplitude(self, r: ArrayLike) -> None: ...
    @property
    def centres(self) -> F64: ...

@final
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

@final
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
    @property
    def formation_error(self) -> F64:
        """Formation error of each row, shape (T,), dimensionless.

        The largest relative distance error over the formation's edges,
        ``max_(i,j) | |x_i - x_j| - d_ij | / d_ij``, of the row's desired positions ``x``: how
        far the row is from the minimum of the potential of eq (9) (0 when every edge holds its
        distance). The same measure as :attr:`CooperativeTeam.formation_error`.
        """
    def to_dict(self) -> dict[str, F64]:
        """The arrays keyed by attribute name (t, x, v, a, phase, coupling, formation_error;
        the same arrays, not copies)."""

@final
class CooperativeTeam:
    """N robots x n DoFs of DMPs coupled by a formation (eqs 15-17)."""

    def __new__(
        cls,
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
    ) -> Self: ...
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
    @property
    def tau(self) -> F64:
        """Each agent's time constant tau (s), shape (N,). Change them together with
        :meth:`scale_time`."""
    def scale_time(self, factor: float) -> None:
        """Replay the team ``factor`` times slower (``factor > 1``) or faster (``< 1``) from
        where it stands.

        Every agent's tau is multiplied by ``factor``; ``sync`` (rad/(m^2 s)) and the rate of a
        cooperation ramp in progress (1/s) are divided by it. Eqs (15)-(17) are then the
        unscaled ones in the time ``t / factor``: the same paths, each point reached
        ``factor`` times later (velocities divided by ``factor``, accelerations by
        ``factor**2``). Elapsed time is not rescaled and ``dt`` stays yours. The scaled values
        are live state: :func:`to_json` saves them and a loaded team replays bit for bit.

        Parameters
        ----------
        factor : float
            Time stretch, finite and > 0 (dimensionless).

        Raises
        ------
        InvalidArgumentError
            ``factor`` not finite and > 0, or a scaled tau that is not (nothing changes).
        """
    def set_cooperation(self, on: bool, ramp: float = 0.0) -> None: ...
    def reset(self, starts: ArrayLike | None = None, goals: ArrayLike | None = None) -> None:
        """Restart every agent at ``starts`` (N, n) m (default: the DMPs' starts) towards
        ``goals`` (N, n) m (default: unchanged), at rest, phases and time reset.

        Warns
        -----
        FormationWarning
            New goals whose distances differ from the formation's (naming the edge and the
            mismatch in m), or new starts where two neighbours coincide.
        """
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

_Rollable = Union[CooperativeTeam, DiscreteDMP, PeriodicDMP]

@overload
def rollout_many(
    items: Sequence[CooperativeTeam],
    *,
    dt: float = 0.001,
    n_steps: int | None = None,
    duration: float | None = None,
    threads: int | None = None,
    return_exceptions: Literal[False] = False,
    progress: bool | Callable[[int, int], object] = False,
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
    progress: bool | Callable[[int, int], object] = False,
) -> list[Rollout]: ...
@overload
def rollout_many(
    items: Sequence[_Rollable],
    *,
    dt: float = 0.001,
    n_steps: int | None = None,
    duration: float | None = None,
    threads: int | None = None,
    return_exceptions: bool = False,
    progress: bool | Callable[[int, int], object] = False,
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
    progress : bool or callable
        True: a progress bar (tqdm if installed, else a stderr line); a callable: called as
        ``progress(done, total)`` from the calling thread about every 0.1 s. Progress is also
        logged (INFO) to the ``logging`` logger ``"coopdmp"`` when that is enabled. Records are
        the same either way.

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

_Saveable = Union[
    DiscreteDMP,
    PeriodicDMP,
    Lwpr,
    Formation,
    CooperativeTeam,
    "LocalAgent",
    Rollout,
    TeamRollout,
]

def to_json(obj: _Saveable) -> str:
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

def from_json(text: str) -> _Saveable:
    """The object saved by to_json (schema version 1 or 2); its ``kind`` picks the class.

    Raises
    ------
    ConfigError
        An unknown version, a malformed, truncated or edited text; the message names the JSON
        path of the bad field, and every value is checked as its setter checks it.
    """

@final
class LocalAgent:
    """One robot's cooperative DMP as a local controller (eqs 15-17 for its own n DoFs)."""

    def __new__(
        cls,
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
    ) -> Self: ...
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
    @property
    def tau(self) -> float:
        """The time constant tau (s) of the agent's DMP; change it with :meth:`scale_time`."""
    def scale_time(self, factor: float) -> None:
        """Replay the agent ``factor`` times slower (> 1) or faster (< 1): tau times
        ``factor``, ``sync`` divided by it, as :meth:`CooperativeTeam.scale_time`.

        Raises
        ------
        InvalidArgumentError
            ``factor`` not finite and > 0, or a scaled tau that is not.
        """
    def hold(self) -> None: ...
    def resume(self) -> None: ...
    def reset(self, start: ArrayLike | None = None, goal: ArrayLike | None = None) -> None: ...
    def step(
        self, dt: float, neighbours: ArrayLike, measured: ArrayLike | None = None
    ) -> tuple[F64, F64, F64]: ...

@final
class Timeline:
    """Pushes, holds and cooperation switches of one run (Section IV); intervals [t0, t1) in s,
    end-effectors 0 and 1. push, hold and cooperation return the timeline, so calls chain."""

    def __new__(cls, cooperation: bool = True) -> Self: ...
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
    def initial_cooperation(self) -> bool:
        """Whether cooperation is on before the first switch (the constructor's argument)."""
    @property
    def switches(self) -> list[tuple[float, bool]]: ...

@final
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
    @staticmethod
    def _from_dict(d: dict[str, npt.NDArray[np.generic]]) -> SceneRecords:
        """Records from :meth:`to_dict`'s dict (copies, shapes and dtypes checked); what
        ``pickle`` and ``copy`` use."""
    def __len__(self) -> int: ...

@final
class BeamScene:
    """Two impedance-controlled end-effectors (eq 11) in a rapier world, optionally carrying a
    beam on spherical grips (Section IV-D), with a Timeline's disturbances."""

    def __new__(
        cls,
        start: ArrayLike | None = None,
        timeline: Timeline | None = None,
        **kwargs: Unpack[SceneKeywords],
    ) -> Self: ...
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

@final
class SceneRobot:
    """The rapier scene in process as the robot of a RealtimeLoop, stepped once per tick."""

    def __new__(
        cls,
        start: ArrayLike | None = None,
        *,
        beam: bool = True,
        robot: Literal["point", "lwr"] = "point",
        gravity: ArrayLike | None = None,
    ) -> Self: ...

@final
class UdpRobot:
    """A robot in another process over UDP (e.g. a SimRobot); a run connects first."""

    def __new__(cls, port: int, *, host: str = "127.0.0.1", connect_timeout: float = 1.0) -> Self: ...

@final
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
    def to_dict(self) -> dict[str, object]:
        """Every field keyed by name (the same objects, not copies)."""
    @staticmethod
    def _from_dict(d: dict[str, object]) -> LoopResult:
        """A result from :meth:`to_dict`'s dict (copies); what ``pickle`` and ``copy`` use."""

@final
class RealtimeLoop:
    """A cooperative team against a robot at a fixed rate, in a Rust thread without the GIL."""

    def __new__(
        cls,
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
    ) -> Self: ...
    def run(self, duration: float) -> LoopResult: ...

@final
class SimRobot:
    """The simulated UDP robot: the rapier scene at a fixed rate in a Rust thread."""

    def __new__(
        cls,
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
    ) -> Self: ...
    @property
    def port(self) -> int: ...
    @property
    def running(self) -> bool: ...
    def stop(self) -> dict[str, object]: ...
