/* bikesim's motion row in native code: what an environment step reads of the simulation --
 * the rear frame's motion in the Meijaard conventions, the time, the tyre slip, the energy,
 * whether a frame geom touches the floor and the mechanism platform -- in one call after the
 * physics steps (bikesim/sim/simulation.py: Simulation.motion_row holds the same in Python,
 * the definition this file is tested against bit for bit).
 *
 * The conventions are those of bikesim/conventions.py, transcribed operation for operation
 * (the same libm functions as Python's math module, no contraction into fused multiply-adds):
 *
 *      R = rear frame xmat (row-major),  s = clamp(R[2,1], -1, 1)
 *      lean = asin(s),  yaw = -atan2(-R[0,1], R[1,1]),  b = atan2(-R[2,0], R[2,2])
 *      (wx, wy, wz) = the free joint's body-frame angular velocity
 *      yaw rate  = -(wz cos b - wx sin b) / cos(lean),  lean rate = wx cos b + wz sin b
 *      (x, y) = (qpos_x, 0 - qpos_y)    (Meijaard ground frame: y right)
 *
 * The slip is measured as the native callback measures it (callback.c: the horizontal speed of
 * the material point at each wheel's lowest rim point, zero for a wheel lying flat), the
 * platform as its servo computes it, the energy is MuJoCo's (mj_energyPos + mj_energyVel).
 * The parameters (prm: bikesim.sim.layout.MOTION_SPEC, the MS_* offsets) and the row
 * (bikesim.sim.layout.MOTION, MO_*) come from the generated bikesim_layout.h.
 *
 * The row needs the state's positions, contacts and mass matrix, not its accelerations: with
 * MOTION_FORWARD it computes those (kinematics, com, tendons, the mass matrix, collisions),
 * about half of an mj_forward, whose acceleration stage -- the constraint solve -- is the
 * costlier half.  The next mj_step computes its whole forward as always.
 */
#include <math.h>
#include <mujoco/mujoco.h>

#include "bikesim_layout.h"

/* callback.c's: a wheel's lowest rim point, the platform's pose and rates. */
mjtNum bikesim_rim_point(const mjData* d, int body, mjtNum radius, mjtNum flat, mjtNum p[3], mjtNum u[3]);
int bikesim_platform(const mjData* d, const mjtNum* prm, mjtNum pose[6], mjtNum J[12]);

/* Flags of bikesim_motion. */
#define MOTION_CHECK 1   /* first report a diverged step (1: a warning or a non-finite state;
                            2: a failure the callback recorded), filling nothing */
#define MOTION_FORWARD 2 /* compute the state's positions, contacts and mass matrix first */
#define MOTION_MAX_NV 64

/* The slip of each wheel of the exact mode's rolling constraints (their bodies, radii and
 * flatness threshold in prm, read from the "bikesim_knife_edge" numeric), into slip[2]. */
static void wheel_slip(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum slip[2]) {
  slip[0] = slip[1] = 0.0;
  if (m->nv > MOTION_MAX_NV) return;
  mjtNum flat = prm[MS_FLAT], jacp[3 * MOTION_MAX_NV], jacr[3 * MOTION_MAX_NV], p[3], u[3], v[3];
  for (int i = 0; i < (int)prm[MS_WHEELS]; i++) {
    int body = (int)prm[MS_WHEEL_BODY + i];
    if (bikesim_rim_point(d, body, prm[MS_WHEEL_RADIUS + i], flat, p, u) < flat) continue;
    mj_jac(m, d, jacp, jacr, p, body);
    mju_mulMatVec(v, jacp, d->qvel, 3, m->nv);
    slip[i] = sqrt(v[0] * v[0] + v[1] * v[1]);
  }
}

/* What the row reads of a state: mj_forward's position stage less the camera, light, flex,
 * factorization, constraint and transmission parts. */
static void row_positions(const mjModel* m, mjData* d) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_tendon(m, d);
  mj_makeM(m, d);
  mj_collision(m, d);
}

static void motion_row(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum* out) {
  const mjtNum* R = d->xmat + 9 * (int)prm[MS_REAR_FRAME];
  mjtNum s = R[7] < 1.0 ? R[7] : 1.0; /* Python's max(-1.0, min(1.0, R[7])) */
  s = s > -1.0 ? s : -1.0;
  mjtNum lean = asin(s);
  mjtNum a = atan2(-R[1], R[4]);
  mjtNum b = atan2(-R[6], R[8]);
  const mjtNum* w = d->qvel + (int)prm[MS_FREE_V] + 3;
  mjtNum sb = sin(b), cb = cos(b), cphi = cos(lean);
  mjtNum a_dot = (w[2] * cb - w[0] * sb) / cphi;
  const mjtNum* q = d->qpos + (int)prm[MS_FREE_Q];
  out[MO_LEAN] = lean;
  out[MO_STEER] = d->qpos[(int)prm[MS_STEER_Q]];
  out[MO_LEAN_RATE] = w[0] * cb + w[2] * sb;
  out[MO_STEER_RATE] = d->qvel[(int)prm[MS_STEER_V]];
  out[MO_SPEED] = d->qvel[(int)prm[MS_REAR_V]] * prm[MS_RR];
  out[MO_YAW] = -a;
  out[MO_YAW_RATE] = -a_dot;
  out[MO_X] = q[0];
  out[MO_Y] = 0.0 - q[1];
  out[MO_TIME] = d->time;
  wheel_slip(m, d, prm, out + MO_SLIP);
  mj_energyPos(m, d);
  mj_energyVel(m, d);
  out[MO_ENERGY] = d->energy[0] + d->energy[1];
  int frame = (int)prm[MS_FRAME_CONTYPE], ground = 0;
  for (int i = 0; i < d->ncon && !ground; i++) {
    const int* g = d->contact[i].geom;
    ground = (m->geom_contype[g[0]] & frame) != 0 || (m->geom_contype[g[1]] & frame) != 0;
  }
  out[MO_ON_GROUND] = ground;
  for (int i = 0; i < 6; i++) out[MO_PLATFORM + i] = 0.0;
  int servo = (int)prm[MS_SERVO];
  if (servo >= 0 && m->nuserdata >= UD_SIZE) {
    mjtNum J[12];
    if (!bikesim_platform(d, m->numeric_data + servo, out + MO_PLATFORM, J))
      mju_copy(out + MO_PLATFORM, d->userdata + UD_PLATFORM, 6); /* singular: the servo's last */
  }
}

/* nstep mj_steps (none: 0), then the motion row of the state in d into out (MO_SIZE
 * numbers); flags MOTION_*.  Returns 0, or (with MOTION_CHECK) the divergence found, leaving
 * out untouched.
 *
 * Called through ctypes, not the MuJoCo Python bindings, so a MuJoCo error (mju_error) here
 * would end the process instead of raising; the only one mj_step and mj_forward raise is an
 * exhausted arena, which these models cannot reach (at most 17 kB of their 13 MB used, lying
 * on the floor with every geom touching it). */
int bikesim_motion(const mjModel* m, mjData* d, const mjtNum* prm, mjtNum* out, int nstep, int flags) {
  for (int i = 0; i < nstep; i++) mj_step(m, d);
  if (flags & MOTION_CHECK) {
    for (int i = 0; i < mjNWARNING; i++)
      if (d->warning[i].number) return 1;
    for (int i = 0; i < m->nq; i++)
      if (!isfinite(d->qpos[i])) return 1;
    for (int i = 0; i < m->nv; i++)
      if (!isfinite(d->qvel[i])) return 1;
    if (m->nuserdata >= UD_SIZE && d->userdata[UD_STATUS] != 0) return 2;
  }
  if (flags & MOTION_FORWARD) row_positions(m, d);
  motion_row(m, d, prm, out);
  return 0;
}

/* Roll n control steps of the env from the state in d, as its step does them: the control of
 * step k (nu numbers at ctrl + k * ctrl_stride) into d->ctrl, frame_skip mj_steps, then
 * bikesim_motion with its checks and forward, the row into rows + MO_SIZE * k.  Stops after
 * the first step that diverged (its row not written) or fell by its row -- |lean| beyond
 * fall[0], a frame geom on the floor, or the speed more than fall[2] from fall[1] -- and
 * returns the number of rows written; *status is then 0, bikesim_motion's 1 or 2, or 3 (fell).
 * The batched rollouts call it from a worker thread per env (ctypes releases the GIL). */
int bikesim_roll(const mjModel* m, mjData* d, const mjtNum* prm, const mjtNum* ctrl, int ctrl_stride, int n,
                 int frame_skip, const mjtNum* fall, mjtNum* rows, int* status) {
  *status = 0;
  for (int k = 0; k < n; k++) {
    mju_copy(d->ctrl, ctrl + (size_t)k * ctrl_stride, m->nu);
    mjtNum* row = rows + (size_t)k * MO_SIZE;
    int failed = bikesim_motion(m, d, prm, row, frame_skip, MOTION_CHECK | MOTION_FORWARD);
    if (failed) {
      *status = failed;
      return k;
    }
    if (fabs(row[MO_LEAN]) > fall[0] || row[MO_ON_GROUND] != 0 || fabs(row[MO_SPEED] - fall[1]) > fall[2]) {
      *status = 3;
      return k + 1;
    }
  }
  return n;
}
