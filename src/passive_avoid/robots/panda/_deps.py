"""The optional simulator dependencies (``pip install "passive-avoid[sim]"``).

Nothing in :mod:`passive_avoid` imports MuJoCo except the modules of this subpackage that
need it, and they import it through :func:`require_mujoco`, so ``import passive_avoid``
works without the ``[sim]`` extra and a missing simulator gives one clear message.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType

from ...exceptions import PassiveAvoidError

#: Where ``example-robot-data`` installs the Panda description, relative to its dist root.
PANDA_DESCRIPTION = "cmeel.prefix/share/example-robot-data/robots/panda_description"
INSTALL_HINT = 'pip install "passive-avoid[sim]"'


class MissingSimulatorError(PassiveAvoidError, ImportError):
    """MuJoCo or the Panda model (``example-robot-data``) is not installed."""


def simulation_available() -> bool:
    """Whether ``mujoco`` and ``example-robot-data`` are installed (nothing is imported)."""
    if sys.modules.get("mujoco", False) is None:  # import explicitly blocked
        return False
    try:
        if importlib.util.find_spec("mujoco") is None:
            return False
    except (ImportError, ValueError):
        return False
    try:
        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def require_mujoco() -> ModuleType:
    """Import and return :mod:`mujoco`, or raise :class:`MissingSimulatorError`.

    On a Linux machine without a display, ``MUJOCO_GL`` defaults to ``egl`` (headless
    rendering for ``--video``); MuJoCo reads the variable once, when it is first imported,
    and only uses it when something is rendered. An existing ``MUJOCO_GL`` is respected.
    """
    if "mujoco" not in sys.modules and sys.platform.startswith("linux"):
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco
    except ImportError as error:
        raise MissingSimulatorError(
            f"the Franka Panda simulation needs MuJoCo: {INSTALL_HINT} ({error})"
        ) from error
    return mujoco


def panda_description_dir() -> Path:
    """The ``panda_description`` folder of the ``example-robot-data`` package (URDF, meshes)."""
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as error:
        raise MissingSimulatorError(
            f"the Franka Panda model comes from the package example-robot-data: {INSTALL_HINT}"
        ) from error
    folder = Path(str(distribution.locate_file(PANDA_DESCRIPTION)))
    if not (folder / "urdf" / "panda.urdf").is_file():
        raise MissingSimulatorError(
            f"example-robot-data {distribution.version} has no {PANDA_DESCRIPTION}/urdf/"
            f"panda.urdf; reinstall it: {INSTALL_HINT}"
        )
    return folder
