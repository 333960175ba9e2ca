/* Exact knife-edge rolling constraints as a MuJoCo control callback.
 *
 * Installed as mjcb_control by bikesim (bikesim/sim/native/build.py).  It acts only on models
 * that carry the custom numeric "bikesim_knife_edge"; every other model in the
 * process is left untouched.  The numeric's data are
 *
 *     [nwheel, tau, body_0, radius_0, body_1, radius_1, ..., nconnect,
 *      (body_a, body_b, anchor_a[3], anchor_b[3]) x nconnect]
 *
 * with tau the Baumgarte time constant [s], body_i the wheel body id and radius_i the
 * tyre radius [m]; each connect is a loop closure that keeps the body-fixed points
 * anchor_a (in body_a's frame) and anchor_b (in body_b's frame) together, enforced
 * exactly alongside the rolling constraints (the model's own equality is then disabled).  The mathematics is documented in bikesim/sim/rolling.py, which holds the
 * same computation in Python (the fallback and the cross-check of this file):
 *
 *   contact point  p = c + r u,  u = unit(-n + (n.a) a)         (lowest rim point)
 *   constraint     J qvel = 0,   J = point Jacobian at p        (3 rows per wheel)
 *   derivative     J qacc + Jdot_mat qvel + w x (pdot - J qvel) = 0
 *   multipliers    (J M^-1 J') lambda = rhs - J a_free,  force J' lambda
 *
 * The callback runs after the velocity stage and before actuation, so it computes the
 * actuator forces itself (mj_fwdActuation is idempotent) and adds the constraint force
 * to qfrc_passive, which MuJoCo recomputes at every evaluation (RK4 stages included).
 */
#include <math.h>
#include <mujoco/mujoco.h>

#define MAX_WHEELS 4
#define MAX_CONNECTS 4
#define MAX_ROWS (3 * MAX_WHEELS + 3 * MAX_CONNECTS)

static void cross3(mjtNum res[3], const mjtNum a[3], const mjtNum b[3]) {
  res[0] = a[1] * b[2] - a[2] * b[1];
  res[1] = a[2] * b[0] - a[0] * b[2];
  res[2] = a[0] * b[1] - a[1] * b[0];
}

/* Rows, bias and residuals of the rolling constraints; returns the number of rows. */
int bikesim_knife_edge_rows(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum* J,
                            mjtNum* bias, mjtNum* vel, mjtNum* height) {
  int nv = m->nv, nwheel = (int)prm[0];
  mjtNum jacr[3 * 64], jdot[3 * 64], jrdot[3 * 64];
  if (nv > 64 || nwheel > MAX_WHEELS) return -1;
  for (int i = 0; i < nwheel; i++) {
    int body = (int)prm[2 + 2 * i];
    mjtNum radius = prm[3 + 2 * i];
    const mjtNum* c = d->xpos + 3 * body;
    const mjtNum* R = d->xmat + 9 * body;
    mjtNum a[3] = {R[1], R[4], R[7]};  /* body y axis = axle */
    mjtNum down[3] = {a[2] * a[0], a[2] * a[1], a[2] * a[2] - 1.0};
    mjtNum norm = mju_norm3(down), u[3], p[3], omega[3], v[3], adot[3], ddot[3], udot[3];
    mjtNum rel[3], wxr[3], pdot[3], slide[3], extra[3];
    mjtNum* Ji = J + 3 * i * nv;
    for (int k = 0; k < 3; k++) {
      u[k] = down[k] / norm;
      p[k] = c[k] + radius * u[k];
    }
    mj_jac(m, d, Ji, jacr, p, body);
    mj_jacDot(m, d, jdot, jrdot, p, body);
    mju_mulMatVec(omega, jacr, d->qvel, 3, nv);
    mju_mulMatVec(v, Ji, d->qvel, 3, nv);
    cross3(adot, omega, a);
    for (int k = 0; k < 3; k++) ddot[k] = adot[2] * a[k] + a[2] * adot[k];
    mjtNum ud = mju_dot3(u, ddot);
    for (int k = 0; k < 3; k++) {
      udot[k] = (ddot[k] - ud * u[k]) / norm;
      rel[k] = p[k] - c[k];
    }
    cross3(wxr, omega, rel);
    for (int k = 0; k < 3; k++) {
      pdot[k] = v[k] - wxr[k] + radius * udot[k];
      slide[k] = pdot[k] - v[k];
    }
    cross3(extra, omega, slide);
    mju_mulMatVec(bias + 3 * i, jdot, d->qvel, 3, nv);
    for (int k = 0; k < 3; k++) {
      bias[3 * i + k] += extra[k];
      vel[3 * i + k] = v[k];
    }
    height[i] = p[2];
  }
  return 3 * nwheel;
}

/* Rows of the connect (loop-closure) constraints: p1 - p2 = 0 for two body-fixed points.
 * Writes J rows, the bias Jdot qvel, the velocity and the position residuals. */
static int connect_rows(const mjModel* m, mjData* d, const mjtNum* c, int nconnect, mjtNum* J,
                        mjtNum* bias, mjtNum* vel, mjtNum* pos) {
  int nv = m->nv;
  mjtNum jacp[3 * 64], jacr[3 * 64], jdot[3 * 64], jrdot[3 * 64], a2[3];
  for (int i = 0; i < nconnect; i++, c += 8) {
    int body[2] = {(int)c[0], (int)c[1]};
    mjtNum point[2][3];
    for (int s = 0; s < 2; s++) {
      mju_mulMatVec3(point[s], d->xmat + 9 * body[s], c + 2 + 3 * s);
      mju_addTo3(point[s], d->xpos + 3 * body[s]);
    }
    mjtNum* Ji = J + 3 * i * nv;
    mj_jac(m, d, Ji, jacr, point[0], body[0]);
    mj_jac(m, d, jacp, jacr, point[1], body[1]);
    mju_subFrom(Ji, jacp, 3 * nv);
    mju_mulMatVec(vel + 3 * i, Ji, d->qvel, 3, nv);
    mj_jacDot(m, d, jdot, jrdot, point[0], body[0]);
    mju_mulMatVec(bias + 3 * i, jdot, d->qvel, 3, nv);
    mj_jacDot(m, d, jdot, jrdot, point[1], body[1]);
    mju_mulMatVec(a2, jdot, d->qvel, 3, nv);
    mju_subFrom3(bias + 3 * i, a2);
    mju_sub3(pos + 3 * i, point[0], point[1]);
    /* Express the three rows in body_a's axes: for a planar loop its out-of-plane row then
     * vanishes identically (exact on the constraint manifold, where the rotation's own
     * derivative terms multiply zero residuals). */
    const mjtNum* R = d->xmat + 9 * body[0];
    mjtNum rot[3 * 64], tmp[3];
    mju_mulMatTMat(rot, R, Ji, 3, 3, nv);
    mju_copy(Ji, rot, 3 * nv);
    mju_mulMatTVec3(tmp, R, bias + 3 * i);
    mju_copy3(bias + 3 * i, tmp);
    mju_mulMatTVec3(tmp, R, vel + 3 * i);
    mju_copy3(vel + 3 * i, tmp);
    mju_mulMatTVec3(tmp, R, pos + 3 * i);
    mju_copy3(pos + 3 * i, tmp);
  }
  return 3 * nconnect;
}

void bikesim_knife_edge_control(const mjModel* m, mjData* d) {
  int id = mj_name2id(m, mjOBJ_NUMERIC, "bikesim_knife_edge");
  if (id < 0) return;
  const mjtNum* prm = m->numeric_data + m->numeric_adr[id];
  int nv = m->nv, nwheel = (int)prm[0];
  int nconnect = (int)prm[2 + 2 * nwheel];
  int nw = 3 * nwheel, n = nw + 3 * nconnect;
  mjtNum tau = prm[1];
  if (nwheel > MAX_WHEELS || nconnect > MAX_CONNECTS || nv > 64) {
    mju_warning("bikesim_knife_edge: model too large for the knife-edge callback");
    return;
  }
  mj_markStack(d);
  mjtNum* J = mj_stackAllocNum(d, n * nv);
  mjtNum* X = mj_stackAllocNum(d, n * nv);
  mjtNum* A = mj_stackAllocNum(d, n * n);
  mjtNum* qfrc = mj_stackAllocNum(d, nv);
  mjtNum* afree = mj_stackAllocNum(d, nv);
  mjtNum bias[MAX_ROWS], vel[MAX_ROWS], height[MAX_WHEELS], pos[MAX_ROWS];
  mjtNum rhs[MAX_ROWS], lam[MAX_ROWS];
  bikesim_knife_edge_rows(m, d, prm, J, bias, vel, height);
  connect_rows(m, d, prm + 3 + 2 * nwheel, nconnect, J + nw * nv, bias + nw, vel + nw, pos + nw);

  /* Unconstrained acceleration, as mj_fwdAcceleration would compute it. */
  mj_fwdActuation(m, d);
  for (int k = 0; k < nv; k++)
    qfrc[k] = d->qfrc_passive[k] - d->qfrc_bias[k] + d->qfrc_actuator[k] + d->qfrc_applied[k];
  for (int b = 1; b < m->nbody; b++) {  /* xfrc_applied acts at each body's centre of mass */
    const mjtNum* f = d->xfrc_applied + 6 * b;
    if (f[0] || f[1] || f[2] || f[3] || f[4] || f[5])
      mj_applyFT(m, d, f, f + 3, d->xipos + 3 * b, b, qfrc);
  }
  mj_solveM(m, d, afree, qfrc, 1);

  mj_solveM(m, d, X, J, n);  /* rows of X = M^-1 J' */
  mju_mulMatMatT(A, J, X, n, nv, n);
  mju_mulMatVec(rhs, J, afree, n, nv);
  for (int k = 0; k < n; k++) {
    /* Baumgarte feedback: holonomic rows (wheel normals, connects) on velocity and
     * position, the nonholonomic no-slip rows on velocity only. */
    int wheel_normal = k < nw && (k % 3) == 2, holonomic = wheel_normal || k >= nw;
    rhs[k] = -rhs[k] - bias[k] - (holonomic ? 2.0 : 1.0) * vel[k] / tau;
    if (wheel_normal) rhs[k] -= height[k / 3] / (tau * tau);
    if (k >= nw) rhs[k] -= pos[k] / (tau * tau);
  }
  /* A row that vanishes identically -- the out-of-plane row of a planar loop closure --
   * carries no constraint: give it a unit pivot and no multiplier. */
  for (int k = 0; k < n; k++) {
    if (A[k * n + k] < 1e-14) {
      for (int j = 0; j < n; j++) A[k * n + j] = A[j * n + k] = 0.0;
      A[k * n + k] = 1.0;
      rhs[k] = 0.0;
    }
  }
  if (mju_cholFactor(A, n, mjMINVAL) < n) {
    mju_warning("bikesim_knife_edge: singular constraint matrix");
  } else {
    mju_cholSolve(lam, A, rhs, n);
    mju_mulMatTVec(qfrc, J, lam, n, nv);
    mju_addTo(d->qfrc_passive, qfrc, nv);
  }
  mj_freeStack(d);
}
