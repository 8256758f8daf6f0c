"""Sanity check of the peer models from Python (run by run.sh --check with the venv's python):
the joint accelerations theta_ddot of MuJoCo (default soft constraints, and a stiffened
copy) against Pinocchio's constraintDynamics (proximal mu = 1e-12, practically exact) at the
paper's start pose, for three states. Same tree, masses and constraints as the C/C++ benches."""
import os
import numpy as np
import mujoco
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
A, L, R = 0.135, 0.25, 1 / 6
BASE = [(0.0, 0.0), (0.54, 0.0), (0.27, 0.4676537180435969)]
MODE = (1, -1, 1)  # "+-+"
G = np.array([A / 2, A / (2 * np.sqrt(3))])
VERT = np.array([[0, 0], [A, 0], [A / 2, A * np.sqrt(3) / 2]])
ACT, PAS = [0, 3, 5], [1, 2, 4, 6]  # tree dof order theta1 phi1 alpha theta2 phi2 theta3 phi3


def ik(x, y, al):  # docs/model.md §2.2, absolute angles (th1..3, ph1..3, alpha)
    rot = np.array([[np.cos(al), -np.sin(al)], [np.sin(al), np.cos(al)]])
    th, ph = np.zeros(3), np.zeros(3)
    for i in range(3):
        d = np.array([x, y]) + rot @ (VERT[i] - G) - BASE[i]
        dn = np.linalg.norm(d)
        th[i] = np.arctan2(d[1], d[0]) - MODE[i] * np.arccos((L * L + dn * dn - R * R) / (2 * L * dn))
        e = d - L * np.array([np.cos(th[i]), np.sin(th[i])])
        ph[i] = np.arctan2(e[1], e[0])
    return np.r_[th, ph, al]


def relative(q):
    return np.array([q[0], q[3] - q[0], q[6] - q[3], q[1], q[4] - q[1], q[2], q[5] - q[2]])


def pinocchio_model():
    model = pin.Model()
    model.gravity = pin.Motion.Zero()
    pl = lambda x, y: pin.SE3(np.eye(3), np.array([x, y, 0.0]))
    bd = lambda m, c, i: pin.Inertia(m, np.array([c[0], c[1], 0.0]), np.diag([i] * 3))
    ids = {}
    for i in range(3):
        jt = model.addJoint(0, pin.JointModelRZ(), pl(*BASE[i]), f"theta{i + 1}")
        model.appendBodyToJoint(jt, bd(0.468, (L / 2, 0), 0.0024), pin.SE3.Identity())
        jp = model.addJoint(jt, pin.JointModelRZ(), pl(L, 0), f"phi{i + 1}")
        model.appendBodyToJoint(jp, bd(0.312, (R / 2, 0), 0.0007), pin.SE3.Identity())
        ids[i] = jp
        if i == 0:
            ja = model.addJoint(jp, pin.JointModelRZ(), pl(R, 0), "alpha")
            model.appendBodyToJoint(ja, bd(0.234, G, 0.0003), pin.SE3.Identity())
    cm = pin.StdVec_RigidConstraintModel()
    for k in (1, 2):
        cm.append(pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, ja, pl(*VERT[k]),
                                           ids[k], pl(R, 0), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))
    data = model.createData()
    cd = pin.StdVec_RigidConstraintData()
    for c in cm:
        cd.append(c.createData())
    pin.initConstraintDynamics(model, data, cm, cd)
    return model, data, cm, cd


def main():
    model, data, cm, cd = pinocchio_model()
    qr = relative(ik(0.23, 0.20, 0.0))
    pin.computeJointJacobians(model, data, qr)
    for c, d in zip(cm, cd):
        c.calc(model, data, d)
    jac = pin.getConstraintsJacobian(model, data, cm, cd)[[0, 1, 3, 4]]
    mj = mujoco.MjModel.from_xml_path(os.path.join(HERE, "rrr3.xml"))
    stiff = mujoco.MjModel.from_xml_path(os.path.join(HERE, "rrr3.xml"))
    stiff.eq_solimp[:, :3] = [0.9999, 0.9999, 0.001]
    stiff.eq_solref[:] = [2e-4, 1.0]
    print(f"MuJoCo {mujoco.__version__}, Pinocchio {pin.__version__}; q (tree order) = {qr}")
    cases = {
        "rest, tau = 0 (the paper's initial state)": ([0, 0, 0], [0, 0, 0]),
        "rest, tau = (0.1, -0.2, 0.15)": ([0, 0, 0], [0.1, -0.2, 0.15]),
        "theta_dot = (1, -0.5, 0.8), tau = 0": ([1, -0.5, 0.8], [0, 0, 0]),
        "loaded: theta_dot = (1, -0.5, 0.8), tau = (0.1, -0.2, 0.15)": ([1, -0.5, 0.8], [0.1, -0.2, 0.15]),
    }
    for name, (thd, tau) in cases.items():
        thd, tau = np.array(thd, float), np.array(tau, float)
        v = np.zeros(7)
        v[ACT] = thd
        v[PAS] = -np.linalg.solve(jac[:, PAS], jac[:, ACT] @ thd)
        t = np.zeros(7)
        t[ACT] = tau
        prox = pin.ProximalSettings(1e-14, 1e-12, 100)
        exact = np.array(pin.constraintDynamics(model, data, qr, v, t, cm, cd, prox))[ACT]
        prox3 = pin.ProximalSettings(1e-12, 1e-8, 3)
        p3 = np.array(pin.constraintDynamics(model, data, qr, v, t, cm, cd, prox3))[ACT]
        print(f"{name}\n  Pinocchio constraintDynamics mu 1e-12: theta_ddot = {exact} ({prox.iter} iterations)")
        print(f"  Pinocchio constraintDynamics mu 1e-8, 3 it: {p3} ({prox3.iter} iterations)")
        for label, m in (("MuJoCo default soft constraints", mj), ("MuJoCo stiffened (solimp 0.9999, solref 2e-4)", stiff)):
            d = mujoco.MjData(m)
            d.qpos[:], d.qvel[:], d.ctrl[:] = qr, v, tau
            mujoco.mj_forward(m, d)
            got = d.qacc[ACT]
            diff = np.abs(got - exact).max()
            scale = np.abs(exact).max()
            rel = f", {diff / scale:.2e} of max |exact|" if scale > 0 else ""
            print(f"  {label}: {got}  (max |diff| {diff:.2e} rad/s^2{rel}; "
                  f"|efc_pos| max {np.abs(d.efc_pos).max():.1e} m, {d.solver_niter[0]} solver iterations)")


if __name__ == "__main__":
    main()
