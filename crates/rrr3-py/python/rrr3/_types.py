"""Types of rrr3's results that are plain Python containers."""

from __future__ import annotations

from typing import TypedDict

import numpy as np
import numpy.typing as npt

__all__ = ["IkBatch"]


class IkBatch(TypedDict):
    """What ``rrr3.ik`` returns for poses of shape (..., 3): arrays over the leading shape
    (...). Where a pose has no solution (out of reach, or not finite) ``reachable`` is False
    and its numbers are NaN; every other row equals the one-pose call bit for bit.

    Keys:
        theta: active angles θ1..θ3 (..., 3), radians.
        phi: passive angles φ1..φ3 (..., 3), radians.
        alpha: platform orientation α (...), radians (the pose's α, where reachable).
        q: the 7-vector q = (θ, φ, α) (..., 7), as ``Configuration.q``.
        s: the singularity function S (...), as ``Configuration.s``.
        reachable: (...) bool.
    """

    theta: npt.NDArray[np.float64]
    phi: npt.NDArray[np.float64]
    alpha: npt.NDArray[np.float64]
    q: npt.NDArray[np.float64]
    s: npt.NDArray[np.float64]
    reachable: npt.NDArray[np.bool_]
