// Pinocchio on the paper's 3-RRR: constraintDynamics (two loop-closure point constraints)
// and, for reference, aba on the open tree, per call.
//
//   pinocchio_bench count CASE N   run CASE N times inside measured() (for callgrind:
//                                  valgrind --tool=callgrind --toggle-collect=measured)
//   pinocchio_bench time           wall time per call of every case (median of repeats)
//   pinocchio_bench check          the state, constraint residuals and joint accelerations
//
// CASE: constraintDynamics | aba | lcaba (the loaded state) | the same with _rest.
// lcaba is Pinocchio 4's loop-constrained ABA (marked "unsupported: the API will change"),
// with the same constraints and proximal settings, on a Data of its own.
// The model is that of tests/python/test_pinocchio.py: seven revolute z joints, three 2-link
// legs from the base pivots, the platform on leg 1's distal end (joint alpha at vertex p1);
// two RigidConstraintModel CONTACT_3D (LOCAL_WORLD_ALIGNED) close leg 2's and leg 3's
// distal ends on the vertices p2, p3 (their z rows vanish: the mechanism is planar).
// No gravity (the plane is horizontal), no Baumgarte correction.
// constraintDynamics uses ProximalSettings(accuracy 1e-12, mu 1e-8, max_iter 3), as the
// performance issue; initConstraintDynamics is called once, outside the measured loop.
// States (both at the paper's start pose, IK of (0.23, 0.20, alpha = 0), mode "+-+"):
//   rest:   v = 0, tau = 0 (the paper's initial state: the proximal loop stops after 1 iteration);
//   loaded: theta_dot = (1, -0.5, 0.8) rad/s with consistent passive rates,
//           tau = (0.1, -0.2, 0.15) N m (the proximal loop runs its 3 iterations).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/loop-constrained-aba.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <tuple>
#include <vector>

extern "C" {
#include "paper_state.h"
}

namespace pin = pinocchio;
using Vec = Eigen::VectorXd;
typedef PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pin::RigidConstraintModel) ConstraintModels;
typedef PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pin::RigidConstraintData) ConstraintDatas;

static pin::Model model;
static pin::Data *data, *data_lcaba;
static ConstraintModels cmodels;
static ConstraintDatas cdatas, cdatas_lcaba;
static Vec q, v, tau;
static int which; // 0 constraintDynamics, 1 aba, 2 lcaba
static long ncalls;
static pin::ProximalSettings prox(1e-12, 1e-8, 3);

static const double THETA_DOT[3] = {1.0, -0.5, 0.8};
static const double TAU[3] = {0.1, -0.2, 0.15};
// tree dof order: theta1, phi1, alpha, theta2, phi2, theta3, phi3
static const int ACT[3] = {0, 3, 5}, PAS[4] = {1, 2, 4, 6};

static pin::SE3 place(double x, double y) {
  return pin::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, 0));
}
static pin::Inertia body(double mass, double cx, double cy, double izz) {
  return pin::Inertia(mass, Eigen::Vector3d(cx, cy, 0), Eigen::Vector3d::Constant(izz).asDiagonal());
}

static void build() {
  model.gravity.setZero();
  pin::JointIndex phi[3], alpha = 0;
  for (int i = 0; i < 3; i++) {
    std::string k = std::to_string(i + 1);
    auto jt = model.addJoint(0, pin::JointModelRZ(), place(rrr3_base[i][0], rrr3_base[i][1]), "theta" + k);
    model.appendBodyToJoint(jt, body(rrr3_m_active, rrr3_l / 2, 0, rrr3_i_active), pin::SE3::Identity());
    phi[i] = model.addJoint(jt, pin::JointModelRZ(), place(rrr3_l, 0), "phi" + k);
    model.appendBodyToJoint(phi[i], body(rrr3_m_passive, rrr3_r / 2, 0, rrr3_i_passive), pin::SE3::Identity());
    if (i == 0) {
      double g[2];
      rrr3_centroid(g);
      alpha = model.addJoint(phi[0], pin::JointModelRZ(), place(rrr3_r, 0), "alpha");
      model.appendBodyToJoint(alpha, body(rrr3_m_platform, g[0], g[1], rrr3_i_platform), pin::SE3::Identity());
    }
  }
  for (int k = 1; k <= 2; k++) {
    double vtx[2];
    rrr3_vertex(k, vtx);
    cmodels.push_back(pin::RigidConstraintModel(pin::CONTACT_3D, model, alpha, place(vtx[0], vtx[1]),
                                                phi[k], place(rrr3_r, 0), pin::LOCAL_WORLD_ALIGNED));
  }
  data = new pin::Data(model);
  for (auto &c : cmodels) cdatas.push_back(pin::RigidConstraintData(c));
  pin::initConstraintDynamics(model, *data, cmodels, cdatas);
  // lcaba (Pinocchio 4's loop-constrained ABA) on its own Data: its joint ordering is set once
  data_lcaba = new pin::Data(model);
  for (auto &c : cmodels) cdatas_lcaba.push_back(pin::RigidConstraintData(c));
  pin::computeJointMinimalOrdering(model, *data_lcaba, cmodels);
}

// The stacked constraint Jacobian (6 x nv) at q.
static Eigen::MatrixXd constraint_jacobian() {
  pin::computeJointJacobians(model, *data, q);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, model.nv);
  for (size_t c = 0; c < cmodels.size(); c++) {
    cmodels[c].calc(model, *data, cdatas[c]);
    Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(3, model.nv);
    cmodels[c].jacobian(model, *data, cdatas[c], Jc);
    J.middleRows(3 * c, 3) = Jc;
  }
  return J;
}

static void set_state(bool loaded) {
  double qa[7], qr[7];
  if (rrr3_start(qa)) { std::fprintf(stderr, "start pose out of reach\n"); std::exit(2); }
  rrr3_relative(qa, qr);
  q = Eigen::Map<Vec>(qr, 7);
  v = Vec::Zero(7);
  tau = Vec::Zero(7);
  if (loaded) {
    Eigen::MatrixXd J = constraint_jacobian();
    const int rows[4] = {0, 1, 3, 4};
    Eigen::Matrix4d A;
    Eigen::Vector4d b;
    for (int i = 0; i < 4; i++) {
      b[i] = 0;
      for (int k = 0; k < 3; k++) b[i] -= J(rows[i], ACT[k]) * THETA_DOT[k];
      for (int k = 0; k < 4; k++) A(i, k) = J(rows[i], PAS[k]);
    }
    Eigen::Vector4d vp = A.partialPivLu().solve(b);
    for (int k = 0; k < 3; k++) { v[ACT[k]] = THETA_DOT[k]; tau[ACT[k]] = TAU[k]; }
    for (int k = 0; k < 4; k++) v[PAS[k]] = vp[k];
  }
}

extern "C" __attribute__((noinline)) void measured() {
  if (which == 0) {
    for (long i = 0; i < ncalls; i++)
      pin::constraintDynamics(model, *data, q, v, tau, cmodels, cdatas, prox);
  } else if (which == 1) {
    for (long i = 0; i < ncalls; i++) pin::aba(model, *data, q, v, tau);
  } else {
    for (long i = 0; i < ncalls; i++)
      pin::lcaba(model, *data_lcaba, q, v, tau, cmodels, cdatas_lcaba, prox);
  }
  __asm__ volatile("" ::: "memory");
}

static bool setup_case(const std::string &name) {
  if (name == "constraintDynamics") { which = 0; set_state(true); }
  else if (name == "aba") { which = 1; set_state(true); }
  else if (name == "constraintDynamics_rest") { which = 0; set_state(false); }
  else if (name == "aba_rest") { which = 1; set_state(false); }
  else if (name == "lcaba") { which = 2; set_state(true); }
  else if (name == "lcaba_rest") { which = 2; set_state(false); }
  else return false;
  return true;
}

static double now_ns() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e9 + t.tv_nsec;
}

int main(int argc, char **argv) {
  build();
  if (argc == 4 && !std::strcmp(argv[1], "count")) {
    if (!setup_case(argv[2])) { std::fprintf(stderr, "unknown case %s\n", argv[2]); return 2; }
    ncalls = std::atol(argv[3]);
    measured();
  } else if (argc == 2 && !std::strcmp(argv[1], "time")) {
    for (const char *c : {"constraintDynamics", "aba", "lcaba", "constraintDynamics_rest", "aba_rest", "lcaba_rest"}) {
      setup_case(c);
      const int repeats = 31;
      std::vector<double> per(repeats);
      ncalls = 4000;
      measured();
      for (int r = 0; r < repeats; r++) {
        double t0 = now_ns();
        measured();
        per[r] = (now_ns() - t0) / ncalls;
      }
      std::sort(per.begin(), per.end());
      std::printf("pinocchio/%s %.3f us (median of %d x %ld calls; min %.3f, max %.3f)\n", c,
                  per[repeats / 2] / 1e3, repeats, ncalls, per[0] / 1e3, per[repeats - 1] / 1e3);
    }
  } else if (argc == 2 && !std::strcmp(argv[1], "check")) {
    std::printf("Pinocchio %s, Eigen %d.%d.%d, nq %d, nv %d, %zu constraints\n", PINOCCHIO_VERSION,
                EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, model.nq, model.nv, cmodels.size());
    for (bool loaded : {false, true}) {
      set_state(loaded);
      pin::forwardKinematics(model, *data, q);
      double gap = 0;
      for (auto &c : cmodels) {
        Eigen::Vector3d d = (data->oMi[c.joint1_id] * c.joint1_placement).translation() -
                            (data->oMi[c.joint2_id] * c.joint2_placement).translation();
        gap = std::max(gap, d.cwiseAbs().maxCoeff());
      }
      double jv = (constraint_jacobian() * v).cwiseAbs().maxCoeff();
      std::printf("%s: q = [", loaded ? "loaded" : "rest");
      for (int k = 0; k < 7; k++) std::printf("%s%.12g", k ? ", " : "", q[k]);
      std::printf("]\n  v = [");
      for (int k = 0; k < 7; k++) std::printf("%s%.12g", k ? ", " : "", v[k]);
      std::printf("]\n  |closure gap| max %.3e m, |J v| max %.3e m/s\n", gap, jv);
      for (auto [acc, mu, it] : {std::tuple{1e-12, 1e-8, 3}, std::tuple{1e-14, 1e-12, 100}}) {
        pin::ProximalSettings s(acc, mu, it);
        Vec a = pin::constraintDynamics(model, *data, q, v, tau, cmodels, cdatas, s);
        std::printf("  theta_ddot (constraintDynamics, mu %g, max_iter %d) = [%.9g, %.9g, %.9g] rad/s^2, "
                    "proximal iterations %d\n", mu, it, a[0], a[3], a[5], s.iter);
      }
      {
        pin::ProximalSettings s(1e-12, 1e-8, 3);
        Vec a = pin::lcaba(model, *data_lcaba, q, v, tau, cmodels, cdatas_lcaba, s);
        std::printf("  theta_ddot (lcaba, mu 1e-08, max_iter 3) = [%.9g, %.9g, %.9g] rad/s^2, "
                    "proximal iterations %d\n", a[0], a[3], a[5], s.iter);
      }
      Vec a = pin::aba(model, *data, q, v, tau);
      std::printf("  open tree (aba, no constraints): theta_ddot = [%.9g, %.9g, %.9g] rad/s^2\n", a[0], a[3], a[5]);
    }
  } else {
    std::fprintf(stderr, "usage: %s count CASE N | time | check\n", argv[0]);
    return 2;
  }
  delete data;
  delete data_lcaba;
  return 0;
}
