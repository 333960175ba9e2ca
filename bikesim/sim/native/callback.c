/* bikesim's native control callback: the exact contact mode's constraints and the unmanned
 * bicycle's mechanism servo, inside MuJoCo's pipeline.
 *
 * Installed as mjcb_control by bikesim (bikesim/sim/native/build.py).  It acts only on models
 * that carry its custom numerics; every other model in the process is left untouched.
 *
 * 1. "bikesim_servo" (the unmanned bicycle with its mechanism command; both contact modes):
 *    the command, the control of a force-free actuator, is realized through the four
 *    mechanism actuators as bikesim.mechanism.servo.PlatformServo.efforts does in Python --
 *    platform pose from the closed-form forward kinematics, its rates through the Jacobian's
 *    least-squares inverse, the servo law per pose coordinate (stiffness towards the held
 *    pose plus the command's target, damping, the command's force, the load's weight),
 *    minimum-norm limit-weighted efforts, scaled down together beyond a limit -- and written
 *    to their controls.  Like the Python realization the efforts are computed from the
 *    state at the start of each physics step and held over it: with RK4 the callback runs at
 *    each of the four stages, and the intermediate ones (recognized by their times,
 *    bookkept in d->userdata) keep the controls.  The numeric's data:
 *
 *        [cmd_actuator, actuator[4], qposadr[4], dofadr[4], psi_offset, b, a, L, h0,
 *         limit[4], stiffness[3], damping[3], hold[3], command_target[3], command_force[3],
 *         weight]
 *
 *    at the offsets SV_* of the generated bikesim_layout.h (bikesim.sim.layout.SERVO).
 *
 * 2. "bikesim_knife_edge" (the exact contact mode): the knife-edge rolling constraints of the
 *    wheels, the loop closures (connects) and joint limits, solved together for the
 *    constraint forces, which are added to qfrc_passive.  The numeric's data:
 *
 *        [nwheel, tau, (body, radius) x nwheel, nconnect,
 *         (body_a, body_b, anchor_a[3], anchor_b[3]) x nconnect,
 *         nlimit, (qposadr, dofadr, lower, upper) x nlimit, flat, engage, unilateral]
 *
 *    tau is the Baumgarte time constant [s]; each connect keeps the body-fixed points
 *    anchor_a and anchor_b together (the model's own equality is then disabled), each limit
 *    keeps a hinge or slide within [lower, upper] (the model's own limits are then off).
 *    The mathematics is documented in bikesim/sim/rolling.py, which holds the same
 *    computation in Python (the cross-check of this file):
 *
 *      contact point  p = c + r u,  u = unit(-n + (n.a) a)         (lowest rim point)
 *      constraint     J qvel = 0,   J = point Jacobian at p        (3 rows per wheel)
 *      derivative     J qacc + Jdot_mat qvel + w x (pdot - J qvel) = 0
 *      multipliers    (J M^-1 J') lambda = rhs - J a_free,  force J' lambda
 *
 *    A wheel lying flat has no rolling direction, so a wheel takes part only while
 *    |-n + (n.a) a| >= flat (its plane more than asin(flat) from the ground's) and its
 *    contact point is within `engage` of the ground (above or below: a wheel that has sunk
 *    deeper, landing hard while released, is pushed back up by MuJoCo's tyre contact
 *    first, instead of by a violent position feedback).  The Whipple model's contact is
 *    bilateral; with `unilateral` set, a wheel is also released when the solve asks the
 *    ground to pull it down (normal multiplier < 0).  A limit takes part while the joint is
 *    at or beyond its bound and releases when its multiplier would pull.  A released wheel
 *    is left to MuJoCo's own tyre contact.
 *
 * The callback runs after the velocity stage and before actuation, so it computes the
 * actuator forces itself (mj_fwdActuation is idempotent).  It never prints: a singular
 * solve or mechanism pose is recorded in d->userdata (status, time), which bikesim reads
 * after each step and reports.
 */
#include <math.h>
#include <mujoco/mujoco.h>

#include "bikesim_layout.h"

#define MAX_WHEELS 4
#define MAX_CONNECTS 4
#define MAX_LIMITS 8
#define MAX_ROWS (3 * MAX_WHEELS + 3 * MAX_CONNECTS + MAX_LIMITS)
#define MAX_NV 64

/* The layouts (userdata slots UD_*, the servo numeric SV_*, row kinds ROW_*, STATUS_*,
 * EMPTY_ROW) come from bikesim/sim/layout.py, which generates this header at build
 * time; the library reports its hash back to the loader. */
int bikesim_layout_hash(void) { return BIKESIM_LAYOUT_HASH; }

static void fail(const mjModel* m, mjData* d, int status) {
  if (m->nuserdata >= UD_SIZE && d->userdata[UD_STATUS] == 0) {
    d->userdata[UD_STATUS] = status;
    d->userdata[UD_STATUS_TIME] = d->time;
  }
}

static void cross3(mjtNum res[3], const mjtNum a[3], const mjtNum b[3]) {
  res[0] = a[1] * b[2] - a[2] * b[1];
  res[1] = a[2] * b[0] - a[0] * b[2];
  res[2] = a[0] * b[1] - a[1] * b[0];
}

/* ---------------------------------------------------------------------------------------- */
/* The mechanism servo.                                                                     */

/* Whether the efforts are to be computed now: always but for RK4's intermediate stages. */
static int step_start(const mjModel* m, mjData* d) {
  if (m->opt.integrator != mjINT_RK4) return 1;
  mjtNum t = d->time, h = m->opt.timestep, tol = 1e-9 * h;
  mjtNum* ud = d->userdata;
  if (fabs(t - ud[UD_SERVO_TIME]) <= tol) { /* the step start again (a forward of that state) */
    ud[UD_SERVO_STAGE4] = 0;
    return 1;
  }
  if (t > ud[UD_SERVO_TIME] + tol && t < ud[UD_SERVO_TIME] + h - tol) return 0; /* stages 2, 3 */
  if (fabs(t - (ud[UD_SERVO_TIME] + h)) <= tol && ud[UD_SERVO_STAGE4] == 0) { /* stage 4 */
    ud[UD_SERVO_STAGE4] = 1;
    return 0;
  }
  ud[UD_SERVO_TIME] = t; /* the next step's start, or a state set elsewhere */
  ud[UD_SERVO_STAGE4] = 0;
  return 1;
}

/* Solve the symmetric positive definite 3x3 system S x = r; 0 if S is (nearly) singular. */
static int solve3(mjtNum S[9], mjtNum x[3], const mjtNum r[3]) {
  if (mju_cholFactor(S, 3, mjMINVAL) < 3) return 0;
  mju_cholSolve(x, S, r, 3);
  return 1;
}

/* The platform pose (u, w, B) and its rates from the mechanism's joint state, into pose[6],
 * and the velocity Jacobian into J (4x3); 0 at a singular pose.  The servo's first part, and
 * what the motion row (motion.c) reports of the platform. */
int bikesim_platform(const mjData* d, const mjtNum* prm, mjtNum pose[6], mjtNum J[12]) {
  const mjtNum *qadr = prm + SV_QPOSADR, *dadr = prm + SV_DOFADR;
  mjtNum psi0 = prm[SV_PSI0], b = prm[SV_B], a = prm[SV_A], L = prm[SV_L], h0 = prm[SV_H0];
  mjtNum q[4], qd[4];
  for (int j = 0; j < 4; j++) {
    q[j] = d->qpos[(int)qadr[j]] + (j < 2 ? psi0 : 0.0);
    qd[j] = d->qvel[(int)dadr[j]];
  }
  /* Forward kinematics (bikesim.mechanism.kinematics.forward_kinematics). */
  mjtNum l1 = L + q[2], l2 = L + q[3];
  mjtNum p1[2] = {-b / 2 + l1 * cos(q[0]), l1 * sin(q[0])};
  mjtNum p2[2] = {b / 2 - l2 * cos(q[1]), l2 * sin(q[1])};
  mjtNum u = 0.5 * (p1[0] + p2[0]), w = 0.5 * (p1[1] + p2[1]) - h0;
  mjtNum B = atan2(-(p2[1] - p1[1]), p2[0] - p1[0]);
  /* Velocity Jacobian J (4x3) = d(psi1, psi2, delta1, delta2)/d(u, w, B) at the pose
   * (bikesim.mechanism.kinematics.velocity_jacobian). */
  mjtNum c = cos(B), s = sin(B), e[2] = {c, -s}, de[2] = {-s, -c};
  mjtNum centre[2] = {u, h0 + w};
  for (int i = 0; i < 2; i++) {
    mjtNum sign = i == 0 ? -1.0 : 1.0; /* P1 = centre - (a/2) e, P2 = centre + (a/2) e */
    mjtNum P[2] = {centre[0] + sign * 0.5 * a * e[0], centre[1] + sign * 0.5 * a * e[1]};
    mjtNum dv[2] = {P[0] - (i == 0 ? -b / 2 : b / 2), P[1]};
    mjtNum len = sqrt(dv[0] * dv[0] + dv[1] * dv[1]), turn = i == 0 ? 1.0 : -1.0;
    if (!(len > mjMINVAL)) return 0; /* a leg of zero length (or a non-finite pose): no Jacobian */
    mjtNum tang[2] = {-dv[1] / (len * len) * turn, dv[0] / (len * len) * turn};
    mjtNum rad[2] = {dv[0] / len, dv[1] / len};
    mjtNum dPB[2] = {sign * 0.5 * a * de[0], sign * 0.5 * a * de[1]};
    /* columns: d/du = (1, 0), d/dw = (0, 1), d/dB = dPB */
    J[3 * i + 0] = tang[0];
    J[3 * i + 1] = tang[1];
    J[3 * i + 2] = tang[0] * dPB[0] + tang[1] * dPB[1];
    J[3 * (2 + i) + 0] = rad[0];
    J[3 * (2 + i) + 1] = rad[1];
    J[3 * (2 + i) + 2] = rad[0] * dPB[0] + rad[1] * dPB[1];
  }
  /* Pose rates: the least-squares solution of J pdot = qd. */
  mjtNum JtJ[9], Jtq[3], pdot[3];
  mju_mulMatTMat(JtJ, J, J, 4, 3, 3);
  mju_mulMatTVec(Jtq, J, qd, 4, 3);
  if (!solve3(JtJ, pdot, Jtq)) return 0;
  pose[0] = u, pose[1] = w, pose[2] = B, pose[3] = pdot[0], pose[4] = pdot[1], pose[5] = pdot[2];
  return 1;
}

static void mechanism_servo(const mjModel* m, mjData* d, const mjtNum* prm) {
  if (!step_start(m, d)) return;
  const int cmd = (int)prm[SV_COMMAND_ACTUATOR];
  const mjtNum* act = prm + SV_ACTUATORS;
  const mjtNum* lim = prm + SV_LIMITS;
  const mjtNum *stiff = prm + SV_STIFFNESS, *damp = prm + SV_DAMPING, *hold = prm + SV_HOLD;
  const mjtNum *target = prm + SV_COMMAND_TARGET, *force = prm + SV_COMMAND_FORCE;
  mjtNum weight = prm[SV_WEIGHT];
  mjtNum* pose = d->userdata + UD_PLATFORM;
  mjtNum J[12];
  if (!bikesim_platform(d, prm, pose, J)) {
    fail(m, d, STATUS_SINGULAR_MECHANISM);
    return;
  }
  /* Minimum-norm limit-weighted efforts for the wrench: efforts = W^2 J S^-1 wrench with
   * S = J' W^2 J, W = diag(limits) (bikesim.mechanism.kinematics.min_norm_efforts). */
  mjtNum S[9] = {0};
  for (int r = 0; r < 3; r++)
    for (int k = 0; k < 3; k++)
      for (int j = 0; j < 4; j++) S[3 * r + k] += J[3 * j + r] * lim[j] * lim[j] * J[3 * j + k];
  mjtNum command = d->ctrl[cmd]; /* clipped to the command actuator's range, as MuJoCo clips */
  if (m->actuator_ctrllimited[cmd]) {
    const mjtNum* range = m->actuator_ctrlrange + 2 * cmd;
    command = command < range[0] ? range[0] : command > range[1] ? range[1] : command;
  }
  /* The servo law, bracketed as bikesim.mechanism.servo.PlatformServo.wrench. */
  mjtNum feed[3] = {0.0, weight, 0.0}, wrench[3];
  for (int i = 0; i < 3; i++)
    wrench[i] = ((force[i] * command + stiff[i] * ((hold[i] + target[i] * command) - pose[i])) -
                 damp[i] * pose[3 + i]) +
                feed[i];
  mjtNum y[3];
  if (!solve3(S, y, wrench)) {
    fail(m, d, STATUS_SINGULAR_MECHANISM);
    return;
  }
  mjtNum effort[4], scale = 1.0;
  for (int j = 0; j < 4; j++) {
    effort[j] = lim[j] * lim[j] * (J[3 * j] * y[0] + J[3 * j + 1] * y[1] + J[3 * j + 2] * y[2]);
    mjtNum ratio = fabs(effort[j]) / lim[j];
    if (!isfinite(ratio)) {
      fail(m, d, STATUS_SINGULAR_MECHANISM);
      return;
    }
    if (ratio > scale) scale = ratio;
  }
  for (int j = 0; j < 4; j++) d->ctrl[(int)act[j]] = effort[j] / scale;
}

/* ---------------------------------------------------------------------------------------- */
/* The exact mode's constraints.                                                            */

/* A wheel's lowest rim point p and the unit u from its centre to it (the axle a, the body's y
 * axis: u = unit(-n + (n.a) a)); returns |-n + (n.a) a|, and computes p and u only where that
 * is at least `flat` (a wheel lying flat has no lowest point to roll on).  The rolling rows'
 * first part, and what the motion row (motion.c) measures the slip at. */
mjtNum bikesim_rim_point(const mjData* d, int body, mjtNum radius, mjtNum flat, mjtNum p[3], mjtNum u[3]) {
  const mjtNum* c = d->xpos + 3 * body;
  const mjtNum* R = d->xmat + 9 * body;
  mjtNum a[3] = {R[1], R[4], R[7]}; /* body y axis = axle */
  mjtNum down[3] = {a[2] * a[0], a[2] * a[1], a[2] * a[2] - 1.0};
  mjtNum norm = mju_norm3(down);
  if (norm < flat) return norm;
  for (int k = 0; k < 3; k++) {
    u[k] = down[k] / norm;
    p[k] = c[k] + radius * u[k];
  }
  return norm;
}

/* Rows, bias and residuals of the rolling constraints of every wheel; flatness[i] is
 * |-n + (n.a) a| (zero for a wheel lying flat, when its rows are not computed). */
static void wheel_rows(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum* J, mjtNum* bias,
                       mjtNum* vel, mjtNum* height, mjtNum* flatness, mjtNum flat) {
  int nv = m->nv, nwheel = (int)prm[0];
  mjtNum jacr[3 * MAX_NV], jdot[3 * MAX_NV], jrdot[3 * MAX_NV];
  for (int i = 0; i < nwheel; i++) {
    int body = (int)prm[2 + 2 * i];
    mjtNum radius = prm[3 + 2 * i];
    const mjtNum* c = d->xpos + 3 * body;
    const mjtNum* R = d->xmat + 9 * body;
    mjtNum a[3] = {R[1], R[4], R[7]}; /* body y axis = axle */
    mjtNum u[3], p[3], omega[3], v[3], adot[3], ddot[3], udot[3];
    mjtNum rel[3], wxr[3], pdot[3], slide[3], extra[3];
    mjtNum* Ji = J + 3 * i * nv;
    mjtNum norm = bikesim_rim_point(d, body, radius, flat, p, u);
    flatness[i] = norm;
    if (norm < flat) { /* lying flat: no lowest rim point to roll on */
      height[i] = 0.0;
      continue;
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
}

/* Rows of the connect (loop-closure) constraints: p1 - p2 = 0 for two body-fixed points.
 * Writes J rows, the bias Jdot qvel, the velocity and the position residuals. */
static void connect_rows(const mjModel* m, mjData* d, const mjtNum* c, int nconnect, mjtNum* J,
                         mjtNum* bias, mjtNum* vel, mjtNum* pos) {
  int nv = m->nv;
  mjtNum jacp[3 * MAX_NV], jacr[3 * MAX_NV], jdot[3 * MAX_NV], jrdot[3 * MAX_NV], a2[3];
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
    mjtNum rot[3 * MAX_NV], tmp[3];
    mju_mulMatTMat(rot, R, Ji, 3, 3, nv);
    mju_copy(Ji, rot, 3 * nv);
    mju_mulMatTVec3(tmp, R, bias + 3 * i);
    mju_copy3(bias + 3 * i, tmp);
    mju_mulMatTVec3(tmp, R, vel + 3 * i);
    mju_copy3(vel + 3 * i, tmp);
    mju_mulMatTVec3(tmp, R, pos + 3 * i);
    mju_copy3(pos + 3 * i, tmp);
  }
}

/* Kinds of constraint rows. */

static void constraints(const mjModel* m, mjData* d, const mjtNum* prm) {
  int nv = m->nv, nwheel = (int)prm[0];
  const mjtNum* cprm = prm + 3 + 2 * nwheel;
  int nconnect = (int)prm[2 + 2 * nwheel];
  const mjtNum* lprm = cprm + 8 * nconnect + 1;
  int nlimit = (int)cprm[8 * nconnect];
  mjtNum flat = lprm[4 * nlimit], engage = lprm[4 * nlimit + 1];
  int unilateral = lprm[4 * nlimit + 2] != 0;
  mjtNum tau = prm[1];
  if (nwheel > MAX_WHEELS || nconnect > MAX_CONNECTS || nlimit > MAX_LIMITS || nv > MAX_NV) {
    fail(m, d, STATUS_TOO_LARGE);
    return;
  }
  int nw = 3 * nwheel, nall = nw + 3 * nconnect + nlimit;
  mj_markStack(d);
  mjtNum* Jall = mj_stackAllocNum(d, nall * nv);
  mjtNum* J = mj_stackAllocNum(d, nall * nv);
  mjtNum* X = mj_stackAllocNum(d, nall * nv);
  mjtNum* A = mj_stackAllocNum(d, nall * nall);
  mjtNum* qfrc = mj_stackAllocNum(d, nv);
  mjtNum* afree = mj_stackAllocNum(d, nv);
  mjtNum bias_all[MAX_ROWS], vel_all[MAX_ROWS], pos_all[MAX_ROWS], height[MAX_WHEELS];
  mjtNum flatness[MAX_WHEELS];
  mjtNum bias[MAX_ROWS], vel[MAX_ROWS], rhs[MAX_ROWS], lam[MAX_ROWS];
  int kind[MAX_ROWS], owner[MAX_ROWS], source[MAX_ROWS], active[MAX_ROWS];
  mju_zero(Jall, nall * nv);
  wheel_rows(m, d, prm, Jall, bias_all, vel_all, height, flatness, flat);
  connect_rows(m, d, cprm, nconnect, Jall + nw * nv, bias_all + nw, vel_all + nw, pos_all + nw);
  for (int k = 0; k < nall; k++) {
    kind[k] = k < nw ? (k % 3 == 2 ? ROW_WHEEL_NORMAL : ROW_WHEEL_TANGENT) : ROW_CONNECT;
    owner[k] = k < nw ? k / 3 : -1;
    active[k] = 1;
  }
  for (int i = 0; i < nwheel; i++) {
    int engaged = flatness[i] >= flat && fabs(height[i]) <= engage;
    for (int k = 3 * i; k < 3 * i + 3; k++) active[k] = engaged;
  }
  for (int j = 0; j < nlimit; j++) {
    const mjtNum* l = lprm + 4 * j;
    int k = nw + 3 * nconnect + j, dof = (int)l[1];
    mjtNum q = d->qpos[(int)l[0]];
    Jall[k * nv + dof] = 1.0;
    bias_all[k] = 0.0;
    vel_all[k] = d->qvel[dof];
    kind[k] = q <= l[2] ? ROW_LOWER : ROW_UPPER;
    pos_all[k] = q <= l[2] ? q - l[2] : q - l[3];
    owner[k] = -1;
    active[k] = q <= l[2] || q >= l[3];
  }

  /* Unconstrained acceleration, as mj_fwdAcceleration would compute it. */
  mj_fwdActuation(m, d);
  for (int k = 0; k < nv; k++)
    qfrc[k] = d->qfrc_passive[k] - d->qfrc_bias[k] + d->qfrc_actuator[k] + d->qfrc_applied[k];
  for (int b = 1; b < m->nbody; b++) { /* xfrc_applied acts at each body's centre of mass */
    const mjtNum* f = d->xfrc_applied + 6 * b;
    if (f[0] || f[1] || f[2] || f[3] || f[4] || f[5])
      mj_applyFT(m, d, f, f + 3, d->xipos + 3 * b, b, qfrc);
  }
  mj_solveM(m, d, afree, qfrc, 1);

  /* The active set: solve, release the unilateral rows whose multipliers would pull, solve
   * again (at most once per row). */
  int n = 0, solved = 0;
  for (int round = 0; round <= nwheel + nlimit; round++) {
    n = 0;
    for (int k = 0; k < nall; k++) {
      if (!active[k]) continue;
      source[n] = k;
      mju_copy(J + n * nv, Jall + k * nv, nv);
      bias[n] = bias_all[k];
      vel[n] = vel_all[k];
      n++;
    }
    if (n == 0) break;
    mj_solveM(m, d, X, J, n); /* rows of X = M^-1 J' */
    mju_mulMatMatT(A, J, X, n, nv, n);
    mju_mulMatVec(rhs, J, afree, n, nv);
    for (int r = 0; r < n; r++) {
      /* Baumgarte feedback: holonomic rows (wheel normals, connects, limits) on velocity
       * and position, the nonholonomic no-slip rows on velocity only. */
      int k = source[r], holonomic = kind[k] != ROW_WHEEL_TANGENT;
      rhs[r] = -rhs[r] - bias[r] - (holonomic ? 2.0 : 1.0) * vel[r] / tau;
      if (kind[k] == ROW_WHEEL_NORMAL) rhs[r] -= height[owner[k]] / (tau * tau);
      if (kind[k] >= ROW_CONNECT) rhs[r] -= pos_all[k] / (tau * tau);
    }
    /* A row that vanishes identically -- the out-of-plane row of a planar loop closure --
     * carries no constraint: give it a unit pivot and no multiplier.  Off the manifold (a
     * residual, an RK4 stage's predicted state) it is not quite zero, so "vanishing" is
     * relative to the largest pivot: a real row's pivot is an inverse effective mass (the
     * smallest here is 2e-2 of the largest), the out-of-plane row's the squared residual
     * over a mass -- solved as a row, that tiny pivot would turn the residual's feedback
     * into huge forces. */
    mjtNum largest = 0.0;
    for (int r = 0; r < n; r++)
      if (A[r * n + r] > largest) largest = A[r * n + r];
    for (int r = 0; r < n; r++) {
      if (A[r * n + r] < EMPTY_ROW * largest) {
        for (int j = 0; j < n; j++) A[r * n + j] = A[j * n + r] = 0.0;
        A[r * n + r] = 1.0;
        rhs[r] = 0.0;
      }
    }
    if (mju_cholFactor(A, n, mjMINVAL) < n) {
      fail(m, d, STATUS_SINGULAR_CONSTRAINTS);
      solved = 0;
      break;
    }
    mju_cholSolve(lam, A, rhs, n);
    solved = 1;
    int released = 0;
    for (int r = 0; r < n; r++) {
      int k = source[r];
      if (kind[k] == ROW_WHEEL_NORMAL && unilateral && lam[r] < 0) { /* the ground would pull */
        for (int j = 3 * owner[k]; j < 3 * owner[k] + 3; j++) active[j] = 0;
        released = 1;
      } else if ((kind[k] == ROW_LOWER && lam[r] < 0) || (kind[k] == ROW_UPPER && lam[r] > 0)) {
        active[k] = 0;
        released = 1;
      }
    }
    if (!released) break;
    solved = 0;
  }
  if (solved && n > 0) {
    mju_mulMatTVec(qfrc, J, lam, n, nv);
    mju_addTo(d->qfrc_passive, qfrc, nv);
  }
  if (m->nuserdata >= UD_SIZE)
    for (int i = 0; i < nwheel && i < 2; i++) {
      d->userdata[UD_ENGAGED + i] = active[3 * i];
      d->userdata[UD_SLIP + i] = flatness[i] >= flat ? sqrt(vel_all[3 * i] * vel_all[3 * i] +
                                                               vel_all[3 * i + 1] * vel_all[3 * i + 1])
                                                      : 0.0;
    }
  mj_freeStack(d);
}

void bikesim_control(const mjModel* m, mjData* d) {
  int servo = mj_name2id(m, mjOBJ_NUMERIC, "bikesim_servo");
  int knife = mj_name2id(m, mjOBJ_NUMERIC, "bikesim_knife_edge");
  if (servo >= 0 && m->nuserdata >= UD_SIZE)
    mechanism_servo(m, d, m->numeric_data + m->numeric_adr[servo]);
  if (knife >= 0) constraints(m, d, m->numeric_data + m->numeric_adr[knife]);
}
