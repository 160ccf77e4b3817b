"""coopdmp: cooperative Dynamic Movement Primitives with a Rust core.

Several robots carry an object or move in sync while their DMPs are coupled by a
formation-control term (Umlauft, Sieber, Hirche, ICRA 2014). Every number is computed in the
Rust extension ``coopdmp._core``; this package adds conversion, plotting and the command line.

Conventions
-----------
- Positions in m, time in s, arrays are float64 of shape (T, n_dims) for trajectories.
- ``tau`` is a time constant in seconds (``tau z' = ...``). The ``paper`` presets read Table I's
  "tau = 20 1/s" as the rate 1/tau, i.e. tau = 0.05 s.
- Orientations are unit quaternions ``[w, x, y, z]`` (scalar first) everywhere;
  :func:`quat_from_scipy` / :func:`quat_to_scipy` reorder from and to scipy's ``[x, y, z, w]``.
- The default discrete formulation is the paper's eq (3); 'ijspeert2013' and 'pastor2009' are
  available by name.
"""

from coopdmp._core import (
    AgentLoop,
    BeamScene,
    ConfigError,
    CooperativeTeam,
    CoopDmpError,
    CoopDmpWarning,
    DiscreteDMP,
    DivergenceError,
    Formation,
    FormationWarning,
    InvalidArgumentError,
    Lwpr,
    LocalAgent,
    LoopResult,
    MAX_DOCUMENT_BYTES,
    MAX_RECORD_VALUES,
    MAX_STATE,
    MAX_THREADS,
    NORM_TOLERANCE,
    GAIN_RANGE,
    MASS_RANGE,
    TIME_CONSTANT_RANGE,
    NotFittedError,
    PeriodicDMP,
    PeriodicQuaternionDMP,
    PoseDMP,
    PoseTeam,
    QuaternionDMP,
    PointGrasp,
    RealtimeLoop,
    RigidGrasp,
    RigidityError,
    Rollout,
    SceneRecords,
    SceneRobot,
    SimRobot,
    TeamRollout,
    Timeline,
    UdpRobot,
    __version__,
    arm_bases_beside,
    equilibria,
    equilibrium_search,
    from_json,
    henneberg_edges,
    matrix_from_quat,
    quat_from_matrix,
    rollout_many,
    run_experiment,
    to_json,
)
import pathlib as _pathlib

from coopdmp._extras import MissingExtraError
from coopdmp.io import load, save
from coopdmp.model_size import KernelSelection, select_n_basis
from coopdmp.orientation import quat_from_scipy, quat_to_scipy
from coopdmp.urdf import read_urdf

#: The built-in LWR 4+-like arm as a URDF file (``robot=LWR_URDF`` is ``robot="lwr"``, bit for bit).
LWR_URDF = _pathlib.Path(__file__).parent / "data" / "lwr.urdf"
#: A 6-DoF example arm in URDF (turned joint frames, a camera, a tool frame); it needs rotor
#: inertia (``arm_armature``), e.g. (0.05, 0.05, 0.05, 0.01, 0.01, 0.01) kg m^2.
SIX_URDF = _pathlib.Path(__file__).parent / "data" / "six.urdf"

__all__ = [
    "LWR_URDF",
    "SIX_URDF",
    "AgentLoop",
    "BeamScene",
    "ConfigError",
    "CooperativeTeam",
    "CoopDmpError",
    "CoopDmpWarning",
    "DiscreteDMP",
    "DivergenceError",
    "Formation",
    "FormationWarning",
    "InvalidArgumentError",
    "KernelSelection",
    "Lwpr",
    "LocalAgent",
    "LoopResult",
    "MAX_DOCUMENT_BYTES",
    "MAX_RECORD_VALUES",
    "MissingExtraError",
    "MAX_STATE",
    "MAX_THREADS",
    "NORM_TOLERANCE",
    "GAIN_RANGE",
    "MASS_RANGE",
    "TIME_CONSTANT_RANGE",
    "NotFittedError",
    "PeriodicDMP",
    "PeriodicQuaternionDMP",
    "PoseDMP",
    "PoseTeam",
    "QuaternionDMP",
    "PointGrasp",
    "RealtimeLoop",
    "RigidGrasp",
    "RigidityError",
    "Rollout",
    "SceneRecords",
    "SceneRobot",
    "SimRobot",
    "TeamRollout",
    "Timeline",
    "UdpRobot",
    "__version__",
    "arm_bases_beside",
    "read_urdf",
    "equilibria",
    "equilibrium_search",
    "from_json",
    "henneberg_edges",
    "load",
    "matrix_from_quat",
    "quat_from_matrix",
    "quat_from_scipy",
    "quat_to_scipy",
    "rollout_many",
    "run_experiment",
    "save",
    "select_n_basis",
    "to_json",
]
