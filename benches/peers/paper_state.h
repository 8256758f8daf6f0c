/* The paper's 3-RRR (Nasa & Bandyopadhyay, section 5, with rrr3's conventions:
 * docs/model.md §1.2, §2.2, §10) and its start state: the inverse kinematics of
 * (x, y, alpha) = (0.23, 0.20, 0) in working mode "+-+", at rest.
 * Shared by mujoco_bench.c and pinocchio_bench.cpp. Plain C99. */
#ifndef RRR3_PAPER_STATE_H
#define RRR3_PAPER_STATE_H
#include <math.h>

#define RRR3_B 0.54
static const double rrr3_base[3][2] = {
    {0.0, 0.0}, {0.54, 0.0}, {0.27, 0.4676537180435969}}; /* b*sqrt(3)/2 */
static const double rrr3_a = 0.135;                  /* platform side, b/4 */
static const double rrr3_l = 0.25;                   /* active links */
static const double rrr3_r = 0.16666666666666666;    /* passive links, 1/6 */
static const double rrr3_m_active = 0.468, rrr3_i_active = 0.0024;
static const double rrr3_m_passive = 0.312, rrr3_i_passive = 0.0007;
static const double rrr3_m_platform = 0.234, rrr3_i_platform = 0.0003;
static const int rrr3_mode[3] = {+1, -1, +1};        /* "+-+" */

/* Vertex k of the platform in its own frame: (0,0), (a,0), (a/2, a*sqrt(3)/2). */
static inline void rrr3_vertex(int k, double v[2]) {
  const double a = rrr3_a;
  v[0] = k == 0 ? 0.0 : (k == 1 ? a : a / 2);
  v[1] = k == 2 ? a * sqrt(3.0) / 2 : 0.0;
}
/* Centroid in the platform frame. */
static inline void rrr3_centroid(double g[2]) {
  g[0] = rrr3_a / 2;
  g[1] = rrr3_a / (2 * sqrt(3.0));
}

/* IK (docs/model.md §2.2): absolute angles q = (th1, th2, th3, ph1, ph2, ph3, alpha).
 * Returns 0 on success. */
static inline int rrr3_ik(double x, double y, double alpha, double q[7]) {
  double g[2];
  rrr3_centroid(g);
  const double c = cos(alpha), s = sin(alpha), l = rrr3_l, r = rrr3_r;
  for (int i = 0; i < 3; i++) {
    double v[2];
    rrr3_vertex(i, v);
    const double ox = v[0] - g[0], oy = v[1] - g[1];
    const double px = x + c * ox - s * oy, py = y + s * ox + c * oy;
    const double dx = px - rrr3_base[i][0], dy = py - rrr3_base[i][1];
    const double dn = sqrt(dx * dx + dy * dy);
    const double cg = (l * l + dn * dn - r * r) / (2 * l * dn);
    if (!(cg >= -1.0 && cg <= 1.0)) return 1;
    const double th = atan2(dy, dx) - rrr3_mode[i] * acos(cg);
    q[i] = th;
    q[3 + i] = atan2(dy - l * sin(th), dx - l * cos(th));
  }
  q[6] = alpha;
  return 0;
}

/* The start state: the path's start (0.23, 0.20), alpha = 0. */
static inline int rrr3_start(double q[7]) { return rrr3_ik(0.23, 0.20, 0.0, q); }

/* Relative joint angles of the kinematic tree used by both peers, in tree order
 * (theta1, phi1 - theta1, alpha - phi1, theta2, phi2 - theta2, theta3, phi3 - theta3). */
static inline void rrr3_relative(const double q[7], double rel[7]) {
  rel[0] = q[0]; rel[1] = q[3] - q[0]; rel[2] = q[6] - q[3];
  rel[3] = q[1]; rel[4] = q[4] - q[1];
  rel[5] = q[2]; rel[6] = q[5] - q[2];
}
#endif
