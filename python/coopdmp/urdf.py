"""Arms from URDF files: what coopdmp reads from one, to check it before a scene uses it.

A scene takes a URDF arm directly (``BeamScene(robot="my_arm.urdf")``); :func:`read_urdf` returns
the same reading as plain Python values, and :func:`describe` (``coopdmp arm FILE``) prints it as
a table: each revolute joint with its axis and limits, the mass each joint moves (bodies bolted
on by fixed joints included) and the tool frame the grip sits on.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Optional, Union

from coopdmp import _core


def read_urdf(path: Union[str, "os.PathLike[str]"], tip: Optional[str] = None) -> dict[str, Any]:
    """The serial arm coopdmp reads from the URDF file ``path`` (the Rust reader, as the scene).

    Parameters
    ----------
    path : str or os.PathLike
        The URDF file.
    tip : str, optional
        The tool link the grip sits on; default None, the leaf link behind the most revolute
        joints.

    Returns
    -------
    dict
        ``name``; ``joints`` (``name``, ``origin`` [x, y, z, qw, qx, qy, qz] in the previous
        link's frame, ``axis``, ``lower`` and ``upper`` in rad); ``links`` (``name``, ``mass`` kg,
        ``com`` m, ``inertia`` 3 x 3 kg m² row by row); ``tool`` [x, y, z, qw, qx, qy, qz] in the
        last link's frame.

    Raises
    ------
    InvalidArgumentError
        For a file that cannot be read or parsed, or what coopdmp does not model (closed chains,
        mimic joints, joints other than revolute and fixed, missing limits or inertials), naming
        the element.
    """
    return json.loads(_core.read_urdf(path, tip))


def describe(model: dict[str, Any]) -> str:
    """A table of the arm :func:`read_urdf` returned: joints, axes, limits (deg), moved masses.

    Parameters
    ----------
    model : dict
        What :func:`read_urdf` returned.

    Returns
    -------
    str
        The table, one line per joint, then the total mass and the tool frame.
    """
    lines = [f"{model['name']}: {len(model['joints'])} revolute joints"]
    lines.append(f"{'joint':<16} {'axis':<20} {'limits (deg)':<18} {'link':<16} {'mass (kg)':>9}")
    for joint, link in zip(model["joints"], model["links"]):
        axis = " ".join(f"{a:+.3f}" for a in joint["axis"])
        limits = f"{math.degrees(joint['lower']):.1f} .. {math.degrees(joint['upper']):.1f}"
        lines.append(f"{joint['name']:<16} {axis:<20} {limits:<18} {link['name']:<16} {link['mass']:>9.3f}")
    total = sum(link["mass"] for link in model["links"])
    x, y, z, w, i, j, k = model["tool"]
    lines.append(f"moving mass {total:.3f} kg; tool at ({x:.4f}, {y:.4f}, {z:.4f}) m, "
                 f"turned by the quaternion ({w:.4f}, {i:.4f}, {j:.4f}, {k:.4f}) in the last link")
    return "\n".join(lines)
