"""Type stubs of the extension module ``rrr3._rrr3`` (re-exported by ``rrr3``).

The point calls (``ik``, ``fk_all``, the Jacobians, ``det_j_eta_phi``,
``Model.forward_dynamics``) take one point (shape (3,) or (7,), or a ``Configuration``) or an
array of them of shape (..., 3) / (..., 7) with two or more dimensions; a batch returns the
leading shape (...) prepended to each result, NaN (and ``reachable`` False for ``ik``) where
the one-point call would raise ``UnreachableError`` or ``SingularError`` or gets a NaN, and
equals the one-point calls bit for bit elsewhere. Where one point and a batch return
different types, the overloads say so; a NumPy array whose dimension the type checker cannot
see gets the union.

Array arguments accept a float64 numpy array of any strides, a list or tuple of numbers, or
anything ``numpy.asarray(x, dtype=float64)`` turns into the right shape; array results are
fresh float64 C-contiguous numpy arrays. Angles are radians, lengths metres, SI units.
"""

from __future__ import annotations

import os
from typing import (Any, Callable, Dict, Iterator, List, Literal, Optional, Sequence, Tuple,
                    Union, final, overload)

import numpy as np
import numpy.typing as npt

from rrr3._types import IkBatch

__all__ = [
    "CSV_COLUMNS",
    "Configuration",
    "Manipulator",
    "Model",
    "Multipliers",
    "Reduced",
    "RunResult",
    "Scenario",
    "__version__",
    "_bench_forward_dynamics",
    "_design",
    "_design_evaluate",
    "_grid_len",
    "_sweep",
    "corridor",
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
]

_ArrayLike = Union[npt.ArrayLike, Sequence[float]]
#: A configuration argument: a solved ``Configuration`` or the 7-vector q.
_QLike = Union["Configuration", _ArrayLike]
_Float1 = npt.NDArray[np.float64]
_Float2 = npt.NDArray[np.float64]
#: An array of any shape (a batch's leading shape (...) with the result's trailing one).
_FloatN = npt.NDArray[np.float64]
#: One point: a flat sequence of numbers (a 1-D array is typed as an ``_ArrayLike`` below).
_Point = Sequence[float]
#: A batch: an array of shape (..., k) of two or more dimensions, or nested sequences.
_Points = Union[npt.NDArray[np.float64], Sequence[Sequence[float]], Sequence[npt.ArrayLike]]

CSV_COLUMNS: List[str]
"""The columns of ``timeseries.csv`` (and of ``RunResult``), in order."""

__version__: str

@final
class Manipulator:
    """The mechanism: base pivots, platform, link lengths, masses and inertias."""

    @staticmethod
    def paper() -> Manipulator:
        """The manipulator of the paper's section 5 (equilateral base of side 0.54 m,
        a = 0.135 m, l = 0.25 m, r = 1/6 m, the paper's masses and inertias)."""
    @staticmethod
    def from_toml(text: str) -> Manipulator:
        """A manipulator from TOML text: a whole scenario file (its ``[manipulator]`` table)
        or the keys of that table alone. Omitted keys take the paper's values; unknown keys
        and bad values raise ``ScenarioError`` naming the key."""
    @property
    def base_m(self) -> _Float2:
        """Base pivots b1, b2, b3 (3×2), metres."""
    @property
    def platform_side_m(self) -> float:
        """Platform side a, metres."""
    @property
    def active_length_m(self) -> _Float1:
        """Active link lengths l1..l3, metres."""
    @property
    def passive_length_m(self) -> _Float1:
        """Passive link lengths r1..r3, metres."""
    @property
    def active_mass_kg(self) -> _Float1:
        """Active link masses, kg (uniform rods: mass centre at l/2)."""
    @property
    def active_inertia_kg_m2(self) -> _Float1:
        """Active link inertias about their mass centres, kg·m²."""
    @property
    def passive_mass_kg(self) -> _Float1:
        """Passive link masses, kg (uniform rods: mass centre at r/2)."""
    @property
    def passive_inertia_kg_m2(self) -> _Float1:
        """Passive link inertias about their mass centres, kg·m²."""
    @property
    def platform_mass_kg(self) -> float:
        """Platform mass, kg (mass centre at the centroid)."""
    @property
    def platform_inertia_kg_m2(self) -> float:
        """Platform inertia about its centroid, kg·m²."""
    @property
    def vertices_local_m(self) -> _Float2:
        """Platform vertices p1, p2, p3 in the platform frame (3×2; p1 at the origin, p1→p2
        along x), metres."""
    @property
    def centroid_local_m(self) -> _Float1:
        """The platform centroid in the platform frame, metres."""

@final
class Configuration:
    """A configuration q = (θ1, θ2, θ3, φ1, φ2, φ3, α): absolute angles, radians."""

    def __new__(cls, theta: _ArrayLike, phi: _ArrayLike, alpha: float) -> Configuration: ...
    @staticmethod
    def from_q(q: _ArrayLike) -> Configuration:
        """From the 7-vector q = (θ1, θ2, θ3, φ1, φ2, φ3, α)."""
    @property
    def theta(self) -> _Float1:
        """Active joint angles θ1..θ3 (absolute), radians."""
    @property
    def phi(self) -> _Float1:
        """Passive link angles φ1..φ3 (absolute), radians."""
    @property
    def alpha(self) -> float:
        """Platform orientation α, radians."""
    @property
    def q(self) -> _Float1:
        """The 7-vector q."""
    @property
    def s(self) -> float:
        """The singularity function S (eq. 37); type-II singular at S = 0."""
    @property
    def mode(self) -> str:
        """The working mode, the signs of sin(φi − θi), e.g. ``"+-+"``."""
    def pose(self, manipulator: Manipulator) -> Tuple[float, float, float]:
        """The pose ``(x_m, y_m, alpha_rad)`` of the platform centroid."""
    def loop_residual(self, manipulator: Manipulator) -> float:
        """max|η(q)|, metres."""

@overload
def ik(manipulator: Manipulator, pose: _Point, mode: str = "+-+") -> Configuration: ...
@overload
def ik(manipulator: Manipulator, pose: Sequence[Sequence[float]], mode: str = "+-+") -> IkBatch: ...
@overload
def ik(manipulator: Manipulator, pose: _ArrayLike,
       mode: str = "+-+") -> Union[Configuration, IkBatch]:
    """Inverse kinematics of ``pose = (x_m, y_m, alpha_rad)`` in working mode ``mode``
    (closed form).

    One pose (shape (3,)) gives a ``Configuration``, or raises ``UnreachableError`` naming
    the first leg out of reach. Poses of shape (..., 3) give an ``IkBatch`` dict of arrays
    over the leading shape: ``theta`` (..., 3), ``phi`` (..., 3), ``alpha`` (...), ``q``
    (..., 7), ``s`` (...) and ``reachable`` (...) (bool); an unreachable or non-finite pose
    is NaN with ``reachable`` False, never an exception. The loop runs in Rust with the GIL
    released, over every core from 8192 poses on."""

@overload
def fk_all(manipulator: Manipulator, theta: _Point) -> List[Configuration]: ...
@overload
def fk_all(manipulator: Manipulator, theta: Sequence[Sequence[float]]) -> List[Any]: ...
@overload
def fk_all(manipulator: Manipulator,
           theta: _ArrayLike) -> Union[List[Configuration], List[Any]]:
    """Every real assembly mode for active angles ``theta``, sorted by α. θ of shape
    (..., 3) gives nested lists over the leading shape (as ``ndarray.tolist`` nests them),
    one ``List[Configuration]`` per θ; a θ with a NaN has the empty list."""
def follow_branch(manipulator: Manipulator, start: _QLike, theta: _ArrayLike) -> Configuration:
    """Branch-following FK from the solved ``start`` to active angles ``theta``. Raises
    ``SingularError``, ``BranchJumpError`` or ``NotConvergedError``."""

#: Every Jacobian below takes one q (``Configuration`` or 7-vector: the result's shape is
#: given) or q of shape (..., 7) (the leading shape is prepended; NaN where a row has a NaN
#: or is singular; a finite row that does not close the loop raises ``ValueError`` with its
#: index).
def j_phi_theta(manipulator: Manipulator, q: Union[_QLike, _Points]) -> _FloatN:
    """Jφθ = −Jηφ⁻¹·Jηθ (4×3, eq. 12). Raises ``SingularError`` for |S| < 1e-10 (one q)."""

def j_q_theta(manipulator: Manipulator, q: Union[_QLike, _Points]) -> _FloatN:
    """Jqθ = [I; Jφθ] (7×3, eq. 13): q̇ = Jqθ·θ̇."""

def j1(manipulator: Manipulator, q: Union[_QLike, _Points]) -> _FloatN:
    """J1 = ∂r1/∂θ (2×3, eq. 29): the platform centroid's velocity per active rate."""

def dp_dtheta(manipulator: Manipulator, q: Union[_QLike, _Points],
              potential: str = "det") -> _FloatN:
    """∂P/∂θ (3,) of the potential (``"det"``: P = |det Jηφ|; ``"s"``: P = |S|)."""

def ds_dtheta(manipulator: Manipulator, q: Union[_QLike, _Points]) -> _FloatN:
    """∂S/∂θ (3,)."""

@overload
def det_j_eta_phi(manipulator: Manipulator, q: Union[Configuration, _Point]) -> float: ...
@overload
def det_j_eta_phi(manipulator: Manipulator, q: Sequence[Sequence[float]]) -> _FloatN: ...
@overload
def det_j_eta_phi(manipulator: Manipulator, q: _ArrayLike) -> Union[float, _FloatN]:
    """det Jηφ (= −a·r1·r2·r3·S, eq. 36) of any q; q of shape (..., 7) gives (...)."""

@final
class Reduced:
    """The reduced model Mθ·θ̈ + Cθ·θ̇ = τ at one state (eq. 26); unpacks as
    ``m_theta, c_theta_theta_dot``."""

    @property
    def m_theta(self) -> _Float2:
        """Mθ = Jqθᵀ·M·Jqθ (3×3), kg·m²."""
    @property
    def c_theta_theta_dot(self) -> _Float1:
        """Cθ·θ̇ (3,), N·m."""
    @property
    def s(self) -> float:
        """S at the configuration."""
    @property
    def positive_definite(self) -> bool:
        """Whether Mθ is numerically positive definite."""
    def forward(self, tau: _ArrayLike) -> _Float1:
        """θ̈ = Mθ⁻¹·(τ − Cθ·θ̇), rad/s²."""
    def inverse(self, theta_ddot: _ArrayLike) -> _Float1:
        """τ = Mθ·θ̈ + Cθ·θ̇, N·m."""
    def __iter__(self) -> Iterator[_Float2]: ...

@final
class Multipliers:
    """The multiplier form's solution (eq. 21) at one state."""

    @property
    def q_ddot(self) -> _Float1:
        """q̈ (7,)."""
    @property
    def theta_ddot(self) -> _Float1:
        """θ̈ (3,)."""
    @property
    def lambda_n(self) -> _Float1:
        """λ = (λ12, λ34) (4,), newtons, in M·q̈ + C·q̇ = τ_q + Jηqᵀ·λ."""
    @property
    def joint_force_on_platform_n(self) -> _Float2:
        """Force on the platform at p1, p2, p3 (3×2, rows = vertices) from the leg attached
        there, newtons, world frame."""
    @property
    def platform_leg(self) -> int:
        """The leg (1-based) whose vertex force comes from the platform's Newton equation."""

@final
class Model:
    """The dynamic model: seven rigid bodies on q = (θ, φ, α) closed by η(q) = 0; no
    gravity. ``q`` arguments are a ``Configuration`` or a 7-vector (θ alone does not fix the
    state: up to six assembly modes share it); solved ones are checked (max|η| ≤ 1e-9 m)."""

    def __new__(cls, manipulator: Manipulator, platform_leg: int = 1) -> Model: ...
    @staticmethod
    def paper() -> Model: ...
    @property
    def manipulator(self) -> Manipulator: ...
    @property
    def platform_leg(self) -> int: ...
    def mass_matrix(self, q: _QLike) -> _Float2:
        """M(q) (7×7, eq. 17) in q's order."""
    def coriolis(self, q: _QLike, q_dot: _ArrayLike) -> _Float1:
        """C(q, q̇)·q̇ (7,)."""
    def reduced(self, q: _QLike, theta_dot: _ArrayLike) -> Reduced:
        """Mθ and Cθ·θ̇ at (q, θ̇) (eq. 26)."""
    def forward_dynamics(self, q: Union[_QLike, _Points], theta_dot: _ArrayLike,
                         tau: _ArrayLike) -> _FloatN:
        """θ̈ = Mθ⁻¹·(τ − Cθ·θ̇) (3,). Raises ``SingularError`` near S = 0. Batches: q
        (..., 7), θ̇ (..., 3), τ (..., 3) broadcast by numpy's rule to θ̈ (..., 3), NaN where
        a row is singular or has a non-finite input."""
    def inverse_dynamics(self, q: _QLike, theta_dot: _ArrayLike,
                         theta_ddot: _ArrayLike) -> _Float1:
        """τ = Mθ·θ̈ + Cθ·θ̇ (3,)."""
    def multipliers(self, q: _QLike, theta_dot: _ArrayLike, tau: _ArrayLike) -> Multipliers:
        """The KKT solve of eq. 21: q̈, λ and the joint forces on the platform."""
    def energy(self, q: _QLike, theta_dot: _ArrayLike) -> float:
        """Kinetic energy ½·θ̇ᵀ·Mθ·θ̇, joules."""

@final
class RunResult:
    """The result of ``Scenario.run()``: ``result[column]`` is a float64 array for every
    column of ``timeseries.csv``; ``summary`` is the ``summary.json`` dict."""

    def __getitem__(self, name: str, /) -> _Float1: ...
    def __contains__(self, name: str, /) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    @property
    def columns(self) -> List[str]: ...
    def keys(self) -> List[str]: ...
    @property
    def summary(self) -> Dict[str, Any]:
        """The ``summary.json`` dict (with the scenario that ran under ``"scenario"``)."""
    @property
    def status(self) -> Literal["completed", "failed", "interrupted"]:
        """``"completed"``, ``"failed"`` or ``"interrupted"`` (as in ``summary.json``)."""
    @property
    def stop_reason(
        self,
    ) -> Literal[
        "completed",
        "singularity",
        "fk_not_converged",
        "type_i_singularity",
        "branch_jump",
        "reference_out_of_reach",
        "task_singular",
        "non_finite_state",
        "failed",
        "step_size_too_small",
        "no_corridor",
        "interrupted",
    ]:
        """Why the run stopped: ``"completed"``, ``"singularity"``, ``"fk_not_converged"``,
        ``"type_i_singularity"``, ``"branch_jump"``, ``"reference_out_of_reach"``,
        ``"task_singular"``, ``"non_finite_state"``, ``"failed"``, ``"step_size_too_small"``,
        ``"no_corridor"`` or ``"interrupted"``."""
    @property
    def stop_detail(self) -> str: ...
    def to_dict(self) -> Dict[str, _Float1]: ...
    def to_numpy(self) -> _Float2:
        """All columns as one (rows × 27) array."""
    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` of the columns (needs pandas)."""
    def write(self, out_dir: Union[str, os.PathLike]) -> None:
        """``timeseries.csv``, ``summary.json``, ``scenario.toml`` as ``rrr3 run`` writes them."""
    def write_csv(self, path: Union[str, os.PathLike]) -> None: ...

@final
class Scenario:
    """A scenario file's contents: mechanism, working mode, path, controller and gains,
    integrator, control rate, duration."""

    @staticmethod
    def paper() -> Scenario:
        """The paper's section-5 scenario."""
    @staticmethod
    def from_toml(text: str) -> Scenario:
        """From TOML text (a str, never taken for a path; a path object raises
        ``TypeError`` pointing to ``from_file``). Raises ``ScenarioError`` naming a bad key."""
    @staticmethod
    def from_file(path: Union[str, os.PathLike]) -> Scenario:
        """From the TOML file at ``path``; relative files in it resolve against its
        directory. Raises ``FileNotFoundError`` or ``ScenarioError`` naming a bad key."""
    def set(self, key: str, value: Any) -> None:
        """Set a dotted key (``"controller.k_nm"``) through the file's parser and checks;
        ``None`` removes it. Raises ``ScenarioError`` (a ``ValueError``) naming the key;
        the scenario is then unchanged."""
    def get(self, key: str) -> Any:
        """The value at a dotted key, or ``None``."""
    def to_dict(self) -> Dict[str, Any]: ...
    def to_toml(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def base_dir(self) -> os.PathLike: ...
    def manipulator(self) -> Manipulator: ...
    def validate(self) -> None:
        """Raise now what ``run`` would raise before it starts."""
    def run(self) -> RunResult:
        """Run it (GIL released). A run that stops early is a result, not an exception."""
    def copy(self) -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, _memo: Any) -> Scenario: ...

def _sweep(scenario: Scenario, axes: Sequence[Tuple[str, Sequence[Any]]],
           shard_index: int = 0, shard_count: int = 1,
           threads: int = 0) -> List[Dict[str, Any]]: ...

def _bench_forward_dynamics(model: Model, q: _QLike, theta_dot: _ArrayLike, tau: _ArrayLike,
                            n: int) -> float:
    """For benches/python_overhead.py: the mean time, seconds, of forward_dynamics' work in
    a Rust loop of n."""

def _grid_len(axes: Sequence[Tuple[str, Sequence[Any]]]) -> int: ...

def _design(scenarios: List[Scenario], vary: Sequence[Tuple[str, float, float]],
            objectives: Sequence[str], max_extent_m: Optional[float], budget: int, seed: int,
            particles: int, threads: int,
            batch: Optional[Callable[[int, List[List[float]]], List[Dict[str, Any]]]] = None,
            records: bool = False) -> Dict[str, Any]: ...

def _design_evaluate(scenarios: List[Scenario], vary: Sequence[Tuple[str, float, float]],
                     objectives: Sequence[str], max_extent_m: Optional[float],
                     first_index: int, xs: Sequence[Sequence[float]],
                     threads: int = 1) -> List[Dict[str, Any]]: ...

def corridor(scenario: Scenario, max_turn_rad_per_m: Optional[float] = None) -> Dict[str, Any]:
    """The orientation corridor of the scenario's path (``rrr3 corridor``; GIL released):
    the fields of ``rrr3 corridor --json`` (``feasible``, ``margin``, ``bottleneck``,
    ``fixed_orientation_min_abs_s``, ``grid``, ``max_turn_rad_per_m``,
    ``effective_max_turn_rad_per_m``, ``converged``, ``margin_fine``, ``grid_fine``, ...),
    ``profile`` (numpy arrays ``s_m``, ``t_s``, ``x_m``, ``y_m``, ``alpha_rad``, ``abs_s``)
    and ``map`` (``s_m``, ``alpha_rad``, ``abs_s`` of shape (len(alpha_rad), len(s_m)),
    NaN where blocked). ``max_turn_rad_per_m`` overrides ``corridor.max_turn_rad_per_m``.
    Raises ``ScenarioError`` naming a bad key."""

def s_map(manipulator: Manipulator, mode: str, xs: _ArrayLike, ys: _ArrayLike,
          alpha: float) -> npt.NDArray[np.float64]:
    """S at centroids (xs, ys) (arrays of one shape) at orientation alpha in working mode
    ``mode``; NaN where out of reach. The shape of xs."""
