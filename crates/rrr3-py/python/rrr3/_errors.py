"""The exceptions rrr3 raises, with the fields of the Rust errors as attributes.

Bad input is a ``ValueError``: an out-of-range or unknown scenario key (``ScenarioError``,
a subclass of it), a pose out of reach (``UnreachableError``, also a subclass), a wrong
shape or a non-finite number (plain ``ValueError``). A configuration at or too near a
type-II singularity is a ``SingularError``. Why a *run* stopped is not an exception: it is
``RunResult.stop_reason``.
"""

from __future__ import annotations

from typing import Any, Optional

__all__ = [
    "Rrr3Error",
    "ScenarioError",
    "UnreachableError",
    "SingularError",
    "NotConvergedError",
    "BranchJumpError",
]


def _rebuild(cls: type, message: str, fields: dict) -> "Rrr3Error":
    return cls(message, **fields)


class Rrr3Error(Exception):
    """Base class of rrr3's own exceptions. The message is ``str(err)``; the fields are
    attributes (see each subclass) and ``err.fields`` as a dict."""

    _fields: tuple = ()

    def __init__(self, message: str, **fields: Any) -> None:
        super().__init__(message)
        unknown = set(fields) - set(self._fields)
        if unknown:
            raise TypeError(f"{type(self).__name__}: unknown fields {sorted(unknown)}")
        for name in self._fields:
            setattr(self, name, fields.get(name))

    @property
    def fields(self) -> dict:
        """The fields as a dict."""
        return {name: getattr(self, name) for name in self._fields}

    def __reduce__(self):  # pickles with its fields (a Dask worker's error reaches the client)
        return (_rebuild, (type(self), str(self), self.fields))


class ScenarioError(Rrr3Error, ValueError):
    """A scenario key is unknown, has the wrong type, or is out of range.

    Attributes:
        key: the dotted key (``"controller.kp"``), ``"."`` for the document itself.
    """

    _fields = ("key",)
    key: str


class UnreachableError(Rrr3Error, ValueError):
    """A pose is out of reach: a platform vertex lies outside its leg's annulus.

    Attributes:
        leg: the leg, 1-based as in the paper.
        distance_m: distance from the leg's base pivot to its platform vertex, metres.
        min_m: inner radius ``|l - r|`` of the annulus, metres.
        max_m: outer radius ``l + r``, metres.
        excess_m: how far outside the annulus the vertex is, metres.
    """

    _fields = ("leg", "distance_m", "min_m", "max_m", "excess_m")
    leg: int
    distance_m: float
    min_m: float
    max_m: float
    excess_m: float


class SingularError(Rrr3Error, ArithmeticError):
    """The configuration is at or too near a type-II (gain) singularity, S = 0: Jηφ or the
    reduced mass matrix Mθ cannot be inverted.

    Attributes:
        s_value: the singularity function S (eq. 37) there.
        threshold: the ``|S|`` it fell below, or ``None`` where the test was that Mθ (or the
            KKT matrix) failed to factor.
    """

    _fields = ("s_value", "threshold")
    s_value: float
    threshold: Optional[float]


class NotConvergedError(Rrr3Error):
    """Newton's method on the loop closure did not converge.

    Attributes:
        iterations: iterations spent.
        residual: max-norm of η at the last iterate, metres.
    """

    _fields = ("iterations", "residual")
    iterations: int
    residual: float


class BranchJumpError(Rrr3Error):
    """Branch-following forward kinematics would have jumped to another assembly or
    working mode.

    Attributes:
        s_before: S at the start configuration.
        s_after: S at the configuration found.
        modes_before: working mode before, e.g. ``"+-+"``.
        modes_after: working mode after.
        correction_rad: size of the Newton correction away from the prediction, radians.
        kind: which test refused the step: ``"SignOfS"``, ``"WorkingMode"`` or
            ``"Correction"``.
    """

    _fields = ("s_before", "s_after", "modes_before", "modes_after", "correction_rad", "kind")
    s_before: float
    s_after: float
    modes_before: str
    modes_after: str
    correction_rad: float
    kind: str
