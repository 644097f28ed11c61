"""Exceptions raised by passive-avoid.

Every error caused by the caller's input derives from :class:`InvalidInputError`, which is
also a :class:`ValueError`, so ``except ValueError`` keeps working. Each message names the
offending argument and what was expected.
"""

from __future__ import annotations


class PassiveAvoidError(Exception):
    """Base class of every exception raised by passive-avoid."""


class InvalidInputError(PassiveAvoidError, ValueError):
    """An argument has the wrong shape, dtype or value."""


class ShapeError(InvalidInputError):
    """An array argument has the wrong shape (or the batch shapes do not match)."""


class DTypeError(ShapeError):
    """An array argument is not made of real numbers: complex, bool, string, bytes, object
    (including ``None``), datetime or structured dtypes.

    Real input of any float or integer dtype, byte order and memory layout is accepted and
    converted to float64. Bool arrays are rejected rather than read as 0/1 (a mask passed
    where a state is expected is a bug). A subclass of :class:`ShapeError`, which earlier
    versions raised for non-numeric input.
    """


class NonFiniteError(InvalidInputError):
    """An array argument contains NaN or +-inf, or values too large to be physical."""


class InvalidParameterError(InvalidInputError):
    """A scalar parameter (gain, margin, time step, ...) is outside its valid range."""


class InvalidGeometryError(InvalidParameterError):
    """An obstacle definition is degenerate (empty shape, reference point outside, ...)."""


class UnstableGainsError(InvalidParameterError):
    """Damping values exceed the discrete-time stability bound ``s <= 2 min eig(M) / dt``.

    See :func:`passive_avoid.analysis.check_discrete_stability` (the paper's appendix lemma).
    """


class SceneError(InvalidInputError):
    """A scene file is malformed: unknown key, missing key or a value a constructor rejects.

    Raised by the scene reader of ``passive_avoid.experiments``; the message names the file
    and the key path (``file.toml: [obstacles[1]] margin: ...``).
    """
