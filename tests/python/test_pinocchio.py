"""rrr3's dynamics against Pinocchio, an independent rigid-body engine, on states nobody
picked.

The same mechanism is built in Pinocchio as a tree of seven revolute z-joints: leg 1
(θ1, then φ1 at the elbow) carries the platform (joint α at p1); legs 2 and 3 are open
chains whose passive-link tips are closed on the platform's vertices p2 and p3 by two point
constraints (``RigidConstraintModel``, ``CONTACT_3D``, platform first; their z rows are
identically zero for a planar mechanism). Joint angles in Pinocchio are relative
(φi − θi, α − φ1); rrr3's are absolute, and the tests map between them.

Masses, inertias about the mass centres and mass centres are rrr3's (uniform links with
their mass centres at mid-length, the platform's at its centroid); no gravity (the plane is
horizontal). The x and y moments of inertia are set equal to the z one: with every joint
axis along z they do not enter the planar dynamics.

At seeded random configurations (random pose and working mode, |S| >= 0.05) with random
consistent velocities (q̇ = Jqθ·θ̇, which Pinocchio's constraint Jacobian must annihilate)
and random torques, rrr3's θ̈ from the reduced model is compared with Pinocchio's
``constraintDynamics`` (proximal μ = 1e-12), and the joint forces at p2, p3 from
``Model.multipliers`` with Pinocchio's contact forces.

A disagreement is a finding: the tolerances are the targets of issue 9, not tuned to pass.
"""

from __future__ import annotations

import numpy as np
import pytest

import rrr3

pin = pytest.importorskip(
    "pinocchio",
    reason="Pinocchio (PyPI package `pin`) is not importable: the rrr3-vs-Pinocchio "
    "cross-check needs `pip install pin`",
)

#: Number of accepted random states (issue 9 asks for at least 50).
N_STATES = 64
#: Configurations closer than this to a type-II singularity are rejected.
S_MIN = 0.05
#: Relative agreement asked for θ̈ and the joint forces (issue 9).
REL_TOL = 1e-8
#: Pinocchio's proximal parameter (issue 9: μ <= 1e-12) and its accuracy.
PROX_MU = 1e-12
PROX_ACCURACY = 1e-14
#: Seed of the random states.
SEED = 20261216

# Sampling ranges: poses around the paper's workspace, rates and torques of the paper's
# run's magnitude.
X_RANGE_M = (0.10, 0.44)
Y_RANGE_M = (0.05, 0.42)
ALPHA_RANGE_RAD = (-1.3, 1.3)
THETA_DOT_MAX_RAD_S = 3.0
TAU_MAX_NM = 2.0

JOINTS = ("theta1", "theta2", "theta3", "phi1", "phi2", "phi3", "alpha")


class PinocchioMechanism:
    """The 3-RRR in Pinocchio: the model, its data, the two point constraints, and the map
    between rrr3's absolute coordinates and Pinocchio's relative ones."""

    def __init__(self, m: rrr3.Manipulator) -> None:
        model = pin.Model()
        model.gravity = pin.Motion.Zero()
        base, l, r = m.base_m, m.active_length_m, m.passive_length_m

        def place(x: float, y: float) -> "pin.SE3":
            return pin.SE3(np.eye(3), np.array([x, y, 0.0]))

        def body(mass: float, com, izz: float) -> "pin.Inertia":
            return pin.Inertia(mass, np.array([com[0], com[1], 0.0]), np.diag([izz] * 3))

        ids = {}
        for i in range(3):
            jt = model.addJoint(0, pin.JointModelRZ(), place(*base[i]), f"theta{i + 1}")
            model.appendBodyToJoint(
                jt, body(m.active_mass_kg[i], (l[i] / 2, 0.0), m.active_inertia_kg_m2[i]),
                pin.SE3.Identity())
            jp = model.addJoint(jt, pin.JointModelRZ(), place(l[i], 0.0), f"phi{i + 1}")
            model.appendBodyToJoint(
                jp, body(m.passive_mass_kg[i], (r[i] / 2, 0.0), m.passive_inertia_kg_m2[i]),
                pin.SE3.Identity())
            ids[f"theta{i + 1}"], ids[f"phi{i + 1}"] = jt, jp
            if i == 0:  # leg 1 carries the platform, frame at p1 with x along p1 -> p2
                ja = model.addJoint(jp, pin.JointModelRZ(), place(r[0], 0.0), "alpha")
                model.appendBodyToJoint(
                    ja, body(m.platform_mass_kg, m.centroid_local_m, m.platform_inertia_kg_m2),
                    pin.SE3.Identity())
                ids["alpha"] = ja
        vertex = m.vertices_local_m
        self.constraints = pin.StdVec_RigidConstraintModel()
        for k in (1, 2):  # p2 on leg 2, p3 on leg 3; joint1 = the platform
            self.constraints.append(pin.RigidConstraintModel(
                pin.ContactType.CONTACT_3D, model,
                ids["alpha"], place(*vertex[k]),
                ids[f"phi{k + 1}"], place(r[k], 0.0),
                pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))
        for c in self.constraints:  # no Baumgarte correction: the pure acceleration constraint
            assert c.m_baumgarte_parameters.Kp == 0.0 and c.m_baumgarte_parameters.Kd == 0.0
        self.model = model
        self.data = model.createData()
        self.constraint_data = pin.StdVec_RigidConstraintData()
        for c in self.constraints:
            self.constraint_data.append(c.createData())
        pin.initConstraintDynamics(model, self.data, self.constraints, self.constraint_data)
        # q_abs = T · q_rel, rrr3's order (θ1, θ2, θ3, φ1, φ2, φ3, α) by rows
        iv = {k: model.joints[j].idx_v for k, j in ids.items()}
        self.iv = iv
        t = np.zeros((7, model.nv))
        for i in range(3):
            t[i, iv[f"theta{i + 1}"]] = 1.0
            t[3 + i, iv[f"theta{i + 1}"]] = 1.0
            t[3 + i, iv[f"phi{i + 1}"]] = 1.0
        t[6] = t[3]
        t[6, iv["alpha"]] = 1.0
        self.t = t
        self.t_inv = np.linalg.inv(t)

    def rel(self, x_abs: np.ndarray) -> np.ndarray:
        """Pinocchio's relative coordinates (or rates) from rrr3's absolute ones."""
        return self.t_inv @ x_abs

    def torques(self, tau: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        for i in range(3):
            out[self.iv[f"theta{i + 1}"]] = tau[i]
        return out

    def theta(self, x_rel: np.ndarray) -> np.ndarray:
        return np.array([x_rel[self.iv[f"theta{i + 1}"]] for i in range(3)])

    def constraint_jacobian(self, q_rel: np.ndarray) -> np.ndarray:
        pin.computeJointJacobians(self.model, self.data, q_rel)
        for c, cd in zip(self.constraints, self.constraint_data):
            c.calc(self.model, self.data, cd)  # the constraint frames at this q
        return pin.getConstraintsJacobian(
            self.model, self.data, self.constraints, self.constraint_data)

    def gaps(self, q_rel: np.ndarray) -> np.ndarray:
        """Position of each constraint's platform point minus its leg tip, metres."""
        pin.forwardKinematics(self.model, self.data, q_rel)
        return np.array([
            (self.data.oMi[c.joint1_id] * c.joint1_placement).translation
            - (self.data.oMi[c.joint2_id] * c.joint2_placement).translation
            for c in self.constraints
        ])

    def dynamics(self, q_rel, v_rel, tau_rel):
        """Pinocchio's constrained forward dynamics: q̈ (relative), the contact forces on
        the platform (2×3, world axes), and the proximal solver's settings after the solve."""
        prox = pin.ProximalSettings(PROX_ACCURACY, PROX_MU, 100)
        ddq = pin.constraintDynamics(self.model, self.data, q_rel, v_rel, tau_rel,
                                     self.constraints, self.constraint_data, prox)
        forces = np.array([cd.contact_force.linear for cd in self.constraint_data])
        return np.array(ddq), forces, prox


def random_states(m: rrr3.Manipulator, n: int, seed: int = SEED):
    """``n`` seeded random states ``(q, theta_dot, tau)`` with |S| >= S_MIN."""
    rng = np.random.default_rng(seed)
    modes = ["".join(s) for s in np.array(np.meshgrid(*[["+", "-"]] * 3)).T.reshape(-1, 3)]
    out, tries = [], 0
    while len(out) < n:
        tries += 1
        assert tries < 200 * n, "the sampling ranges give too few reachable states"
        pose = (rng.uniform(*X_RANGE_M), rng.uniform(*Y_RANGE_M), rng.uniform(*ALPHA_RANGE_RAD))
        mode = modes[rng.integers(len(modes))]
        try:
            q = rrr3.ik(m, pose, mode)
        except rrr3.UnreachableError:
            continue
        if abs(q.s) < S_MIN:
            continue
        theta_dot = rng.uniform(-THETA_DOT_MAX_RAD_S, THETA_DOT_MAX_RAD_S, 3)
        tau = rng.uniform(-TAU_MAX_NM, TAU_MAX_NM, 3)
        out.append((q, theta_dot, tau))
    return out


@pytest.fixture(scope="module")
def setup():
    m = rrr3.Manipulator.paper()
    return m, rrr3.Model(m), PinocchioMechanism(m), random_states(m, N_STATES)


def describe(q, theta_dot, tau) -> str:
    return (f"q = {q.q.tolist()!r} (mode {q.mode}, S = {q.s:.4f}), "
            f"theta_dot = {theta_dot.tolist()!r}, tau = {tau.tolist()!r}")


def test_pinocchio_states_close_the_loop_and_velocities_are_consistent(setup):
    m, _, mech, states = setup
    assert len(states) >= 50
    for q, theta_dot, _ in states:
        q_rel = mech.rel(q.q)
        # Pinocchio's geometry closes where rrr3's IK says it does
        assert np.abs(mech.gaps(q_rel)).max() <= 1e-15 * 100, describe(q, theta_dot, 0 * theta_dot)
        # rrr3's q̇ = Jqθ·θ̇ is in the null space of Pinocchio's constraint Jacobian
        j = mech.constraint_jacobian(q_rel)
        assert np.all(j[[2, 5]] == 0.0), "the z rows of a planar point contact vanish"
        v_rel = mech.rel(rrr3.j_q_theta(m, q) @ theta_dot)
        assert np.abs(j @ v_rel).max() <= 1e-14 * max(1.0, np.abs(v_rel).max())


def test_pinocchio_mass_matrix_matches(setup):
    _, model, mech, states = setup
    worst = 0.0
    for q, _, _ in states:
        m_pin = pin.crba(mech.model, mech.data, mech.rel(q.q))
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        m_rrr3 = mech.t.T @ model.mass_matrix(q) @ mech.t  # rrr3's M in relative coordinates
        worst = max(worst, np.abs(m_pin - m_rrr3).max() / np.abs(m_pin).max())
    print(f"\nmass matrix: worst relative difference {worst:.2e} over {len(states)} states")
    assert worst <= 1e-14


def test_pinocchio_forward_dynamics_agrees(setup):
    m, model, mech, states = setup
    worst, worst_state, iters = 0.0, None, []
    for q, theta_dot, tau in states:
        theta_ddot = model.forward_dynamics(q, theta_dot, tau)
        v_rel = mech.rel(rrr3.j_q_theta(m, q) @ theta_dot)
        ddq, _, prox = mech.dynamics(mech.rel(q.q), v_rel, mech.torques(tau))
        iters.append(prox.iter)
        expected = mech.theta(ddq)
        rel = np.abs(theta_ddot - expected).max() / np.abs(expected).max()
        if rel > worst:
            worst, worst_state = rel, (q, theta_dot, tau, theta_ddot, expected)
    print(f"\nθ̈: worst relative difference {worst:.2e} over {len(states)} states "
          f"(Pinocchio proximal iterations {min(iters)}..{max(iters)}, μ = {PROX_MU:g})")
    q, theta_dot, tau, got, expected = worst_state
    assert worst <= REL_TOL, (
        f"rrr3 θ̈ = {got!r} vs Pinocchio {expected!r} at {describe(q, theta_dot, tau)}")


def test_pinocchio_joint_forces_agree(setup):
    m, model, mech, states = setup
    worst, worst_state = 0.0, None
    for q, theta_dot, tau in states:
        sol = model.multipliers(q, theta_dot, tau)
        ours = sol.joint_force_on_platform_n[1:]  # p2, p3: force of leg 2, 3 on the platform
        v_rel = mech.rel(rrr3.j_q_theta(m, q) @ theta_dot)
        ddq, forces, _ = mech.dynamics(mech.rel(q.q), v_rel, mech.torques(tau))
        assert np.abs(forces[:, 2]).max() == 0.0, "no out-of-plane contact force"
        theirs = forces[:, :2]
        rel = np.abs(ours - theirs).max() / np.abs(theirs).max()
        # the multiplier form's θ̈ is the reduced model's (same KKT system, other solve)
        expected = mech.theta(ddq)
        assert np.abs(sol.theta_ddot - expected).max() <= REL_TOL * np.abs(expected).max()
        if rel > worst:
            worst, worst_state = rel, (q, theta_dot, tau, ours, theirs)
    print(f"\njoint forces at p2, p3: worst relative difference {worst:.2e} "
          f"over {len(states)} states")
    q, theta_dot, tau, ours, theirs = worst_state
    assert worst <= REL_TOL, (
        f"rrr3 forces {ours.tolist()!r} vs Pinocchio {theirs.tolist()!r} at "
        f"{describe(q, theta_dot, tau)}")


def test_pinocchio_platform_leg_choice_does_not_change_the_reduced_model(setup):
    m, _, mech, states = setup
    for leg in (2, 3):
        other = rrr3.Model(m, platform_leg=leg)
        for q, theta_dot, tau in states[:10]:
            v_rel = mech.rel(rrr3.j_q_theta(m, q) @ theta_dot)
            ddq, _, _ = mech.dynamics(mech.rel(q.q), v_rel, mech.torques(tau))
            expected = mech.theta(ddq)
            got = other.forward_dynamics(q, theta_dot, tau)
            assert np.abs(got - expected).max() <= REL_TOL * np.abs(expected).max()
