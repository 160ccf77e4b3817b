"""Orientations in coopdmp's quaternion order (w, x, y, z) and scipy's (x, y, z, w).

coopdmp writes a unit quaternion scalar first, ``[w, x, y, z]``, everywhere (as pytransform3d and
movement_primitives do); scipy's :class:`scipy.spatial.transform.Rotation` writes it scalar last.
These two functions reorder, so that nobody reorders by hand. The conversions from and to
rotation matrices (:func:`coopdmp.quat_from_matrix`, :func:`coopdmp.matrix_from_quat`) and the
checks of unit norm are in the Rust core; scipy is optional and imported only by
:func:`quat_to_scipy`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coopdmp._core import InvalidArgumentError, matrix_from_quat
from coopdmp.types import ArrayLike, F64

__all__ = ["quat_from_scipy", "quat_to_scipy"]


def quat_from_scipy(rotation: Any) -> F64:
    """The quaternions (w, x, y, z) of a scipy ``Rotation`` (one or a stack).

    Parameters
    ----------
    rotation : scipy.spatial.transform.Rotation
        Any object whose ``as_quat()`` returns scalar-last quaternions of shape (4,) or (T, 4).

    Returns
    -------
    ndarray, shape (4,) or (T, 4)
        The same rotations, scalar first, float64.

    Raises
    ------
    InvalidArgumentError
        ``rotation`` has no ``as_quat`` or it returned another shape, or a quaternion that is not
        unit (norm beyond ``NORM_TOLERANCE``).
    """
    as_quat = getattr(rotation, "as_quat", None)
    if not callable(as_quat):
        raise InvalidArgumentError(
            f"rotation: expected a scipy.spatial.transform.Rotation, got {type(rotation).__name__!r}"
        )
    xyzw = np.asarray(as_quat(), dtype=float)
    if xyzw.shape[-1:] != (4,) or xyzw.ndim not in (1, 2):
        raise InvalidArgumentError(
            f"rotation: expected as_quat() of shape (4,) or (T, 4), got shape {xyzw.shape}"
        )
    wxyz = np.ascontiguousarray(xyzw[..., [3, 0, 1, 2]])
    matrix_from_quat(wxyz)  # the core's unit-norm check, naming the bad row
    return wxyz


def quat_to_scipy(q: ArrayLike) -> Any:
    """A scipy ``Rotation`` of quaternions given as (w, x, y, z).

    Parameters
    ----------
    q : array_like, shape (4,) or (T, 4)
        Unit quaternions, scalar first (norm within ``NORM_TOLERANCE`` of 1).

    Returns
    -------
    scipy.spatial.transform.Rotation
        One rotation or a stack of T.

    Raises
    ------
    InvalidArgumentError
        A wrong shape, a non-finite entry or a quaternion that is not unit (named).
    ImportError
        scipy is not installed (``pip install scipy``); coopdmp itself does not need it.
    """
    matrix_from_quat(q)  # shape, finiteness and unit norm, checked by the core
    wxyz = np.asarray(q, dtype=float)
    try:
        from scipy.spatial.transform import Rotation
    except ImportError as err:
        raise ImportError(
            "coopdmp.quat_to_scipy needs scipy, which is not installed: pip install scipy",
            name="scipy",
        ) from err
    return Rotation.from_quat(np.ascontiguousarray(wxyz[..., [1, 2, 3, 0]]))
