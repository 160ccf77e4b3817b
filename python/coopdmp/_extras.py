"""Optional dependencies, imported only by the functions that need them.

The core (DMPs, teams, the scene, saving and loading) needs numpy alone. Figures need matplotlib
(the ``plot`` extra), the distributed agents need eclipse-zenoh and, for their certificates,
cryptography (the ``distributed`` extra). A
function that needs an extra imports it through :func:`require`, so a missing one is reported as
one :class:`MissingExtraError` that names the package and the ``pip install`` line, not as a bare
``ModuleNotFoundError`` from deep inside a call.
"""

from __future__ import annotations

import importlib
from types import ModuleType

#: extra name -> the PyPI distributions it brings (kept equal to pyproject.toml's
#: [project.optional-dependencies]; tests/test_extras.py checks it).
EXTRAS = {
    "plot": ("matplotlib",),
    "distributed": ("eclipse-zenoh", "cryptography"),
    "ros": ("rosbags",),
    "sweep": ("distributed",),
    "viz": ("rerun-sdk",),
    "video": ("imageio-ffmpeg",),
}


class MissingExtraError(ImportError):
    """An optional dependency of coopdmp is not installed.

    Attributes
    ----------
    module : str
        The module that could not be imported (e.g. ``"matplotlib"``).
    extra : str
        The coopdmp extra that installs it (e.g. ``"plot"``).
    """

    def __init__(self, module: str, extra: str, needed_by: str):
        self.module = module
        self.extra = extra
        super().__init__(
            f"{needed_by} needs the optional package {module!r}, which is not installed: "
            f"pip install 'coopdmp[{extra}]'",
            name=module,
        )


def require(module: str, extra: str, needed_by: str) -> ModuleType:
    """Imports ``module`` or raises :class:`MissingExtraError` naming ``extra``."""
    if extra not in EXTRAS:
        raise ValueError(f"extra: expected one of {', '.join(EXTRAS)}, got {extra!r}")
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise MissingExtraError(module, extra, needed_by) from err
