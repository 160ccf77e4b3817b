"""Type stubs of the Rust extension ``coopdmp._core``."""

from typing import Literal, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
Formulation = Literal["paper", "ijspeert2013", "pastor2009"]
PhaseMode = Literal["per_dof", "shared"]
Scheme = Literal["euler", "rk4"]
Regression = Literal["ridge", "lwr"]

class CoopDmpError(ValueError): ...
class InvalidArgumentError(CoopDmpError): ...
class RigidityError(CoopDmpError): ...
class ConfigError(CoopDmpError): ...

class DivergenceError(CoopDmpError):
    step: int
    agent: int
    what: str
    value: float

class FitReport(TypedDict):
    n_samples: int
    forcing_rms: F64
    spread: F64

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
    ) -> FitReport: ...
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
        regression: Regression = "ridge",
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
