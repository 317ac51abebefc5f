"""quadctl: inverse optimal position control of a quadrotor, from Python.

The numbers are computed by the Rust crates (``quadctl-core``, ``quadctl-sim``) through the
extension module :mod:`quadctl._core`; this package re-exports it and adds the paper's figures
(:mod:`quadctl.plot`, needs the ``plot`` extra) and ``python -m quadctl reproduce``.

SI units and radians everywhere. Angles are ``(phi, theta, psi)`` = (roll, pitch, yaw).
"""

from __future__ import annotations

from quadctl import _core
from quadctl._core import *  # noqa: F403  (the public API is _core's, listed in __all__ below)
from quadctl._core import __version__

__all__ = [name for name in dir(_core) if not name.startswith("_")] + ["__version__", "plot"]


def __getattr__(name: str) -> object:
    # `quadctl.plot` is imported on first use so that the core package does not need matplotlib.
    if name == "plot":
        import importlib

        return importlib.import_module("quadctl.plot")
    raise AttributeError(f"module 'quadctl' has no attribute {name!r}")
