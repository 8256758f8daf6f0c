/* MuJoCo on the paper's 3-RRR (rrr3.xml): mj_forward and an RK4 mj_step, per call.
 *
 *   mujoco_bench MODEL.xml count CASE N   run CASE N times inside measured() (for callgrind:
 *                                         valgrind --tool=callgrind --toggle-collect=measured)
 *   mujoco_bench MODEL.xml time           wall time per call of every case (median of repeats)
 *   mujoco_bench MODEL.xml check          the state, constraint violation and joint accelerations
 *
 * CASE: mj_forward | mj_step_rk4 (the loaded state, below) | mj_forward_rest | mj_step_rk4_rest.
 * States, both at the paper's start pose (IK of (0.23, 0.20, alpha = 0), mode "+-+"):
 *   rest:   theta_dot = 0, tau = 0 (the paper's initial state; every constraint force is zero
 *           and MuJoCo's solver returns after 0 iterations);
 *   loaded: theta_dot = (1, -0.5, 0.8) rad/s with consistent passive rates, and
 *           tau = (0.1, -0.2, 0.15) N m, so that the constraint solver does real work.
 * mj_step restores qpos, qvel and time before each call, so every call steps from the same
 * state (the restore, 15 doubles, is counted with it). */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "paper_state.h"

static mjModel *m;
static mjData *d;
static mjtNum qpos0[7], qvel0[7], ctrl0[3];
static int which; /* 0 forward, 1 step */
static long ncalls;

static const double THETA_DOT[3] = {1.0, -0.5, 0.8};
static const double TAU[3] = {0.1, -0.2, 0.15};

/* Passive rates from theta_dot so that the constraint Jacobian annihilates qvel: solve
 * J[:, passive] v_p = -J[:, active] theta_dot over the x, y rows of the two connects. */
static void consistent_velocity(const double thd[3], mjtNum v[7]) {
  mjtNum saved[7];
  mju_copy(saved, d->qvel, 7);
  mju_zero(d->qvel, 7);
  mj_forward(m, d);
  /* dense efc_J: rows x, y, z of close2 then close3, columns tree dof order
   * (theta1, phi1, alpha, theta2, phi2, theta3, phi3) */
  const int act[3] = {0, 3, 5}, pas[4] = {1, 2, 4, 6}, rows[4] = {0, 1, 3, 4};
  double A[4][5];
  for (int i = 0; i < 4; i++) {
    const mjtNum *row = d->efc_J + rows[i] * m->nv;
    double rhs = 0;
    for (int k = 0; k < 3; k++) rhs -= row[act[k]] * thd[k];
    for (int k = 0; k < 4; k++) A[i][k] = row[pas[k]];
    A[i][4] = rhs;
  }
  for (int c = 0; c < 4; c++) { /* Gauss-Jordan with partial pivoting */
    int p = c;
    for (int i = c + 1; i < 4; i++) if (fabs(A[i][c]) > fabs(A[p][c])) p = i;
    for (int k = 0; k < 5; k++) { double t = A[c][k]; A[c][k] = A[p][k]; A[p][k] = t; }
    for (int i = 0; i < 4; i++) if (i != c) {
      double f = A[i][c] / A[c][c];
      for (int k = c; k < 5; k++) A[i][k] -= f * A[c][k];
    }
  }
  mju_zero(v, 7);
  for (int k = 0; k < 3; k++) v[act[k]] = thd[k];
  for (int k = 0; k < 4; k++) v[pas[k]] = A[k][4] / A[k][k];
  mju_copy(d->qvel, saved, 7);
}

static void set_state(int loaded) {
  double q[7];
  if (rrr3_start(q)) { fprintf(stderr, "start pose out of reach\n"); exit(2); }
  rrr3_relative(q, qpos0);
  mju_copy(d->qpos, qpos0, 7);
  mju_zero(d->qvel, 7);
  mju_zero(d->ctrl, 3);
  mju_zero(qvel0, 7);
  mju_zero(ctrl0, 3);
  if (loaded) {
    consistent_velocity(THETA_DOT, qvel0);
    for (int k = 0; k < 3; k++) ctrl0[k] = TAU[k];
  }
  mju_copy(d->qvel, qvel0, 7);
  mju_copy(d->ctrl, ctrl0, 3);
  d->time = 0;
  mj_forward(m, d); /* warm start as in a running simulation */
}

__attribute__((noinline)) void measured(void) {
  if (which == 0) {
    for (long i = 0; i < ncalls; i++) mj_forward(m, d);
  } else {
    for (long i = 0; i < ncalls; i++) {
      mju_copy(d->qpos, qpos0, 7);
      mju_copy(d->qvel, qvel0, 7);
      d->time = 0;
      mj_step(m, d);
    }
  }
  __asm__ volatile("" ::: "memory");
}

static int setup_case(const char *name) {
  m->opt.integrator = mjINT_RK4; /* also in rrr3.xml; mj_forward does not depend on it */
  m->opt.timestep = 1e-4;
  if (!strcmp(name, "mj_forward")) { which = 0; set_state(1); }
  else if (!strcmp(name, "mj_step_rk4")) { which = 1; set_state(1); }
  else if (!strcmp(name, "mj_forward_rest")) { which = 0; set_state(0); }
  else if (!strcmp(name, "mj_step_rk4_rest")) { which = 1; set_state(0); }
  else return 1;
  return 0;
}

static double now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e9 + t.tv_nsec;
}
static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  if (argc < 3) { fprintf(stderr, "usage: %s MODEL.xml count CASE N | time | check\n", argv[0]); return 2; }
  char err[1000] = "";
  m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) { fprintf(stderr, "mj_loadXML: %s\n", err); return 2; }
  d = mj_makeData(m);
  if (!strcmp(argv[2], "count") && argc == 5) {
    if (setup_case(argv[3])) { fprintf(stderr, "unknown case %s\n", argv[3]); return 2; }
    ncalls = atol(argv[4]);
    measured();
  } else if (!strcmp(argv[2], "time")) {
    const char *cases[] = {"mj_forward", "mj_step_rk4", "mj_forward_rest", "mj_step_rk4_rest"};
    for (int c = 0; c < 4; c++) {
      setup_case(cases[c]);
      enum { REPEATS = 31 };
      double per[REPEATS];
      ncalls = which == 0 ? 4000 : 1000;
      measured(); /* warm up */
      for (int r = 0; r < REPEATS; r++) {
        double t0 = now_ns();
        measured();
        per[r] = (now_ns() - t0) / ncalls;
      }
      qsort(per, REPEATS, sizeof per[0], cmp);
      printf("mujoco/%s %.3f us (median of %d x %ld calls; min %.3f, max %.3f)\n", cases[c],
             per[REPEATS / 2] / 1e3, REPEATS, ncalls, per[0] / 1e3, per[REPEATS - 1] / 1e3);
    }
  } else if (!strcmp(argv[2], "check")) {
    printf("MuJoCo %s, nq %d, nv %d, neq %d, nefc (after forward) ", mj_versionString(), m->nq, m->nv, m->neq);
    for (int loaded = 0; loaded < 2; loaded++) {
      set_state(loaded);
      mj_forward(m, d);
      if (!loaded) printf("%d, integrator %d, solver %d\n", d->nefc, m->opt.integrator, m->opt.solver);
      double viol = 0, jv = 0;
      for (int i = 0; i < d->nefc; i++) viol = fmax(viol, fabs(d->efc_pos[i]));
      for (int i = 0; i < d->nefc; i++) {
        double s = 0;
        for (int k = 0; k < m->nv; k++) s += d->efc_J[i * m->nv + k] * d->qvel[k];
        jv = fmax(jv, fabs(s));
      }
      printf("%s: qpos = [", loaded ? "loaded" : "rest");
      for (int k = 0; k < 7; k++) printf("%s%.12g", k ? ", " : "", d->qpos[k]);
      printf("]\n  qvel = [");
      for (int k = 0; k < 7; k++) printf("%s%.12g", k ? ", " : "", d->qvel[k]);
      printf("]\n  |constraint violation| max %.3e m, |J qvel| max %.3e m/s, solver iterations %d\n",
             viol, jv, d->solver_niter[0]);
      printf("  theta_ddot (mj_forward) = [%.9g, %.9g, %.9g] rad/s^2\n", d->qacc[0], d->qacc[3], d->qacc[5]);
      /* one RK4 step: violation after it */
      mj_step(m, d);
      viol = 0;
      mj_forward(m, d);
      for (int i = 0; i < d->nefc; i++) viol = fmax(viol, fabs(d->efc_pos[i]));
      printf("  after one RK4 step of 1e-4 s: |constraint violation| max %.3e m\n", viol);
    }
  } else {
    fprintf(stderr, "bad arguments\n");
    return 2;
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
