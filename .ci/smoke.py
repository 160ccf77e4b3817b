"""Smoke test of an installed coopdmp (a wheel or an sdist build), run from outside the source tree.

Checks that the package imports from site-packages (not from the checkout), that the native core
learns and rolls out a DMP and a cooperative team, that a bad argument is a coopdmp error, that the
shipped URDF arms are installed and load, and that the console script answers. Exits non-zero with a message on the first failure.
"""

import pathlib
import subprocess
import sys

import numpy as np

import coopdmp

here = pathlib.Path(coopdmp.__file__).resolve()
assert "site-packages" in here.parts, f"coopdmp imported from {here}, not from the installed package"

t = np.linspace(0.0, 1.0, 501)
y = np.stack([0.3 * t**2, np.sin(t)], axis=1)
dmp = coopdmp.DiscreteDMP(2, 30)
dmp.fit(t, y)
roll = dmp.rollout(dt=0.002)
assert np.all(np.isfinite(roll.x)) and np.allclose(roll.x[-1], y[-1], atol=0.05), roll.x[-1]

other = coopdmp.DiscreteDMP(2, 30)
other.fit(t, y + [1.0, 0.0])
formation = coopdmp.Formation.from_positions([y[-1], y[-1] + [1.0, 0.0]])
team = coopdmp.CooperativeTeam([dmp, other], formation)
team_roll = team.rollout(dt=0.002, duration=1.0)
assert np.all(np.isfinite(team_roll.x)), "team rollout not finite"

try:
    coopdmp.DiscreteDMP(2, 30).fit(t, np.full_like(y, np.nan))
except coopdmp.CoopDmpError as err:
    assert "y" in str(err), err
else:
    raise AssertionError("a NaN demonstration was accepted")

# The shipped arm files are in the package, and the LWR-like arm's file loads to the built-in arm.
for urdf in (coopdmp.LWR_URDF, coopdmp.SIX_URDF):
    assert urdf.is_file(), f"{urdf} is not in the installed package"
scene = coopdmp.BeamScene(robot=coopdmp.LWR_URDF)
assert scene.records.joint_limits.shape == (7, 2), scene.records.joint_limits
scene.step(scene.positions)
assert scene.records.joint_angles.shape == (1, 2, 7), scene.records.joint_angles.shape

# The console script of the environment that runs this file (activated or not).
script = pathlib.Path(sys.executable).parent / "coopdmp"
version = subprocess.run([str(script), "--version"], capture_output=True, text=True, check=True)
assert version.stdout.strip() == f"coopdmp {coopdmp.__version__}", version.stdout
print(f"smoke test passed: coopdmp {coopdmp.__version__} from {here.parent}")
