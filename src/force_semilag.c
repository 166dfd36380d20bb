/* force_semilag.c - internal force of the semi-Lagrangian RKPM discretization with SNNI
 * (manual eqs. 13-31, Fig. 14), the counterpart of force.c.
 *
 * The particles sit at x_I = X_I + d_I (the coefficients are particle displacements).
 * At every evaluation the RK shape functions and the SNNI cells are built on this
 * current configuration (snni.c) over the candidate lists of semilag.c.  Per point L:
 *  pass 1 (strain and stress), with the smoothed gradients b_I(x_L) on x^{n+1}:
 *     G    = sum_I (d_I^{n+1} - d_I^n) (x) b_I(x_L)     (= d(du)/dx^{n+1})
 *     F_inc = dx^{n+1}/dx^n = (I - G)^-1,  J_inc = 1 / det(I - G)   (det <= 0: inverted)
 *     L^   = G (I - G/2)^-1                             (= d(du)/dx^{n+1/2}, Hughes-Winget,
 *                                                         the same L^ as force.c's (F1-F0)Fmid^-1)
 *     Q, deps from L^ (nm_hw_from_gradient); sigma, eps rotated; material update;
 *     V_L^{n+1} = V_L^n J_inc, cell side h_L = V_L^(1/3)  (physics.md 5.2)
 *  pass 2 (force assembly), eq. 27 on the current configuration:
 *     f_I += V_L sigma_L b_I(x_L)
 *  scattered in a fixed order (L ascending, row order), so runs are bit-reproducible.
 * The passes run over blocks of SL_BLOCK points so that the block's rows stay in cache
 * and the phase timers cost nothing; the order of every sum is that of a point-by-point
 * loop.
 *
 * Kernel-rate term (eqs. 20-26).  Psi*_I = C phi_dot_a, phi_dot_a ~ n.(v - v_I)/a, gives
 * the term N v of eq. 24.  It is NEGLECTED here: (1) with the lumped (row-sum) mass the
 * coefficients are the particle velocities and the N term is a convective correction of
 * order |grad v| a relative to the inertia term's own velocity scale; it vanishes for a
 * rigid translation (v = v_I makes phi_dot = 0); (2) a consistent N would need the
 * consistent-mass structure that the lumped explicit scheme does not carry.  The energy
 * ledger therefore holds without an N-work column.  See docs/notes/semilag.md.
 *
 * Contact (contact.h): when the scene has a contact object, nm_contact_select decides
 * which cross-body candidates join L's list before its shape functions are built.
 * ICONTACT 2, 3 act in the KINEMATICS (docs/notes/taylor_sl.md, docs/notes/contact.md): at
 * a point L whose row holds other-body nodes, with n the contact normal (nm_contact_normal,
 * outward from L's body) and dbar = sum_own Psi_I du_I / sum_own Psi_I the increment of
 * L's own body at x_L, each other-body node J enters G with
 *     du_J' = dbar + n (n.(du_J - dbar)) + beta P_t (du_J - dbar),   P_t = I - n (x) n
 * (its own normal motion, and beta times its tangential motion relative to L's body), and
 * the forces are the exact conjugates
 *     own I:   f_I = V sigma b_I + (Psi_I / sum_own Psi) (1 - beta) P_t V sigma g_o,
 *     other J: f_J = (n (x) n + beta P_t) V sigma b_J,        g_o = sum_J b_J,
 * (sum f = 0: momentum exact; sum f . du = V sigma : G: the contact does exactly the work
 * the strain records).  beta = 0 for mu = 0 (frictionless: no tangential strain across the
 * interface); for mu > 0 beta is the stick fraction that keeps the transmitted tangential
 * force beta |P_t F| within mu |n.F|, F = V sigma g_o (update_point: 1 if that holds,
 * else bisection).  The earlier treatment projected only the forces: the strain still saw
 * the tangential slip (a plastic shear layer that acts as friction) and the modified forces
 * were not conjugate to it, so they did work the strain energy did not record; the Taylor
 * bar blew up at its flaring rim.  nm_contact_adjust now runs only for ICONTACT 1 (force
 * statistics) and for points whose contact normal is undefined.  Without a contact object
 * no contact code runs.
 *
 * Stabilization (optional, NM_STAB_SUBCELL; physics.md 5.3, after the modified nodal
 * integration of Puso, Chen, Zywicki and Elmer 2008): each cube is split into two halves
 * along each direction d; the half-cell gradients along d differ from the cell's by
 * +-q_d, q_d = sum_I d_I q_Id (snni.h), which is blind to linear fields and large for
 * the odd-even modes that SNNI's face points cannot see.  The energy
 *     E_stab = sum_L sum_d (c/2) V_L sym(q_d (x) e_d) : C : sym(q_d (x) e_d)
 * with the elastic tangent C (lambda, G of the point's material) and c = stab_coef is
 * accumulated incrementally like the stress (rotated with Q): per direction a
 * stabilization stress S_d += c C : sym(dq_d (x) e_d), force f_I += V_L S_d e_d q_Id.
 * Its work is kept separately for the ledger (history.csv column "stabilization").
 *
 * Calls: semilag.c (lists), snni.c (rows), kinematics.c, linalg.c, contact.c, the
 * material models, timers.c, error.c.
 */
#include <math.h>
#include <string.h>
#include "error.h"
#include "kinematics.h"
#include "linalg.h"
#include "mem.h"
#include "semilag.h"
#include "solver.h"
#include "timers.h"

#define SL_BLOCK 32

static void ensure_block(nm_semilag *sl, int need)
{
    int cap = sl->bcap > 0 ? sl->bcap : 1024;
    if (!sl->boff) sl->boff = nm_alloc(SL_BLOCK + 1, sizeof(int), "semi-Lagrangian block rows");
    if (!sl->bskip) sl->bskip = nm_alloc(SL_BLOCK, sizeof(unsigned char), "semi-Lagrangian skipped points");
    if (need <= sl->bcap) return;
    while (cap < need) cap *= 2;
    sl->bcap = cap;
    sl->bnb = nm_realloc(sl->bnb, (size_t)cap, sizeof(int), "semi-Lagrangian block rows");
    sl->bpsi = nm_realloc(sl->bpsi, (size_t)cap, sizeof(double), "semi-Lagrangian block values");
    sl->bgrad = nm_realloc(sl->bgrad, 3 * (size_t)cap, sizeof(double), "semi-Lagrangian block gradients");
    sl->bf = nm_realloc(sl->bf, 3 * (size_t)cap, sizeof(double), "semi-Lagrangian block forces");
    if (sl->stab) sl->bq = nm_realloc(sl->bq, 3 * (size_t)cap, sizeof(double), "semi-Lagrangian block sub-cell operator");
    if (sl->ct) {
        sl->keep = nm_realloc(sl->keep, (size_t)cap, sizeof(unsigned char), "contact selection");
        sl->sel = nm_realloc(sl->sel, (size_t)cap, sizeof(int), "contact selection");
    }
}

/* Row of point L into the block buffers at offset o; returns its length in *nnb. */
static int build_row(nm_solver *s, nm_semilag *sl, int L, int o, int *nnb)
{
    const int *cand = sl->cand.rows.idx + sl->cand.rows.off[L];
    int nc = sl->cand.rows.off[L + 1] - sl->cand.rows.off[L];
    if (sl->ct && sl->mixed_row[L]) {
        int k, m = 0;
        nm_contact_select(sl->ct, L, nc, cand, sl->x, s->v, sl->sig_prev, sl->keep);
        for (k = 0; k < nc; k++)
            if (sl->keep[k]) sl->sel[m++] = cand[k];
        cand = sl->sel;
        nc = m;
    }
    if (nm_snni_row(sl->ws, sl->x + 3 * (size_t)L, sl->h[L], nc, cand, sl->x, sl->a, sl->ainv,
                    sl->bnb + o, sl->bpsi + o, sl->bgrad + 3 * (size_t)o, sl->stab ? sl->bq + 3 * (size_t)o : NULL,
                    nnb, NULL) != NM_OK)
        return nm_fail(NULL, 0, "semi-Lagrangian SNNI at node %d (step %d, t = %.6g): %d candidates, cell side %g, "
                       "support (%g, %g, %g)", L + 1, s->step, s->t, nc, sl->h[L],
                       sl->a[3 * L], sl->a[3 * L + 1], sl->a[3 * L + 2]);
    return NM_OK;
}

/* Increment of the sub-cell stresses of point L (rotated with Q). */
static void update_stabilization(nm_semilag *sl, const nm_material *mat, int L, int nnb, const int *nb,
                                 const double *q, const double *d, const double Q[9])
{
    double dq[3][3];   /* dq[dir][comp] = sum_k du_comp q_dir */
    int k, dir, i;
    memset(dq, 0, sizeof dq);
    for (k = 0; k < nnb; k++) {
        const double *dI = d + 3 * (size_t)nb[k], *pI = sl->dprev + 3 * (size_t)nb[k], *qk = q + 3 * k;
        double du0 = dI[0] - pI[0], du1 = dI[1] - pI[1], du2 = dI[2] - pI[2];
        for (dir = 0; dir < 3; dir++) {
            dq[dir][0] += du0 * qk[dir];
            dq[dir][1] += du1 * qk[dir];
            dq[dir][2] += du2 * qk[dir];
        }
    }
    for (dir = 0; dir < 3; dir++) {
        double *S = sl->sstab + 18 * (size_t)L + 6 * dir, e[6], tr;
        /* e = sym(dq (x) e_dir): e_ij = (dq_i delta_j,dir + dq_j delta_i,dir)/2 */
        memset(e, 0, sizeof e);
        e[dir] = dq[dir][dir];
        if (dir == 0) { e[3] = 0.5 * dq[0][1]; e[5] = 0.5 * dq[0][2]; }
        if (dir == 1) { e[3] = 0.5 * dq[1][0]; e[4] = 0.5 * dq[1][2]; }
        if (dir == 2) { e[5] = 0.5 * dq[2][0]; e[4] = 0.5 * dq[2][1]; }
        nm_rotate_voigt(Q, S);
        tr = mat->lambda * (e[0] + e[1] + e[2]);
        for (i = 0; i < 3; i++) S[i] += sl->stab_coef * (tr + 2.0 * mat->G * e[i]);
        for (i = 3; i < 6; i++) S[i] += sl->stab_coef * 2.0 * mat->G * e[i];
    }
}

/* Kernel contact frame of point L (ICONTACT 2, 3; see the header): 1 when L's row holds
 * nodes of another body, the contact normal n (outward normal of L's body) is defined and
 * L's own-body nodes carry a positive share *wown = sum_own Psi_I(x_L) of the partition
 * of unity.  *mu: the smallest friction coefficient of L's body with the other bodies of
 * the row. */
static int contact_frame(const nm_semilag *sl, int L, int nnb, const int *nb, const double *psi,
                         const double *grad, double n[3], double *wown, double *mu)
{
    int k, bL, other = 0;
    double ws = 0.0, mu_min = HUGE_VAL;
    if (!sl->ct || !sl->kinematic || !sl->mixed_row[L]) return 0;
    bL = nm_contact_body(sl->ct, L);
    for (k = 0; k < nnb; k++) {
        int B = nm_contact_body(sl->ct, nb[k]);
        if (B == bL) {
            ws += psi[k];
        } else {
            double m = nm_contact_mu(sl->ct, bL, B);
            other = 1;
            if (m < mu_min) mu_min = m;
        }
    }
    if (!other || !(ws > 0.0)) return 0;
    if (!nm_contact_normal(sl->ct, L, nnb, nb, psi, grad, n)) return 0;
    *wown = ws;
    *mu = mu_min;
    return 1;
}

/* G = sum_I du_I (x) b_I(x_L), du = d - dprev.  In a contact frame (fr) the other body's
 * node J enters as L's approximation sees it,
 *     du_J' = dbar + n (n.(du_J - dbar)) + beta P_t (du_J - dbar),
 * its own normal motion and beta times its tangential motion relative to L's body
 * (beta = 0 frictionless, 1 stick). */
static void contact_gradient(const nm_semilag *sl, int L, int nnb, const int *nb, const double *grad,
                             const double *d, int fr, const double n[3], const double dbar[3], double beta,
                             double G[9])
{
    int k, i, bL = fr ? nm_contact_body(sl->ct, L) : 0;
    memset(G, 0, 9 * sizeof(double));
    for (k = 0; k < nnb; k++) {
        const double *dI = d + 3 * (size_t)nb[k], *pI = sl->dprev + 3 * (size_t)nb[k], *g = grad + 3 * k;
        double du[3];
        for (i = 0; i < 3; i++) du[i] = dI[i] - pI[i];
        if (fr && nm_contact_body(sl->ct, nb[k]) != bL) {
            double rel[3], r;
            for (i = 0; i < 3; i++) rel[i] = du[i] - dbar[i];
            r = n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2];
            if (beta > 0.0)
                for (i = 0; i < 3; i++) du[i] = dbar[i] + r * n[i] + beta * (rel[i] - r * n[i]);
            else
                for (i = 0; i < 3; i++) du[i] = dbar[i] + r * n[i];
        }
        for (i = 0; i < 3; i++) {
            G[3 * i + 0] += du[i] * g[0];
            G[3 * i + 1] += du[i] * g[1];
            G[3 * i + 2] += du[i] * g[2];
        }
    }
}

/* From G: incremental kinematics, Hughes-Winget rotation, material update of sig, eps and
 * hist in place; the new cell volume in *Vnew and the rotation in Q. */
static int strain_and_stress(nm_solver *s, nm_semilag *sl, int L, const double G[9], double *sig, double *eps,
                             double *hist, double *Vnew, double Q[9])
{
    const nm_material *mat = &s->mats[s->mdl->mat[L]];
    double A[9], B[9], Binv[9], Lh[9], deps[6], detA;
    nm_matctx ctx;
    int k;
    for (k = 0; k < 9; k++) {
        A[k] = -G[k];
        B[k] = -0.5 * G[k];
    }
    A[0] += 1.0; A[4] += 1.0; A[8] += 1.0;
    B[0] += 1.0; B[4] += 1.0; B[8] += 1.0;
    detA = nm_det3(A);
    if (!(detA > 0.0) || !isfinite(detA))
        return nm_fail(NULL, 0, "inverted volume at node %d (step %d, t = %.6g): the incremental deformation "
                       "gradient has det = 1/det(I - grad du) with det(I - grad du) = %.6g", L + 1, s->step, s->t, detA);
    if (nm_inv3(B, Binv) != 0)
        return nm_fail(NULL, 0, "singular mid-step deformation at node %d (step %d, t = %.6g)", L + 1, s->step, s->t);
    nm_mul3(G, Binv, Lh);
    nm_hw_from_gradient(Lh, deps, Q);
    nm_rotate_voigt(Q, sig);
    nm_rotate_voigt(Q, eps);
    for (k = 0; k < 6; k++) eps[k] += deps[k];
    *Vnew = sl->vol[L] / detA;
    ctx.dt = s->dt;
    ctx.J = *Vnew / sl->vol0[L];
    ctx.h = cbrt(*Vnew);
    ctx.Q = Q;
    if (mat->cls->update(mat, &ctx, deps, sig, hist) != NM_OK)
        return nm_fail(NULL, 0, "material update failed at node %d (step %d, t = %.6g)", L + 1, s->step, s->t);
    for (k = 0; k < 6; k++)
        if (!isfinite(sig[k]))
            return nm_fail(NULL, 0, "non-finite stress at node %d (step %d, t = %.6g)", L + 1, s->step, s->t);
    if (!(*Vnew > 0.0) || !isfinite(*Vnew))
        return nm_fail(NULL, 0, "cell volume %g at node %d (step %d, t = %.6g)", *Vnew, L + 1, s->step, s->t);
    return NM_OK;
}

/* F = V sigma g_o, g_o = sum of the other bodies' smoothed gradients in L's row: the
 * force L's integration sends to the other bodies before the projection. */
static void other_body_force(const nm_semilag *sl, int L, int nnb, const int *nb, const double *grad,
                             const double *S, double V, double F[3])
{
    double go[3] = {0.0, 0.0, 0.0};
    int k, bL = nm_contact_body(sl->ct, L);
    for (k = 0; k < nnb; k++)
        if (nm_contact_body(sl->ct, nb[k]) != bL) {
            go[0] += grad[3 * k];
            go[1] += grad[3 * k + 1];
            go[2] += grad[3 * k + 2];
        }
    F[0] = V * (S[0] * go[0] + S[3] * go[1] + S[5] * go[2]);
    F[1] = V * (S[3] * go[0] + S[1] * go[1] + S[4] * go[2]);
    F[2] = V * (S[5] * go[0] + S[4] * go[1] + S[2] * go[2]);
}

/* Coulomb measure of the transmitted force: beta |P_t F| / (mu |n.F|) for a compressive
 * interface (n.F < 0), and +inf for a tensile one with beta > 0 (no friction in tension). */
static double coulomb_ratio(const double F[3], const double n[3], double beta, double mu)
{
    double fn = F[0] * n[0] + F[1] * n[1] + F[2] * n[2], t[3], tm;
    int i;
    for (i = 0; i < 3; i++) t[i] = F[i] - fn * n[i];
    tm = beta * sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (tm == 0.0) return 0.0;
    if (!(fn < 0.0)) return HUGE_VAL;
    return tm / (mu * (-fn));
}

/* A point's material state (stress, strain, history of nh doubles) into / out of buf. */
static void state_save(double *buf, const double *sig, const double *eps, const double *hist, int nh)
{
    memcpy(buf, sig, 6 * sizeof(double));
    memcpy(buf + 6, eps, 6 * sizeof(double));
    if (nh) memcpy(buf + 12, hist, (size_t)nh * sizeof(double));
}

static void state_load(const double *buf, double *sig, double *eps, double *hist, int nh)
{
    memcpy(sig, buf, 6 * sizeof(double));
    memcpy(eps, buf + 6, 6 * sizeof(double));
    if (nh) memcpy(hist, buf + 12, (size_t)nh * sizeof(double));
}

/* Frictional contact (mu > 0) at point L: the stick fraction beta, the largest in [0, 1]
 * found whose updated stress keeps the transmitted tangential force within Coulomb's
 * cone, beta |P_t F| <= mu |n.F| with F = V sigma(beta) g_o.  beta = 1 (stick) if that
 * holds; else bisection of [lo, hi] to 1e-6, lo admissible (lo = 0 always is: nothing
 * tangential is transmitted), hi not, each trial a material update restarted from the
 * saved state.  (A false-position search was tried: the ratio is not monotone in beta
 * under plastic flow and it settled on smaller admissible values; the sliding block then
 * felt 0.62 of mu times the normal impulse instead of 0.98.)  The state is left as found. */
static double stick_fraction(nm_solver *s, nm_semilag *sl, int L, int nnb, const int *nb, const double *grad,
                             const double *d, const double n[3], const double dbar[3], double mu,
                             double *sig, double *eps, double *hist, int nh)
{
    double lo = 0.0, hi = 1.0, G[9], Q[9], F[3], Vnew;
    int it;
    state_save(sl->trial, sig, eps, hist, nh);
    for (it = 0; it < 40 && hi - lo >= 1e-6; it++) {
        double b = it == 0 ? 1.0 : 0.5 * (lo + hi);
        int ok;
        state_load(sl->trial, sig, eps, hist, nh);
        contact_gradient(sl, L, nnb, nb, grad, d, 1, n, dbar, b, G);
        ok = strain_and_stress(s, sl, L, G, sig, eps, hist, &Vnew, Q) == NM_OK;
        if (!ok) nm_clear_error();          /* a trial may fail: look lower */
        if (ok) other_body_force(sl, L, nnb, nb, grad, sig, Vnew, F);
        if (ok && coulomb_ratio(F, n, b, mu) <= 1.0) {
            lo = b;
            if (it == 0) break;             /* stick */
        } else {
            hi = b;
        }
    }
    state_load(sl->trial, sig, eps, hist, nh);
    return lo;
}

/* Pass 1 at point L: incremental kinematics, Hughes-Winget, material, volume.  In a
 * contact frame the other body's nodes enter with the projected motion of
 * contact_gradient, beta = 0 frictionless or the stick fraction above; the forces of
 * pass 2 are the conjugates of the same kinematics, so the contact does exactly the work
 * the strain records. */
static int update_point(nm_solver *s, nm_semilag *sl, int L, int nnb, const int *nb, const double *psi,
                        const double *grad, const double *q, const double *d)
{
    const nm_material *mat = &s->mats[s->mdl->mat[L]];
    double *sig = s->sig + 6 * (size_t)L, *eps = s->eps + 6 * (size_t)L;
    double *hist = s->hist ? s->hist + s->hist_off[L] : NULL;
    int nh = s->hist ? s->hist_off[L + 1] - s->hist_off[L] : 0;
    double G[9], Q[9], Vnew, cL, n[3], wown = 0.0, mu = 0.0, beta = 0.0, dbar[3] = {0.0, 0.0, 0.0};
    int k, i, fr, rc;
    fr = contact_frame(sl, L, nnb, nb, psi, grad, n, &wown, &mu);
    if (fr) {   /* own-body increment at x_L: sum_own Psi_I du_I / sum_own Psi_I */
        int bL = nm_contact_body(sl->ct, L);
        for (k = 0; k < nnb; k++) {
            const double *dI = d + 3 * (size_t)nb[k], *pI = sl->dprev + 3 * (size_t)nb[k];
            if (nm_contact_body(sl->ct, nb[k]) != bL) continue;
            for (i = 0; i < 3; i++) dbar[i] += psi[k] * (dI[i] - pI[i]) / wown;
        }
        if (mu > 0.0) beta = stick_fraction(s, sl, L, nnb, nb, grad, d, n, dbar, mu, sig, eps, hist, nh);
    }
    contact_gradient(sl, L, nnb, nb, grad, d, fr, n, dbar, beta, G);
    if ((rc = strain_and_stress(s, sl, L, G, sig, eps, hist, &Vnew, Q)) != NM_OK) return rc;
    if (fr) {
        double F[3];
        other_body_force(sl, L, nnb, nb, grad, sig, Vnew, F);
        nm_contact_record_kinematic(sl->ct, F, n, beta, mu);
        sl->beta[L] = beta;
    }
    sl->vol[L] = Vnew;
    sl->h[L] = cbrt(Vnew);
    if (sl->stab) update_stabilization(sl, mat, L, nnb, nb, q, d, Q);
    cL = mat->cls->wave_speed ? mat->cls->wave_speed(mat, hist) : mat->c_dil;
    if (cL > 0.0 && sl->h[L] / cL < sl->hc_min) sl->hc_min = sl->h[L] / cL;
    return NM_OK;
}

/* Pass 2 at point L: contributions V sigma b (+ stabilization), contact, scatter. */
static void assemble_point(nm_solver *s, nm_semilag *sl, int L, int nnb, const int *nb, const double *psi,
                           const double *grad, const double *q, double *f, double *fint)
{
    const double *S = s->sig + 6 * (size_t)L;
    double V = sl->vol[L], n[3], wown = 0.0, mu = 0.0, beta = 0.0;
    int k, fr;
    fr = contact_frame(sl, L, nnb, nb, psi, grad, n, &wown, &mu);
    if (fr) beta = sl->beta[L];
    for (k = 0; k < nnb; k++) {
        const double *g = grad + 3 * k;
        double *fk = f + 3 * k;
        fk[0] = V * (S[0] * g[0] + S[3] * g[1] + S[5] * g[2]);
        fk[1] = V * (S[3] * g[0] + S[1] * g[1] + S[4] * g[2]);
        fk[2] = V * (S[5] * g[0] + S[4] * g[1] + S[2] * g[2]);
    }
    if (fr) {   /* forces conjugate to the projected kinematics of update_point */
        int bL = nm_contact_body(sl->ct, L);
        double go[3] = {0.0, 0.0, 0.0}, t[3], tn;
        for (k = 0; k < nnb; k++)
            if (nm_contact_body(sl->ct, nb[k]) != bL) {
                const double *g = grad + 3 * k;
                double *fk = f + 3 * k, fn = fk[0] * n[0] + fk[1] * n[1] + fk[2] * n[2];
                go[0] += g[0];
                go[1] += g[1];
                go[2] += g[2];
                /* other body: the normal part, and beta times the tangential part */
                fk[0] = fn * n[0] + beta * (fk[0] - fn * n[0]);
                fk[1] = fn * n[1] + beta * (fk[1] - fn * n[1]);
                fk[2] = fn * n[2] + beta * (fk[2] - fn * n[2]);
            }
        t[0] = V * (S[0] * go[0] + S[3] * go[1] + S[5] * go[2]);
        t[1] = V * (S[3] * go[0] + S[1] * go[1] + S[4] * go[2]);
        t[2] = V * (S[5] * go[0] + S[4] * go[1] + S[2] * go[2]);
        tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
        for (k = 0; k < 3; k++) t[k] = (1.0 - beta) * (t[k] - tn * n[k]);   /* (1 - beta) P_t V sigma g_o */
        for (k = 0; k < nnb; k++)
            if (nm_contact_body(sl->ct, nb[k]) == bL) {
                double w = psi[k] / wown;
                f[3 * k] += w * t[0];
                f[3 * k + 1] += w * t[1];
                f[3 * k + 2] += w * t[2];
            }
    }
    if (sl->stab) {
        const double *T = sl->sstab + 18 * (size_t)L;
        for (k = 0; k < nnb; k++) {
            const double *qk = q + 3 * k;
            double *fs = sl->fstab + 3 * (size_t)nb[k], st[3];
            /* column dir of S_dir: (S_0dir, S_1dir, S_2dir) */
            st[0] = V * (T[0] * qk[0] + T[6 + 3] * qk[1] + T[12 + 5] * qk[2]);
            st[1] = V * (T[3] * qk[0] + T[6 + 1] * qk[1] + T[12 + 4] * qk[2]);
            st[2] = V * (T[5] * qk[0] + T[6 + 4] * qk[1] + T[12 + 2] * qk[2]);
            f[3 * k] += st[0];
            f[3 * k + 1] += st[1];
            f[3 * k + 2] += st[2];
            fs[0] += st[0];
            fs[1] += st[1];
            fs[2] += st[2];
        }
    }
    if (sl->ct && sl->mixed_row[L] && !fr) nm_contact_adjust(sl->ct, L, nnb, nb, psi, grad, s->v, f);
    for (k = 0; k < nnb; k++) {
        double *fI = fint + 3 * (size_t)nb[k];
        fI[0] += f[3 * k];
        fI[1] += f[3 * k + 1];
        fI[2] += f[3 * k + 2];
    }
}

/* A dormant point (semilag.h, frozen rows): all its candidates are fixed in x, y, z, so
 * G = 0 exactly this step, and its stresses are zero, so its contributions V sigma b
 * (and V S_d q) are zero.  Its update would leave sigma, eps, the history and V as they
 * are; skipping it changes no number of the run. */
static int point_is_dormant(const nm_solver *s, const nm_semilag *sl, int L)
{
    const double *sig = s->sig + 6 * (size_t)L;
    int k;
    if (!sl->frozen_row || !sl->frozen_row[L]) return 0;
    for (k = 0; k < 6; k++)
        if (sig[k] != 0.0) return 0;
    if (sl->stab)
        for (k = 0; k < 18; k++)
            if (sl->sstab[18 * (size_t)L + k] != 0.0) return 0;
    return 1;
}

/* What update_point leaves of a dormant point: its share of min h/c. */
static void skip_point(const nm_solver *s, nm_semilag *sl, int L)
{
    const nm_material *mat = &s->mats[s->mdl->mat[L]];
    const double *hist = s->hist ? s->hist + s->hist_off[L] : NULL;
    double cL = mat->cls->wave_speed ? mat->cls->wave_speed(mat, hist) : mat->c_dil;
    if (cL > 0.0 && sl->h[L] / cL < sl->hc_min) sl->hc_min = sl->h[L] / cL;
    sl->stat_skipped += 1.0;
}

int nm_force_semilag(nm_solver *s, const double *d, double *fint)
{
    nm_semilag *sl = s->sl;
    const nm_model *m = s->mdl;
    int n = s->n, L0, i, rc = NM_OK;
    size_t rows_now = 0;

    for (i = 0; i < 3 * n; i++) sl->x[i] = m->X[i] + d[i];
    if (nm_semilag_update_lists(sl, m, s->v, s->dt) != NM_OK)
        return nm_fail(NULL, 0, "semi-Lagrangian neighbour search at step %d (t = %.6g)", s->step, s->t);
    memset(fint, 0, 3 * (size_t)n * sizeof(double));
    if (sl->stab) {
        double *t = sl->fstab_old;
        sl->fstab_old = sl->fstab;
        sl->fstab = t;
        memset(sl->fstab, 0, 3 * (size_t)n * sizeof(double));
    }
    if (sl->ct) {
        memcpy(sl->sig_prev, s->sig, 6 * (size_t)n * sizeof(double));
        nm_contact_begin_step(sl->ct);
    }
    sl->hc_min = HUGE_VAL;
    if (sl->estimate_due) nm_semilag_capture_begin(sl);
    for (L0 = 0; L0 < n && rc == NM_OK; L0 += SL_BLOCK) {
        int L1 = L0 + SL_BLOCK < n ? L0 + SL_BLOCK : n, L;
        ensure_block(sl, sl->cand.rows.off[L1] - sl->cand.rows.off[L0]);
        nm_timer_start(NM_T_SHAPE);
        sl->boff[0] = 0;
        for (L = L0; L < L1; L++) {
            int nnb = 0;
            sl->bskip[L - L0] = (unsigned char)point_is_dormant(s, sl, L);
            if (!sl->bskip[L - L0] && (rc = build_row(s, sl, L, sl->boff[L - L0], &nnb)) != NM_OK) break;
            sl->boff[L - L0 + 1] = sl->boff[L - L0] + nnb;
        }
        sl->stat_rows += (double)sl->boff[L1 - L0];
        rows_now += (size_t)sl->boff[L1 - L0];
        nm_timer_stop(NM_T_SHAPE);
        if (rc != NM_OK) break;
        nm_timer_start(NM_T_STRESS);
        for (L = L0; L < L1; L++) {
            int o = sl->boff[L - L0];
            if (sl->bskip[L - L0]) {
                skip_point(s, sl, L);
                continue;
            }
            if ((rc = update_point(s, sl, L, sl->boff[L - L0 + 1] - o, sl->bnb + o, sl->bpsi + o, sl->bgrad + 3 * (size_t)o,
                                   sl->stab ? sl->bq + 3 * (size_t)o : NULL, d)) != NM_OK)
                break;
        }
        nm_timer_stop(NM_T_STRESS);
        if (rc != NM_OK) break;
        nm_timer_start(NM_T_FORCE);
        for (L = L0; L < L1; L++) {
            int o = sl->boff[L - L0];
            if (sl->estimate_due)
                nm_semilag_capture_row(sl, L, sl->boff[L - L0 + 1] - o, sl->bnb + o, sl->bgrad + 3 * (size_t)o, sl->vol[L]);
            if (sl->bskip[L - L0]) continue;
            assemble_point(s, sl, L, sl->boff[L - L0 + 1] - o, sl->bnb + o, sl->bpsi + o, sl->bgrad + 3 * (size_t)o,
                           sl->stab ? sl->bq + 3 * (size_t)o : NULL, sl->bf + 3 * (size_t)o, fint);
        }
        nm_timer_stop(NM_T_FORCE);
    }
    if (rc == NM_OK && sl->estimate_due) rc = nm_semilag_capture_estimate(sl, m);
    sl->rows_last = rows_now;
    if (rc != NM_OK) return NM_ERR;
    sl->stat_cands += (double)sl->cand.rows.off[n];
    sl->stat_points += (double)n;
    memcpy(sl->dprev, d, 3 * (size_t)n * sizeof(double));
    sl->first = 0;
    return NM_OK;
}
