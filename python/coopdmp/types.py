"""Names for the types coopdmp's functions take and return, for annotating your own code.

The classes are in :mod:`coopdmp`; this module holds the rest of the vocabulary: the literal
option names, the dicts that calls return (:class:`FitReport`, :class:`EquilibriumDict`, ...)
and what a call accepts where an array is expected. They exist at runtime (``TypedDict`` classes
and aliases), so ``from coopdmp.types import FitReport`` works in annotations and in code alike.
"""

import os
from typing import Any, Dict, Literal, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__all__ = [
    "ArrayLike",
    "BeamArg",
    "PlateArg",
    "Demos",
    "EquilibriumDict",
    "EquilibriumSearchDict",
    "F64",
    "FitReport",
    "Formulation",
    "Gain",
    "LwprFields",
    "LwprParams",
    "OrientationEquilibriumDict",
    "PairInternalDict",
    "PeriodicRegression",
    "PointSplitDict",
    "PhaseMode",
    "Regression",
    "RigidityPolicy",
    "SceneKeywords",
    "Scheme",
]

#: Anything numpy turns into a float64 array: arrays, nested lists, scalars.
ArrayLike = npt.ArrayLike
#: A float64 array (what every coopdmp array output is).
F64 = npt.NDArray[np.float64]
#: The discrete forcing formulation: the paper's eq (3) (``'paper'``), Ijspeert et al. 2013
#: (``'ijspeert2013'``, with the ``(g - x0)`` amplitude factor) or Pastor et al. 2009
#: (``'pastor2009'``).
Formulation = Literal["paper", "ijspeert2013", "pastor2009"]
#: One phase per DoF (``'per_dof'``, the paper's eq 17) or one shared by a DMP's DoFs
#: (``'shared'``, the slowing combined over them).
PhaseMode = Literal["per_dof", "shared"]
#: Fixed-step integration: semi-implicit Euler or classical Runge-Kutta 4.
Scheme = Literal["euler", "rk4"]
#: How a discrete DMP learns its forcing term.
Regression = Literal["ridge", "lwr", "lwpr"]
#: How a periodic DMP learns its forcing term.
PeriodicRegression = Literal["ridge", "lwr"]
#: What :meth:`coopdmp.Formation.from_positions` does with a graph that is not rigid.
RigidityPolicy = Literal["refuse", "warn", "ignore"]
#: One demonstration (an array) or several (a sequence of arrays).
Demos = Union[ArrayLike, Sequence[ArrayLike]]
#: The beam of a scene: ``True`` (default, a 1 kg beam spanning the start grips), ``False`` or
#: ``None`` (no beam), or a dict of its properties.
BeamArg = Union[None, bool, Dict[str, float]]
#: The ``plate`` keyword: None/False (no plate), True (a 2 kg triangle of 0.5 m sides) or a dict
#: of ``sides`` (int), ``side``, ``thickness``, ``mass`` (floats), ``vertices`` (V, 2), ``grips``
#: (N, 2), ``inertia`` (3, 3) (array_like).
PlateArg = Union[None, bool, Dict[str, Any]]
#: A gain given once for every axis (a float) or per axis (an array).
Gain = Union[float, ArrayLike]


class LwprParams(TypedDict, total=False):
    """LWPR meta-parameters (Vijayakumar, D'Souza, Schaal 2005), any subset.

    Keys: ``w_gen`` (activation below which a new receptive field is made, default 0.1),
    ``w_prune`` (activation above which overlapping fields are pruned, 1.0 = never),
    ``penalty`` (smoothness penalty on the distance metric, 1e-6), ``init_lambda``,
    ``final_lambda``, ``tau_lambda`` (forgetting factor: starts at 0.999, tends to 0.99999 at
    rate 0.99), ``init_d`` (initial distance metric of a new field, 1/unit^2 of the input),
    ``init_alpha`` (initial learning rate of the metric), ``norm_in`` (input normalisation),
    ``meta`` (meta learning of the rates, off).
    """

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
    """The receptive fields of an :class:`coopdmp.Lwpr` model, one entry per field (shape (K,)).

    ``centre`` (input units), ``d`` (distance metric, 1/input unit^2), ``slope`` and ``offset``
    of the local line (output per input unit, output units), ``sum_w`` (accumulated activation)
    and ``n_data`` (effective number of samples seen).
    """

    centre: F64
    d: F64
    slope: F64
    offset: F64
    sum_w: F64
    n_data: F64


class FitReport(TypedDict):
    """What a fit found (returned by ``fit`` and ``end_stream``).

    n_samples : int
        Samples used, over all demonstrations.
    forcing_rms : ndarray, shape (n_dims,)
        Per DoF, the RMS over the samples of the target forcing (eq 1 solved for f, from the
        demonstration) minus the fitted forcing, in the forcing's units (m/s^2 times tau^2).
        For a stream, the online error of each sample before it was learned.
    spread : ndarray, shape (n_dims,)
        Per DoF, the RMS over time of the standard deviation across the time-normalised
        demonstrations (m); 0 for one demonstration.
    replay_error : ndarray, shape (n_demos,)
        Per demonstration, the RMS position error of an open-loop replay from the
        demonstration's own start to its own goal, divided by its largest per-axis range
        (dimensionless: 0.01 is 1 % of the range). Above 0.05 ``fit`` warns (UserWarning).
        Empty for streams and periodic DMPs.
    """

    n_samples: int
    forcing_rms: F64
    spread: F64
    replay_error: F64


class EquilibriumDict(TypedDict):
    """One equilibrium of eq (20) found by :func:`coopdmp.equilibria`.

    ``position`` (N, n) m; ``residual`` (m, the largest of eq 20's residuals); ``iterations``
    (Newton steps); ``is_desired`` (every edge at its distance); ``at_goal`` (every agent at its
    goal); ``formation_error`` (largest relative distance error); ``eigenvalues`` of the
    linearised team at it; ``stability`` read from them.
    """

    position: F64
    residual: float
    iterations: int
    is_desired: bool
    at_goal: bool
    formation_error: float
    eigenvalues: npt.NDArray[np.complex128]
    stability: Literal["stable", "marginal", "saddle", "unstable"]


class EquilibriumSearchDict(TypedDict):
    """What :func:`coopdmp.equilibrium_search` found and how complete it is.

    ``equilibria`` (desired first, then by increasing potential); ``method`` ('enumeration' for
    n = 1, exact; 'tensions' otherwise); ``exact``; ``starts`` tried; ``found_by_halves`` (by the
    even starts, the odd ones, both); ``estimated_total`` (Chapman estimate from the halves).
    """

    equilibria: list[EquilibriumDict]
    method: Literal["enumeration", "tensions"]
    exact: bool
    starts: int
    found_by_halves: tuple[int, int, int]
    estimated_total: float


class OrientationEquilibriumDict(TypedDict):
    """One orientation equilibrium of a pose team found by :meth:`coopdmp.PoseTeam.equilibria`
    (the rotational eq 20, ``docs/pose_coupling.md``).

    ``orientations`` (N, 4) w x y z; ``residual`` (rad); ``iterations`` (Newton steps);
    ``is_desired`` (every edge holds its relative orientation); ``at_goal``; ``relative_error``
    (the largest edge angle, rad); ``eigenvalues`` (1/s) of the linearised (eta, w) system;
    ``stability`` read from them.
    """

    orientations: F64
    residual: float
    iterations: int
    is_desired: bool
    at_goal: bool
    relative_error: float
    eigenvalues: npt.NDArray[np.complex128]
    stability: Literal["stable", "marginal", "saddle", "unstable"]


class PairInternalDict(TypedDict):
    """The internal wrench of two rigid grips in its modes (:meth:`coopdmp.RigidGrasp.pair_internal`).

    ``axial_force`` N (> 0 = tension); ``twist`` N m about the axis from grip 0 to grip 1, on
    grip 0; ``bending`` (3,) N m and ``shear`` (3,) N on grip 0, perpendicular to the axis. Grip 1
    feels the opposite of each.
    """

    axial_force: float
    twist: float
    bending: F64
    shear: F64


class PointSplitDict(TypedDict):
    """The split of point-grip forces (:meth:`coopdmp.PointGrasp.split`).

    ``motion``, ``internal``, ``residual``: (N, 3) N; ``tensions``: (E,) N per edge of the grip
    graph, > 0 = the object pulls the edge's grips together.
    """

    motion: F64
    internal: F64
    tensions: F64
    residual: F64


class SceneKeywords(TypedDict, total=False):
    """The keyword-only arguments :class:`coopdmp.BeamScene` and :func:`coopdmp.run_experiment`
    share, each with its default when left out (``Optional`` rather than ``X | None`` so that
    this module imports on Python 3.9).

    beam : BeamArg
        Default True for two grips without a plate (a 1 kg beam spanning them), else None.
    plate : PlateArg
        Default None (no plate); a plate for N >= 3 grips.
    gravity : bool or array_like, shape (3,), optional
        Default None (off); True is (0, 0, -9.81) m/s^2.
    mass, damping, stiffness : float or array_like, optional
        Impedance of eq (11) per axis; None (default) is Table I's 10.0 kg, 120.0 N s/m,
        160.0 N/m.
    dt : float
        Physics step (s), default 0.001.
    solver_iterations : int, optional
        Default None (8 with point masses, 2 with arms).
    desired_distance : float, optional
        Default None (the beam length, or the start distance).
    end_effector_radius : float
        Default 0.05 (m).
    robot : {'point', 'lwr'} or str or os.PathLike
        Default None ('point'); 'lwr' the built-in arm; a path to a ``.urdf`` file any serial
        arm of revolute joints (its limits, inertias and tool frame from the file).
    arm_tip : str, optional
        With a URDF ``robot``: the tool link the grip sits on; default None (the leaf link
        behind the most revolute joints).
    arm_bases : array_like, shape (N, 3), optional
        Default None (outboard of the start grips).
    arm_posture : array_like, shape (J,), optional
        The arms' rest posture (rad), one angle per joint; default None ((0, 15, 0, 105, 0,
        -30, 0) degrees for 'lwr'; a URDF arm's zero posture moved inside its limits).
    arm_armature : array_like, shape (J,), optional
        Reflected rotor inertia per joint (kg m^2); default None (zeros). Light URDF wrists
        need it: an arm too light for the damping at ``dt`` is refused (``arm.armature``).
    grip : {'spherical', 'rigid'}
        Default 'spherical' (rotationally free, the paper's); 'rigid' welds the object to its
        carriers (point masses, or arms holding a beam).
    rotation : dict, optional
        The rigid carriers' rotational impedance, any of ``inertia`` (kg m^2), ``damping``
        (N m s/rad), ``stiffness`` (N m/rad); default None (0.1, 1.2, 1.6).
    """

    beam: BeamArg  # default True (a 1 kg beam spanning the start grips)
    plate: PlateArg  # default None (no plate)
    gravity: Optional[Union[bool, ArrayLike]]  # default None (off)
    mass: Optional[Gain]  # default None (10.0 kg, Table I); within MASS_RANGE (1e-6 to 1e6 kg)
    damping: Optional[Gain]  # default None (120.0 N s/m, Table I)
    stiffness: Optional[Gain]  # default None (160.0 N/m, Table I)
    dt: float  # default 0.001 (s)
    solver_iterations: Optional[int]  # default None (8 with point masses, 2 with arms)
    desired_distance: Optional[float]  # default None (the beam length or the start distance)
    end_effector_radius: float  # default 0.05 (m)
    robot: Optional[Union[Literal["point", "lwr"], str, "os.PathLike[str]"]]  # default None ("point")
    arm_tip: Optional[str]  # default None (the leaf behind the most revolute joints)
    arm_bases: Optional[ArrayLike]  # default None (outboard of the start grips)
    arm_posture: Optional[ArrayLike]  # default None ((0, 15, 0, 105, 0, -30, 0) deg for "lwr")
    arm_armature: Optional[ArrayLike]  # default None (no rotor inertia)
    grip: Literal["spherical", "rigid"]  # default "spherical"
    rotation: Optional[Dict[str, float]]  # default None (inertia 0.1, damping 1.2, stiffness 1.6)
