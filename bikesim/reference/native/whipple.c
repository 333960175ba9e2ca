/* The nonlinear Whipple-Carvallo bicycle's state derivative, compiled.
 *
 * The same formula set as bikesim/reference/nonlinear.py (WhippleModel: pose, motion,
 * constraint_jacobian, constraint_bias, speed_map, mass_and_bias, _solve), step for step and
 * in its names, on plain C arrays: the Python is the definition and this its compiled twin,
 * equal to round-off (tests/reference/test_compiled.py: 1e-12 over random states).
 *
 * Coordinates q = (X, Y, Z, psi, phi, theta, delta, thetaR, thetaF, alphaR, alphaF), Meijaard's
 * axes (x forward, y right, z down); independent speeds u = (phi', delta', thetaR').
 * Bodies in order B (rear frame), R (rear wheel), H (front frame), F (front wheel).
 * Matrices are row-major; Jw and Jv are 3 x 9 per body.
 */

#include <math.h>
#include <string.h>

/* The model's constants (bikesim.reference.compiled.WhippleConstants: the same fields in
 * the same order). */
typedef struct {
    double rR, rF, g;
    double axis[3]; /* the steer axis, pointing down */
    double b_B[3], s[3], h_H[3], d_F[3];
    double mass[4];
    double inertia[4][9];
} whipple_constants;

enum { X, Y, Z, PSI, PHI, THETA, DELTA, THETA_R, THETA_F, ALPHA_R, ALPHA_F };
enum { B_, R_, H_, F_ };

static const int INDEPENDENT[3] = {4, 6, 7};
static const int DEPENDENT[8] = {0, 1, 2, 3, 5, 8, 9, 10};

int bikesim_whipple_constants_size(void) { return (int)sizeof(whipple_constants); }

static void cross(const double a[3], const double b[3], double out[3]) {
    double o0 = a[1] * b[2] - a[2] * b[1], o1 = a[2] * b[0] - a[0] * b[2], o2 = a[0] * b[1] - a[1] * b[0];
    out[0] = o0, out[1] = o1, out[2] = o2;
}

static void matvec(const double m[9], const double v[3], double out[3]) {
    for (int i = 0; i < 3; i++) out[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
}

static void matmul(const double a[9], const double b[9], double out[9]) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* out (3 x 9) -= skew(r) jw (3 x 9) */
static void sub_skew_times(const double r[3], const double jw[27], double out[27]) {
    for (int j = 0; j < 9; j++) {
        double w0 = jw[j], w1 = jw[9 + j], w2 = jw[18 + j];
        out[j] -= -r[2] * w1 + r[1] * w2;
        out[9 + j] -= r[2] * w0 - r[0] * w2;
        out[18 + j] -= -r[1] * w0 + r[0] * w1;
    }
}

/* Solve a x = b in place for n unknowns and m right-hand sides (b is n x m, row-major) by
 * Gaussian elimination with partial pivoting; returns 1 if a is singular. */
static int solve(int n, int m, double *a, double *b) {
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k])) p = i;
        if (a[p * n + k] == 0.0 || !isfinite(a[p * n + k])) return 1;
        if (p != k) {
            for (int j = 0; j < n; j++) { double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t; }
            for (int j = 0; j < m; j++) { double t = b[k * m + j]; b[k * m + j] = b[p * m + j]; b[p * m + j] = t; }
        }
        for (int i = k + 1; i < n; i++) {
            double f = a[i * n + k] / a[k * n + k];
            if (f == 0.0) continue;
            for (int j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
            for (int j = 0; j < m; j++) b[i * m + j] -= f * b[k * m + j];
        }
    }
    for (int k = n - 1; k >= 0; k--)
        for (int j = 0; j < m; j++) {
            double v = b[k * m + j];
            for (int i = k + 1; i < n; i++) v -= a[k * n + i] * b[i * m + j];
            b[k * m + j] = v / a[k * n + k];
        }
    return 0;
}

/* Kane's equations beside the constraints, solved for qdd (nq): the rows B qdd = -gamma (B:
 * nc x nq) and T (M qdd[:n] - force) = 0 (T = Tt[:n]^T, Tt: nq x nu, M: n x n); returns 1 if
 * singular (WhippleModel._solve, UnmannedBicycleModel._solve). */
static int constrained_solve(int nc, int nq, int n, int nu, const double *Bm, const double *gamma,
                             const double *Tt, const double *M, const double *force, double *qdd) {
    double A[18 * 18];
    memset(A, 0, sizeof A);
    for (int i = 0; i < nc; i++) {
        for (int j = 0; j < nq; j++) A[nq * i + j] = Bm[nq * i + j];
        qdd[i] = -gamma[i];
    }
    for (int r = 0; r < nu; r++) {
        double f = 0.0;
        for (int j = 0; j < n; j++) {
            double v = 0.0;
            for (int k = 0; k < n; k++) v += Tt[nu * k + r] * M[n * k + j];
            A[nq * (nc + r) + j] = v;
            f += Tt[nu * j + r] * force[j];
        }
        qdd[nc + r] = f;
    }
    return solve(nq, 1, A, qdd);
}

typedef struct {
    double R[4][9];
    double Jv[4][27], Jw[4][27];
    double n1[3], n2[3], a_w[3], hF[3], r_S[3], r_com[4][3];
    double e[2][3], e_t[2][3]; /* contact_dirs */
} pose_t;

/* WhippleModel.steer_rotation: the front frame relative to the rear frame, I + sin(delta) K
 * + (1 - cos(delta)) K^2 with K = skew(axis) */
static void steer_rotation(const whipple_constants *c, double delta, double rd[9]) {
    const double *ax = c->axis;
    double K[9] = {0.0, -ax[2], ax[1], ax[2], 0.0, -ax[0], -ax[1], ax[0], 0.0}, K2[9];
    matmul(K, K, K2);
    double sd = sin(delta), cd1 = 1.0 - cos(delta);
    for (int i = 0; i < 9; i++) rd[i] = (i % 4 == 0 ? 1.0 : 0.0) + sd * K[i] + cd1 * K2[i];
}

/* WhippleModel.pose */
static void pose(const whipple_constants *c, const double *q, pose_t *P) {
    double cps = cos(q[PSI]), sps = sin(q[PSI]), cph = cos(q[PHI]), sph = sin(q[PHI]);
    double cth = cos(q[THETA]), sth = sin(q[THETA]);
    double RB[9] = {cps * cth - sps * sph * sth, -sps * cph, cps * sth + sps * sph * cth,
                    sps * cth + cps * sph * sth, cps * cph, sps * sth - cps * sph * cth,
                    -cph * sth, sph, cph * cth};
    const double *ax = c->axis;
    double Rd[9], RH[9];
    steer_rotation(c, q[DELTA], Rd);
    matmul(RB, Rd, RH);
    memcpy(P->R[B_], RB, sizeof RB), memcpy(P->R[R_], RB, sizeof RB);
    memcpy(P->R[H_], RH, sizeof RH), memcpy(P->R[F_], RH, sizeof RH);
    P->n1[0] = cps, P->n1[1] = sps, P->n1[2] = 0.0;
    for (int i = 0; i < 3; i++) P->n2[i] = RB[3 * i + 1], P->hF[i] = RH[3 * i + 1];
    matvec(RB, ax, P->a_w);
    memset(P->Jw, 0, sizeof P->Jw);
    for (int b = 0; b < 4; b++)
        for (int i = 0; i < 3; i++) {
            P->Jw[b][9 * i + PSI] = i == 2 ? 1.0 : 0.0;
            P->Jw[b][9 * i + PHI] = P->n1[i];
            P->Jw[b][9 * i + THETA] = P->n2[i];
        }
    for (int i = 0; i < 3; i++) {
        P->Jw[R_][9 * i + THETA_R] = P->n2[i];
        P->Jw[H_][9 * i + DELTA] = P->a_w[i];
        P->Jw[F_][9 * i + DELTA] = P->a_w[i];
        P->Jw[F_][9 * i + THETA_F] = P->hF[i];
    }
    double r_B[3], r_H[3], r_F[3];
    matvec(RB, c->b_B, r_B), matvec(RB, c->s, P->r_S), matvec(RH, c->h_H, r_H), matvec(RH, c->d_F, r_F);
    memset(P->Jv, 0, sizeof P->Jv);
    for (int b = 0; b < 4; b++)
        for (int i = 0; i < 3; i++) P->Jv[b][9 * i + i] = 1.0; /* columns X, Y, Z */
    sub_skew_times(r_B, P->Jw[B_], P->Jv[B_]);
    double J_S[27];
    memcpy(J_S, P->Jv[R_], sizeof J_S);
    sub_skew_times(P->r_S, P->Jw[B_], J_S);
    memcpy(P->Jv[H_], J_S, sizeof J_S), memcpy(P->Jv[F_], J_S, sizeof J_S);
    sub_skew_times(r_H, P->Jw[H_], P->Jv[H_]);
    sub_skew_times(r_F, P->Jw[H_], P->Jv[F_]);
    for (int i = 0; i < 3; i++)
        P->r_com[B_][i] = r_B[i], P->r_com[R_][i] = 0.0, P->r_com[H_][i] = r_H[i], P->r_com[F_][i] = r_F[i];
    for (int k = 0; k < 2; k++) {
        const double *Rk = k == 0 ? RB : RH;
        double a = q[k == 0 ? ALPHA_R : ALPHA_F], sa = sin(a), ca = cos(a);
        for (int i = 0; i < 3; i++) {
            P->e[k][i] = Rk[3 * i] * sa + Rk[3 * i + 2] * ca;
            P->e_t[k][i] = Rk[3 * i] * ca - Rk[3 * i + 2] * sa;
        }
    }
}

typedef struct {
    double omega[4][3], alpha[4][3], a_bias[4][3];
} motion_t;

/* a_P - a_O = alpha x r + omega x (omega x r) */
static void carry(const double r[3], const double w[3], const double al[3], double out[3]) {
    double ar[3], wr[3], wwr[3];
    cross(al, r, ar), cross(w, r, wr), cross(w, wr, wwr);
    for (int i = 0; i < 3; i++) out[i] = ar[i] + wwr[i];
}

/* WhippleModel.motion */
static void motion(const pose_t *P, const double *qd, motion_t *M) {
    for (int b = 0; b < 4; b++)
        for (int i = 0; i < 3; i++) {
            double v = 0.0;
            for (int j = 0; j < 9; j++) v += P->Jw[b][9 * i + j] * qd[j];
            M->omega[b][i] = v;
        }
    double w_yaw[3] = {0.0, 0.0, qd[PSI]}, t[3], u[3], v[3];
    const double *w_B = M->omega[B_], *w_H = M->omega[H_];
    /* alpha_B = phi' (w_yaw x n1) + theta' ((phi' n1 + w_yaw) x n2) */
    cross(w_yaw, P->n1, t);
    for (int i = 0; i < 3; i++) u[i] = qd[PHI] * P->n1[i] + w_yaw[i];
    cross(u, P->n2, v);
    double *al_B = M->alpha[B_], *al_R = M->alpha[R_], *al_H = M->alpha[H_], *al_F = M->alpha[F_];
    for (int i = 0; i < 3; i++) al_B[i] = qd[PHI] * t[i] + (qd[THETA] * v[i] + 0.0);
    cross(w_B, P->a_w, t);
    for (int i = 0; i < 3; i++) al_H[i] = qd[DELTA] * t[i] + al_B[i];
    cross(w_B, P->n2, t);
    for (int i = 0; i < 3; i++) al_R[i] = qd[THETA_R] * t[i] + al_B[i];
    cross(w_H, P->hF, t);
    for (int i = 0; i < 3; i++) al_F[i] = qd[THETA_F] * t[i] + al_H[i];
    double a_S[3], a_H[3], a_F[3];
    carry(P->r_S, w_B, al_B, a_S);
    carry(P->r_com[B_], w_B, al_B, M->a_bias[B_]);
    carry(P->r_com[H_], w_H, al_H, a_H);
    carry(P->r_com[F_], w_H, al_H, a_F);
    for (int i = 0; i < 3; i++) {
        M->a_bias[R_][i] = 0.0;
        M->a_bias[H_][i] = a_S[i] + a_H[i];
        M->a_bias[F_][i] = a_S[i] + a_F[i];
    }
}

/* WhippleModel.constraint_jacobian: B (8 x 11) */
static void constraint_jacobian(const whipple_constants *c, const pose_t *P, double Bm[88]) {
    memset(Bm, 0, 88 * sizeof(double));
    for (int k = 0; k < 2; k++) {
        int carrier = k == 0 ? B_ : H_, wheel = k == 0 ? R_ : F_, col = k == 0 ? ALPHA_R : ALPHA_F;
        double r = k == 0 ? c->rR : c->rF;
        const double *e = P->e[k], *et = P->e_t[k], *Jc = P->Jv[wheel];
        const double *JK = P->Jw[carrier], *JW = P->Jw[wheel];
        double *height = Bm + 11 * (2 * k), *tangency = Bm + 11 * (2 * k + 1);
        double *slip_x = Bm + 11 * (4 + 2 * k), *slip_y = Bm + 11 * (5 + 2 * k);
        for (int j = 0; j < 9; j++) {
            height[j] = Jc[18 + j] - r * (-e[1] * JK[j] + e[0] * JK[9 + j]);
            tangency[j] = -(-et[1] * JK[j] + et[0] * JK[9 + j]);
            slip_x[j] = Jc[j] - r * (-e[2] * JW[9 + j] + e[1] * JW[18 + j]);
            slip_y[j] = Jc[9 + j] - r * (e[2] * JW[j] - e[0] * JW[18 + j]);
        }
        height[col] = r * et[2];
        tangency[col] = -e[2];
    }
}

/* WhippleModel.constraint_bias: gamma = B' qd */
static void constraint_bias(const whipple_constants *c, const pose_t *P, const motion_t *M, const double *qd,
                            double gamma[8]) {
    for (int k = 0; k < 2; k++) {
        int carrier = k == 0 ? B_ : H_, wheel = k == 0 ? R_ : F_, col = k == 0 ? ALPHA_R : ALPHA_F;
        double r = k == 0 ? c->rR : c->rF, ald = qd[col];
        const double *e = P->e[k], *et = P->e_t[k], *a_c = M->a_bias[wheel];
        const double *w_K = M->omega[carrier], *al_K = M->alpha[carrier];
        const double *w_W = M->omega[wheel], *al_W = M->alpha[wheel];
        double e_dot[3], et_dot[3], t1[3], t2[3];
        cross(w_K, e, t1), cross(w_K, et, t2);
        for (int i = 0; i < 3; i++) e_dot[i] = ald * et[i] + t1[i], et_dot[i] = -ald * e[i] + t2[i];
        double a1[3], a2[3];
        cross(al_K, e, a1), cross(w_K, e_dot, a2);
        gamma[2 * k] = a_c[2] + r * (ald * et_dot[2] + (a1[2] + a2[2]));
        cross(al_K, et, a1), cross(w_K, et_dot, a2);
        gamma[2 * k + 1] = -ald * e_dot[2] + (a1[2] + a2[2]);
        cross(al_W, e, a1), cross(w_W, e_dot, a2);
        gamma[4 + 2 * k] = r * (a1[0] + a2[0]) + a_c[0];
        gamma[5 + 2 * k] = r * (a1[1] + a2[1]) + a_c[1];
    }
}

/* WhippleModel.speed_map: Tt (11 x 3) with qd = Tt u */
static int speed_map(const double Bm[88], double Tt[33]) {
    double a[64], b[24];
    for (int i = 0; i < 8; i++) {
        for (int j = 0; j < 8; j++) a[8 * i + j] = Bm[11 * i + DEPENDENT[j]];
        for (int j = 0; j < 3; j++) b[3 * i + j] = Bm[11 * i + INDEPENDENT[j]];
    }
    if (solve(8, 3, a, b)) return 1;
    memset(Tt, 0, 33 * sizeof(double));
    for (int j = 0; j < 3; j++) Tt[3 * INDEPENDENT[j] + j] = 1.0;
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 3; j++) Tt[3 * DEPENDENT[i] + j] = -b[3 * i + j];
    return 0;
}

/* WhippleModel.mass_and_bias: M (9 x 9), h and G (9) */
static void mass_and_bias(const whipple_constants *c, const pose_t *P, const motion_t *Mo, double M[81],
                          double h[9], double G[9]) {
    memset(M, 0, 81 * sizeof(double));
    memset(h, 0, 9 * sizeof(double));
    memset(G, 0, 9 * sizeof(double));
    for (int b = 0; b < 4; b++) {
        const double *R = P->R[b], *Jv = P->Jv[b], *Jw = P->Jw[b];
        double RI[9], Iw[9], Rt[9], m = c->mass[b];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) Rt[3 * i + j] = R[3 * j + i];
        matmul(R, c->inertia[b], RI);
        matmul(RI, Rt, Iw);
        double IwJw[27];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 9; j++) IwJw[9 * i + j] = Iw[3 * i] * Jw[j] + Iw[3 * i + 1] * Jw[9 + j] + Iw[3 * i + 2] * Jw[18 + j];
        for (int i = 0; i < 9; i++)
            for (int j = 0; j < 9; j++) {
                double v = 0.0;
                for (int k = 0; k < 3; k++) v += Jv[9 * k + i] * (m * Jv[9 * k + j]) + Jw[9 * k + i] * IwJw[9 * k + j];
                M[9 * i + j] += v;
            }
        double Iww[3], moment[3], gyro[3];
        matvec(Iw, Mo->omega[b], Iww);
        matvec(Iw, Mo->alpha[b], moment);
        cross(Mo->omega[b], Iww, gyro);
        for (int i = 0; i < 3; i++) moment[i] += gyro[i];
        for (int j = 0; j < 9; j++) {
            double v = 0.0;
            for (int k = 0; k < 3; k++) v += m * Jv[9 * k + j] * Mo->a_bias[b][k] + Jw[9 * k + j] * moment[k];
            h[j] += v;
            G[j] += c->g * m * Jv[18 + j];
        }
    }
}

/* WhippleModel.state_derivative: qd = Tt u and qdd (both 11) under the torques (lean, steer,
 * pedal) [N m]; returns 0, or 1 if a constraint matrix is singular. */
int bikesim_whipple_state_derivative(const whipple_constants *c, const double *q, const double *u,
                                     const double *torques, double *qd, double *qdd) {
    pose_t P;
    motion_t Mo;
    double Bm[88], Tt[33], gamma[8], M[81], h[9], G[9];
    pose(c, q, &P);
    constraint_jacobian(c, &P, Bm);
    if (speed_map(Bm, Tt)) return 1;
    for (int i = 0; i < 11; i++) qd[i] = Tt[3 * i] * u[0] + Tt[3 * i + 1] * u[1] + Tt[3 * i + 2] * u[2];
    motion(&P, qd, &Mo);
    constraint_bias(c, &P, &Mo, qd, gamma);
    mass_and_bias(c, &P, &Mo, M, h, G);
    double force[9];
    for (int j = 0; j < 9; j++) force[j] = G[j] - h[j];
    force[PHI] += torques[0], force[DELTA] += torques[1], force[THETA_R] += torques[2];
    if (constrained_solve(8, 11, 9, 3, Bm, gamma, Tt, M, force, qdd)) return 1;
    return 0;
}

/* -- the unmanned bicycle: the Whipple model with the 2-RHR mechanism's six bodies on its rear
 * frame (bikesim/reference/unmanned_dynamics.py: UnmannedBicycleModel, and the planar
 * kinematics of bikesim/reference/mechanism_dynamics.py: MechanismKinematics).
 * q = (X, Y, Z, psi, phi, theta, delta, thetaR, thetaF, psi1, psi2, delta1, delta2, u, w, B,
 * alphaR, alphaF); u = (phi', delta', thetaR', u', w', B'). */

/* The mechanism's constants (bikesim.reference.compiled.MechanismConstants, same order). */
typedef struct {
    double b, L, a, h0, load_height;
    double mount[3];
    double mass[6], alpha[6], beta[6];
} mechanism_constants;

int bikesim_mechanism_constants_size(void) { return (int)sizeof(mechanism_constants); }

static const int BICYCLE[11] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 16, 17};
static const int U_INDEPENDENT[6] = {4, 6, 7, 13, 14, 15};
static const int U_DEPENDENT[12] = {0, 1, 2, 3, 5, 8, 9, 10, 11, 12, 16, 17};
/* theta_k' = RATE[k] * qm'[RATE_OF[k]] (MechanismKinematics.rotation_rates) */
static const double RATE[6] = {1.0, 1.0, -1.0, -1.0, -1.0, -1.0};
static const int RATE_OF[6] = {0, 0, 1, 1, 6, 6};

typedef struct {
    double com[6][2], jac[6][14], bias[6][2], axis[6][2]; /* jac: 2 x 7 per body */
} planar_t;

/* MechanismKinematics.bodies */
static void planar_bodies(const mechanism_constants *m, const double *qm, const double *qdm, planar_t *P) {
    double psi1 = qm[0], psi2 = qm[1], delta1 = qm[2], delta2 = qm[3], u = qm[4], w = qm[5], B = qm[6];
    double dpsi1 = qdm[0], dpsi2 = qdm[1], ddelta1 = qdm[2], ddelta2 = qdm[3], dB = qdm[6];
    double c1 = cos(psi1), s1 = sin(psi1), c2 = cos(psi2), s2 = sin(psi2);
    double d1[2] = {c1, s1}, d1p[2] = {-s1, c1}, d2[2] = {-c2, s2}, d2p[2] = {s2, c2};
    double base1[2] = {-m->b / 2, 0.0}, base2[2] = {m->b / 2, 0.0};
    double n[2] = {sin(B), cos(B)}, e[2] = {cos(B), -sin(B)}, centre[2] = {u, m->h0 + w};
    double quarter = m->L / 4, upper1 = 0.75 * m->L + delta1, upper2 = 0.75 * m->L + delta2;
    memset(P->jac, 0, sizeof P->jac);
    for (int i = 0; i < 2; i++) {
        P->com[0][i] = base1[i] + quarter * d1[i];
        P->jac[0][7 * i + 0] = quarter * d1p[i];
        P->bias[0][i] = -quarter * dpsi1 * dpsi1 * d1[i];
        P->com[1][i] = base1[i] + upper1 * d1[i];
        P->jac[1][7 * i + 0] = upper1 * d1p[i], P->jac[1][7 * i + 2] = d1[i];
        P->bias[1][i] = -upper1 * dpsi1 * dpsi1 * d1[i] + 2 * dpsi1 * ddelta1 * d1p[i];
        P->com[2][i] = base2[i] + quarter * d2[i];
        P->jac[2][7 * i + 1] = quarter * d2p[i];
        P->bias[2][i] = -quarter * dpsi2 * dpsi2 * d2[i];
        P->com[3][i] = base2[i] + upper2 * d2[i];
        P->jac[3][7 * i + 1] = upper2 * d2p[i], P->jac[3][7 * i + 3] = d2[i];
        P->bias[3][i] = -upper2 * dpsi2 * dpsi2 * d2[i] + 2 * dpsi2 * ddelta2 * d2p[i];
        P->com[4][i] = centre[i];
        P->jac[4][7 * i + 4 + i] = 1.0;
        P->bias[4][i] = 0.0;
        P->com[5][i] = centre[i] + m->load_height * n[i];
        P->jac[5][7 * i + 4 + i] = 1.0;
        P->jac[5][7 * i + 6] = m->load_height * e[i];
        P->bias[5][i] = -m->load_height * dB * dB * n[i];
        P->axis[0][i] = P->axis[1][i] = d1[i];
        P->axis[2][i] = P->axis[3][i] = d2[i];
        P->axis[4][i] = P->axis[5][i] = e[i];
    }
}

/* MechanismKinematics.closure_jacobian (4 x 7) and closure_bias (4) */
static void closure(const mechanism_constants *m, const double *qm, const double *qdm, double Phi[28],
                    double gamma[4]) {
    double psi1 = qm[0], psi2 = qm[1], delta1 = qm[2], delta2 = qm[3], B = qm[6];
    double dpsi1 = qdm[0], dpsi2 = qdm[1], ddelta1 = qdm[2], ddelta2 = qdm[3], dB = qdm[6];
    double c1 = cos(psi1), s1 = sin(psi1), c2 = cos(psi2), s2 = sin(psi2);
    double d1[2] = {c1, s1}, d1p[2] = {-s1, c1}, d2[2] = {-c2, s2}, d2p[2] = {s2, c2};
    double de[2] = {-sin(B), -cos(B)}, e[2] = {cos(B), -sin(B)};
    memset(Phi, 0, 28 * sizeof(double));
    for (int i = 0; i < 2; i++) {
        double *r1 = Phi + 7 * i, *r2 = Phi + 7 * (2 + i);
        r1[0] = (m->L + delta1) * d1p[i], r1[2] = d1[i];
        r2[1] = (m->L + delta2) * d2p[i], r2[3] = d2[i];
        r1[4 + i] = -1.0, r2[4 + i] = -1.0;
        r1[6] = 0.5 * m->a * de[i], r2[6] = -0.5 * m->a * de[i];
        gamma[i] = -(m->L + delta1) * dpsi1 * dpsi1 * d1[i] + 2 * dpsi1 * ddelta1 * d1p[i] - 0.5 * m->a * dB * dB * e[i];
        gamma[2 + i] = -(m->L + delta2) * dpsi2 * dpsi2 * d2[i] + 2 * dpsi2 * ddelta2 * d2p[i] + 0.5 * m->a * dB * dB * e[i];
    }
}

/* UnmannedBicycleModel.state_derivative: qd and qdd (both 18) under the bicycle's torques
 * (lean, steer, pedal) [N m] and the mechanism's efforts (tau_psi1, tau_psi2 [N m], F_delta1,
 * F_delta2 [N]); returns 0, or 1 if a constraint matrix is singular. */
int bikesim_unmanned_state_derivative(const whipple_constants *c, const mechanism_constants *m, const double *q,
                                      const double *u, const double *torques, const double *efforts, double *qd,
                                      double *qdd) {
    double qb[11], qdb[11];
    for (int i = 0; i < 11; i++) qb[i] = q[BICYCLE[i]];
    pose_t P;
    pose(c, qb, &P);
    double Bb[88], Phi[28], gamma_m[4], Bm[12 * 18];
    constraint_jacobian(c, &P, Bb);
    memset(Bm, 0, sizeof Bm);
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 11; j++) Bm[18 * i + BICYCLE[j]] = Bb[11 * i + j];
    closure(m, q + 9, q + 9, Phi, gamma_m); /* the bias is recomputed below with the rates */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 7; j++) Bm[18 * (8 + i) + 9 + j] = Phi[7 * i + j];
    /* speed_map: Tt (18 x 6) */
    double a[144], b[72], Tt[108];
    for (int i = 0; i < 12; i++) {
        for (int j = 0; j < 12; j++) a[12 * i + j] = Bm[18 * i + U_DEPENDENT[j]];
        for (int j = 0; j < 6; j++) b[6 * i + j] = Bm[18 * i + U_INDEPENDENT[j]];
    }
    if (solve(12, 6, a, b)) return 1;
    memset(Tt, 0, sizeof Tt);
    for (int j = 0; j < 6; j++) Tt[6 * U_INDEPENDENT[j] + j] = 1.0;
    for (int i = 0; i < 12; i++)
        for (int j = 0; j < 6; j++) Tt[6 * U_DEPENDENT[i] + j] = -b[6 * i + j];
    for (int i = 0; i < 18; i++) {
        double v = 0.0;
        for (int j = 0; j < 6; j++) v += Tt[6 * i + j] * u[j];
        qd[i] = v;
    }
    for (int i = 0; i < 11; i++) qdb[i] = qd[BICYCLE[i]];
    /* mass_and_forces */
    motion_t Mo;
    motion(&P, qdb, &Mo);
    double gamma[12], M9[81], h9[9], G9[9];
    constraint_bias(c, &P, &Mo, qdb, gamma);
    closure(m, q + 9, qd + 9, Phi, gamma + 8);
    mass_and_bias(c, &P, &Mo, M9, h9, G9);
    double M[256], h[16], G[16];
    memset(M, 0, sizeof M), memset(h, 0, sizeof h), memset(G, 0, sizeof G);
    for (int i = 0; i < 9; i++) {
        for (int j = 0; j < 9; j++) M[16 * i + j] = M9[9 * i + j];
        h[i] = h9[i], G[i] = G9[i];
    }
    /* _mechanism_bodies */
    planar_t pl;
    const double *qdm = qd + 9;
    planar_bodies(m, q + 9, qdm, &pl);
    const double *R = P.R[B_], *JwB = P.Jw[B_], *w_B = Mo.omega[B_], *al_B = Mo.alpha[B_];
    double n_x[3] = {R[0], R[3], R[6]};
    double RE[6]; /* R @ PLANE (3 x 2): p along y, q along -z */
    for (int i = 0; i < 3; i++) RE[2 * i] = R[3 * i + 1], RE[2 * i + 1] = -R[3 * i + 2];
    double wxn[3];
    cross(w_B, n_x, wxn);
    for (int k = 0; k < 6; k++) {
        double rho[3] = {m->mount[0], m->mount[1] + pl.com[k][0], m->mount[2] - pl.com[k][1]}, r[3];
        matvec(R, rho, r);
        double rate = RATE[k] * qdm[RATE_OF[k]];
        double Jv[48], Jw[48]; /* 3 x 16 */
        memset(Jv, 0, sizeof Jv), memset(Jw, 0, sizeof Jw);
        for (int i = 0; i < 3; i++) {
            Jv[16 * i + i] = 1.0;
            for (int j = 0; j < 9; j++) Jw[16 * i + j] = JwB[9 * i + j];
            for (int j = 0; j < 7; j++) {
                Jv[16 * i + 9 + j] = RE[2 * i] * pl.jac[k][j] + RE[2 * i + 1] * pl.jac[k][7 + j];
            }
            Jw[16 * i + 9 + RATE_OF[k]] = -n_x[i] * RATE[k];
        }
        for (int j = 0; j < 9; j++) { /* Jv[:, :9] -= skew(r) JwB */
            double w0 = JwB[j], w1 = JwB[9 + j], w2 = JwB[18 + j];
            Jv[j] -= -r[2] * w1 + r[1] * w2;
            Jv[16 + j] -= r[2] * w0 - r[0] * w2;
            Jv[32 + j] -= -r[1] * w0 + r[0] * w1;
        }
        double pdot[2] = {0.0, 0.0}, rho_dot[3], t1[3], t2[3], t3[3], t4[3], a_bias[3];
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 7; j++) pdot[i] += pl.jac[k][7 * i + j] * qdm[j];
        for (int i = 0; i < 3; i++) rho_dot[i] = RE[2 * i] * pdot[0] + RE[2 * i + 1] * pdot[1];
        cross(al_B, r, t1), cross(w_B, r, t2), cross(w_B, t2, t3), cross(w_B, rho_dot, t4);
        for (int i = 0; i < 3; i++)
            a_bias[i] = t1[i] + t3[i] + 2.0 * t4[i] + (RE[2 * i] * pl.bias[k][0] + RE[2 * i + 1] * pl.bias[k][1]);
        double a3[3], I[9], omega[3], alpha_bias[3];
        for (int i = 0; i < 3; i++) a3[i] = RE[2 * i] * pl.axis[k][0] + RE[2 * i + 1] * pl.axis[k][1];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) I[3 * i + j] = (i == j ? m->alpha[k] : 0.0) + m->beta[k] * a3[i] * a3[j];
        for (int i = 0; i < 3; i++) omega[i] = w_B[i] - rate * n_x[i], alpha_bias[i] = al_B[i] - rate * wxn[i];
        double IJw[48];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 16; j++) IJw[16 * i + j] = I[3 * i] * Jw[j] + I[3 * i + 1] * Jw[16 + j] + I[3 * i + 2] * Jw[32 + j];
        double mk = m->mass[k];
        for (int i = 0; i < 16; i++)
            for (int j = 0; j < 16; j++) {
                double v = 0.0;
                for (int l = 0; l < 3; l++) v += Jv[16 * l + i] * (mk * Jv[16 * l + j]) + Jw[16 * l + i] * IJw[16 * l + j];
                M[16 * i + j] += v;
            }
        double Iw[3], spin[3], gyro[3];
        matvec(I, omega, Iw), matvec(I, alpha_bias, spin), cross(omega, Iw, gyro);
        for (int i = 0; i < 3; i++) spin[i] += gyro[i];
        for (int j = 0; j < 16; j++) {
            double v = 0.0;
            for (int l = 0; l < 3; l++) v += mk * Jv[16 * l + j] * a_bias[l] + Jw[16 * l + j] * spin[l];
            h[j] += v;
            G[j] += c->g * mk * Jv[32 + j];
        }
    }
    /* _solve */
    double force[16];
    for (int j = 0; j < 16; j++) force[j] = G[j] - h[j];
    force[PHI] += torques[0], force[DELTA] += torques[1], force[THETA_R] += torques[2];
    for (int j = 0; j < 4; j++) force[9 + j] += efforts[j];
    return constrained_solve(12, 18, 16, 6, Bm, gamma, Tt, M, force, qdd);
}

/* What ReferenceSimulator._sample records of a state (WhippleModel.sample_state): qd = Tt u
 * (11) and out = (kinetic energy [J], potential energy [J] (zero at the ground, z down), the
 * largest holonomic residual [m] (contact heights, tangency), the largest |B qd| [m/s]);
 * returns 1 if the constraint matrix is singular. */
int bikesim_whipple_sample(const whipple_constants *c, const double *q, const double *u, double *qd, double *out) {
    pose_t P;
    motion_t Mo;
    double Bm[88], Tt[33], M[81], h[9], G[9];
    pose(c, q, &P);
    constraint_jacobian(c, &P, Bm);
    if (speed_map(Bm, Tt)) return 1;
    for (int i = 0; i < 11; i++) qd[i] = Tt[3 * i] * u[0] + Tt[3 * i + 1] * u[1] + Tt[3 * i + 2] * u[2];
    motion(&P, qd, &Mo);
    mass_and_bias(c, &P, &Mo, M, h, G);
    double kinetic = 0.0, potential = 0.0, holonomic = 0.0, nonholonomic = 0.0;
    for (int i = 0; i < 9; i++)
        for (int j = 0; j < 9; j++) kinetic += qd[i] * M[9 * i + j] * qd[j];
    for (int b = 0; b < 4; b++) {
        double z = q[Z] + (b >= H_ ? P.r_S[2] : 0.0) + P.r_com[b][2];
        potential += c->mass[b] * z;
    }
    double heights[4] = {q[Z] + c->rR * P.e[0][2], P.e_t[0][2],
                         q[Z] + P.r_S[2] + P.r_com[F_][2] + c->rF * P.e[1][2], P.e_t[1][2]};
    for (int i = 0; i < 4; i++) holonomic = fmax(holonomic, fabs(heights[i]));
    for (int i = 0; i < 8; i++) {
        double v = 0.0;
        for (int j = 0; j < 11; j++) v += Bm[11 * i + j] * qd[j];
        nonholonomic = fmax(nonholonomic, fabs(v));
    }
    out[0] = 0.5 * kinetic, out[1] = -c->g * potential, out[2] = holonomic, out[3] = nonholonomic;
    return 0;
}

/* The front wheel's lowest rim point's height f and df/dtheta at the pitch theta (the third
 * row of R_B, and of R_H = R_B rd, the front wheel centre o in the rear frame). */
typedef struct {
    double cph, sph, z_rear, rF, o[3], c00, c10, c20, c02, c12, c22;
} front_height_t;

static double front_height(const front_height_t *F, double theta, double *df) {
    double cth = cos(theta), sth = sin(theta);
    double r0 = -F->cph * sth, r1 = F->sph, r2 = F->cph * cth, d0 = -F->cph * cth, d2 = -F->cph * sth;
    double h0 = r0 * F->c00 + r1 * F->c10 + r2 * F->c20, h2 = r0 * F->c02 + r1 * F->c12 + r2 * F->c22;
    double g0 = d0 * F->c00 + d2 * F->c20, g2 = d0 * F->c02 + d2 * F->c22, rim = hypot(h0, h2);
    *df = d0 * F->o[0] + d2 * F->o[2] + F->rF * (h0 * g0 + h2 * g2) / rim;
    return F->z_rear + r0 * F->o[0] + r1 * F->o[1] + r2 * F->o[2] + F->rF * rim;
}

/* WhippleModel.complete: the eleven coordinates with Z, theta, alphaR, alphaF solved from the
 * holonomic constraints (the rear contact in closed form, Newton on the pitch for the front
 * wheel's lowest rim point, from theta_guess); returns 1 if no pitch puts both wheels down. */
int bikesim_whipple_complete(const whipple_constants *c, const double *q_in, double theta_guess, double *q) {
    memcpy(q, q_in, 11 * sizeof(double));
    double rd[9];
    steer_rotation(c, q[DELTA], rd);
    front_height_t F = {cos(q[PHI]), sin(q[PHI]), -c->rR * cos(q[PHI]), c->rF, {0, 0, 0},
                        rd[0], rd[3], rd[6], rd[2], rd[5], rd[8]};
    matvec(rd, c->d_F, F.o);
    for (int i = 0; i < 3; i++) F.o[i] += c->s[i];
    double theta = theta_guess, df, f = front_height(&F, theta, &df);
    for (int it = 0; it < 30 && !(fabs(f) < 1e-16); it++) {
        double step = f / df;
        theta -= step;
        f = front_height(&F, theta, &df);
        if (fabs(step) < 1e-15) break; /* converged to round-off */
    }
    if (!(fabs(f) < 1e-12)) return 1;
    q[THETA] = theta;
    pose_t P;
    pose(c, q, &P);
    q[Z] = F.z_rear;
    q[ALPHA_R] = atan2(P.R[B_][6], P.R[B_][8]);
    q[ALPHA_F] = atan2(P.R[H_][6], P.R[H_][8]);
    return 0;
}
