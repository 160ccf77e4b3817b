"""The paper's experiments (Section IV and Fig. 2), and beyond it plate3 (three carriers, issue
18) and rigid (a rigid carry in 6-D, issue 17), one module each, importable and re-runnable:

>>> from coopdmp.experiments import fig4_push
>>> result = fig4_push.run(push_force=[0.0, 15.0])   # doctest: +SKIP
>>> result.metrics["on"]["max_error_during_push_m"], result.passed   # doctest: +SKIP

Each module has ``NAME``, ``TITLE``, ``DEFAULTS`` (every parameter, documented in the module's
docstring) and ``run(progress=False, **overrides) -> ExperimentResult``; :mod:`coopdmp.plot`
draws a result. ``coopdmp reproduce`` runs them all from the command line. A physics experiment (one with a
``robot`` parameter) names the robot models it runs with in ``ROBOTS`` (today every one runs with
both); one that left some out would say why in ``ROBOT_NOTE``, and ``coopdmp reproduce --robot``
would skip it for those.
"""

from coopdmp.experiments import (
    fig2_equilibria,
    fig4_push,
    fig5_sync,
    fig6_forces,
    plate3_forces,
    rigid_carry,
)
from coopdmp.experiments.common import Check, ExperimentResult, load_config

#: The experiments by short name, in the order ``coopdmp reproduce`` runs them.
EXPERIMENTS = {
    "fig2": fig2_equilibria,
    "fig4": fig4_push,
    "fig5": fig5_sync,
    "fig6": fig6_forces,
    "plate3": plate3_forces,
    "rigid": rigid_carry,
}

__all__ = [
    "EXPERIMENTS",
    "Check",
    "ExperimentResult",
    "fig2_equilibria",
    "fig4_push",
    "fig5_sync",
    "fig6_forces",
    "load_config",
    "plate3_forces",
    "rigid_carry",
]
