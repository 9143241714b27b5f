"""Exceptions of faultkin. Every error faultkin raises is a :class:`FaultkinError`; those caused
by a bad argument are also :class:`ValueError`, so ``except ValueError`` keeps working."""

from __future__ import annotations


class FaultkinError(Exception):
    """Base class of every faultkin error."""


class InvalidArgumentError(FaultkinError, ValueError):
    """An argument is outside its domain: an index out of range, an unknown name, ..."""


class DimensionError(InvalidArgumentError):
    """An array or sequence has the wrong shape or length."""


class NotFiniteError(InvalidArgumentError):
    """A NaN or infinite value where a finite number is needed."""


class InvalidModelError(FaultkinError, ValueError):
    """The robot model is inconsistent (zero-length axis, crossed limits, no joints, ...)."""


class URDFError(InvalidModelError):
    """A URDF file cannot be turned into a serial chain (malformed XML, loops, mimic joints...)."""


class MeshError(FaultkinError, ValueError):
    """A mesh file is missing, unreadable, or not a closed surface that can be repaired."""


class RobotFileError(InvalidModelError):
    """A robot file (TOML) is malformed or inconsistent."""


class NotConvergedError(FaultkinError, RuntimeError):
    """An iterative method stopped before meeting its tolerance."""


class MissingDependencyError(FaultkinError, ImportError):
    """An optional dependency is needed (the message says what to install)."""


class InternalError(FaultkinError, RuntimeError):
    """A bug in faultkin: the core failed an internal check. Please report it."""


__all__ = [
    "FaultkinError",
    "InvalidArgumentError",
    "DimensionError",
    "NotFiniteError",
    "InvalidModelError",
    "URDFError",
    "MeshError",
    "RobotFileError",
    "NotConvergedError",
    "MissingDependencyError",
    "InternalError",
]
