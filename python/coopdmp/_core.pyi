"""Type stubs of the Rust extension ``coopdmp._core``."""

import os
from typing import Callable, Literal, Sequence, Union, final, overload

from typing_extensions import Self, Unpack  # typing.Self, typing.Unpack from Python 3.11 on

import numpy as np
import numpy.typing as npt

from coopdmp.types import (
    ArrayLike,
    Demos,
    EquilibriumDict,
    EquilibriumSearchDict,
    F64,
    FitReport,
    Formulation,
    LwprFields,
    LwprParams,
    OrientationEquilibriumDict,
    PairInternalDict,
    PeriodicRegression,
    PhaseMode,
    PointSplitDict,
    Regression,
    RigidityPolicy,
    SceneKeywords,
    Scheme,
)

__all__ = [
    "__version__",
    "MAX_STATE",
    "MAX_RECORD_VALUES",
    "TIME_CONSTANT_RANGE",
    "MASS_RANGE",
    "GAIN_RANGE",
    "MAX_DOCUMENT_BYTES",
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
    "equilibrium_search",
    "RigidGrasp",
    "PointGrasp",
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
    "read_urdf",
    "RealtimeLoop",
    "LoopResult",
    "SceneRobot",
    "UdpRobot",
    "SimRobot",
    "AgentLoop",
    "StateGuard",
    "pack_state",
    "unpack_state",
    "GUARD_REASONS",
    "SEQ_SLACK",
    "REANCHOR_PERIODS",
    "_CallFloor",
    "QuaternionDMP",
    "PeriodicQuaternionDMP",
    "PoseDMP",
    "PoseTeam",
    "quat_from_matrix",
    "matrix_from_quat",
    "NORM_TOLERANCE",
]

__version__: str
MAX_STATE: float  # 1e12: bound of every DMP/team state entry (m, rad); beyond it DivergenceError
TIME_CONSTANT_RANGE: tuple[float, float]  # (1e-6, 1e6): tau in s, Omega in rad/s
MASS_RANGE: tuple[float, float]  # (1e-6, 1e6) kg: a scene's end-effector and beam masses
GAIN_RANGE: tuple[float, float]  # (1e-9, 1e9): alpha, beta, kappa of equilibria()
MAX_DOCUMENT_BYTES: int  # 64 MiB: the largest text from_json and load read unless max_bytes is given
MAX_RECORD_VALUES: int  # 2**28: most float64 values one rollout (or rollout_many) records (2 GiB)
MAX_THREADS: int  # 1024: most worker threads rollout_many may use
SCHEMA_VERSION: int  # 2: the JSON schema version to_json writes (from_json reads 1 and 2)
GUARD_REASONS: tuple[str, ...]  # why a received state is dropped, in the order of the checks
SEQ_SLACK: int  # 52: steps a sender may run ahead of its time stamps (REANCHOR_PERIODS + 2)
REANCHOR_PERIODS: int  # 50: lateness (periods) after which an agent's loop re-anchors its schedule

class CoopDmpError(ValueError):
    """Root of every coopdmp error (a ValueError)."""
class InvalidArgumentError(CoopDmpError):
    """An argument had the wrong shape, a non-finite value or a value out of range."""
class NotFittedError(InvalidArgumentError):
    """A DMP that has learned nothing (no fit, no weights; a discrete one with its goal at its start) was given where a fitted one is needed."""
class RigidityError(CoopDmpError):
    """A formation graph is not rigid where rigidity was required."""
class ConfigError(CoopDmpError):
    """A configuration file or saved model is malformed or of another version."""
class CoopDmpWarning(UserWarning):
    """Root of every coopdmp warning (a UserWarning)."""
class FormationWarning(CoopDmpWarning):
    """Goals that do not hold the formation's distances, neighbours at the same position (their coupling has no direction), or a formation graph that is not rigid."""

class DivergenceError(CoopDmpError):
    """A state became non-finite or left ``MAX_STATE``.

    Attributes
    ----------
    step : int
        The step (since the last reset) at which it happened.
    agent : int
        The agent (0 for a lone DMP).
    what : str
        Which quantity ('position', 'velocity', 'phase', ...).
    value : float
        Its value.
    record : Rollout or TeamRollout
        Set by rollouts: the rows up to the last finite state.
    index : int
        Set by rollout_many: the failing item.
    results : list
        Set by rollout_many: every item's outcome.
    """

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
    Inputs and targets must be finite with ``|v| <= MAX_STATE``; a prediction that would not be
    finite is an InvalidArgumentError (an empty model predicts 0 with an infinite bound).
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
    ) -> Self:
        """Incremental Locally Weighted Projection Regression for a scalar input and output
        (Vijayakumar, D'Souza, Schaal 2005), the learner of the paper's forcing term.

        Every parameter is keyword-only and dimensionless unless said otherwise.

        Parameters
        ----------
        w_gen : float, default 0.1
            Activation threshold in (0, 1): a sample that activates no field above it creates one.
        w_prune : float, default 1.0
            Activation in (w_gen, 1]: of two fields both activated above it one is pruned; 1.0 never
            prunes.
        penalty : float, default 1e-6
            Penalty (>= 0) on the distance metric's size, against fields shrinking without bound.
        init_lambda : float, default 0.999
            Forgetting factor of a new field, in (0, 1].
        final_lambda : float, default 0.99999
            Forgetting factor that ``init_lambda`` tends to, in (0, 1].
        tau_lambda : float, default 0.99
            Rate of that schedule, in [0, 1): lambda <- tau_lambda lambda + (1 - tau_lambda)
            final_lambda after each update.
        init_d : float, default 1000.0
            Initial distance metric of a field (1/norm_in^2), > 0: 1000 is a half width of 0.037
            of a unit input range.
        init_alpha : float, default 2.0
            Learning rate of the distance metric, >= 0 (0 keeps every field at ``init_d``).
        norm_in : float, default 1.0
            Input scale (units of x), > 0: distances are measured in ``x / norm_in``.
        capacity : int, default 64
            Fields preallocated, >= 0: updates do not allocate until the model holds more.

        Raises
        ------
        InvalidArgumentError
            A value out of its range (named), e.g. ``w_prune <= w_gen``."""
    def update(self, x: float, y: float, rho: float = 1.0) -> None:
        """Learn one sample ``(x, y)``.

        Parameters
        ----------
        x : float
            Input (units of ``norm_in``), finite, within MAX_STATE.
        y : float
            Target output, finite, within MAX_STATE.
        rho : float, default 1.0
            Importance of the sample, > 0: every field weighs it by ``rho`` times its activation
            (field creation ignores it).

        Raises
        ------
        InvalidArgumentError
            A non-finite value or one beyond MAX_STATE, ``rho <= 0``, or an ``x`` that needs a new
            field when the model already holds the most it may."""
    def update_batch(self, x: ArrayLike, y: ArrayLike) -> None:
        """Learn every sample of ``x`` and ``y`` in order, in one Rust call with the GIL released
        (the same model as calling :meth:`update` on each).

        Parameters
        ----------
        x : array_like, shape (N,)
            Inputs (units of ``norm_in``), finite, within MAX_STATE.
        y : array_like, shape (N,)
            Target outputs, finite, within MAX_STATE, as many as ``x``.

        Raises
        ------
        InvalidArgumentError
            Arrays of other shapes or lengths, a value that is not finite or beyond MAX_STATE
            (nothing is learned then), or an input that needs a field beyond the most a model
            may hold."""
    @overload
    def predict(self, x: float) -> tuple[float, float]: ...
    @overload
    def predict(self, x: ArrayLike) -> tuple[F64, F64]:
        """Prediction and confidence bound at ``x``.

        Parameters
        ----------
        x : float or array_like, shape (N,)
            Input(s) (units of ``norm_in``), finite, within MAX_STATE.

        Returns
        -------
        y, conf : float, or ndarray of shape (N,)
            The prediction and its confidence bound (one standard deviation, units of y): floats
            for a float ``x``, arrays for an array.

        Raises
        ------
        InvalidArgumentError
            A non-finite ``x``, one beyond MAX_STATE, or one where the prediction is not finite
            (the message names the index)."""
    @property
    def n_fields(self) -> int:
        """Number of receptive fields (int, >= 0)."""
    @property
    def n_updates(self) -> int:
        """Samples learned (int, >= 0; one per sample whatever its ``rho``)."""
    @property
    def fields(self) -> LwprFields:
        """The receptive fields, sorted by centre: a dict of 1-D arrays ``centre``, ``d`` (distance
        metric, 1/x^2), ``slope``, ``offset`` (local model at the centre), ``sum_w``, ``n_data``."""
    @property
    def params(self) -> LwprParams:
        """The meta-parameters as a dict (the constructor's keywords but ``capacity``, and ``meta``)."""

@final
class Rollout:
    """Record of a rollout: t (T,), x, v, a, phase (T, n_dims)."""

    @property
    def t(self) -> F64:
        """Time of each sample (s), shape (T,)."""
    @property
    def x(self) -> F64:
        """Positions (m), shape (T, n_dims)."""
    @property
    def v(self) -> F64:
        """Velocities (m/s), shape (T, n_dims)."""
    @property
    def a(self) -> F64:
        """Accelerations (m/s^2), shape (T, n_dims)."""
    @property
    def phase(self) -> F64:
        """Phases (s_k or phi_k), shape (T, n_dims)."""
    def __len__(self) -> int: ...
    def to_dict(self) -> dict[str, F64]:
        """The arrays keyed by attribute name (t, x, v, a, phase; the same arrays, not copies)."""

class _Dmp:
    @property
    def n_dims(self) -> int:
        """Number of DoFs (int, >= 1)."""
    @property
    def n_basis(self) -> int:
        """Kernels per DoF (int, >= 1)."""
    @property
    def weights(self) -> F64:
        """Weights, shape (n_dims, n_basis). Settable."""
    @weights.setter
    def weights(self, w: ArrayLike) -> None: ...
    @property
    def goal(self) -> F64:
        """Goal g (m), shape (n_dims,). Settable mid-run."""
    @goal.setter
    def goal(self, g: ArrayLike) -> None: ...
    @property
    def start(self) -> F64:
        """Start of the current movement (m), shape (n_dims,)."""
    @property
    def alpha(self) -> float:
        """alpha of eq (1), dimensionless."""
    @property
    def beta(self) -> float:
        """beta of eq (1), dimensionless."""
    @property
    def position(self) -> F64:
        """Current position x (m), shape (n_dims,)."""
    @property
    def velocity(self) -> F64:
        """Current velocity (m/s), shape (n_dims,)."""
    @property
    def acceleration(self) -> F64:
        """Current acceleration (m/s^2), shape (n_dims,)."""
    @property
    def phase(self) -> F64:
        """Current phase of every DoF (s_k, or phi_k in rad), shape (n_dims,)."""
    @property
    def time(self) -> float:
        """Time since the last reset (s)."""
    @property
    def phase_mode(self) -> PhaseMode:
        """Phase mode: 'per_dof' or 'shared'."""
    @property
    def scheme(self) -> Scheme:
        """Integration scheme: 'euler' or 'rk4'."""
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
    def step(self, dt: float = 0.001, measured: ArrayLike | None = None) -> tuple[F64, F64, F64]:
        """Advance by one step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured : array_like, shape (n_dims,), optional
            The measured position x~ (m) of the feedback of eqs (13)-(14).

        Returns
        -------
        position, velocity, acceleration : ndarray, shape (n_dims,)
            m, m/s and m/s^2 after the step.

        Raises
        ------
        InvalidArgumentError
            A bad ``dt`` or ``measured``.
        DivergenceError
            The state left ``MAX_STATE`` or an output became non-finite."""
    def step_into(
        self, out: F64, dt: float = 0.001, measured: ArrayLike | None = None
    ) -> None:
        """The step of :meth:`step`, written into ``out`` instead of three new arrays. Nothing
        is allocated per call (the step for loops driven from Python at kHz rates).

        Parameters
        ----------
        out : ndarray, shape (3, n_dims)
            Writeable, C-contiguous float64: receives the position (m), velocity (m/s) and
            acceleration (m/s^2) after the step in its rows.
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured : array_like, shape (n_dims,), optional
            The measured position x~ (m) of the feedback of eqs (13)-(14); read in place when
            it is a C-contiguous float64 array.

        Raises
        ------
        InvalidArgumentError
            An ``out`` of another shape, dtype or layout, or not writeable (checked before
            the step, so a refused call changes nothing); a bad ``dt`` or ``measured``.
        DivergenceError
            The state left ``MAX_STATE`` or an output became non-finite."""
    def rollout(
        self,
        dt: float = 0.001,
        n_steps: int | None = None,
        duration: float | None = None,
        *,
        record_every: int | None = None,
    ) -> Rollout:
        """Run open loop from the current state, with the GIL released; Ctrl-C stops it within
        about 20 ms (KeyboardInterrupt, the DMP left where it stopped).

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        n_steps : int, optional
            Steps to run; not with ``duration``.
        duration : float, optional
            Seconds to run, rounded to whole steps; with neither, the learned movement's
            duration (discrete) or period (periodic).
        record_every : int, default 1
            Steps between recorded rows: the current state, the state after every
            ``record_every``-th step and after the last step are kept (the same rows, bit for
            bit, as the full record's rows 0, k, 2k, ... and its last).

        Returns
        -------
        Rollout
            ``n_steps + 1`` samples (fewer with ``record_every``), the current state first.

        Raises
        ------
        InvalidArgumentError
            A bad argument, or a record over ``MAX_RECORD_VALUES``.
        DivergenceError
            The DMP diverged; its ``record`` holds the rows up to the last finite state."""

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
    ) -> Self:
        """A discrete DMP over ``n_dims`` Cartesian DoFs (eqs 1-4, feedback eqs 12-14).

        Parameters
        ----------
        n_dims : int, default 1
            DoFs, >= 1 (the weights n_dims x n_basis within a size bound).
        n_basis : int, default 50
            Gaussian kernels per DoF, 1 to 1000 (MAX_BASIS).
        alpha : float, default 25.0
            Damping of the transformation system (eq 1), dimensionless, in GAIN_RANGE (1e-9 to 1e9).
        beta : float, optional
            Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4`` (critically damped).
        gamma : float, optional
            Decay of the canonical system (eq 4), 1e-9 to 700 (the phase at ``t = tau``, exp(-gamma),
            stays a normal float); default ln(100) (phase 0.01 at ``t = tau``).
        tau : float, optional
            Time constant (s), > 0; default 1 s, replaced by the first demonstration's duration
            on :meth:`fit` unless given here.
        formulation : {'paper', 'ijspeert2013', 'pastor2009'}, default 'paper'
            The forcing formulation (the paper's eq 3, or with the ``(g - x0)`` factor, or Pastor
            2009's).
        overlap : float, default 0.5
            Value at which neighbouring kernels cross, in (0, 1).
        phase_mode : {'per_dof', 'shared'}, default 'per_dof'
            One phase per DoF or one shared phase.
        alpha_err, gamma_err : float, default 0.0
            Tracking feedback gains of eqs (13)-(14) (dimensionless, 1/m^2), 0 to 1e9.
        scheme : {'euler', 'rk4'}, default 'euler'
            Fixed-step integration.
        substeps : int, default 1
            Integration substeps per step (1 to 1000).

        Raises
        ------
        InvalidArgumentError
            A value out of its range (named)."""
    @staticmethod
    def paper(n_dims: int = 1, n_basis: int = 50) -> DiscreteDMP:
        """The paper's Table I parameters (alpha = 5, beta = 0.01, gamma = 0.01, tau = 1/20 s: Table
        I's "tau = 20 1/s" read as the rate 1/tau).

        Parameters
        ----------
        n_dims : int, default 1
            DoFs, >= 1.
        n_basis : int, default 50
            Gaussian kernels per DoF, 1 to 1000 (MAX_BASIS).

        Returns
        -------
        DiscreteDMP
            Unfitted (zero weights), the paper's other settings at the constructor's defaults.

        Raises
        ------
        InvalidArgumentError
            A count out of its range."""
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
        progress: bool | Callable[[int, int], object] = False,
    ) -> FitReport:
        """Learn the forcing term from one demonstration or several.

        Unless ``tau`` was given to the constructor, tau becomes the first demonstration's
        duration. Start and goal become the first demonstration's first and last samples.

        Parameters
        ----------
        t : array_like, shape (T,), or a list of them
            Sample times (s), increasing.
        y : array_like, shape (T, n_dims), or a list of them
            Positions (m).
        yd, ydd : array_like, shape (T, n_dims), optional
            Velocities (m/s) and accelerations (m/s^2), both or neither; default finite
            differences.
        regression : {'ridge', 'lwr', 'lwpr'}, default 'ridge'
            'lwpr' is the paper's learner: one LWPR model per DoF replaces the kernels.
        ridge : float, default 1e-9
            Relative ridge regularisation (ridge and lwr).
        lwpr : dict, optional
            :class:`Lwpr` parameters over the kernel-budget defaults (as many fields as
            ``n_basis``; see docs/learning.md).
        progress : bool or callable, default False
            True: a progress bar over the demonstrations (tqdm if installed, else a stderr line);
            a callable: called as ``progress(done, total)`` as demonstrations are learned. An
            'lwpr' fit, which learns one demonstration after another, also logs its progress at
            INFO level to the ``"coopdmp"`` logger when that is enabled (see
            :mod:`coopdmp.progress`); 'ridge' and 'lwr' learn all at once in one solve. The fit
            is the same either way.

        Returns
        -------
        FitReport
            ``n_samples``; ``forcing_rms`` and ``spread`` per DoF; ``replay_error`` per
            demonstration (see :class:`coopdmp.types.FitReport`). The fit's summary goes to the
            ``coopdmp`` logger as one INFO record at the end (after an 'lwpr' fit's progress).

        Raises
        ------
        InvalidArgumentError
            A bad shape, a non-finite sample, times not increasing, an unknown regression, a
            ``progress`` that is neither a bool nor a callable.

        Warns
        -----
        UserWarning
            A replay error above 5 % (a poor fit: more kernels or a smoother demonstration)."""
    def begin_stream(
        self, duration: float | None = None, *, lwpr: LwprParams | None = None
    ) -> None:
        """Start learning the forcing term by LWPR from a demonstration recorded now, sample by
        sample (:meth:`stream_sample`, then :meth:`end_stream`). The DMP is unchanged until
        :meth:`end_stream`.

        Parameters
        ----------
        duration : float, optional
            The expected length of the recording (s), finite and > 0; it becomes tau. Default:
            tau as given to the constructor, or else the current one.
        lwpr : dict, optional
            :class:`Lwpr` parameters over the kernel-budget defaults (see docs/learning.md).

        Raises
        ------
        InvalidArgumentError
            A bad ``duration``, an unknown or out-of-range LWPR parameter."""
    def stream_sample(
        self,
        t: float,
        y: ArrayLike,
        yd: ArrayLike | None = None,
        ydd: ArrayLike | None = None,
    ) -> None:
        """Learn one recorded sample of the stream begun by :meth:`begin_stream`.

        Parameters
        ----------
        t : float
            Time (s), finite, increasing from sample to sample.
        y : array_like, shape (n_dims,)
            Position (m), finite.
        yd, ydd : array_like, shape (n_dims,), optional
            Velocity (m/s) and acceleration (m/s^2), both or neither; default online finite
            differences.

        Raises
        ------
        InvalidArgumentError
            No stream begun, a bad shape or a non-finite value, a time not after the last one."""
    def end_stream(self) -> FitReport:
        """Give the DMP the learned forcing term (start = first sample, goal = last)."""
    @property
    def forcing_model(self) -> Literal["rbf", "lwpr"]:
        """What represents the forcing term: 'rbf' (weights) or 'lwpr'."""
    @property
    def lwpr_models(self) -> list[Lwpr]:
        """The LWPR models (copies), one per DoF, of a DMP learned with 'lwpr'; empty otherwise."""
    @property
    def tau(self) -> float:
        """Time constant tau (s) of ``tau z' = ...``. Settable: doubling it plays the same path twice
        as slowly."""
    @tau.setter
    def tau(self, tau: float) -> None:
        """Time constant in s, within TIME_CONSTANT_RANGE (1e-6 to 1e6 s)."""
    @property
    def gamma(self) -> float:
        """gamma of eq (4), dimensionless."""
    @property
    def formulation(self) -> Formulation:
        """The forcing formulation: 'paper', 'ijspeert2013' or 'pastor2009'."""
    @property
    def centres(self) -> F64:
        """Kernel centres in the phase s (decreasing), shape (n_basis,)."""
    @property
    def widths(self) -> F64:
        """Kernel widths h (eq 3), shape (n_basis,)."""
    @property
    def duration(self) -> float:
        """Nominal duration (s) of the learned movement at the current tau."""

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
    ) -> Self:
        """A periodic DMP over ``n_dims`` DoFs (eqs 5-8, feedback eqs 12-14 on the phase phi).

        Parameters
        ----------
        n_dims : int, default 1
            DoFs, >= 1 (the weights n_dims x n_basis within a size bound).
        n_basis : int, default 25
            von Mises kernels per DoF, 1 to 1000 (MAX_BASIS).
        alpha : float, default 25.0
            Damping of the transformation system (eq 6), in GAIN_RANGE (1e-9 to 1e9).
        beta : float, optional
            Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
        omega : float, optional
            Frequency Omega (rad/s, eq 8), > 0; default 2 pi, or estimated by :meth:`fit` when
            not given.
        overlap : float, default 0.5
            Value at which neighbouring kernels cross, in (0, 1).
        phase_mode : {'per_dof', 'shared'}, default 'per_dof'
            One phase per DoF or one shared phase.
        alpha_err, gamma_err : float, default 0.0
            Tracking feedback gains of eqs (13)-(14), 0 to 1e9.
        scheme : {'euler', 'rk4'}, default 'euler'
            Fixed-step integration.
        substeps : int, default 1
            Integration substeps per step (1 to 1000).

        Raises
        ------
        InvalidArgumentError
            A value out of its range (named)."""
    @staticmethod
    def paper(n_dims: int = 1, n_basis: int = 25) -> PeriodicDMP:
        """The paper's Table I parameters (alpha = 5, beta = 0.01, Omega = 1 rad/s).

        Parameters
        ----------
        n_dims : int, default 1
            DoFs, >= 1.
        n_basis : int, default 25
            Von Mises kernels per DoF, 1 to 1000 (MAX_BASIS).

        Returns
        -------
        PeriodicDMP
            Unfitted (zero weights), the paper's other settings at the constructor's defaults.

        Raises
        ------
        InvalidArgumentError
            A count out of its range."""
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
    ) -> FitReport:
        """Learn from one periodic demonstration or several (each starting at the same point of the
        cycle).

        Parameters
        ----------
        t : array_like, shape (T,), or a list of them
            Sample times (s), increasing.
        y : array_like, shape (T, n_dims), or a list of them
            Positions (m).
        yd, ydd : array_like, shape (T, n_dims), optional
            Velocities (m/s) and accelerations (m/s^2), both or neither; default finite
            differences.
        omega : float, optional
            The demonstration's frequency (rad/s), > 0; default the constructor's ``omega`` if
            one was given, else estimated from the data (needs about 1.5 cycles).
        regression : {'ridge', 'lwr'}, default 'ridge'
            The batch regression of the kernel weights.
        ridge : float, default 1e-9
            Relative ridge regularisation.

        Returns
        -------
        FitReport
            As :meth:`DiscreteDMP.fit`'s (see :class:`coopdmp.types.FitReport`). One INFO record
            goes to the ``coopdmp`` logger.

        Raises
        ------
        InvalidArgumentError
            A bad shape, a non-finite sample, times not increasing, an unknown regression, an
            ``omega`` that is not finite and > 0 or that cannot be estimated."""
    @property
    def omega(self) -> float:
        """Frequency Omega (rad/s). Settable."""
    @omega.setter
    def omega(self, omega: float) -> None:
        """Frequency in rad/s, within TIME_CONSTANT_RANGE (1e-6 to 1e6 rad/s)."""
    @property
    def period(self) -> float:
        """Period 2 pi / Omega (s)."""
    @property
    def amplitude(self) -> F64:
        """Amplitude r per DoF (eq 5), 1 = as demonstrated. Settable."""
    @amplitude.setter
    def amplitude(self, r: ArrayLike) -> None: ...
    @property
    def centres(self) -> F64:
        """Kernel centres in phi (rad), shape (n_basis,)."""

@final
class Formation:
    """Undirected neighbour graph with desired distances d_ij (m) and gains delta_ij (eqs 9-10)."""

    @staticmethod
    def from_edges(
        n_agents: int, n_dims: int, edges: Sequence[tuple[int, int, float, float]]
    ) -> Formation:
        """Formation from explicit edges.

        Parameters
        ----------
        n_agents : int
            Agents N (>= 1).
        n_dims : int
            Workspace dimension n (>= 1).
        edges : sequence of (i, j, d_ij, delta_ij)
            Agent indices (0-based, either order), desired distance d_ij (m, > 0) and gain
            delta_ij of eq (10) (dimensionless, > 0, typically 1).

        Returns
        -------
        Formation

        Raises
        ------
        InvalidArgumentError
            An index out of range, a self-edge, a pair given twice, or a distance or gain that is
            not a finite value > 0."""
    @staticmethod
    def from_positions(
        positions: ArrayLike,
        edges: Sequence[tuple[int, int]] | None = None,
        gain: float = 1.0,
        rigidity: RigidityPolicy = "refuse",
    ) -> Formation:
        """Formation whose desired distances are those of ``positions``, e.g. the goals.

        Parameters
        ----------
        positions : array_like, shape (N, n)
            Agent positions (m), finite; N >= 1 agents in n >= 1 dimensions.
        edges : sequence of (int, int), optional
            Agent pairs ``(i, j)`` (0-based, either order). Default (None): a minimally rigid set
            proposed by Henneberg steps (:func:`henneberg_edges`).
        gain : float, default 1.0
            delta_ij of eq (10) on every edge (dimensionless, > 0).
        rigidity : {'refuse', 'warn', 'ignore'}, default 'refuse'
            What a given graph that is not infinitesimally rigid at ``positions`` gives: a
            RigidityError, a :class:`FormationWarning` (a UserWarning), or nothing (no check).

        Returns
        -------
        Formation

        Raises
        ------
        InvalidArgumentError
            Positions of a bad shape or non-finite, a bad edge (an index out of range, a
            self-edge, a pair given twice, two agents at one place), a gain that is not finite
            and > 0, an unknown ``rigidity``.
        RigidityError
            ``rigidity='refuse'`` and the given graph is not rigid at ``positions``, or no
            minimally rigid set exists (e.g. all agents collinear in 2-D)."""
    @property
    def n_agents(self) -> int:
        """Number of agents N."""
    @property
    def n_dims(self) -> int:
        """Workspace dimension n."""
    @property
    def edges(self) -> list[tuple[int, int, float, float]]:
        """The edges as a list of ``(i, j, d_ij, delta_ij)`` with ``i < j``."""
    def neighbours(self, i: int) -> list[int]:
        """The neighbours of an agent.

        Parameters
        ----------
        i : int
            The agent, 0 <= i < N.

        Returns
        -------
        list of int
            The agents sharing an edge with ``i``, sorted by edge index.

        Raises
        ------
        InvalidArgumentError
            An index that is not an int in 0..N."""
    def coupling(self, x: ArrayLike) -> F64:
        """The cooperation term c(x) of eq (10).

        Parameters
        ----------
        x : array_like, shape (N, n)
            Agent positions (m), finite.

        Returns
        -------
        ndarray, shape (N, n)
            c(x) per agent (m): minus the gradient of :meth:`potential`.

        Raises
        ------
        InvalidArgumentError
            ``x`` of another shape or with a non-finite entry."""
    def potential(self, x: ArrayLike) -> float:
        """The formation potential sum delta_ij (|x_i - x_j| - d_ij)^2 / 2 (eq 9).

        Parameters
        ----------
        x : array_like, shape (N, n)
            Agent positions (m), finite.

        Returns
        -------
        float
            The potential (m^2), >= 0; ``coupling(x)`` is minus its gradient.

        Raises
        ------
        InvalidArgumentError
            ``x`` of another shape or with a non-finite entry."""
    def formation_error(self, x: ArrayLike) -> float:
        """The largest relative edge-length error max |(|x_i - x_j| - d_ij)| / d_ij.

        Parameters
        ----------
        x : array_like, shape (N, n)
            Agent positions (m), finite.

        Returns
        -------
        float
            The error, dimensionless (0.01 is 1 % of an edge's length), >= 0.

        Raises
        ------
        InvalidArgumentError
            ``x`` of another shape or with a non-finite entry."""
    def jacobian(self, x: ArrayLike) -> F64:
        """The Jacobian dc/dx of :meth:`coupling`.

        Parameters
        ----------
        x : array_like, shape (N, n)
            Agent positions (m), finite.

        Returns
        -------
        ndarray, shape (N n, N n)
            dc/dx (dimensionless), rows and columns agent-major (agent 0's n axes first).

        Raises
        ------
        InvalidArgumentError
            ``x`` of another shape or with a non-finite entry."""
    def rigidity(self, positions: ArrayLike) -> dict[str, object]:
        """The infinitesimal rigidity of the graph at some positions.

        Parameters
        ----------
        positions : array_like, shape (N, n)
            Agent positions (m), finite, e.g. the goals.

        Returns
        -------
        dict
            ``rank`` (of the rigidity matrix), ``needed_rank`` (what rigidity needs), ``rigid``,
            ``minimally_rigid`` (rigid with no edge to spare), ``n_edges``, ``n_agents``,
            ``n_dims``.

        Raises
        ------
        InvalidArgumentError
            ``positions`` of another shape or with a non-finite entry."""
    def laman(self) -> dict[str, object]:
        """Laman's count for the graph as a plane framework: dict with n_edges, needed_edges,
        independent, first_redundant_edge (or None), laman."""

def henneberg_edges(positions: ArrayLike) -> list[tuple[int, int]]:
    """A minimally rigid edge set by Henneberg type-I steps.

    Parameters
    ----------
    positions : array_like, shape (N, n)
        Agent positions (m), finite.

    Returns
    -------
    list of (int, int)
        Pairs ``(i, j)``, ``i < j``, a graph infinitesimally rigid at ``positions`` with no edge to
        spare.

    Raises
    ------
    InvalidArgumentError
        ``positions`` of a bad shape or with a non-finite entry.
    RigidityError
        No such set exists at ``positions`` (e.g. all agents collinear in 2-D)."""

def equilibria(
    formation: Formation,
    goals: ArrayLike,
    starts: ArrayLike | None = None,
    n_starts: int | None = None,
    seed: int = 0,
    margin: float = 0.0,
    alpha: float = 5.0,
    beta: float = 1.0,
    kappa: float = 1.0,
    tau: float = 1.0,
    tol: float = 1e-11,
    max_iter: int = 100,
) -> list[EquilibriumDict]:
    """Equilibria of the cooperative DMPs, eq (20): x* = g + (kappa/beta) c(x*).

    By default (no ``starts``, no ``n_starts``) and for up to 8 agents every one that
    :func:`equilibrium_search` finds: all of them in one dimension, and from edge-tension and
    position starts otherwise (complete against independent counts for N <= 3, and against the
    union of every other search on 36 random problems for N <= 4); desired first, then by
    increasing potential. Beyond 8 agents, Newton from 64 sampled starts. With ``starts`` or
    ``n_starts``, those reached by Newton from them, in the order found. Gains are scalars for
    all agents and DoFs. Runs without the GIL; Ctrl-C stops it (KeyboardInterrupt).

    Parameters
    ----------
    formation : Formation
        The graph, desired distances d_ij (m) and gains delta_ij.
    goals : array_like, shape (N, n)
        Goals g (m), finite.
    starts : array_like, shape (K, N, n) or (N, n), optional
        Newton's starting positions (m); not with ``n_starts``.
    n_starts : int, optional
        Newton from this many seeded starts: the goals, then samples from their bounding box
        widened by half its largest extent.
    seed : int, default 0
        Seed of the sampled starts (the same seed, the same starts).
    margin : float, default 0.0
        Least widening (m) of the sampling box on every side, >= 0.
    alpha : float, default 5.0
        Damping of the transformation system (eq 15), dimensionless, > 0 (Table I: 5).
    beta : float, default 1.0
        Stiffness towards the goal (eq 15), dimensionless, > 0 (the paper's equilibrium
        analysis: 1).
    kappa : float, default 1.0
        Cooperation weight (eq 16), dimensionless, > 0.
    tau : float, default 1.0
        Time constant (s), > 0: it scales the eigenvalues, not their signs.
    tol : float, default 1e-11
        Newton stops when the largest residual of eq (20) is at most ``tol`` times the
        problem's length scale.
    max_iter : int, default 100
        Newton iterations per start.

    Returns
    -------
    list of dict
        One per equilibrium: ``position`` (N, n) (m), ``residual`` (m), ``iterations``,
        ``is_desired`` (every edge at its distance), ``at_goal``, ``formation_error``
        (dimensionless), ``eigenvalues`` (complex, of the linearised (z, x) system, 1/s) and
        ``stability`` ('stable', 'marginal', 'saddle', 'unstable').

    Raises
    ------
    InvalidArgumentError
        Goals or starts of a bad shape or non-finite, a gain or tolerance out of its range, a
        bad count or seed."""

def equilibrium_search(
    formation: Formation,
    goals: ArrayLike,
    *,
    alpha: float = 5.0,
    beta: float = 1.0,
    kappa: float = 1.0,
    tau: float = 1.0,
    tol: float = 1e-11,
    max_iter: int | None = None,
    grid: int | None = None,
    random_per_edge: int | None = None,
    seed: int | None = None,
    margin: float = 0.0,
) -> EquilibriumSearchDict:
    """Every equilibrium of eq (20) for ``goals`` (N, n), and how complete the search is.

    For n = 1 the 2^E sign patterns of the piecewise-linear coupling are enumerated: the list is
    exact. Otherwise Newton runs in the edge tensions ``t_e = k delta_e (1 - d_e / r_e)`` (eq 20
    is linear in x for given tensions, so E unknowns whatever n) from a grid of ``grid`` edge
    lengths per edge (where E <= 3, default 12) and ``random_per_edge`` random ones per edge
    (default 192), half in edge lengths and half in positions (each also read as edge lengths);
    mirror images through the goals' affine hull are tried where it is lower-dimensional. Runs
    without the GIL; Ctrl-C stops it (KeyboardInterrupt).

    Parameters
    ----------
    formation : Formation
        The graph, desired distances d_ij (m) and gains delta_ij.
    goals : array_like, shape (N, n)
        Goals g (m), finite.
    alpha : float, default 5.0
        Damping of the transformation system (eq 15), dimensionless, > 0 (Table I: 5).
    beta : float, default 1.0
        Stiffness towards the goal (eq 15), dimensionless, > 0 (the paper's equilibrium
        analysis: 1).
    kappa : float, default 1.0
        Cooperation weight (eq 16), dimensionless, > 0.
    tau : float, default 1.0
        Time constant (s), > 0: it scales the eigenvalues, not their signs.
    tol : float, default 1e-11
        Newton stops when the largest residual of eq (20) is at most ``tol`` times the
        problem's length scale.
    max_iter : int, default 100
        Newton iterations per start.
    grid : int, default 12
        Edge lengths per edge on the regular grid of tension starts (used where E <= 3:
        ``grid**E`` starts).
    random_per_edge : int, default 192
        Random starts per edge, besides the grid.
    seed : int, default 0
        Seed of the random starts.
    margin : float, default 0.0
        Least widening (m) of the position samples' box on every side, >= 0.

    Returns
    -------
    dict
        ``equilibria`` (list of dicts as :func:`equilibria` returns, desired first, then by
        increasing potential), ``method`` ('enumeration' or 'tensions'), ``exact`` (complete by
        construction), ``starts``, ``found_by_halves`` (found by the even starts, the odd ones,
        both) and ``estimated_total`` (the Chapman estimate of the count from the two halves).

    Raises
    ------
    InvalidArgumentError
        Goals of a bad shape or non-finite, a gain or tolerance out of its range, a bad count
        or seed."""

@final
class RigidGrasp:
    """Rigid grips on one object: their wrenches (N, 6), what the object exerts on each grip,
    split into the part that moves the object and the internal part (grasp-matrix null space,
    moments weighed by ``1 / length_scale``, m)."""

    def __new__(cls, points: ArrayLike, length_scale: float | None = None) -> Self:
        """Rigid grips on one object: the split of their wrenches into the part that moves the object
        and the internal part that only stresses it (grasp-matrix null space; see the docs of
        ``coopdmp.grasp`` in the Rust crate for the derivation).

        Parameters
        ----------
        points : array_like, shape (N, 3)
            Grip points (m, world frame), 2 <= N <= 64, pairwise distinct.
        length_scale : float, optional
            L (m): moments count like forces of ``|m| / L`` in the split. Default: the RMS distance of
            the grips from their centroid (half the grip distance for two grips). Only the shear modes
            depend on it.

        Wrenches are ``(N, 6)``: per grip the force (N) and the moment about the grip point (N m)
        that the object exerts on the grip, world frame."""
    @property
    def n_grips(self) -> int:
        """Number of grips N."""
    @property
    def points(self) -> F64:
        """The grip points (m), shape (N, 3)."""
    @property
    def length_scale(self) -> float:
        """The length scale L of the split's metric (m)."""
    @property
    def centroid(self) -> F64:
        """The grips' centroid (m), the reference point of :meth:`grasp_matrix` and
        :meth:`net_wrench`."""
    @property
    def internal_dim(self) -> int:
        """Dimension of the internal wrenches, 6N - 6."""
    def grasp_matrix(self) -> F64:
        """The grasp matrix G (6, 6N) about the centroid: ``G @ wrenches.ravel()`` is the net force
        and moment."""
    def net_wrench(self, wrenches: ArrayLike) -> F64:
        """Net force and moment of the grips' wrenches about the centroid.

        Parameters
        ----------
        wrenches : array_like, shape (N, 6)
            Per grip the force (N) and the moment about the grip point (N m), finite.

        Returns
        -------
        ndarray, shape (6,)
            Net force (N), then net moment about the centroid (N m).

        Raises
        ------
        InvalidArgumentError
            Wrenches of another shape or with a non-finite entry."""
    def split(self, wrenches: ArrayLike) -> tuple[F64, F64]:
        """Split the grips' wrenches into the part that moves the object and the internal part.

        Parameters
        ----------
        wrenches : array_like, shape (N, 6)
            Per grip the force (N) and the moment about the grip point (N m), finite.

        Returns
        -------
        motion, internal : ndarray, shape (N, 6)
            ``motion + internal`` is the input; ``internal`` has zero net force and moment.

        Raises
        ------
        InvalidArgumentError
            Wrenches of another shape or with a non-finite entry."""
    def pair_internal(self, wrenches: ArrayLike) -> PairInternalDict:
        """The six internal modes of the wrenches of two grips.

        Parameters
        ----------
        wrenches : array_like, shape (2, 6)
            Per grip the force (N) and the moment about the grip point (N m), finite.

        Returns
        -------
        dict
            ``axial_force`` (float, N, > 0 = tension, the scene's ``internal_force``), ``twist``
            (float, N m about the axis from grip 0 to grip 1, on grip 0), ``bending`` (shape (3,),
            N m) and ``shear`` (shape (3,), N), both on grip 0 and perpendicular to the axis.

        Raises
        ------
        InvalidArgumentError
            A grasp of more than two grips, or wrenches of another shape or non-finite."""
    def to_dict(self) -> dict[str, object]:
        """What rebuilds this grasp: ``{"points": (N, 3), "length_scale": L}``."""

@final
class PointGrasp:
    """Point grips on one object: their forces (N, 3) split into the motion part, the internal
    part and a tension per edge of the grip graph (least-norm where not unique)."""

    def __new__(cls, points: ArrayLike, edges: Sequence[tuple[int, int]] | None = None) -> Self:
        """Point grips (forces only, rotationally free) on one object: the split of their forces into
        the part that moves the object, the internal part, and that part as a tension per edge of
        the grip graph.

        Parameters
        ----------
        points : array_like, shape (N, 3)
            Grip points (m, world frame), 2 <= N <= 64, pairwise distinct.
        edges : sequence of (int, int), optional
            The grip graph. Default: every pair ``(i, j)``, ``i < j``, in lexicographic order.

        Forces are ``(N, 3)``: what the object exerts on each grip (N), world frame. Tensions are
        unique for up to four grips in general position; beyond, the least-norm tensions are given
        (:attr:`tensions_unique`). Grips in one plane with N >= 4 have internal forces across the
        plane that no tension reaches: they come back as ``residual`` (:attr:`tensions_span`)."""
    @property
    def n_grips(self) -> int:
        """Number of grips N."""
    @property
    def points(self) -> F64:
        """The grip points (m), shape (N, 3)."""
    @property
    def edges(self) -> list[tuple[int, int]]:
        """The grip graph's edges, in the order of the tensions."""
    @property
    def internal_dim(self) -> int:
        """Dimension of the internal forces (3N - 6 in general position, 1 for two grips)."""
    @property
    def tensions_unique(self) -> bool:
        """Whether the tensions are unique."""
    @property
    def tensions_span(self) -> bool:
        """Whether every internal force is a combination of edge tensions."""
    def split(self, forces: ArrayLike) -> PointSplitDict:
        """Split the grips' forces into motion, internal and edge tensions.

        Parameters
        ----------
        forces : array_like, shape (N, 3)
            What the object exerts on each grip (N, world frame), finite.

        Returns
        -------
        dict
            ``motion``, ``internal`` and ``residual`` (each shape (N, 3), N; ``motion +
            internal`` is the input, ``residual`` the internal part no tension reaches) and
            ``tensions`` (shape (E,), N, in the order of :attr:`edges`; positive = the object
            pulls the edge's grips together).

        Raises
        ------
        InvalidArgumentError
            Forces of another shape or with a non-finite entry."""
    def to_dict(self) -> dict[str, object]:
        """What rebuilds this grasp: ``{"points": (N, 3), "edges": [(i, j), ...]}``."""

@final
class TeamRollout:
    """Record of a team rollout: t (T,), x, v, a, phase, coupling (T, N, n)."""

    @property
    def t(self) -> F64:
        """Time of each sample (s), shape (T,)."""
    @property
    def x(self) -> F64:
        """Desired positions (m), shape (T, N, n)."""
    @property
    def v(self) -> F64:
        """Desired velocities (m/s), shape (T, N, n)."""
    @property
    def a(self) -> F64:
        """Accelerations of the transformation systems (m/s^2), shape (T, N, n)."""
    @property
    def phase(self) -> F64:
        """Phases (s_k, or phi_k in rad), shape (T, N, n)."""
    @property
    def coupling(self) -> F64:
        """Cooperation terms c (m), eq (10), shape (T, N, n)."""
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
    ) -> Self:
        """N robots x n DoFs of cooperative DMPs coupled by a formation (eqs 15-17).

        The team copies the DMPs it is built from (read them back with :attr:`dmps`); later changes
        to the originals change nothing in the team.

        Parameters
        ----------
        dmps : sequence of DiscreteDMP, or of PeriodicDMP
            N fitted DMPs, one per agent, all of one kind and with the formation's n_dims.
        formation : Formation
            The neighbour graph with desired distances d_ij (m) and gains delta_ij.
        kappa : float, optional
            Weight of the cooperation term in the transformation system (eq 16), dimensionless,
            0 to 1e9 (the top of GAIN_RANGE); default Table I: 10 (discrete), 1 (periodic).
        eta : float, optional
            Weight of the cooperation term in the phase slowing (eq 17), 1/m^2, 0 to 1e9; default
            as ``kappa``.
        sync : float, default 0.0
            Phase synchronisation gain rho of periodic agents (rad/(m^2 s)); an extension, 0 = the
            paper's equations. Must be 0 for discrete teams.
        phase_mode : {'per_dof', 'shared'}, default 'per_dof'
            One phase per DoF (eq 17) or one per agent.
        alpha_err, gamma_err : float, default 0.0
            Tracking feedback gains of eqs (13)-(14) (dimensionless, 1/m^2), active with measured
            positions.
        scheme : {'euler', 'rk4'}, default 'euler'
            Fixed-step integration.
        substeps : int, default 1
            Integration substeps per step.

        Raises
        ------
        NotFittedError
            A DMP that was never fitted nor given weights, a start or a goal (named ``dmps[i]``).
        InvalidArgumentError
            Mixed kinds, a DMP count other than the formation's N, a dimension mismatch, a gain
            that is not finite and >= 0, ``sync`` on a discrete team.

        Warns
        -----
        FormationWarning
            Goals whose distances differ from the formation's (naming the edge and the mismatch in
            m), or neighbours that start at the same position (no coupling direction)."""
    @property
    def kind(self) -> Literal["discrete", "periodic"]:
        """'discrete' or 'periodic'."""
    @property
    def dmps(self) -> list[DiscreteDMP] | list[PeriodicDMP]:
        """Copies of the agents' DMPs as they stand in the team (shape, tau, start, goal,
        state); the team copied the DMPs it was built from, and changing a copy changes nothing
        in the team."""
    @property
    def formation(self) -> Formation:
        """The formation graph (immutable)."""
    def local_agent(self, id: int) -> LocalAgent:
        """One agent of this team as a :class:`LocalAgent`, as it stands (DMP, state, per-DoF
        gains, sync, execution, edges); N agents so made and stepped in lockstep reproduce the
        team (see :class:`LocalAgent`).

        Parameters
        ----------
        id : int
            The agent, 0 <= id < N.

        Returns
        -------
        LocalAgent

        Raises
        ------
        InvalidArgumentError
            An ``id`` outside 0..N-1, or a team whose cooperation is switched off or ramping."""
    @property
    def n_agents(self) -> int:
        """Agents N."""
    @property
    def n_dims(self) -> int:
        """DoFs per agent n."""
    @property
    def positions(self) -> F64:
        """Desired positions (m), shape (N, n)."""
    @property
    def velocities(self) -> F64:
        """Desired velocities (m/s), shape (N, n)."""
    @property
    def accelerations(self) -> F64:
        """Accelerations (m/s^2), shape (N, n)."""
    @property
    def phases(self) -> F64:
        """Phases (s_k, or phi_k in rad), shape (N, n)."""
    @phases.setter
    def phases(self, p: ArrayLike) -> None: ...
    @property
    def coupling(self) -> F64:
        """Cooperation terms c of the last step (m), shape (N, n), eq (10)."""
    @property
    def goals(self) -> F64:
        """Goals (m), shape (N, n). Settable mid-run."""
    @goals.setter
    def goals(self, g: ArrayLike) -> None: ...
    @property
    def kappa(self) -> F64:
        """kappa per agent and DoF (eq 16), shape (N, n). Settable with a scalar or an (N, n) array."""
    @kappa.setter
    def kappa(self, k: float | ArrayLike) -> None: ...
    @property
    def eta(self) -> F64:
        """eta per agent and DoF (eq 17, 1/m^2), shape (N, n). Settable like kappa."""
    @eta.setter
    def eta(self, e: float | ArrayLike) -> None: ...
    @property
    def sync(self) -> float:
        """The phase synchronisation gain rho (rad/(m^2 s))."""
    @property
    def force_gain(self) -> float:
        """The force coupling gain kappa_F (m/N, >= 0; 0 = off, the default): each agent's plan
        yields to the internal force on its grip, ``b = kappa_F F`` added to eq (16)'s extra
        velocity (m). At rest it shifts an agent's equilibrium by ``b / beta``, so a pair under
        an impedance of stiffness K carrying a length error settles at ``1 / (1 + K kappa_F /
        beta)`` of the uncoupled internal force. The forces come from :meth:`set_forces` (or
        from the scene in :func:`run_experiment`)."""
    @force_gain.setter
    def force_gain(self, gain: float) -> None: ...
    @property
    def forces(self) -> F64:
        """The internal grip forces last given (N), shape (N, n); zero after a reset."""
    def set_forces(self, forces: ArrayLike) -> None:
        """Gives the team the internal part of the force the object exerted on each agent's grip
        over the last step: what the force coupling and the force recording use from the next
        step on. :func:`run_experiment` calls it every step.

        Parameters
        ----------
        forces : array_like, shape (N, n)
            Internal grip forces (N), finite.

        Raises
        ------
        InvalidArgumentError
            ``forces`` of another shape or with a non-finite entry (by row and column)."""
    @property
    def force_recording(self) -> bool:
        """Whether the forces given to :meth:`set_forces` are recorded (for
        :meth:`learn_feedforward`); a reset empties the record. Not saved."""
    @force_recording.setter
    def force_recording(self, on: bool) -> None: ...
    @property
    def recorded_forces(self) -> F64:
        """The forces recorded since the last reset (N), shape (T, N, n)."""
    @property
    def feedforward(self) -> F64:
        """The learned feedforward psi (m), shape (T, N, n): row k is added to eq (16)'s extra
        velocity at step k since the reset (the last row holds past the end); (0, N, n) = none.
        Settable (an empty array removes it); saved with the team."""
    @feedforward.setter
    def feedforward(self, rows: ArrayLike) -> None: ...
    def learn_feedforward(
        self, forces: ArrayLike | None = None, *, gain: float, lead: int = 0, forgetting: float = 1.0
    ) -> None:
        """One repetition of iterative learning control of the force coupling: ``psi[k] <-
        forgetting * (psi[k] + gain * F[min(k + lead, T - 1)])`` (Gams et al., IEEE T-RO 2014),
        from ``forces`` (T, N, n) N, or by default from :attr:`recorded_forces`. The first update
        starts from zero; later ones need the same T.

        Parameters
        ----------
        forces : array_like, shape (T, N, n), optional
            Internal grip forces over one repetition (N), one row per step from the reset.
        gain : float
            Learning gain lambda (m/N, > 0); about beta / K for a pair under stiffness K.
        lead : int, default 0
            Phase lead (steps): the force ``lead`` steps later updates step k.
        forgetting : float, default 1.0
            Forgetting factor in (0, 1]."""
    @property
    def cooperation(self) -> float:
        """The current cooperation scale in [0, 1]."""
    @property
    def time(self) -> float:
        """Time since the last reset (s)."""
    @property
    def formation_error(self) -> float:
        """Largest relative distance error of the desired positions over the edges."""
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
    def set_cooperation(self, on: bool, ramp: float = 0.0) -> None:
        """Switch cooperation on or off (kappa, eta and sync scaled to 0). The commanded position
        never jumps.

        Parameters
        ----------
        on : bool
            Cooperation on (the gains as given) or off (scaled to 0).
        ramp : float, default 0.0
            Seconds (finite, >= 0) over which the scale changes linearly; 0 switches at once.

        Raises
        ------
        InvalidArgumentError
            A ``ramp`` that is not finite and >= 0."""
    def reset(self, starts: ArrayLike | None = None, goals: ArrayLike | None = None) -> None:
        """Restart at rest, phases and time reset.

        Parameters
        ----------
        starts : array_like, shape (N, n), optional
            Start positions (m), finite; default the DMPs' starts.
        goals : array_like, shape (N, n), optional
            Goal positions (m), finite; default unchanged.

        Raises
        ------
        InvalidArgumentError
            ``starts`` or ``goals`` of another shape or with a non-finite entry.

        Warns
        -----
        FormationWarning
            New goals whose distances differ from the formation's (naming the edge and the
            mismatch in m), or new starts where two neighbours coincide."""
    def step(
        self, dt: float = 0.001, measured: ArrayLike | None = None
    ) -> tuple[F64, F64, F64]:
        """Advance the whole team by one step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured : array_like, shape (N, n), optional
            Measured positions (m): the coupling comes from them and the tracking feedback of
            eqs (13)-(14) acts (execution, as in the paper's experiments). Without, the coupling
            comes from the DMP states (planning).

        Returns
        -------
        positions, velocities, accelerations : ndarray, shape (N, n)
            Desired positions (m), velocities (m/s) and accelerations (m/s^2) after the step.

        Raises
        ------
        InvalidArgumentError
            A bad ``dt`` or ``measured`` (shape, non-finite entry by row and column).
        DivergenceError
            The state left ``MAX_STATE`` or an output became non-finite."""
    def step_into(
        self, out: F64, dt: float = 0.001, measured: ArrayLike | None = None
    ) -> None:
        """The step of :meth:`step`, written into ``out`` instead of three new arrays. Nothing is
        allocated per call, which makes it the step for loops driven from Python at kHz rates.

        Parameters
        ----------
        out : ndarray, shape (3, N, n)
            Writeable, C-contiguous float64: receives the positions (m), velocities (m/s) and
            accelerations (m/s^2) after the step in ``out[0]``, ``out[1]``, ``out[2]``.
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured : array_like, shape (N, n), optional
            Measured positions (m), as in :meth:`step`; read in place when it is a C-contiguous
            float64 array.

        Raises
        ------
        InvalidArgumentError
            An ``out`` of another shape, dtype or layout, or not writeable (checked before the
            step, so a refused call changes nothing); a bad ``dt`` or ``measured``.
        DivergenceError
            The state left ``MAX_STATE`` or an output became non-finite."""
    def rollout(
        self,
        dt: float = 0.001,
        n_steps: int | None = None,
        duration: float | None = None,
        measured: ArrayLike | None = None,
        *,
        record_every: int | None = None,
    ) -> TeamRollout:
        """Roll the team out with the GIL released; Ctrl-C stops it within about 20 ms
        (KeyboardInterrupt, the team left where it stopped).

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        n_steps : int, optional
            Steps to run; not with ``duration`` or ``measured``.
        duration : float, optional
            Seconds to run, rounded to whole steps. With neither, the longest DMP's duration
            (discrete) or period (periodic), as the team stands (a time scale lengthens it).
        measured : array_like, shape (T, N, n), optional
            One step per row, the coupling from the row's measured positions (m).
        record_every : int, default 1
            Steps between recorded rows: the current state, the state after every
            ``record_every``-th step and after the last step are kept (the same rows, bit for
            bit, as the full record's rows 0, k, 2k, ... and its last).

        Returns
        -------
        TeamRollout
            The current state first, then one row per step (per ``record_every`` steps).

        Raises
        ------
        InvalidArgumentError
            A bad argument, or a record over ``MAX_RECORD_VALUES`` (before any step).
        DivergenceError
            The team diverged; its ``record`` holds the rows up to the last finite state."""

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
    record_every: int | None = None,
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
    record_every: int | None = None,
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
    record_every: int | None = None,
) -> list[TeamRollout | Rollout | CoopDmpError | RuntimeError]:
    """Roll out many independent teams or DMPs in one call, spread over threads with the GIL
    released: a parameter sweep.

    Each item is rolled out from its current state exactly as its own ``rollout(dt=dt,
    n_steps=n_steps, duration=duration)`` would be, and is left at its end state. The records are
    bit for bit those of rolling the items out one after another, whatever ``threads`` is: the
    items are split into contiguous blocks and share nothing.

    Parameters
    ----------
    items : sequence of CooperativeTeam, DiscreteDMP or PeriodicDMP
        M distinct objects (kinds may be mixed), each with its own parameters, start, goal and
        gains. The same object twice is refused: copy it with
        ``coopdmp.from_json(coopdmp.to_json(obj))``.
    dt : float, default 0.001
        Step (s), finite and > 0, the same for every item.
    n_steps : int, optional
        Steps per item. Not together with ``duration``.
    duration : float, optional
        Seconds per item (finite, >= 0), rounded to whole steps of ``dt``. With neither
        ``n_steps`` nor ``duration`` each item runs its own default: the longest DMP's duration
        (discrete) or period (periodic).
    threads : int, optional
        Worker threads, 1 to ``MAX_THREADS``; default (None) all cores. More threads than items
        use one thread per item.
    return_exceptions : bool, default False
        What a failing item gives. False: every item still runs, then the first failure (lowest
        index) is raised. True: its exception takes its place in the returned list.
    record_every : int, default 1
        Steps between recorded rows: each record holds the current state, the state after every
        ``record_every``-th step and the state after the last step (the same rows, bit for bit,
        as a full record's rows 0, k, 2k, ... and its last), so a sweep of long runs keeps its
        records small.
    progress : bool or callable, default False
        True: a progress bar (tqdm if installed, else a stderr line); a callable: called as
        ``progress(done, total)`` from the calling thread as items finish (about every 0.1 s).
        Whatever this is, progress is logged at INFO level to the ``logging`` logger
        ``"coopdmp"`` when it is enabled (see :mod:`coopdmp.progress`); with neither, nothing
        is reported. Records are the same either way.

    Returns
    -------
    list of TeamRollout or Rollout
        One record per item in input order (a TeamRollout for a team, a Rollout for a DMP), each
        with the item's current state first.

    Raises
    ------
    InvalidArgumentError
        A bad argument (``items``, ``items[j]``, ``dt``, ``n_steps``, ``duration``, ``threads``,
        ``record_every``),
        raised before any item runs; no item is changed.
    DivergenceError
        An item diverged (with ``return_exceptions=False``). Besides ``step``, ``agent``, ``what``
        and ``value`` it has ``index`` (the item), ``record`` (that item's rows up to the last
        finite state) and ``results`` (the full list, with each failing item's exception in its
        place). The other items ran to their end all the same.
    RuntimeError
        An item is in use by another thread, or (a bug) an item's rollout panicked; the other
        items still finish.
    KeyboardInterrupt
        Ctrl-C (or another signal's exception) during the batch: it arrives within about 0.1 s
        (every item in progress stops within 256 steps), and every item stays where its rollout
        stopped; nothing is returned."""

NORM_TOLERANCE: float  # 1e-3: how far from 1 the norm of a quaternion (w, x, y, z) may be

@final
class QuaternionDMP:
    """Discrete DMP of a unit quaternion (w, x, y, z) (Ude et al. 2014; feedback eqs 13-14)."""

    def __new__(
        cls,
        n_basis: int = 50,
        *,
        alpha: float = 25.0,
        beta: float | None = None,
        gamma: float | None = None,
        tau: float | None = None,
        formulation: Formulation = "paper",
        overlap: float = 0.5,
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        substeps: int = 1,
    ) -> Self:
        """A discrete DMP of an orientation, a unit quaternion (w, x, y, z) (Ude, Nemec, Petric,
        Morimoto, ICRA 2014): ``tau eta' = alpha (beta 2 log(g conj q) - eta) + f(s)``, ``q``
        integrated by the exponential map (it never leaves the unit sphere), the phase, kernels and
        forcing of :class:`DiscreteDMP` over the three rotation components, and the feedback and
        phase slowing of eqs (13)-(14) on the orientation error ``2 log(q~ conj q)`` (rad).

        Parameters
        ----------
        n_basis : int, default 50
            Gaussian kernels per rotation component, 1 to 1000.
        alpha : float, default 25.0
            Damping (eq 1), dimensionless, in GAIN_RANGE (1e-9 to 1e9).
        beta : float, optional
            Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
        gamma : float, optional
            Decay of the phase (eq 4), 1e-9 to 700; default ln(100).
        tau : float, optional
            Time constant (s), > 0; default 1 s, replaced by the demonstration's duration on
            :meth:`fit` unless given here.
        formulation : {'paper', 'ijspeert2013', 'pastor2009'}, default 'paper'
            The forcing formulation, with ``g - x0`` read as ``2 log(g conj q0)``.
        overlap : float, default 0.5
            Value at which neighbouring kernels cross, in (0, 1).
        alpha_err : float, default 0.0
            Feedback gain of eq (13) on the orientation error, dimensionless, >= 0.
        gamma_err : float, default 0.0
            Phase slowing of eq (14), 1/rad^2, >= 0.
        substeps : int, default 1
            Integration substeps per step (1 to 1000).

        Raises
        ------
        InvalidArgumentError
            A value out of its range (named).

        References
        ----------
        A. Ude, B. Nemec, T. Petric, J. Morimoto, "Orientation in Cartesian space dynamic movement
        primitives", ICRA 2014."""
    def fit(
        self,
        t: ArrayLike | Sequence[ArrayLike],
        q: ArrayLike | Sequence[ArrayLike],
        *,
        regression: Literal["ridge", "lwr", "lwpr"] = "ridge",
        ridge: float = 1e-9,
        lwpr: LwprParams | None = None,
    ) -> dict[str, object]:
        """Learn the forcing term from one orientation demonstration or several.

        Signs are made continuous first (each sample flipped to the hemisphere of the one
        before). Unless ``tau`` was given to the constructor, tau becomes the first
        demonstration's duration. Start and goal become the demonstrations' (mean) first and last
        orientations.

        Parameters
        ----------
        t : array_like, shape (T,), or a list of them
            Sample times (s), strictly increasing, at least 3.
        q : array_like, shape (T, 4) or (T, 3, 3), or a list of them
            Unit quaternions (w, x, y, z; norm within ``NORM_TOLERANCE`` of 1) or rotation
            matrices.
        regression : {'ridge', 'lwr', 'lwpr'}, default 'ridge'
            The regression of the weights; 'lwpr' (the paper's learner) replaces the kernels by
            one LWPR model per rotation component, as for :meth:`DiscreteDMP.fit`.
        ridge : float, default 1e-9
            Relative ridge regularisation (ridge and lwr).
        lwpr : dict, optional
            :class:`Lwpr` parameters over the kernel-budget defaults (as many fields as
            ``n_basis``; see docs/learning.md); only with ``regression='lwpr'``.

        Returns
        -------
        dict
            ``n_samples``; ``forcing_rms`` (3,); ``replay_error`` per demonstration (RMS angle,
            rad, of an open-loop replay at 0.1 ms steps); ``flips`` per demonstration (samples
            whose sign was flipped).

        Raises
        ------
        InvalidArgumentError
            A bad shape, a non-finite or non-unit sample (named by index), times not increasing,
            LWPR parameters without ``regression='lwpr'``."""
    def step(self, dt: float = 0.001, measured: ArrayLike | None = None) -> tuple[F64, F64, F64]:
        """Advance by one step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured : array_like, shape (4,), optional
            The measured orientation q~ (w, x, y, z) of the feedback.

        Returns
        -------
        q : ndarray, shape (4,)
            Orientation after the step (w, x, y, z).
        omega : ndarray, shape (3,)
            Angular velocity (rad/s, world frame).
        domega : ndarray, shape (3,)
            Angular acceleration (rad/s^2).

        Raises
        ------
        InvalidArgumentError
            A bad ``dt`` or ``measured``.
        DivergenceError
            The state left ``MAX_STATE`` or became non-finite."""
    def rollout(
        self, dt: float = 0.001, n_steps: int | None = None, duration: float | None = None
    ) -> dict[str, F64]:
        """Run open loop from the current state, with the GIL released (Ctrl-C stops it).

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        n_steps : int, optional
            Steps to run; not with ``duration``.
        duration : float, optional
            Seconds to run, rounded to whole steps; with neither, the learned movement's duration.

        Returns
        -------
        dict
            ``t`` (T,), ``q`` (T, 4), ``omega`` (T, 3), ``domega`` (T, 3), ``phase`` (T,); the
            current state first, ``T = n_steps + 1``.

        Raises
        ------
        InvalidArgumentError
            A bad argument, or a record over ``MAX_RECORD_VALUES``.
        DivergenceError
            The DMP diverged; its ``record`` holds the rows up to it."""
    def reset(
        self,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        angular_velocity: ArrayLike | None = None,
    ) -> None:
        """Restart at ``start`` (default: the last start) towards ``goal`` (default: unchanged)
        with ``angular_velocity``; phase and time reset.

        Parameters
        ----------
        start : array_like, shape (4,), optional
            Start orientation (w, x, y, z), flipped to the hemisphere of the last start.
        goal : array_like, shape (4,), optional
            Goal orientation, flipped to the hemisphere of the current goal.
        angular_velocity : array_like, shape (3,), optional
            Initial angular velocity (rad/s, world frame); default at rest.

        Raises
        ------
        InvalidArgumentError
            A wrong shape, a non-finite entry or a non-unit quaternion; nothing changes then."""
    @property
    def n_basis(self) -> int:
        """Kernels per rotation component."""
    @property
    def weights(self) -> F64:
        """Weights, shape (3, n_basis) (one row per rotation component). Settable."""
    @weights.setter
    def weights(self, w: ArrayLike) -> None: ...
    @property
    def goal(self) -> F64:
        """Goal orientation (w, x, y, z), shape (4,). Settable mid-run (the sign nearest the
        current goal is kept)."""
    @goal.setter
    def goal(self, g: ArrayLike) -> None: ...
    @property
    def start(self) -> F64:
        """Start of the current movement (w, x, y, z), shape (4,)."""
    @property
    def orientation(self) -> F64:
        """Current orientation (w, x, y, z), shape (4,)."""
    @property
    def angular_velocity(self) -> F64:
        """Current angular velocity (rad/s, world frame), shape (3,)."""
    @property
    def angular_acceleration(self) -> F64:
        """Current angular acceleration (rad/s^2), shape (3,)."""
    @property
    def phase(self) -> float:
        """Current phase s (eq 4)."""
    @property
    def time(self) -> float:
        """Time since the last reset (s)."""
    @property
    def tau(self) -> float:
        """Time constant tau (s). Settable: doubling it plays the same path twice as slowly."""
    @tau.setter
    def tau(self, tau: float) -> None: ...
    @property
    def alpha(self) -> float:
        """alpha of eq (1), dimensionless."""
    @property
    def beta(self) -> float:
        """beta of eq (1), dimensionless."""
    @property
    def gamma(self) -> float:
        """gamma of eq (4), dimensionless."""
    @property
    def formulation(self) -> Formulation:
        """The forcing formulation: 'paper', 'ijspeert2013' or 'pastor2009'."""
    @property
    def alpha_err(self) -> float:
        """Feedback gain alpha_err (eq 13), dimensionless."""
    @property
    def gamma_err(self) -> float:
        """Phase slowing gamma_err (eq 14), 1/rad^2."""
    @property
    def duration(self) -> float:
        """Nominal duration (s) of the learned movement at the current tau."""

@final
class PeriodicQuaternionDMP:
    """Rhythmic DMP of a unit quaternion (w, x, y, z) (Abu-Dakka et al.; eqs 5-8, 13-14)."""

    def __new__(
        cls,
        n_basis: int = 25,
        *,
        alpha: float = 25.0,
        beta: float | None = None,
        omega: float | None = None,
        overlap: float = 0.5,
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        substeps: int = 1,
    ) -> Self:
        """A rhythmic DMP of an orientation, a unit quaternion (w, x, y, z) (Abu-Dakka, Saveriano,
        Peternel, arXiv 2110.10510): the transformation system of :class:`QuaternionDMP` with the
        periodic forcing of :class:`PeriodicDMP` (eqs 5-8; von Mises kernels, amplitude r per
        rotation component) around the goal orientation, and the feedback of eqs (13)-(14) on the
        orientation error.

        Parameters
        ----------
        n_basis : int, default 25
            von Mises kernels per rotation component, 1 to 1000.
        alpha : float, default 25.0
            Damping (eq 6), in GAIN_RANGE (1e-9 to 1e9).
        beta : float, optional
            Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
        omega : float, optional
            Frequency Omega (rad/s, eq 8), > 0; default 2 pi, or estimated by :meth:`fit` when not
            given.
        overlap : float, default 0.5
            Value at which neighbouring kernels cross, in (0, 1).
        alpha_err : float, default 0.0
            Feedback gain of eq (13) on the orientation error, >= 0.
        gamma_err : float, default 0.0
            Phase slowing of eq (14), 1/rad^2, >= 0.
        substeps : int, default 1
            Integration substeps per step (1 to 1000).

        Raises
        ------
        InvalidArgumentError
            A value out of its range (named)."""
    def fit(
        self,
        t: ArrayLike | Sequence[ArrayLike],
        q: ArrayLike | Sequence[ArrayLike],
        *,
        omega: float | None = None,
        regression: Literal["ridge", "lwr"] = "ridge",
        ridge: float = 1e-9,
    ) -> dict[str, object]:
        """Learn from one periodic orientation demonstration or several (each starting at the same
        point of the cycle). The goal becomes the mean orientation, the amplitude 1.

        Parameters
        ----------
        t : array_like, shape (T,), or a list of them
            Sample times (s), strictly increasing.
        q : array_like, shape (T, 4) or (T, 3, 3), or a list of them
            Unit quaternions (w, x, y, z) or rotation matrices.
        omega : float, optional
            The demonstration's frequency (rad/s); default the constructor's if given, else
            estimated from the data (needs about 1.5 cycles).
        regression : {'ridge', 'lwr'}, default 'ridge'
            The regression of the weights.
        ridge : float, default 1e-9
            Relative ridge regularisation.

        Returns
        -------
        dict
            ``n_samples``, ``forcing_rms`` (3,), ``replay_error`` (empty for periodic DMPs),
            ``flips``.

        Raises
        ------
        InvalidArgumentError
            A bad shape, a non-finite or non-unit sample, times not increasing, a period that
            cannot be estimated."""
    def step(self, dt: float = 0.001, measured: ArrayLike | None = None) -> tuple[F64, F64, F64]:
        """Advance by one step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured : array_like, shape (4,), optional
            The measured orientation q~ (w, x, y, z) of the feedback.

        Returns
        -------
        q : ndarray, shape (4,)
            Orientation after the step (w, x, y, z).
        omega : ndarray, shape (3,)
            Angular velocity (rad/s, world frame).
        domega : ndarray, shape (3,)
            Angular acceleration (rad/s^2).

        Raises
        ------
        InvalidArgumentError
            A bad ``dt`` or ``measured``.
        DivergenceError
            The state left ``MAX_STATE`` or became non-finite."""
    def rollout(
        self, dt: float = 0.001, n_steps: int | None = None, duration: float | None = None
    ) -> dict[str, F64]:
        """Run open loop from the current state, with the GIL released (Ctrl-C stops it).

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        n_steps : int, optional
            Steps to run; not with ``duration``.
        duration : float, optional
            Seconds to run, rounded to whole steps; with neither, the learned movement's duration
            (discrete) or period (periodic).

        Returns
        -------
        dict
            ``t`` (T,), ``q`` (T, 4), ``omega`` (T, 3), ``domega`` (T, 3), ``phase`` (T,); the
            current state first, ``T = n_steps + 1``.

        Raises
        ------
        InvalidArgumentError
            A bad argument, or a record over ``MAX_RECORD_VALUES``.
        DivergenceError
            The DMP diverged; its ``record`` holds the rows up to it."""
    def reset(
        self,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        angular_velocity: ArrayLike | None = None,
    ) -> None:
        """Restart at ``start`` (default: the last start) towards ``goal`` (default: unchanged)
        with ``angular_velocity``; phase and time reset.

        Parameters
        ----------
        start : array_like, shape (4,), optional
            Start orientation (w, x, y, z), flipped to the hemisphere of the last start.
        goal : array_like, shape (4,), optional
            Goal orientation, flipped to the hemisphere of the current goal.
        angular_velocity : array_like, shape (3,), optional
            Initial angular velocity (rad/s, world frame); default at rest.

        Raises
        ------
        InvalidArgumentError
            A wrong shape, a non-finite entry or a non-unit quaternion; nothing changes then."""
    @property
    def n_basis(self) -> int:
        """Kernels per rotation component."""
    @property
    def weights(self) -> F64:
        """Weights, shape (3, n_basis) (one row per rotation component). Settable."""
    @weights.setter
    def weights(self, w: ArrayLike) -> None: ...
    @property
    def goal(self) -> F64:
        """Goal orientation (w, x, y, z), shape (4,). Settable mid-run (the sign nearest the
        current goal is kept)."""
    @goal.setter
    def goal(self, g: ArrayLike) -> None: ...
    @property
    def start(self) -> F64:
        """Start of the current movement (w, x, y, z), shape (4,)."""
    @property
    def orientation(self) -> F64:
        """Current orientation (w, x, y, z), shape (4,)."""
    @property
    def angular_velocity(self) -> F64:
        """Current angular velocity (rad/s, world frame), shape (3,)."""
    @property
    def angular_acceleration(self) -> F64:
        """Current angular acceleration (rad/s^2), shape (3,)."""
    @property
    def phase(self) -> float:
        """Current phase s (eq 4)."""
    @property
    def time(self) -> float:
        """Time since the last reset (s)."""
    @property
    def alpha(self) -> float:
        """alpha of eq (1), dimensionless."""
    @property
    def beta(self) -> float:
        """beta of eq (1), dimensionless."""
    @property
    def alpha_err(self) -> float:
        """Feedback gain alpha_err (eq 13), dimensionless."""
    @property
    def gamma_err(self) -> float:
        """Phase slowing gamma_err (eq 14), 1/rad^2."""
    @property
    def omega(self) -> float:
        """Frequency Omega (rad/s). Settable."""
    @omega.setter
    def omega(self, omega: float) -> None: ...
    @property
    def period(self) -> float:
        """Period 2 pi / Omega (s)."""
    @property
    def amplitude(self) -> F64:
        """Amplitude r per rotation component (eq 5), 1 = as demonstrated. Settable."""
    @amplitude.setter
    def amplitude(self, r: ArrayLike) -> None: ...

@final
class PoseTeam:
    """N cooperative pose DMPs: positions coupled by the formation, orientations towards the
    edges' relative orientations (``docs/pose_coupling.md``)."""

    def __new__(
        cls,
        poses: Sequence[PoseDMP],
        formation: Formation,
        *,
        kappa: float | None = None,
        eta: float | None = None,
        orientation_kappa: float | None = None,
        length: float = 0.1,
        relative: ArrayLike | None = None,
        relative_positions: ArrayLike | Literal["goals"] | None = None,
        scheme: Scheme = "euler",
    ) -> Self:
        """N cooperative pose DMPs: positions coupled by the formation (eqs 15-17, exactly a
        :class:`CooperativeTeam` of the position parts), orientations coupled towards the edges'
        desired relative orientations, the phase slowed by the pose error.

        Each edge (i, j), i < j, wants ``conj(q_j) q_i = q_ij``; the coupling is ``c^R_i = sum_j
        delta_ij 2 log(q_j q_ij conj(q_i))`` (rad), the orientation law ``tau omega_i = eta_i +
        orientation_kappa c^R_i`` and the phase ``tau s' = -gamma s / (1 + eta (|c|^2 + length^2
        |c^R|^2))``. The derivation is in ``docs/pose_coupling.md``. The team copies the DMPs.

        Parameters
        ----------
        poses : sequence of PoseDMP
            One per agent of ``formation``.
        formation : Formation
            A 3-D neighbour graph with desired distances d_ij (m) and gains delta_ij (also the
            gains of the orientation edges).
        kappa : float, optional
            Position cooperation weight (eq 16), dimensionless, >= 0; default 10 (Table I).
        eta : float, optional
            Phase slowing weight (eq 17), 1/m^2, >= 0; default 10 (Table I).
        orientation_kappa : float, optional
            Orientation cooperation weight kappa_R, dimensionless, >= 0; default ``kappa``. 0 with
            ``length = 0`` leaves the positions exactly those of a CooperativeTeam.
        length : float, default 0.1
            L (m/rad), >= 0: one radian of orientation error slows the phase as L metres of
            position error do.
        relative : array_like, shape (E, 4), optional
            Desired relative orientations q_ij (w, x, y, z) per edge in ``formation.edges`` order;
            default from the goals, ``conj(g_j) g_i``.
        relative_positions : None, "goals" or array_like, shape (E, 3), optional
            None (default): the positions are coupled by distance (eq 10). Otherwise each edge
            (i, j) wants agent i at p_ij (m) in agent j's frame, ``x_i - x_j = R(q_j) p_ij`` (a
            rigid grasp), and the coupling pulls across the edge as well as along it
            (:meth:`set_relative_positions`); "goals" takes p_ij from the goal poses.
        scheme : {'euler', 'rk4'}, default 'euler'
            Integration of the positions (the orientations step by the exponential map).

        Raises
        ------
        InvalidArgumentError
            A count other than the formation's N, a formation not in 3-D, a gain that is not
            finite and >= 0, a non-unit relative orientation (named ``relative[k]``), relative
            positions of another shape or not finite."""
    @property
    def n_agents(self) -> int:
        """Agents N."""
    @property
    def formation(self) -> Formation:
        """The formation graph."""
    @property
    def positions(self) -> F64:
        """Desired positions (m), shape (N, 3)."""
    @property
    def velocities(self) -> F64:
        """Desired velocities (m/s), shape (N, 3)."""
    @property
    def orientations(self) -> F64:
        """Desired orientations (w, x, y, z), shape (N, 4)."""
    @property
    def angular_velocities(self) -> F64:
        """Angular velocities (rad/s, world frame), shape (N, 3)."""
    @property
    def phases(self) -> F64:
        """Each agent's one phase, shape (N,)."""
    @property
    def coupling(self) -> F64:
        """Position cooperation terms c (m, eq 10), shape (N, 3)."""
    @property
    def orientation_coupling(self) -> F64:
        """Orientation cooperation terms c^R (rad), shape (N, 3)."""
    @property
    def goals(self) -> F64:
        """Goal positions (m), shape (N, 3)."""
    @property
    def goal_orientations(self) -> F64:
        """Goal orientations (w, x, y, z), shape (N, 4)."""
    @property
    def relative_orientations(self) -> F64:
        """The desired relative orientations q_ij (w, x, y, z), shape (E, 4), in
        ``formation.edges`` order."""
    def set_relative_orientations(self, relative: ArrayLike) -> None:
        """Sets the desired relative orientations of the edges.

        Parameters
        ----------
        relative : array_like, shape (E, 4)
            q_ij (w, x, y, z) per edge in ``formation.edges`` order, unit within NORM_TOLERANCE.

        Raises
        ------
        InvalidArgumentError
            Another shape, a non-finite entry, or a quaternion that is not unit (named
            ``relative[k]``)."""
    @property
    def orientation_kappa(self) -> float:
        """kappa_R, dimensionless."""
    @property
    def length(self) -> float:
        """L (m/rad)."""
    @property
    def relative_positions(self) -> F64 | None:
        """The relative positions p_ij of the displacement coupling (m, agent j's frame), shape
        (E, 3), or None with the distance coupling of eq (10)."""
    def set_relative_positions(self, relative: ArrayLike | Literal["goals"] | None) -> None:
        """Couples the positions towards a relative position per edge instead of a distance:
        edge (i, j), i < j, wants ``x_i - x_j = R(q_j) p_ij``, as a rigid grasp holds it, with
        ``c_i = -sum_j delta_ij (x_i - x_j - o_ij)`` in eqs (16)-(17) in place of eq (10) and
        ``o_ij = (R(q_j) + R(q_i conj(q_ij))) p_ij / 2`` at each step's start
        (``docs/pose_coupling.md``).

        Parameters
        ----------
        relative : None, "goals" or array_like, shape (E, 3)
            p_ij (m) per edge in ``formation.edges`` order; "goals": ``R(G_j)^T (g_i - g_j)`` of
            the goal poses; None: back to the distance coupling (a CooperativeTeam's positions,
            bit for bit).

        Raises
        ------
        InvalidArgumentError
            Another shape or a non-finite entry (named ``relative_positions``), another string."""
    def set_orientation_coupling(
        self, orientation_kappa: float | None = None, length: float | None = None
    ) -> None:
        """Sets the orientation coupling's gains.

        Parameters
        ----------
        orientation_kappa : float, optional
            kappa_R (dimensionless), finite and >= 0; default (None) unchanged.
        length : float, optional
            L (m/rad), finite and >= 0; default (None) unchanged.

        Raises
        ------
        InvalidArgumentError
            A value that is not finite and >= 0."""
    @property
    def relative_orientation_error(self) -> float:
        """The largest edge angle from its relative orientation (rad) at the current state."""
    @property
    def cooperation(self) -> float:
        """The current cooperation scale in [0, 1]."""
    @property
    def time(self) -> float:
        """Time since the last reset (s)."""
    def set_cooperation(self, on: bool, ramp: float = 0.0) -> None:
        """Switch cooperation (positions and orientations together) on or off.

        Parameters
        ----------
        on : bool
            Cooperation on (the gains as given) or off (scaled to 0).
        ramp : float, default 0.0
            Seconds (finite, >= 0) over which the scale changes linearly; 0 switches at once.

        Raises
        ------
        InvalidArgumentError
            A ``ramp`` that is not finite and >= 0."""
    def reset(self, orientations: ArrayLike | None = None) -> None:
        """Restart every agent at rest, phases and time reset.

        Parameters
        ----------
        orientations : array_like, shape (N, 4), optional
            Start orientations (w, x, y, z), unit within NORM_TOLERANCE; default each DMP's
            start orientation. The positions restart at their starts either way.

        Raises
        ------
        InvalidArgumentError
            Another shape, a non-finite entry, or a quaternion that is not unit (named by row)."""
    def step(self, dt: float = 0.001) -> tuple[F64, F64]:
        """Advance by one step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.

        Returns
        -------
        x : ndarray, shape (N, 3)
            Positions after the step (m).
        q : ndarray, shape (N, 4)
            Orientations after the step (w, x, y, z)."""
    def rollout(
        self, dt: float = 0.001, n_steps: int | None = None, duration: float | None = None
    ) -> dict[str, F64]:
        """Run the team and record every step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s).
        n_steps : int, optional
            Steps; default ``duration / dt``.
        duration : float, optional
            Seconds; default the longest member's nominal duration.

        Returns
        -------
        dict
            ``t`` (T,), ``x``, ``v``, ``omega``, ``coupling``, ``orientation_coupling`` (T, N, 3),
            ``q`` (T, N, 4), ``phase`` (T, N), ``formation_error`` and ``orientation_error``
            (T,; the largest edge angle, rad); the current state first.

        Raises
        ------
        DivergenceError
            The team diverged; its ``record`` holds the rows up to the last finite state."""
    def equilibria(
        self, starts: ArrayLike | None = None, *, tol: float = 1e-11
    ) -> list[OrientationEquilibriumDict]:
        """The orientation equilibria of the team (the rotational eq 20, ``docs/pose_coupling.md``):
        ``2 log(g_i conj q_i) = -(orientation_kappa / beta) c^R_i(q)``, with the team's alpha,
        beta, tau (the same for every agent) and kappa_R (> 0).

        Parameters
        ----------
        starts : array_like, shape (K, N, 4) or (N, 4), optional
            Newton starts; default the goal orientations and 16 seeded random turns of them (up
            to pi/2 rad).
        tol : float, default 1e-11
            Newton stops at ``max |F| <= tol`` (rad).

        Returns
        -------
        list of dict
            ``orientations`` (N, 4), ``residual`` (rad), ``iterations``, ``is_desired`` (every
            edge holds), ``at_goal``, ``relative_error`` (rad), ``eigenvalues`` (complex, 1/s, of
            the linearised (eta, w) system), ``stability`` ('stable', 'marginal', 'saddle',
            'unstable'), in the order found.

        Raises
        ------
        InvalidArgumentError
            Agents with different alpha, beta or tau, kappa_R = 0, a bad start."""

@final
class PoseDMP:
    """Cartesian pose DMP: a 3-D position DMP and a QuaternionDMP on one phase."""

    def __new__(
        cls,
        n_basis: int = 50,
        *,
        alpha: float = 25.0,
        beta: float | None = None,
        gamma: float | None = None,
        tau: float | None = None,
        formulation: Formulation = "paper",
        overlap: float = 0.5,
        alpha_err: float = 0.0,
        gamma_err: float = 0.0,
        alpha_err_rot: float = 0.0,
        gamma_err_rot: float = 0.0,
        substeps: int = 1,
    ) -> Self:
        """A Cartesian pose DMP: a 3-D position DMP (:class:`DiscreteDMP`, shared phase) and a
        :class:`QuaternionDMP` on one phase, with the same kernels, gains and tau. With feedback the
        phase is slowed by both errors: ``tau s' = -gamma s / (1 + gamma_err |e_x|^2 +
        gamma_err_rot |e_q|^2)``; the ratio ``gamma_err_rot / gamma_err`` (m^2/rad^2) weighs radians
        against metres.

        Parameters
        ----------
        n_basis : int, default 50
            Gaussian kernels per component, 1 to 1000.
        alpha : float, default 25.0
            Damping (eq 1), in GAIN_RANGE (1e-9 to 1e9).
        beta : float, optional
            Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
        gamma : float, optional
            Decay of the phase (eq 4), 1e-9 to 700; default ln(100).
        tau : float, optional
            Time constant (s), > 0; default 1 s, replaced by the demonstration's duration on
            :meth:`fit` unless given here.
        formulation : {'paper', 'ijspeert2013', 'pastor2009'}, default 'paper'
            The forcing formulation of both parts.
        overlap : float, default 0.5
            Value at which neighbouring kernels cross, in (0, 1).
        alpha_err, gamma_err : float, default 0.0
            Position feedback of eqs (13)-(14): dimensionless and 1/m^2, >= 0.
        alpha_err_rot, gamma_err_rot : float, default 0.0
            Orientation feedback: dimensionless and 1/rad^2, >= 0.
        substeps : int, default 1
            Integration substeps per step (1 to 1000).

        Raises
        ------
        InvalidArgumentError
            A value out of its range (named)."""
    def fit(
        self,
        t: ArrayLike | Sequence[ArrayLike],
        x: ArrayLike | Sequence[ArrayLike],
        q: ArrayLike | Sequence[ArrayLike],
        *,
        regression: Literal["ridge", "lwr", "lwpr"] = "ridge",
        ridge: float = 1e-9,
        lwpr: LwprParams | None = None,
    ) -> dict[str, dict[str, object]]:
        """Learn both parts from one pose demonstration or several.

        Parameters
        ----------
        t : array_like, shape (T,), or a list of them
            Sample times (s), strictly increasing, at least 3.
        x : array_like, shape (T, 3), or a list of them
            Positions (m).
        q : array_like, shape (T, 4) or (T, 3, 3), or a list of them
            Unit quaternions (w, x, y, z) or rotation matrices.
        regression : {'ridge', 'lwr', 'lwpr'}, default 'ridge'
            The regression of the weights, for both parts; 'lwpr' (the paper's learner) replaces
            the kernels by one LWPR model per position and rotation component.
        ridge : float, default 1e-9
            Relative ridge regularisation (ridge and lwr).
        lwpr : dict, optional
            :class:`Lwpr` parameters over the kernel-budget defaults (see docs/learning.md);
            only with ``regression='lwpr'``.

        Returns
        -------
        dict
            ``position``: the report of :meth:`DiscreteDMP.fit`; ``orientation``: that of
            :meth:`QuaternionDMP.fit`.

        Raises
        ------
        InvalidArgumentError
            A bad shape, a non-finite or non-unit sample, times not increasing, LWPR parameters
            without ``regression='lwpr'``."""
    def step(
        self,
        dt: float = 0.001,
        measured_position: ArrayLike | None = None,
        measured_orientation: ArrayLike | None = None,
    ) -> tuple[F64, F64]:
        """Advance by one step.

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        measured_position : array_like, shape (3,), optional
            Measured position (m) for the feedback.
        measured_orientation : array_like, shape (4,), optional
            Measured orientation (w, x, y, z) for the feedback.

        Returns
        -------
        x : ndarray, shape (3,)
            Position after the step (m).
        q : ndarray, shape (4,)
            Orientation after the step (w, x, y, z).

        Raises
        ------
        InvalidArgumentError
            A bad ``dt`` or measurement.
        DivergenceError
            The state left ``MAX_STATE`` or became non-finite."""
    def rollout(
        self, dt: float = 0.001, n_steps: int | None = None, duration: float | None = None
    ) -> dict[str, F64]:
        """Run open loop from the current state, with the GIL released (Ctrl-C stops it).

        Parameters
        ----------
        dt : float, default 0.001
            Step (s), finite and > 0.
        n_steps : int, optional
            Steps to run; not with ``duration``.
        duration : float, optional
            Seconds to run, rounded to whole steps; with neither, the learned movement's duration.

        Returns
        -------
        dict
            ``t`` (T,), ``x``, ``v``, ``a`` (T, 3), ``q`` (T, 4), ``omega``, ``domega`` (T, 3),
            ``phase`` (T,); the current state first.

        Raises
        ------
        InvalidArgumentError
            A bad argument, or a record over ``MAX_RECORD_VALUES``.
        DivergenceError
            The DMP diverged; its ``record`` holds the rows up to it."""
    def reset(
        self,
        start_position: ArrayLike | None = None,
        start_orientation: ArrayLike | None = None,
        goal_position: ArrayLike | None = None,
        goal_orientation: ArrayLike | None = None,
    ) -> None:
        """Restart both parts; phase and time reset, at rest.

        Parameters
        ----------
        start_position : array_like, shape (3,), optional
            Start position (m); default the last start.
        start_orientation : array_like, shape (4,), optional
            Start orientation (w, x, y, z); default the last start.
        goal_position : array_like, shape (3,), optional
            Goal position (m); default unchanged.
        goal_orientation : array_like, shape (4,), optional
            Goal orientation; default unchanged.

        Raises
        ------
        InvalidArgumentError
            A wrong shape, a non-finite entry or a non-unit quaternion; nothing changes then."""
    @property
    def n_basis(self) -> int:
        """Kernels per component."""
    @property
    def goal_position(self) -> F64:
        """Goal position (m), shape (3,). Settable mid-run."""
    @goal_position.setter
    def goal_position(self, g: ArrayLike) -> None: ...
    @property
    def goal_orientation(self) -> F64:
        """Goal orientation (w, x, y, z), shape (4,). Settable mid-run."""
    @goal_orientation.setter
    def goal_orientation(self, g: ArrayLike) -> None: ...
    @property
    def start_position(self) -> F64:
        """Start position of the current movement (m), shape (3,)."""
    @property
    def start_orientation(self) -> F64:
        """Start orientation of the current movement (w, x, y, z), shape (4,)."""
    @property
    def position(self) -> F64:
        """Current position (m), shape (3,)."""
    @property
    def velocity(self) -> F64:
        """Current velocity (m/s), shape (3,)."""
    @property
    def orientation(self) -> F64:
        """Current orientation (w, x, y, z), shape (4,)."""
    @property
    def angular_velocity(self) -> F64:
        """Current angular velocity (rad/s, world frame), shape (3,)."""
    @property
    def phase(self) -> float:
        """The one phase s (eq 4)."""
    @property
    def time(self) -> float:
        """Time since the last reset (s)."""
    @property
    def tau(self) -> float:
        """Time constant tau (s) of both parts. Settable (temporal scaling)."""
    @tau.setter
    def tau(self, tau: float) -> None: ...
    @property
    def position_weights(self) -> F64:
        """Weights of the position part, shape (3, n_basis)."""
    @property
    def orientation_weights(self) -> F64:
        """Weights of the orientation part, shape (3, n_basis)."""
    @property
    def duration(self) -> float:
        """Nominal duration (s) of the learned movement at the current tau."""

def quat_from_matrix(m: ArrayLike) -> F64:
    """The unit quaternion (w, x, y, z; w >= 0) of a rotation matrix, by Shepperd's method.

    Parameters
    ----------
    m : array_like, shape (3, 3) or (T, 3, 3)
        Rotation matrices (``R^T R = I`` within ``NORM_TOLERANCE``, ``det R = +1``).

    Returns
    -------
    ndarray, shape (4,) or (T, 4)
        Quaternions (w, x, y, z) with ``w >= 0``.

    Raises
    ------
    InvalidArgumentError
        A wrong shape, a non-finite entry, a matrix that is not a rotation (named by index)."""
def matrix_from_quat(q: ArrayLike) -> F64:
    """The rotation matrix of a unit quaternion (w, x, y, z): ``R v = q v conj(q)``.

    Parameters
    ----------
    q : array_like, shape (4,) or (T, 4)
        Unit quaternions (norm within ``NORM_TOLERANCE`` of 1; normalised).

    Returns
    -------
    ndarray, shape (3, 3) or (T, 3, 3)
        Rotation matrices.

    Raises
    ------
    InvalidArgumentError
        A wrong shape, a non-finite entry, a quaternion that is not unit (named by index)."""

_Saveable = Union[
    DiscreteDMP,
    PeriodicDMP,
    QuaternionDMP,
    PeriodicQuaternionDMP,
    PoseDMP,
    Lwpr,
    Formation,
    CooperativeTeam,
    PoseTeam,
    "LocalAgent",
    Rollout,
    TeamRollout,
]

def to_json(obj: _Saveable) -> str:
    """Versioned JSON text of an object's live state.

    Parameters
    ----------
    obj : DiscreteDMP, PeriodicDMP, QuaternionDMP, PeriodicQuaternionDMP, PoseDMP, Lwpr, Formation, CooperativeTeam, PoseTeam, LocalAgent, Rollout or TeamRollout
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

def from_json(text: str, *, max_bytes: int | None = None) -> _Saveable:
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
    ) -> Self:
        """One robot's cooperative DMP as a local controller (eqs 15-17 for its own n DoFs).

        Agents built like the team's members and stepped in lockstep reproduce the team bit for bit
        (planned coupling with 'euler', or measured coupling).

        Parameters
        ----------
        dmp : DiscreteDMP or PeriodicDMP
            A fitted DMP, copied (its shape, gains, tau, start and goal).
        id : int
            This agent's index in the team (>= 0).
        edges : Formation or sequence of (neighbour, d_ij) / (neighbour, d_ij, delta_ij)
            A formation (the agent's edges are taken from it, in its edge order) or the incident
            edges: neighbour index, desired distance (m, > 0), gain (dimensionless, in GAIN_RANGE,
            default 1).
        kappa : float, optional
            Eq (16) weight, 0 to 1e9; default Table I: 10 (discrete), 1 (periodic).
        eta : float, optional
            Eq (17) weight (1/m^2), 0 to 1e9; default as ``kappa``.
        sync : float, default 0.0
            Phase synchronisation of periodic agents (rad/(m^2 s)).
        phase_mode, alpha_err, gamma_err, scheme, substeps
            As for :class:`CooperativeTeam`.

        Raises
        ------
        NotFittedError
            A DMP that was never fitted nor given weights, a start or a goal.
        InvalidArgumentError
            A bad id, edge, gain or setting (named)."""
    @property
    def kind(self) -> Literal["discrete", "periodic"]:
        """'discrete' or 'periodic'."""
    @property
    def id(self) -> int:
        """This agent's index in the team."""
    @property
    def n_dims(self) -> int:
        """DoFs n."""
    @property
    def neighbours(self) -> list[int]:
        """The neighbours' indices, in the order their positions are passed to :meth:`step`."""
    @property
    def edges(self) -> list[tuple[int, float, float]]:
        """The incident edges as ``(neighbour, d_ij, delta_ij)`` tuples, in neighbour order."""
    @property
    def position(self) -> F64:
        """Desired position x (m), shape (n,)."""
    @property
    def velocity(self) -> F64:
        """Commanded velocity (m/s) after the last step, shape (n,); 0 while held."""
    @property
    def acceleration(self) -> F64:
        """Acceleration of the transformation system (m/s^2), shape (n,); 0 while held."""
    @property
    def z(self) -> F64:
        """Scaled velocity z (m), shape (n,)."""
    @property
    def phase(self) -> F64:
        """Phase of every DoF (s_k or phi_k). Settable, e.g. to start out of phase."""
    @phase.setter
    def phase(self, p: ArrayLike) -> None: ...
    @property
    def coupling(self) -> F64:
        """The cooperation term c_i (m, eq 10) of the last step, from the state it started at."""
    @property
    def goal(self) -> F64:
        """Goal g (m), shape (n,). Settable mid-run."""
    @goal.setter
    def goal(self, g: ArrayLike) -> None: ...
    @property
    def start(self) -> F64:
        """Start of the current movement (m), shape (n,)."""
    @property
    def kappa(self) -> F64:
        """kappa per DoF (eq 16), shape (n,). Settable with a scalar or an (n,) array."""
    @kappa.setter
    def kappa(self, k: float | ArrayLike) -> None: ...
    @property
    def eta(self) -> F64:
        """eta per DoF (eq 17, 1/m^2), shape (n,). Settable like kappa."""
    @eta.setter
    def eta(self, e: float | ArrayLike) -> None: ...
    @property
    def sync(self) -> float:
        """The phase synchronisation gain rho (rad/(m^2 s))."""
    @property
    def held(self) -> bool:
        """True while held (see :meth:`hold`)."""
    @property
    def time(self) -> float:
        """Time since the last reset (s), held steps included."""
    @property
    def steps(self) -> int:
        """Steps since the last reset, held steps included."""
    @property
    def held_steps(self) -> int:
        """Steps taken while held since the last reset."""
    @property
    def tau(self) -> float:
        """The time constant tau (s) of the agent's DMP; change it with :meth:`scale_time`."""
    def scale_time(self, factor: float) -> None:
        """Replay the agent ``factor`` times slower (``factor > 1``) or faster (``< 1``) from where
        it stands: tau times ``factor``, ``sync`` divided by it, as
        :meth:`CooperativeTeam.scale_time` does for a team (N agents scaled by one factor
        reproduce the scaled team). Saved by :func:`to_json` with the rest of the live state.

        Parameters
        ----------
        factor : float
            Time stretch, finite and > 0 (dimensionless).

        Raises
        ------
        InvalidArgumentError
            ``factor`` not finite and > 0, or a scaled tau that is not."""
    def hold(self) -> None:
        """Stop where it is: position and phase frozen, z set to 0 (the DMP at rest), commanded
        velocity and acceleration 0, until :meth:`resume`."""
    def resume(self) -> None:
        """End a hold: the next step integrates again, from rest at the held position and phase."""
    def reset(self, start: ArrayLike | None = None, goal: ArrayLike | None = None) -> None:
        """Restart at rest, phase and time reset, not held.

        Parameters
        ----------
        start : array_like, shape (n,), optional
            Start position (m), finite; default the DMP's start.
        goal : array_like, shape (n,), optional
            Goal (m), finite; default unchanged.

        Raises
        ------
        InvalidArgumentError
            A wrong shape or a non-finite entry (named by argument and index)."""
    def step(
        self, dt: float, neighbours: ArrayLike, measured: ArrayLike | None = None
    ) -> tuple[F64, F64, F64]:
        """Advance by one step with the neighbours' latest positions.

        Parameters
        ----------
        dt : float
            Step (s), finite and > 0.
        neighbours : array_like, shape (n_neighbours, n_dims)
            The neighbours' positions (m), in the order of :attr:`neighbours`.
        measured : array_like, shape (n_dims,), optional
            This robot's measured position (m): measured coupling and the tracking feedback of
            eqs (13)-(14); without, the coupling uses the agent's own desired position.

        Returns
        -------
        position, velocity, acceleration : ndarray, shape (n_dims,)
            Desired position (m), velocity (m/s) and acceleration (m/s^2) after the step (0
            velocity and acceleration while held).

        Raises
        ------
        InvalidArgumentError
            A bad ``dt``, or a wrong shape or non-finite entry in ``neighbours`` / ``measured``.
        DivergenceError
            The state left ``MAX_STATE`` or an output became non-finite."""

@final
class Timeline:
    """Pushes, holds and cooperation switches of one run (Section IV); intervals [t0, t1) in s,
    end-effectors 0 and 1. push, hold and cooperation return the timeline, so calls chain."""

    def __new__(cls, cooperation: bool = True) -> Self:
        """The schedule of disturbances of one run (Section IV): pushes on an end-effector (Fig. 4),
        holds (Fig. 5, 18-22 s) and cooperation switches (Fig. 5, 8 s and 26 s).

        Intervals are half-open, ``[t0, t1)``, in seconds; end-effectors are 0 and 1 (the paper's
        manipulators 1 and 2). ``push``, ``hold`` and ``cooperation`` return the timeline, so calls
        chain: ``Timeline().push(1, 4.0, 5.0, [0, 10, 0]).cooperation(8.0, False)``.

        Parameters
        ----------
        cooperation : bool, default True
            Whether the DMP coupling is on before the first switch (on, as in the paper)."""
    def push(self, agent: int, t0: float, t1: float, force: ArrayLike) -> Timeline:
        """Adds a constant push on an end-effector over ``[t0, t1)``. At rest it deflects the
        end-effector by ``K^-1 force`` (eq 11).

        Parameters
        ----------
        agent : int
            The end-effector, >= 0 (0 and 1 in the paper's beam scene; one beyond the scene's is
            refused by the scene).
        t0, t1 : float
            Start and end of the push (s), finite, ``t0 <= t1``.
        force : array_like, shape (3,)
            The force (N, world frame), finite.

        Returns
        -------
        Timeline
            This timeline, for chained calls.

        Raises
        ------
        InvalidArgumentError
            A negative or non-integer ``agent``, a non-finite time or ``t1 < t0``, a ``force``
            of another shape or with a non-finite entry."""
    def hold(self, agent: int, t0: float, t1: float) -> Timeline:
        """Holds an end-effector fixed where it is over ``[t0, t1)``, as a hand would; it is
        released at rest.

        Parameters
        ----------
        agent : int
            The end-effector, >= 0.
        t0, t1 : float
            Start and end of the hold (s), finite, ``t0 <= t1``.

        Returns
        -------
        Timeline
            This timeline, for chained calls.

        Raises
        ------
        InvalidArgumentError
            A negative or non-integer ``agent``, or a non-finite time or ``t1 < t0``."""
    def cooperation(self, t: float, on: bool) -> Timeline:
        """Switches the DMP coupling (eqs 16-17) on or off from a time on.

        Parameters
        ----------
        t : float
            Time of the switch (s), finite.
        on : bool
            Whether cooperation is on from ``t``.

        Returns
        -------
        Timeline
            This timeline, for chained calls.

        Raises
        ------
        InvalidArgumentError
            A non-finite ``t``."""
    def cooperation_on(self, t: float) -> bool:
        """Whether cooperation is on at a time.

        Parameters
        ----------
        t : float
            The time (s).

        Returns
        -------
        bool
            The state of the last switch at or before ``t``, else ``initial_cooperation``."""
    def is_held(self, agent: int, t: float) -> bool:
        """Whether an end-effector is held at a time.

        Parameters
        ----------
        agent : int
            The end-effector, >= 0.
        t : float
            The time (s).

        Returns
        -------
        bool
            True when ``t`` lies in one of its holds' ``[t0, t1)``.

        Raises
        ------
        InvalidArgumentError
            A negative or non-integer ``agent``."""
    @property
    def pushes(self) -> list[tuple[int, float, float, F64]]:
        """The pushes as ``(agent, t0, t1, force)`` tuples (int, s, s, N as an array of shape (3,)),
        in insertion order."""
    @property
    def holds(self) -> list[tuple[int, float, float]]:
        """The holds as ``(agent, t0, t1)`` tuples (int, s, s), in insertion order."""
    @property
    def initial_cooperation(self) -> bool:
        """Whether cooperation is on before the first switch (the constructor's argument)."""
    @property
    def switches(self) -> list[tuple[float, bool]]:
        """Cooperation switches ``(t, on)`` (s, bool), sorted by time."""

@final
class SceneRecords:
    """Every step of a scene of N end-effectors: t (T,); x, v, xd, vd, command, grip_force
    (T, N, 3); internal_force, formation_error (T,); tensions (T, E) per edge of the grip graph,
    edges (E, 2); held (T, N) bool; from run_experiment also the team's phase and coupling
    (T, N, n_dims), else None; with arms of J joints (robot="lwr", J = 7, or a URDF file) their
    joint_angles (T, N, J) rad, joint_limits (J, 2) rad (lower, upper) and arm_bases (N, 7),
    else None; with grip="rigid" orientation and
    orientation_desired (T, N, 4) (w, x, y, z), angular_velocity, torque, grip_moment (T, N, 3),
    internal_wrench (T, N, 6), internal_force_norm and internal_moment (T,), else None."""

    @property
    def t(self) -> F64:
        """Time at the start of each step (s), shape (T,)."""
    @property
    def x(self) -> F64:
        """Measured end-effector positions (m), shape (T, N, 3)."""
    @property
    def v(self) -> F64:
        """Measured end-effector velocities (m/s), shape (T, N, 3)."""
    @property
    def xd(self) -> F64:
        """Desired positions fed to the impedance law of eq (11) (m), shape (T, N, 3)."""
    @property
    def vd(self) -> F64:
        """Desired velocities (m/s), shape (T, N, 3)."""
    @property
    def command(self) -> F64:
        """Impedance force of eq (11) applied over the step (N), shape (T, N, 3)."""
    @property
    def grip_force(self) -> F64:
        """Mean force of the beam on each grip over the step (N), shape (T, N, 3); 0 without a beam."""
    @property
    def internal_force(self) -> F64:
        """Internal force (N), shape (T,); positive = tension: along the beam, or with a plate the
        edge tension of largest magnitude."""
    @property
    def tensions(self) -> F64:
        """Tension per edge of the grip graph (N), shape (T, E); positive = tension. Two grips: the
        beam's ``internal_force``; a plate: the internal part of the grip forces as edge tensions
        (minimum-norm for N >= 5)."""
    @property
    def edges(self) -> npt.NDArray[np.int64]:
        """The grip pairs ``(i, j)`` of the edges, shape (E, 2), int64."""
    @property
    def formation_error(self) -> F64:
        """``|x1 - x2| - d12`` of the measured positions (m), shape (T,)."""
    @property
    def held(self) -> npt.NDArray[np.bool_]:
        """Whether each end-effector is held by the timeline, shape (T, N), bool."""
    @property
    def phase(self) -> F64 | None:
        """The team's phases at ``t[k]``, shape (T, N, n_dims) (run_experiment), else None."""
    @property
    def coupling(self) -> F64 | None:
        """Cooperation term c of eq (10) used over step ``k`` (m), shape (T, N, n_dims)
        (run_experiment), else None."""
    @property
    def joint_angles(self) -> F64 | None:
        """The arms' joint angles at ``t[k]`` (rad), shape (T, N, J) for arms of J joints, else
        None."""
    @property
    def joint_limits(self) -> F64 | None:
        """Each joint's lower and upper limit (rad), shape (J, 2) for arms, else None."""
    @property
    def arm_bases(self) -> F64 | None:
        """The arms' base poses (world), fixed over the run: position (m) and orientation (w, x,
        y, z) per arm, shape (N, 7) (arms), else None. With ``joint_angles`` they place
        every link (:meth:`arm_points`)."""
    @property
    def orientation(self) -> F64 | None:
        """Measured carrier orientations (w, x, y, z), shape (T, N, 4) (grip="rigid"), else None."""
    @property
    def orientation_desired(self) -> F64 | None:
        """Desired carrier orientations (w, x, y, z), shape (T, N, 4) (grip="rigid"), else None."""
    @property
    def angular_velocity(self) -> F64 | None:
        """Measured angular velocities (rad/s), shape (T, N, 3) (grip="rigid"), else None."""
    @property
    def torque(self) -> F64 | None:
        """Rotational impedance torque over the step (N m), shape (T, N, 3) (grip="rigid"), else
        None."""
    @property
    def grip_moment(self) -> F64 | None:
        """Mean moment of the object on each grip about the grip point over the step (N m), shape
        (T, N, 3) (grip="rigid"), else None."""
    @property
    def internal_wrench(self) -> F64 | None:
        """Internal part of each grip's wrench (force N, moment N m), shape (T, N, 6)
        (grip="rigid"), else None."""
    @property
    def internal_force_norm(self) -> F64 | None:
        """Largest internal force over the grips, ``max_k |f_k^int|`` (N), shape (T,)
        (grip="rigid"), else None."""
    @property
    def internal_moment(self) -> F64 | None:
        """Largest internal moment over the grips, ``max_k |m_k^int|`` (N m), shape (T,)
        (grip="rigid"), else None."""
    def arm_points(self) -> F64 | None:
        """Where the arms were: for every row and arm the base, each of the J joints (for the
        built-in arm A1 at the base, A6 and A7 together at the wrist) and the grip, world (m),
        by the arm's forward kinematics from ``joint_angles`` and ``arm_bases``. A polyline
        through each arm's points draws it; the last point is the grip, ``x``.

        Returns
        -------
        numpy.ndarray or None
            Shape (T, N, J + 2, 3) (J = 7 for ``robot="lwr"``); None for point masses (or
            records without ``arm_bases``)."""
    def to_dict(self) -> dict[str, npt.NDArray[np.generic]]:
        """The arrays as a dict keyed by attribute name (the same arrays, not copies); ``phase``,
        ``coupling``, ``joint_angles``, ``joint_limits``, ``arm_bases``, ``arm_model`` (the
        arm's JSON) and the rigid grips' fields only when present."""
    @staticmethod
    def _from_dict(d: dict[str, npt.NDArray[np.generic]]) -> SceneRecords:
        """Records from :meth:`to_dict`'s dict (copies, shapes and dtypes checked); what
        ``pickle`` and ``copy`` use."""
    def __len__(self) -> int: ...

@final
class BeamScene:
    """N >= 2 impedance-controlled end-effectors (eq 11) in a rapier world, optionally carrying a
    beam (two) or a plate (three or more) on spherical grips (Section IV-D), with a Timeline's
    disturbances."""

    def __new__(
        cls,
        start: ArrayLike | None = None,
        timeline: Timeline | None = None,
        **kwargs: Unpack[SceneKeywords],
    ) -> Self:
        """N >= 2 impedance-controlled end-effectors (eq 11) in a rapier physics world, optionally
        carrying a rigid beam (two) or a plate (three or more) on rotationally free grips
        (Section IV-D), with the disturbances of a :class:`Timeline`. Every step is recorded
        (:attr:`records`).

        Parameters
        ----------
        start : array_like (N, 3), optional
            Initial grip positions (m, world frame), one row per end-effector; default
            (-0.25, 0, 0) and (0.25, 0, 0), or with ``plate`` its grips lying flat around the origin.
        timeline : Timeline, optional
            Pushes, holds and cooperation switches; default: nothing happens.
        beam : None, bool or dict, default True for N = 2, None otherwise
            None or False: free end-effectors (the paper's Fig. 4). True: a 1 kg beam of 3 cm
            square section spanning the two start positions. A dict sets any of ``length`` (m, must
            equal the start distance), ``mass`` (kg), ``width`` (m), ``center_of_mass`` (m along the
            beam from its middle toward grip 1, strictly between the grips; default 0).
        plate : None, bool or dict, default None
            A plate held at N >= 3 grips (then ``beam`` is None). True: a 2 kg equilateral triangle
            of 0.5 m sides, 1 cm thick, held at its corners. A dict sets any of ``sides`` and
            ``side`` (a regular polygon of ``sides`` sides of ``side`` m, one vertex on +y), or
            ``vertices`` (V, 2) (m, the outline in the plate's plane), ``thickness`` (m), ``mass``
            (kg), ``grips`` (N, 2) (m, in the plate's plane; default the vertices) and ``inertia``
            (3, 3) (kg m^2 about the area centroid, plate axes; default the uniform plate's). The
            start positions must be the grips moved rigidly.
        gravity : bool or array_like (3,), default False
            True is (0, 0, -9.81) m/s^2. The end-effectors' own weight is compensated; only the
            beam's weight reaches the grips.
        mass, damping, stiffness : float or array_like (3, 3)
            Impedance gains M (kg, must be isotropic), D (N s/m), K (N/m) of eq (11); a scalar s
            means s I. Default Table I: 10, 120, 160.
        dt : float, default 0.001
            Fixed time step (s).
        solver_iterations : int, optional
            rapier's solver iterations, which are also its substeps per step. Default 8 with point
            masses, 2 with arms (each substep rebuilds the arms' mass matrices; see the README).
        desired_distance : float, optional
            d12 (m) of the recorded formation error of two end-effectors; default the beam length or
            the start distance. None with N != 2 (the start distances of every pair are the
            formation's).
        end_effector_radius : float, default 0.05
            Sets the end-effectors' rotational inertia only (m).
        robot : {"point", "lwr"} or str or os.PathLike, optional
            What carries the grips (default None, "point"): one point mass each, driven by eq (11)
            exactly, or arms under Cartesian impedance control, two or (around a plate) three and
            more (their own inertia stands in for ``mass``; bases placed outboard of the start
            grips, facing the other grip of a pair or the grips' centroid): "lwr" the built-in 7-DoF
            LWR-like arm, or the path of a URDF file (a ``str`` ending in ``.urdf``, or a
            ``pathlib.Path``) for any serial arm of revolute joints, its limits, link inertias and
            tool frame read from the file (:data:`coopdmp.LWR_URDF` is the built-in arm).
        arm_tip : str, optional
            With a URDF ``robot``: the tool link the grip sits on. Default None: the leaf link
            behind the most revolute joints.
        arm_bases : array_like (N, 3), optional
            With arms: where the arm bases stand (m), one per arm; each faces its start grip and the
            start posture is solved for. Place them beside the middle of each grip's path for runs
            that move more than about 0.6 m (the paper's Fig. 6 carry): :func:`arm_bases_beside`
            computes such bases from the grips' start and goal.
        arm_posture : array_like (J,), optional
            With arms of J joints: the arms' rest posture (rad), their start posture with the default
            placement and the target of their null-space posture control. Default (0, 15, 0, 105, 0,
            -30, 0) degrees: the flange level, facing the other arm. (0, 15, 0, 105, 0, 60, 0)
            degrees points the flange down, so that a grip held from above turns about the vertical
            by the last joint alone (the rigid carry of ``coopdmp reproduce rigid --robot lwr``).
            A URDF arm's default is its zero posture moved inside the limits: give one that reaches.
        arm_armature : array_like (J,), optional
            With arms: each joint's reflected rotor inertia (kg m², >= 0), which a URDF does not
            state; default None (zeros). The controller's damping acts once per step and needs the
            joints heavy enough for it at ``dt``: an arm that is not is refused (``arm.armature``),
            typically a URDF wrist of grams; 0.01 to 0.1 kg m² is what geared drives reflect.
        grip : {"spherical", "rigid"}, default "spherical"
            How the grips hold the object. "spherical": rotationally free (the paper's). "rigid":
            welded, position and orientation; each point carrier is then a rigid body of mass
            ``mass`` and isotropic inertia ``rotation["inertia"]`` under the 6-D impedance (eq 11
            and its rotational twin, :meth:`step_pose`); arms (a beam only) track
            the desired orientation with ``rotation``'s damping and stiffness and their own
            inertia. The records carry orientations, grip moments and the internal wrench.
            Needs a beam or plate; no holds.
        rotation : dict, optional
            The rigid carriers' rotational impedance: any of ``inertia`` (kg m^2, default 0.1),
            ``damping`` (N m s/rad, 1.2) and ``stiffness`` (N m/rad, 1.6) -- the paper's
            omega = 4 rad/s and damping ratio 1.5 about every axis. Unused with spherical grips.

        Raises
        ------
        InvalidArgumentError
            For a bad shape or value, naming the argument (``start``, ``beam.mass``, ``mass`` ...)."""
    def step(
        self,
        desired_x: ArrayLike,
        desired_v: ArrayLike | None = None,
        desired_a: ArrayLike | None = None,
    ) -> F64:
        """Advances one ``dt``, the end-effectors tracking a desired state by eq (11).

        Parameters
        ----------
        desired_x : array_like, shape (N, 3)
            Desired positions (m, world frame), finite.
        desired_v : array_like, shape (N, 3), optional
            Desired velocities (m/s); default 0.
        desired_a : array_like, shape (N, 3), optional
            Desired accelerations (m/s^2); default 0.

        Returns
        -------
        ndarray, shape (N, 3)
            The measured grip positions after the step (m).

        Raises
        ------
        InvalidArgumentError
            An array of another shape or with a non-finite entry.
        DivergenceError
            The physics produced a non-finite position, velocity or force."""
    def run(
        self,
        desired_x: ArrayLike,
        desired_v: ArrayLike | None = None,
        desired_a: ArrayLike | None = None,
    ) -> None:
        """Steps through a whole desired trajectory, one row per step, in one Rust call with the GIL
        released. Stops at the first bad row with an error; the rows before it stay stepped.

        Parameters
        ----------
        desired_x : array_like, shape (T, N, 3)
            Desired positions (m, world frame), T <= 1e7 steps.
        desired_v : array_like, shape (T, N, 3), optional
            Desired velocities (m/s); default 0.
        desired_a : array_like, shape (T, N, 3), optional
            Desired accelerations (m/s^2); default 0.

        Raises
        ------
        InvalidArgumentError
            Arrays of other shapes, more than 1e7 rows, or a row with a non-finite entry.
        DivergenceError
            The physics produced a non-finite position, velocity or force."""
    @property
    def positions(self) -> F64:
        """Measured grip positions now (m), shape (N, 3)."""
    @property
    def velocities(self) -> F64:
        """Measured grip velocities now (m/s), shape (N, 3)."""
    @property
    def time(self) -> float:
        """Start time of the next step, ``steps * dt`` (s)."""
    @property
    def steps(self) -> int:
        """Steps taken."""
    @property
    def dt(self) -> float:
        """The fixed time step (s)."""
    @property
    def formation_distance(self) -> float:
        """d12 (m) of the recorded formation error."""
    @property
    def has_beam(self) -> bool:
        """Whether the end-effectors carry a beam."""
    @property
    def n_agents(self) -> int:
        """Number of end-effectors N."""
    @property
    def edges(self) -> list[tuple[int, int]]:
        """The edges ``(i, j)`` of the grip graph, in the order of the records' ``tensions``."""
    @property
    def has_plate(self) -> bool:
        """Whether the end-effectors carry a plate."""
    @property
    def beam_center(self) -> F64 | None:
        """Centre of mass of the beam or the plate now (m), shape (3,), or None without one."""
    @property
    def kinetic_energy(self) -> float:
        """Kinetic energy of the end-effectors and the carried object now (J)."""
    @property
    def timeline(self) -> Timeline:
        """A copy of the scene's timeline."""
    @property
    def records(self) -> SceneRecords:
        """Every step so far as a :class:`SceneRecords` (new arrays on each access)."""
    def step_pose(
        self,
        desired_x: ArrayLike,
        desired_q: ArrayLike,
        desired_v: ArrayLike | None = None,
        desired_a: ArrayLike | None = None,
        desired_omega: ArrayLike | None = None,
        desired_alpha: ArrayLike | None = None,
    ) -> F64:
        """Advances one ``dt`` with rigid grips (``grip="rigid"``), the carriers tracking desired
        positions by eq (11) and desired orientations by the rotational impedance
        ``tau = I w_d' - D_R (w - w_d) + 2 K_R eta eps`` (Caccavale et al. 2008). The
        orientations stay the desired ones for later :meth:`step` calls.

        Parameters
        ----------
        desired_x : array_like, shape (N, 3)
            Desired positions (m, world frame), finite.
        desired_q : array_like, shape (N, 4)
            Desired orientations, unit quaternions (w, x, y, z), world frame; normalised within
            a norm of 1 +- 1e-3, refused beyond.
        desired_v : array_like, shape (N, 3), optional
            Desired velocities (m/s); default 0.
        desired_a : array_like, shape (N, 3), optional
            Desired accelerations (m/s^2); default 0.
        desired_omega : array_like, shape (N, 3), optional
            Desired angular velocities (rad/s, world); default 0.
        desired_alpha : array_like, shape (N, 3), optional
            Desired angular accelerations (rad/s^2, world); default 0.

        Returns
        -------
        ndarray, shape (N, 3)
            The measured grip positions after the step (m).

        Raises
        ------
        InvalidArgumentError
            Spherical grips (they have no orientation to track), an array of another shape, a
            non-finite entry or a quaternion far from unit norm.
        DivergenceError
            The physics produced a non-finite position, velocity, force or moment."""
    @property
    def grip(self) -> Literal["spherical", "rigid"]:
        """``"spherical"`` (rotationally free grips, the paper's) or ``"rigid"``."""
    @property
    def orientations(self) -> F64:
        """Measured orientations of the carriers now, (w, x, y, z), shape (N, 4): point masses on
        spherical grips never turn (identities); arms report their grip link's."""
    @property
    def angular_velocities(self) -> F64:
        """Measured angular velocities of the carriers now (rad/s, world), shape (N, 3)."""
    @property
    def object_orientation(self) -> F64 | None:
        """Orientation of the carried object's body frame now, (w, x, y, z), shape (4,), or None
        without one (a beam's x axis runs from grip 0 to grip 1)."""

def run_experiment(
    team: CooperativeTeam,
    timeline: Timeline | None = None,
    *,
    duration: float,
    coupling: Literal["measured", "planned"] = "measured",
    ramp: float = 0.0,
    start: ArrayLike | None = None,
    **kwargs: Unpack[SceneKeywords],
) -> SceneRecords:
    """Closes the loop of the paper's Fig. 1 for ``duration`` seconds: the two-agent
    :class:`CooperativeTeam` ``team`` plans the desired trajectories, the scene's impedance
    controllers track them, and the team's coupling comes from the grip positions measured at
    the start of each step (``coupling="measured"``) or from its own plans (``"planned"``). The
    timeline's cooperation switches reach the team at once (``ramp=0``) or over ``ramp`` seconds.

    The team's planner axes are the first ``team.n_dims`` world axes; the others stay at the
    start position. The loop runs in Rust with the GIL released; afterwards ``team`` holds its
    final state (time, positions, phases, cooperation), as if it had been stepped from Python.
    On an error ``team`` is left as it was; an error raised while running carries the steps
    recorded up to it as its ``record`` attribute (a :class:`SceneRecords`).

    Parameters
    ----------
    team : CooperativeTeam
        One agent per end-effector (two, or one per grip of ``plate``), 1 to 3 DoFs each.
    timeline : Timeline, optional
        Pushes, holds and cooperation switches; default: nothing, cooperation on.
    duration : float
        Seconds to run (``round(duration / dt)`` steps).
    coupling : {'measured', 'planned'}, default 'measured'
        Where the coupling term of eqs (16)-(17) comes from. 'measured' makes a push or a held arm
        reach the other DMP (Figs. 4, 5); 'planned' keeps disagreeing plans in formation before
        the impedance sees them, which lowers the internal force on a beam (Fig. 6). With a rigid
        beam the measured distance hardly changes, so 'measured' cannot do that.
    ramp : float, default 0
        Seconds over which a cooperation switch takes effect.
    start : array_like (N, 3), optional
        Initial grip positions (m); default the team's current positions (zero on the axes beyond
        ``team.n_dims``).
    beam, plate, gravity, mass, damping, stiffness, dt, solver_iterations, desired_distance, end_effector_radius, robot, arm_tip, arm_bases, arm_posture, arm_armature, grip, rotation
        As for :class:`BeamScene` (``beam`` defaults to True for a team of two).

    Returns
    -------
    SceneRecords

    Raises
    ------
    InvalidArgumentError
        For a team whose agents are not the end-effectors or of other than 1-3 DoFs, or a bad
        scene argument.
    DivergenceError
        If the DMPs or the physics produced a non-finite state (a plan that overflows in its
        acceleration first is refused by the scene as an InvalidArgumentError on ``desired``);
        ``err.record`` holds the rows before it."""

def read_urdf(path: str | os.PathLike[str], tip: str | None = None) -> str:
    """The serial arm coopdmp reads from a URDF file: the chain from the root link to the tool
    link, as the scene builds it (``robot=path`` of :class:`BeamScene`), fixed joints folded in.

    Parameters
    ----------
    path : str or os.PathLike
        The URDF file.
    tip : str, optional
        The tool link the grip sits on; default None, the leaf link behind the most revolute
        joints.

    Returns
    -------
    str
        The arm as JSON: ``name``; ``joints``, each with ``name``, ``origin`` (its frame in the
        previous link's at the zero posture: x, y, z in m and the unit quaternion w, x, y, z),
        ``axis`` (unit, in its own frame), ``lower`` and ``upper`` (rad); ``links``, the body
        each joint moves, with ``name``, ``mass`` (kg), ``com`` (m, link frame) and ``inertia``
        (kg m², about the centre of mass, 3 x 3 row by row), bodies bolted on by fixed joints
        included; ``tool``, the grip's pose in the last link's frame. ``json.loads`` makes it a
        dict.

    Raises
    ------
    InvalidArgumentError
        For a file that cannot be read or parsed, or a feature coopdmp does not model (closed
        chains, mimic joints, prismatic, continuous, planar, floating or spherical joints, a
        revolute joint without finite limits, a moving link without ``<inertial>``), naming the
        element (``urdf joint 'j4' <mimic>: ...``)."""
def arm_bases_beside(start: ArrayLike, goal: ArrayLike) -> F64:
    """Base positions for the LWR arms (``arm_bases`` of :class:`BeamScene` and
    :func:`run_experiment`) when grip ``k`` moves from ``start[k]`` to ``goal[k]`` along a
    roughly straight path: each base stands 0.48 m to the right of the middle of its grip's path
    (seen along the motion) and 0.5 m below it, so that both ends of a path up to 0.8 m long lie
    0.48-0.6 m from the base, inside the arm's reach with the elbow bent. A grip that does not
    move gets its base 0.48 m behind it (-y). The default placement (outboard on the line
    between the start grips) suits motions of up to about 0.6 m across the beam; the paper's
    carrying motions need these.

    Parameters
    ----------
    start, goal : array_like (N, n)
        Start and goal of each grip's path (m), N = 2 to 64 grips (two arms at a beam, three or
        more around a plate), n = 1, 2 or 3; the missing world axes are 0, as for a team of
        ``n`` DoFs in :func:`run_experiment`.

    Returns
    -------
    numpy.ndarray (N, 3)
        One base position per arm (m, world).

    Raises
    ------
    InvalidArgumentError
        For another shape or a non-finite entry, naming ``start`` or ``goal`` (``start[1][0]:
        expected a finite value, got NaN``)."""


# --- real-time loop (rust/src/py/realtime.rs) -----------------------------------------------

@final
class SceneRobot:
    """The rapier scene in process (1 to 8 end-effectors) as the robot of a RealtimeLoop,
    stepped once per tick."""

    def __new__(
        cls,
        start: ArrayLike | None = None,
        *,
        beam: bool | None = None,
        robot: Literal["point", "lwr"] = "point",
        gravity: ArrayLike | None = None,
    ) -> Self:
        """The rapier scene in process as the robot of a :class:`RealtimeLoop`: N point masses
        (``robot="point"``, N = 1 to 8, one per row of ``start``) or two 7-DoF arms (``"lwr"``)
        under the impedance law (eq 11), the two carrying the beam or free, stepped once per tick
        with ``dt = 1 / rate``. One end-effector is the robot of a single DMP; N that of a team of N.

        Parameters
        ----------
        start : array_like, shape (N, 3), optional
            End-effector positions (m), 1 <= N <= 8; default (-0.25, 0, 0) and (0.25, 0, 0). With a
            beam, its length is their distance.
        beam : bool or None
            Whether two grips carry the beam; default (None): the beam for N = 2, free otherwise.
            True with N other than 2 is refused.
        robot : {"point", "lwr"}
            The model (arms: N = 2).
        gravity : array_like, shape (3,), optional
            Gravity (m/s^2); default none.

        Raises
        ------
        InvalidArgumentError
            For a bad shape or value, naming the argument."""
    @property
    def end_effectors(self) -> int:
        """Number of end-effectors N."""

@final
class UdpRobot:
    """A robot in another process over UDP (e.g. a SimRobot); a run connects first."""

    def __new__(cls, port: int, *, host: str = "127.0.0.1", connect_timeout: float = 1.0) -> Self:
        """A robot in another process over UDP (the :mod:`coopdmp` packet format, e.g. a
        :class:`SimRobot` or ``coopdmp sim-robot``). A loop connects at the start of each run.

        Parameters
        ----------
        port : int
            The robot's UDP port.
        host : str
            The robot's host; default loopback.
        connect_timeout : float
            How long a run waits for the robot's first state (s), > 0. Its first state also gives
            the robot's end-effector count, which the loop's planner must match.

        Raises
        ------
        InvalidArgumentError
            For a host that does not resolve or a non-positive ``connect_timeout``."""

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
        """Every field keyed by name (the per-tick arrays, ``summary`` and ``realtime``; the same
        objects, not copies).

        Returns
        -------
        dict
            ``t``, ``x``, ``xd``, ``fresh``, ``holding``, ``robot_holding``, ``round_trip_us``,
            ``lateness_us``, ``period_error_us``, ``compute_us``, ``summary``, ``realtime``."""
    @staticmethod
    def _from_dict(d: dict[str, object]) -> LoopResult:
        """A result from :meth:`to_dict`'s dict (copies); what ``pickle`` and ``copy`` use."""

@final
class RealtimeLoop:
    """A cooperative team or a single DMP against a robot at a fixed rate, in a Rust thread
    without the GIL."""

    def __new__(
        cls,
        team: CooperativeTeam | DiscreteDMP | PeriodicDMP,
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
    ) -> Self:
        """A cooperative team, or a single DMP, against a robot at a fixed rate, in a Rust thread with
        the GIL released.

        Each tick reads the robot's state, sends the planner's desired state for now and advances
        the planner by one period with the measured positions: a team's coupling (eqs 15-17;
        ``coupling="planned"`` couples the desired positions instead), a single DMP's tracking
        feedback and phase slowing (eqs 13-14, active with nonzero ``alpha_err`` / ``gamma_err``;
        ``coupling="planned"`` runs it open loop). No Python code runs inside the loop.

        Parameters
        ----------
        team : CooperativeTeam, DiscreteDMP or PeriodicDMP
            The planner, advanced in place by a run: a team with one agent per end-effector of the
            robot, or one DMP for a robot with one end-effector; 1-3 dims (the first world axes).
        robot : SceneRobot or UdpRobot
            The robot.
        rate : float
            Loop rate (Hz), 1 to 1e6. Typical: 1000.
        clocked_by : {"host", "robot"}
            ``"host"``: absolute deadlines on the monotonic clock; ``"robot"``: a tick per state packet
            (a UDP robot; waits at most one period for each).
        sleep : {"sleep_spin", "sleep", "spin"}
            How to wait for a deadline; ``sleep_spin`` spins the last ``spin_us`` microseconds.
        spin_us : float
            Spin window (us), >= 0 and at most one period. Typical: 100.
        catch_up : {"skip", "burst", "restart"}
            After an overrun: skip passed slots, run them back to back, or restart the grid.
        watchdog : int
            Ticks without a new state before the loop holds the last measured position (>= 1).
        coupling : {"measured", "planned"}
            Where the team's coupling (a DMP's feedback) comes from.
        priority, cpu, lock_memory
            Best effort ``SCHED_FIFO`` priority (1-99), CPU pinning and ``mlockall``; a refusal is
            warned about (``RuntimeWarning``) and the loop runs anyway.

        Raises
        ------
        InvalidArgumentError
            For a bad argument, naming it."""
    def run(self, duration: float) -> LoopResult:
        """Runs for ``duration`` seconds (``round(duration * rate)`` ticks) and returns a
        :class:`LoopResult`. The planner (team or DMP) is advanced in place.

        Parameters
        ----------
        duration : float
            Run time (s), > 0; ``round(duration * rate)`` ticks, at most 1e8.

        Returns
        -------
        LoopResult
            The per-tick records and timing statistics.

        Raises
        ------
        InvalidArgumentError
            For a bad duration, a planner with another agent count than the robot's
            end-effectors, or a UDP robot that sends no state within its ``connect_timeout``.
        DivergenceError
            If the team or the scene diverged."""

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
        beam: bool | None = None,
        robot: Literal["point", "lwr"] = "point",
        gravity: ArrayLike | None = None,
        sleep: Literal["sleep_spin", "sleep", "spin"] = "sleep_spin",
        spin_us: float = 100.0,
        priority: int | None = None,
        cpu: int | None = None,
        lock_memory: bool = False,
    ) -> Self:
        """The simulated robot of the UDP link: the rapier scene at ``rate`` Hz in a Rust thread,
        sending a state packet every period to the controller that announced itself and applying
        the newest valid command; after ``watchdog`` periods without one it holds where the silence
        began.

        Parameters
        ----------
        port : int
            UDP port to listen on; 0 picks a free one (read :attr:`port`).
        host : str
            Address to listen on; default loopback.
        rate : float
            Robot rate (Hz). Typical: 1000.
        watchdog : int
            Periods without a valid command before holding (>= 1).
        max_command_age : int
            Commands answering a state older than this many periods are stale (1-255).
        duration : float
            The longest the robot runs (s): its timing arrays are preallocated for it.
        start, beam, robot, gravity
            The scene, as for :class:`SceneRobot`.
        sleep, spin_us, priority, cpu, lock_memory
            As for :class:`RealtimeLoop`, for the robot's thread."""
    @property
    def port(self) -> int:
        """The UDP port the robot listens on."""
    @property
    def running(self) -> bool:
        """Whether the robot still runs (it ends after ``duration`` or :meth:`stop`)."""
    def stop(self) -> dict[str, object]:
        """Stops the robot (if still running) and returns its report.

        Returns
        -------
        dict
            ``summary`` (its own loop's timing, as :attr:`LoopResult.summary`), ``round_trip_us``
            (distribution of the command round trips it measured, us), ``round_trip_samples_us``
            (array, us), the command counters ``commands_accepted``, ``commands_malformed``
            (including commands for another end-effector count), ``commands_out_of_order``,
            ``commands_stale``, ``commands_io_errors``, ``commands_applied``, the watchdog's
            ``watchdog_trips`` and ``held_periods``, and ``realtime`` (what the operating system
            granted).

        Raises
        ------
        InvalidArgumentError
            When called a second time."""

def pack_state(
    agent: int,
    flags: int,
    run: int,
    seq: int,
    t_send_ns: int,
    t_agent: float,
    position: npt.ArrayLike,
    velocity: npt.ArrayLike,
) -> bytes:
    """One state message's bytes (the layout of :mod:`coopdmp.distributed.wire`).

    Parameters
    ----------
    agent : int
        Sender id (u16).
    flags : int
        Bitwise OR of HELD 1, FINISHED 2, WAITING 4, READY 8, STOPPED 16 (u8).
    run : int
        The run tag (u64).
    seq : int
        Steps taken so far (u64).
    t_send_ns : int
        Send time, ns since the Unix epoch (i64).
    t_agent : float
        The sender's DMP time (s).
    position, velocity : array_like, shape (n,)
        m and m/s; any values (the receiver's guard judges them).

    Returns
    -------
    bytes
        ``40 + 16 n`` bytes.

    Raises
    ------
    InvalidArgumentError
        For position and velocity of different lengths or not 1-D.
    OverflowError
        For an integer field out of its range."""
def unpack_state(buf: bytes) -> tuple[int, int, int, int, int, float, F64, F64]:
    """Decodes one state message.

    Parameters
    ----------
    buf : bytes
        The message.

    Returns
    -------
    tuple
        ``(agent, flags, run, seq, t_send_ns, t_agent, position, velocity)``, the last two
        float64 arrays of shape (n,).

    Raises
    ------
    InvalidArgumentError
        A ValueError: not a version-2 state message (its size, magic or version)."""

@final
class StateGuard:
    """The checks a received state message must pass, for the neighbours of one agent."""

    def __new__(
        cls,
        neighbours: Sequence[int],
        n_dims: int,
        run_tag: int,
        dt: float,
        staleness_limit: float,
        clock_tolerance: float,
        workspace_bound: float,
        velocity_bound: float,
    ) -> Self:
        """The checks a received state message must pass (:mod:`coopdmp.distributed.guard` documents
        them and their reasons), for the neighbours of one agent.

        Parameters
        ----------
        neighbours : list of int
            The neighbours' ids, in slot order.
        n_dims : int
            The team's DoFs (1 to 3).
        run_tag : int
            This run's tag.
        dt : float
            Control period (s).
        staleness_limit, clock_tolerance : float
            s, as in the team file.
        workspace_bound, velocity_bound : float
            m and m/s, as in the team file.

        Raises
        ------
        InvalidArgumentError
            For a setting out of range, naming it."""
    def check(
        self, slot: int, buf: bytes, now_ns: int
    ) -> tuple[int, int, int, int, int, float, F64, F64] | str:
        """Decodes and checks one message that came on neighbour ``slot``'s key at ``now_ns``; an
        accepted one becomes the slot's reference for the sequence and time checks.

        Parameters
        ----------
        slot : int
            The neighbour slot whose key it came on.
        buf : bytes
            The message.
        now_ns : int
            Local wall clock (``time.time_ns()``).

        Returns
        -------
        tuple or str
            The decoded message as :func:`unpack_state` gives it if accepted, else the reason
            it was dropped."""

@final
class AgentLoop:
    """One agent of a distributed team, its whole run in a Rust thread: no Python inside a tick."""

    def __new__(
        cls,
        agent: LocalAgent,
        *,
        rate: float,
        steps: int,
        run_tag: int,
        staleness_limit: float = 0.05,
        abort_after: float = 1.0,
        start_timeout: float = 10.0,
        start_at: float | None = None,
        goal_tolerance: float | None = None,
        clock_tolerance: float = 0.01,
        workspace_bound: float = 10.0,
        velocity_bound: float = 10.0,
        delay: float = 0.0,
        drop: float = 0.0,
        seed: int = 0,
        sleep: Literal["sleep_spin", "sleep", "spin"] = "sleep_spin",
        spin_us: float = 100.0,
        priority: int | None = None,
        cpu: int | None = None,
        lock_memory: bool = False,
    ) -> Self:
        """One agent of a distributed team, its whole run in a Rust thread (``coopdmp agent``'s loop;
        :mod:`coopdmp.distributed.runner` drives it over Zenoh).

        :meth:`start` starts the thread: it waits for the neighbours (publishing WAITING and READY),
        ticks at ``rate`` on absolute deadlines (hold on stale neighbours, resume, abort, the step of
        the :class:`LocalAgent`, the record, the outgoing state), then publishes FINISHED or STOPPED.
        No Python code runs in that thread and no tick waits for another thread or the GIL: the
        received messages (:meth:`receive`), the outgoing ones (:meth:`pump`) and the events
        (:meth:`drain_events`) pass through buffers the tick only tries to lock.

        Parameters
        ----------
        agent : LocalAgent
            The agent (copied); its neighbours, in its edge order, are the message slots.
        rate : float
            Control rate (Hz).
        steps : int
            Steps of the movement.
        run_tag : int
            This run's tag (``TeamConfig.run_tag``).
        staleness_limit : float
            s; a neighbour's state older than this makes the agent hold (at least one period).
        abort_after : float
            s held without a break before the run aborts.
        start_timeout : float
            s to wait for every neighbour before giving up.
        start_at : float, optional
            Unix time (s) not to start before.
        goal_tolerance : float, optional
            m; a discrete agent farther than this from its goal at the end is "incomplete" (None:
            no check, periodic agents).
        clock_tolerance, workspace_bound, velocity_bound : float
            The guard's settings (s, m, m/s).
        delay, drop, seed
            Faults injected on the receiving side (s, probability in [0, 1), int).
        sleep : {"sleep_spin", "sleep", "spin"}
            How a tick waits for its deadline; ``sleep_spin`` spins the last ``spin_us``.
        spin_us : float
            Spin window (us). Typical: 100.
        priority, cpu, lock_memory
            Best effort ``SCHED_FIFO`` priority (1-99), CPU pinning and ``mlockall`` of the loop's
            thread (see :attr:`realtime` after the run).

        Raises
        ------
        InvalidArgumentError
            For a setting out of range, naming it."""
    def start(self) -> None:
        """Starts the run in a thread of its own (the real-time settings apply to that thread).

        Raises
        ------
        InvalidArgumentError
            If the loop was started before."""
    def receive(self, slot: int, payload: bytes, arrival_ns: int) -> None:
        """Hands one received message to the loop (from a Zenoh subscriber's callback): checked by
        the guard, counted, kept if it is the neighbour's newest. Never raises for the
        message's content.

        Parameters
        ----------
        slot : int
            The neighbour slot whose key it came on (the order of :attr:`neighbours`).
        payload : bytes
            The message.
        arrival_ns : int
            When it arrived (``time.time_ns()``)."""
    def intake_failed(self, slot: int, detail: str, now_ns: int) -> None:
        """Counts a message whose intake failed before the checks (reason ``"error"``: a bug in
        the callback, never fatal).

        Parameters
        ----------
        slot : int
            The neighbour slot.
        detail : str
            What failed.
        now_ns : int
            ``time.time_ns()``."""
    def pump(self, put: Callable[[bytes], object]) -> int:
        """Publishes the loop's outgoing messages until the run has ended: waits (GIL released)
        for each and calls ``put`` with its bytes. Run it in a thread of its own. An exception
        of ``put`` is counted (:meth:`counts`) and the next message still goes.

        Parameters
        ----------
        put : callable
            Called with each message (``bytes``), e.g. a Zenoh publisher's ``put``.

        Returns
        -------
        int
            Messages ``put`` took without raising."""
    def stop(self) -> None:
        """Asks the run to end at its next tick (or while waiting) as ``"stopped"``; thread- and
        signal-safe."""
    def wait(self, timeout: float) -> bool:
        """Waits (GIL released) up to ``timeout`` s for the run to end.

        Parameters
        ----------
        timeout : float
            s, >= 0.

        Returns
        -------
        bool
            Whether it has ended."""
    def join(self) -> str:
        """Waits (GIL released) for the run's thread and returns how the run ended.

        Returns
        -------
        str
            ``"complete"``, ``"held"``, ``"aborted"``, ``"incomplete"``, ``"stopped"``,
            ``"error"`` (:attr:`error` holds it) or ``"start_timeout"`` (:attr:`missing` names
            the silent neighbours).

        Raises
        ------
        InvalidArgumentError
            If the loop was never started."""
    @property
    def error(self) -> BaseException | None:
        """The error that ended the run (outcome ``"error"``), or None."""
    @property
    def missing(self) -> list[int]:
        """The neighbours not heard from (outcome ``"start_timeout"``), else empty."""
    def drain_events(self) -> list[dict[str, object]]:
        """Takes the events queued so far, oldest first.

        Returns
        -------
        list of dict
            Each ``{"event", "agent", "t", "wall", ...}`` with the event's own fields, as
            :mod:`coopdmp.distributed.runner` documents them."""
    def record(self) -> dict[str, npt.NDArray[np.float64] | npt.NDArray[np.int64] | npt.NDArray[np.bool_]]:
        """The record so far (rows the loop has published; readable while it runs).

        Returns
        -------
        dict
            ``t``, ``wall``, ``lateness``, ``busy`` (T,); ``x``, ``v``, ``a``, ``phase``,
            ``coupling`` (T, n); ``held`` (T,) bool; ``ages`` (T, deg); ``seq`` (T, deg) int64;
            ``rx_neighbour``, ``rx_seq`` (int64), ``rx_latency`` (s), one per accepted message."""
    def counts(self) -> dict[str, object]:
        """What came in and went out so far.

        Returns
        -------
        dict
            ``received`` and ``dropped`` (lists per neighbour), ``rejected`` (dict reason ->
            count), the outbox's ``written``, ``taken``, ``overwritten`` and ``busy`` (ticks
            whose message met the publisher copying), ``contended`` (ticks that met a
            receiving thread in the inbox and used the previous tick's states), and
            ``publish_failed`` with ``publish_error`` (the first one's message, or None)."""
    def timing(self) -> dict[str, object]:
        """The tick timing statistics of the run (as :attr:`LoopResult.summary`).

        Returns
        -------
        dict
            ``ticks``, ``lateness_us``, ``period_error_us``, ``compute_us`` (each with ``min``,
            ``mean``, ``std``, ``p50``, ``p99``, ``p999``, ``max``), ``missed``, ...

        Raises
        ------
        InvalidArgumentError
            Before :meth:`join`."""
    @property
    def realtime(self) -> dict[str, str]:
        """What the operating system granted the loop's thread per real-time setting (after
        :meth:`join`)."""
    @property
    def agent(self) -> LocalAgent:
        """A copy of the agent: as given before the run, as the run left it after :meth:`join`.

        Raises
        ------
        InvalidArgumentError
            While the run goes on."""
    @property
    def ticks(self) -> int:
        """Ticks run so far (read at any time, from any thread)."""
    @property
    def time(self) -> float:
        """The agent's DMP time after its last step (s)."""
    @property
    def start_wall(self) -> float:
        """Wall clock of the start (s since the Unix epoch); NaN before it."""
    @property
    def id(self) -> int:
        """This agent's id."""
    @property
    def neighbours(self) -> list[int]:
        """The neighbours, in slot order."""

@final
class _CallFloor:
    """Benchmark-only (``benches/python_step.py``): methods that do no work, with the arguments
    of ``step_into`` and the outputs of ``step``, to measure the cost of a call from Python."""
    def __new__(cls) -> Self: ...
    def noop(self, out: object, dt: float = 0.001, measured: object | None = None) -> None:
        """Takes ``step_into``'s arguments and does nothing."""
    def write(self, out: F64, dt: float = 0.001, measured: object | None = None) -> None:
        """Checks ``out`` as a team's ``step_into`` does (shape (3, 2, 3)) and writes zeros."""
    def three_arrays(self, rows: int = 2, cols: int = 3) -> tuple[F64, F64, F64]:
        """Three new (rows, cols) float64 arrays, as ``step`` returns."""
