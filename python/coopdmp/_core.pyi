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
