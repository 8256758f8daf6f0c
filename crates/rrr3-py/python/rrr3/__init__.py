"""rrr3: the planar 3-RRR parallel manipulator from Python.

Exact kinematics, constrained dynamics and singularity-avoiding control of the planar 3-RRR
(Nasa & Bandyopadhyay), with numpy arrays in and out. Every number is computed in Rust; this
package converts arguments and results, and releases the GIL around runs and sweeps.

>>> import rrr3
>>> m = rrr3.Manipulator.paper()
>>> q = rrr3.ik(m, (0.23, 0.20, 0.0), "+-+")
>>> round(q.s, 6) != 0.0
True
>>> batch = rrr3.ik(m, [[0.23, 0.20, 0.0], [2.0, 0.0, 0.0]])   # poses (..., 3): arrays
>>> batch["reachable"].tolist(), batch["q"].shape
([True, False], (2, 7))
>>> result = rrr3.Scenario.paper().run()          # the paper's section-5 run, 2.5 s
>>> result.status, float(result["alpha_rad"].min()) < -1.0
('completed', True)

Angles are radians, lengths metres, SI units throughout; legs are numbered 1, 2, 3 as in
the paper.
"""

from ._errors import (
    BranchJumpError,
    NotConvergedError,
    Rrr3Error,
    ScenarioError,
    SingularError,
    UnreachableError,
)
from ._rrr3 import (
    CSV_COLUMNS,
    Configuration,
    Manipulator,
    Model,
    Multipliers,
    Reduced,
    RunResult,
    Scenario,
    __version__,
    corridor,
    det_j_eta_phi,
    dp_dtheta,
    ds_dtheta,
    fk_all,
    follow_branch,
    ik,
    j1,
    j_phi_theta,
    j_q_theta,
    s_map,
)
from ._design import design
from ._types import IkBatch
from ._sweep import sweep

__all__ = [
    "CSV_COLUMNS",
    "BranchJumpError",
    "Configuration",
    "IkBatch",
    "Manipulator",
    "Model",
    "Multipliers",
    "NotConvergedError",
    "Reduced",
    "Rrr3Error",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "SingularError",
    "UnreachableError",
    "__version__",
    "corridor",
    "design",
    "det_j_eta_phi",
    "dp_dtheta",
    "ds_dtheta",
    "fk_all",
    "follow_branch",
    "ik",
    "j1",
    "j_phi_theta",
    "j_q_theta",
    "s_map",
    "sweep",
]
