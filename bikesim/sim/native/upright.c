/* bikesim's upright start in native code: a bicycle's pose and velocities on the knife-edge
 * constraint manifold, for every environment reset (bikesim/sim/upright.py holds the same
 * computation in Python, its cross-check and the fallback where no library is built).
 *
 * bikesim_upright_pose: with the rear frame's free joint at (0, 0, z) and its orientation
 * q = q0 * (cos b/2, 0, sin b/2, 0) -- q0 the heading and lean given, b MuJoCo's rotation about
 * the frame's own y axis, the rear axle -- solve (b, z) for both wheels' lowest rim points on the
 * ground by Newton's method:
 *
 *      h = c_z + r d_z / |d|,  d = (a_z a_x, a_z a_y, a_z^2 - 1)          (a the wheel's axle)
 *      dh/dz = 1,  dh/db = (a_R x (p - c_R))_z                         (the envelope theorem)
 *
 * A wheel lying flat (|d| < flat) counts as on the ground with no slope, as in Python.  The
 * pose and its kinematics are left in d; the lowest rim points in out[0..5].
 *
 * bikesim_upright_velocity: qvel = G u with u = (the six unknowns, then the three given
 * rates): the six rolling rows J G u = 0 solved for the unknowns (Gaussian elimination with
 * partial pivoting), J the point Jacobian at each lowest rim point.
 *
 * The parameters (prm), built by bikesim/sim/upright.py (bikesim.sim.layout.UPRIGHT: the
 * UP_* offsets of the generated bikesim_layout.h):
 *
 *      [free_qposadr, steer_qposadr, rear_body, front_body, radius[2], z0, steer, q0[4],
 *       converged, on_ground, flat]
 */
#include <math.h>
#include <mujoco/mujoco.h>

#include "bikesim_layout.h"

#define UPRIGHT_MAX_NV 64


/* Heights and pitch slopes of both lowest rim points at (b, z); their points into p. */
static void heights(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum b, mjtNum z, mjtNum h[2],
                    mjtNum slope[2], mjtNum p[6]) {
  int fq = (int)prm[UP_FREE];
  mjtNum pitch[4] = {cos(0.5 * b), 0.0, sin(0.5 * b), 0.0};
  d->qpos[fq + 2] = z;
  mju_mulQuat(d->qpos + fq + 3, prm + UP_Q0, pitch);
  d->qpos[(int)prm[UP_STEER]] = prm[UP_STEER_ANGLE];
  mj_kinematics(m, d);
  int rear = (int)prm[UP_REAR];
  const mjtNum* cR = d->xpos + 3 * rear;
  const mjtNum* RR = d->xmat + 9 * rear;
  for (int i = 0; i < 2; i++) {
    int body = (int)prm[UP_REAR + i];
    mjtNum radius = prm[UP_RADII + i];
    const mjtNum* c = d->xpos + 3 * body;
    const mjtNum* R = d->xmat + 9 * body;
    mjtNum ax = R[1], ay = R[4], az = R[7]; /* the axle: the body's y axis */
    mjtNum dx = az * ax, dy = az * ay, dz = az * az - 1.0;
    mjtNum norm = sqrt(dx * dx + dy * dy + dz * dz);
    if (norm < prm[UP_FLAT]) {
      h[i] = slope[i] = 0.0;
      continue;
    }
    p[3 * i] = c[0] + radius * dx / norm;
    p[3 * i + 1] = c[1] + radius * dy / norm;
    p[3 * i + 2] = c[2] + radius * dz / norm;
    h[i] = p[3 * i + 2];
    slope[i] = RR[1] * (p[3 * i + 1] - cR[1]) - RR[4] * (p[3 * i] - cR[0]);
  }
}

/* 0 on the ground; 1 if no configuration puts both wheels there. */
int bikesim_upright_pose(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum* out) {
  mjtNum b = 0.0, z = prm[UP_Z0], h[2], slope[2];
  heights(m, d, prm, b, z, h, slope, out);
  for (int it = 0; it < 30; it++) {
    if (fmax(fabs(h[0]), fabs(h[1])) < prm[UP_CONVERGED]) break;
    /* [[slope_R, 1], [slope_F, 1]] (db, dz) = -(h_R, h_F) */
    mjtNum db = (h[1] - h[0]) / (slope[0] - slope[1]);
    mjtNum dz = -h[0] - slope[0] * db;
    b += db;
    z += dz;
    heights(m, d, prm, b, z, h, slope, out);
    if (fmax(fabs(db), fabs(dz)) < 1e-16) break;
  }
  return fmax(fabs(h[0]), fabs(h[1])) < prm[UP_ON_GROUND] ? 0 : 1;
}

/* qvel = G u (G: nv x 9, row-major; given: u[6..8]); 0, or 1 for a singular system.  Needs
 * the position stage at the points (mj_comPos is run here). */
int bikesim_upright_velocity(const mjModel* m, mjData* d, const mjtNum* prm, const mjtNum* points,
                             const mjtNum* G, const mjtNum* given) {
  int nv = m->nv;
  if (nv > UPRIGHT_MAX_NV) return 1;
  mjtNum J[6 * UPRIGHT_MAX_NV], jacr[3 * UPRIGHT_MAX_NV], JG[6 * 9], A[36], x[6], u[9];
  mj_comPos(m, d);
  for (int i = 0; i < 2; i++) {
    int body = (int)prm[UP_REAR + i];
    const mjtNum* R = d->xmat + 9 * body;
    mjtNum az = R[7], dx = az * R[1], dy = az * R[4], dz = az * az - 1.0;
    if (sqrt(dx * dx + dy * dy + dz * dz) < prm[UP_FLAT])
      mju_zero(J + 3 * i * nv, 3 * nv);
    else
      mj_jac(m, d, J + 3 * i * nv, jacr, points + 3 * i, body);
  }
  mju_mulMatMat(JG, J, G, 6, nv, 9);
  for (int r = 0; r < 6; r++) { /* A x = -JG_given u_given */
    x[r] = 0.0;
    for (int k = 0; k < 3; k++) x[r] -= JG[9 * r + 6 + k] * given[k];
    for (int k = 0; k < 6; k++) A[6 * r + k] = JG[9 * r + k];
  }
  for (int col = 0; col < 6; col++) {
    int pivot = col;
    for (int r = col + 1; r < 6; r++)
      if (fabs(A[6 * r + col]) > fabs(A[6 * pivot + col])) pivot = r;
    if (!(fabs(A[6 * pivot + col]) > 0.0)) return 1;
    if (pivot != col) {
      for (int k = 0; k < 6; k++) {
        mjtNum t = A[6 * col + k];
        A[6 * col + k] = A[6 * pivot + k];
        A[6 * pivot + k] = t;
      }
      mjtNum t = x[col];
      x[col] = x[pivot];
      x[pivot] = t;
    }
    for (int r = col + 1; r < 6; r++) {
      mjtNum f = A[6 * r + col] / A[6 * col + col];
      for (int k = col; k < 6; k++) A[6 * r + k] -= f * A[6 * col + k];
      x[r] -= f * x[col];
    }
  }
  for (int r = 5; r >= 0; r--) {
    for (int k = r + 1; k < 6; k++) x[r] -= A[6 * r + k] * x[k];
    x[r] /= A[6 * r + r];
  }
  for (int k = 0; k < 6; k++) u[k] = x[k];
  for (int k = 0; k < 3; k++) u[6 + k] = given[k];
  mju_mulMatVec(d->qvel, G, u, nv, 9);
  return 0;
}
