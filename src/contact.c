/* contact.c - kernel contact between bodies (manual ch. 5, eqs. 32-37; physics.md 5.4).
 *
 * Called by the semi-Lagrangian force assembly (force_semilag.c) at the integration points L
 * whose rows meet another body: the selection, then the kinematic contact or the record.
 *
 * nm_contact_select (natural kernel contact, eq. 34).  A candidate node J of another body
 * joins L's neighbour set when the pair is in contact, judged from the state at the start
 * of the step (the test would be circular otherwise):
 *     n  = (x_L - x_J)/|x_L - x_J|           (points from J to L, eq. 34's n_IJ)
 *     vn = (v_L - v_J).n,  sn = n.sigma_prev(L).n,  tau = 1e-6 x the largest modulus
 *          (param[0] of the material sets: E, or G for AFC); |sn| <= tau counts as zero
 *     keep J  iff  sn < -tau                  (interface at L in compression along n)
 *              or  vn < 0 and sn <= tau       (approaching, and L not in tension along n)
 *     coincident points (|x_L - x_J| <= 1e-9 times the smallest support half-width of
 *     L's body) have no direction: they are kept, since two bodies occupying the same
 *     point have interpenetrated and the gap element is what pushes them apart.
 * Everything else is released: separating or at rest without compression (the
 * relative-velocity release of chapter 1), and approaching while L is in tension along n
 * (a node joining then would feel L's existing tension at once and be pulled in: with the
 * two bars of the tests this made natural contact sticky and let particles of the two
 * bodies come within 0.2 h of each other after the rebound).  Nodes of L's own body are
 * always kept.
 *
 * Kinematic contact (ICONTACT = 2, 3; docs/notes/taylor_sl.md, docs/notes/contact.md).
 * At a point L whose row holds other-body nodes, with n the contact normal (outward from
 * L's body, below) and dbar = sum_own Psi_I du_I / sum_own Psi_I the increment of L's own
 * body at x_L (nm_contact_own_increment), each other-body node J enters L's strain with
 *     du_J' = dbar + n (n.(du_J - dbar)) + beta P_t (du_J - dbar),   P_t = I - n (x) n
 * (nm_contact_node_increment: its own normal motion, and beta times its tangential motion
 * relative to L's body), and the forces are the exact conjugates (nm_contact_project_forces)
 *     own I:   f_I = V sigma b_I + (Psi_I / sum_own Psi) (1 - beta) P_t V sigma g_o,
 *     other J: f_J = (n (x) n + beta P_t) V sigma b_J,        g_o = sum_J b_J,
 * so sum f = 0 (momentum exact) and sum f . du = V sigma : G (the contact does exactly the
 * work the strain records).  The particle-mode control's forces take the same projection
 * (nm_contact_project_share, nm_contact_share_rest); the stabilization of force_semilag.c
 * works on L's own-body row instead and sends nothing across.  beta = 0 for mu = 0 (frictionless);
 * for mu > 0 beta is the stick fraction (nm_contact_stick_fraction) that keeps the
 * transmitted tangential force beta |P_t F| within mu |n.F|, F = V sigma(beta) g_o: 1 if
 * that holds, else bisection of [lo, hi] to 1e-6, lo admissible (lo = 0 always is),
 * hi not, each trial a material update by the caller's callback from the saved state.
 * (A false-position search was tried: the ratio is not monotone in beta under plastic
 * flow and it settled on smaller admissible values; the sliding block then felt 0.62 of
 * mu times the normal impulse instead of 0.98.)  mu = mean of the two bodies'
 * FRIC_COEFF (manual ch. 3), the smallest over the row's other bodies.
 * A frame needs a defined normal and a positive own-body share sum_own Psi_I(x_L); a
 * point of ICONTACT 2, 3 without one keeps its raw forces (natural kernel contact) and is
 * counted in stats.skipped (nm_contact_record_raw).
 *
 * Normals:
 *   ICONTACT 2, level set (eqs. 35-37): phi = sum_k psi_k C_k, C = +1 for L's body and -1
 *     for any other; n = -grad phi/|grad phi| with the smoothed gradient grad phi =
 *     sum_k grad_k C_k (eq. 37).  Undefined when |grad phi| <= 1e-10 sum_k |grad_k|.
 *   ICONTACT 3, nodal orientation: n = normalized sum over the other-body nodes k of L's
 *     list of |psi_k| (x_k - x_L)/|x_k - x_L| (the kernel-weighted mean direction from L
 *     to the other body; equal weights if every psi_k is 0; coincident nodes skipped).
 *     Needs the positions (nm_contact_set_positions).
 *   --contact-normal=density (nm_contact_set_normal_kind, session 6; docs/notes/contact.md):
 *     n = grad(rho_other - rho_own)/|...| at x_L, rho_B(x) = sum_{k in B} V_k W(|x - x_k|/R)
 *     over the nodes of L's row that cover x_L (psi or grad not zero), W the cubic B-spline
 *     of radius R = 1.0001 max_k |x_k - x_L| over them (every one weighs), so that
 *     grad rho_B(x_L) = sum_{k in B} V_k |W'(q_k)|/R (x_k - x_L)/r_k.
 *     The level set of eq. 35 is built from RK functions normalized over the row of both
 *     bodies; where the row reaches empty space (at the rim of a face pressed on a plate)
 *     that normalization tilts the normal towards the empty side (measured at the Taylor
 *     bar's rim, VALIDATION.md 4c).  Raw kernel densities see empty space as empty, and
 *     the difference is antisymmetric in the two bodies, so both sides of an interface
 *     agree on the normal.  V_k is the particle's initial volume (its mass over its initial
 *     density: the current volumes change inside the point loop, and the normal must not
 *     depend on the order of the points); without volumes (nm_contact_set_volumes) V_k = 1.
 *   Each falls back to the other when undefined (counted in stats.fallbacks); the density
 *     normal falls back to the level set.
 * ICONTACT = 1 changes nothing: nm_contact_record_raw records the normal and tangential
 * force sent to each other body (level-set normal) for the statistics.
 *
 * Statistics per step: sum of |F_n| and of |F_t| transmitted; for kinematic points the
 * largest beta |P_t F| / (mu |n.F| + 1e-12 |F|), the small term a round-off allowance.
 *
 * Calls mem.c and error.c only (never a material model: the trial updates of the
 * stick-fraction search are the caller's callback).
 */
#include <math.h>
#include <string.h>
#include "contact.h"
#include "error.h"
#include "mem.h"

struct nm_contact {
    int icontact;
    int n, nbody;
    int *body;          /* [n] body set of each node (0-based) */
    double *mu;         /* [nbody * nbody] mean friction coefficient of the pair */
    double *tol;        /* [nbody] coincidence distance of the body's points */
    double stress_tol;  /* normal stresses within +-stress_tol count as zero in select */
    const double *x;    /* current positions (ICONTACT = 3), not owned, may be NULL */
    const double *vol;  /* initial particle volumes (the density normal), not owned, may be NULL */
    int normal_kind;    /* NM_CNORMAL_*: 0 the ICONTACT's own */
    int own_rows;       /* 1: select keeps L's own body only (contact_penalty.h) */
    nm_contact_stats st;
};

int nm_contact_create(const nm_control *c, const nm_model *m, nm_contact **out)
{
    nm_contact *ct;
    int i, j, nb = c->nbody;
    *out = NULL;
    if (nb < 2 || c->icontact == 0) return NM_OK;
    if (c->icontact < 0 || c->icontact > 3)
        return nm_fail(c->path, 0, "ICONTACT: expected 0, 1, 2 or 3, found %d", c->icontact);
    for (i = 0; i < m->n; i++)
        if (m->body[i] < 0 || m->body[i] >= nb)
            return nm_fail(c->path, 0, "contact: node %d has body set index %d, expected 0..%d",
                           i + 1, m->body[i], nb - 1);
    ct = nm_alloc(1, sizeof *ct, "contact");
    ct->icontact = c->icontact;
    ct->n = m->n;
    ct->nbody = nb;
    ct->body = nm_alloc((size_t)m->n, sizeof(int), "contact body of node");
    memcpy(ct->body, m->body, (size_t)m->n * sizeof(int));
    ct->mu = nm_alloc((size_t)nb * (size_t)nb, sizeof(double), "contact friction pairs");
    for (i = 0; i < nb; i++)
        for (j = 0; j < nb; j++) ct->mu[i * nb + j] = 0.5 * (c->body[i].fric + c->body[j].fric);
    for (i = 0; i < c->nmat; i++)   /* param[0] is E (types 1-3) or G (4, 5): a modulus */
        if (1e-6 * fabs(c->mat[i].param[0]) > ct->stress_tol) ct->stress_tol = 1e-6 * fabs(c->mat[i].param[0]);
    ct->tol = nm_alloc((size_t)nb, sizeof(double), "contact coincidence distances");
    for (i = 0; i < nb; i++) ct->tol[i] = -1.0;
    if (m->a) {
        for (i = 0; i < m->n; i++) {
            double amin = m->a[3 * i];
            int b = m->body[i];
            if (m->a[3 * i + 1] < amin) amin = m->a[3 * i + 1];
            if (m->a[3 * i + 2] < amin) amin = m->a[3 * i + 2];
            if (amin > 0.0 && (ct->tol[b] < 0.0 || 1e-9 * amin < ct->tol[b])) ct->tol[b] = 1e-9 * amin;
        }
    }
    for (i = 0; i < nb; i++)
        if (ct->tol[i] < 0.0) ct->tol[i] = 0.0;   /* no size known: exact coincidence only */
    *out = ct;
    return NM_OK;
}

void nm_contact_destroy(nm_contact *ct)
{
    if (!ct) return;
    nm_free(ct->body);
    nm_free(ct->mu);
    nm_free(ct->tol);
    nm_free(ct);
}

void nm_contact_set_positions(nm_contact *ct, const double *x)
{
    if (ct) ct->x = x;
}

void nm_contact_set_volumes(nm_contact *ct, const double *vol)
{
    if (ct) ct->vol = vol;
}

void nm_contact_set_normal_kind(nm_contact *ct, int kind)
{
    if (ct) ct->normal_kind = kind;
}

void nm_contact_set_own_rows(nm_contact *ct, int on)
{
    if (ct) ct->own_rows = on;
}

double nm_contact_mu(const nm_contact *ct, int body_a, int body_b)
{
    return ct->mu[body_a * ct->nbody + body_b];
}

int nm_contact_kind(const nm_contact *ct)
{
    return ct->icontact;
}

int nm_contact_body(const nm_contact *ct, int i)
{
    return ct->body[i];
}

const int *nm_contact_bodies(const nm_contact *ct)
{
    return ct->body;
}

/* n . sigma . n with sigma in Voigt order xx yy zz xy yz xz (tensor shear). */
static double normal_stress(const double s[6], const double n[3])
{
    return s[0] * n[0] * n[0] + s[1] * n[1] * n[1] + s[2] * n[2] * n[2]
         + 2.0 * (s[3] * n[0] * n[1] + s[4] * n[1] * n[2] + s[5] * n[0] * n[2]);
}

void nm_contact_select(const nm_contact *ct, int L, int ncand, const int *cand,
                       const double *x, const double *v, const double *sig_prev,
                       unsigned char *keep)
{
    /* in locals: every store to keep (a char) could alias them, the compiler cannot know */
    const int *body = ct->body, own_rows = ct->own_rows, bL = body[L];
    const double xL0 = x[3 * L], xL1 = x[3 * L + 1], xL2 = x[3 * L + 2], tol2 = ct->tol[bL] * ct->tol[bL];
    const double stol = ct->stress_tol;
    double sL[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    int k;
    if (sig_prev) memcpy(sL, sig_prev + 6 * (size_t)L, sizeof sL);
    for (k = 0; k < ncand; k++) {
        int J = cand[k], BJ = body[J];
        double d[3], r2, r, vn, n[3], sn;
        if (BJ == bL || own_rows) {   /* own rows: penalty contact instead */
            keep[k] = (unsigned char)(BJ == bL);
            continue;
        }
        d[0] = xL0 - x[3 * J];
        d[1] = xL1 - x[3 * J + 1];
        d[2] = xL2 - x[3 * J + 2];
        r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (r2 <= tol2) {       /* coincident: interpenetrated, keep the gap element */
            keep[k] = 1;
            continue;
        }
        r = sqrt(r2);
        n[0] = d[0] / r;
        n[1] = d[1] / r;
        n[2] = d[2] / r;
        sn = sig_prev ? normal_stress(sL, n) : 0.0;
        /* kept when sn < -tol, or when the pair closes (vn < 0) and sn <= tol: vn only
         * where it decides */
        if (sn < -stol) {
            keep[k] = 1;
            continue;
        }
        if (!(sn <= stol)) {
            keep[k] = 0;
            continue;
        }
        vn = 0.0;
        if (v)
            vn = (v[3 * L] - v[3 * J]) * n[0] + (v[3 * L + 1] - v[3 * J + 1]) * n[1]
               + (v[3 * L + 2] - v[3 * J + 2]) * n[2];
        keep[k] = (unsigned char)(vn < 0.0);
    }
}

static double norm3(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* Level-set normal, eqs. 35-37.  Returns 1 when defined. */
static int levelset_normal(const nm_contact *ct, int bL, int nnb, const int *nb,
                           const double *grad, double n[3])
{
    double g[3] = {0.0, 0.0, 0.0}, gs = 0.0, gn;
    int k;
    for (k = 0; k < nnb; k++) {
        double C = ct->body[nb[k]] == bL ? 1.0 : -1.0;
        g[0] += C * grad[3 * k];
        g[1] += C * grad[3 * k + 1];
        g[2] += C * grad[3 * k + 2];
        gs += norm3(grad + 3 * k);
    }
    gn = norm3(g);
    if (!(gn > 1e-10 * gs)) return 0;
    n[0] = -g[0] / gn;
    n[1] = -g[1] / gn;
    n[2] = -g[2] / gn;
    return 1;
}

/* Nodal-orientation normal: kernel-weighted mean direction from L to the other-body
 * nodes of its list.  Returns 1 when defined. */
static int orientation_normal(const nm_contact *ct, int L, int nnb, const int *nb,
                              const double *psi, double n[3])
{
    const double *x = ct->x, *xL;
    double s[3] = {0.0, 0.0, 0.0}, wsum = 0.0, sn, tol2;
    int k, bL = ct->body[L];
    if (!x) return 0;
    xL = x + 3 * L;
    tol2 = ct->tol[bL] * ct->tol[bL];
    for (k = 0; k < nnb; k++)
        if (ct->body[nb[k]] != bL) wsum += fabs(psi[k]);
    for (k = 0; k < nnb; k++) {   /* |psi| weights; equal weights if they all vanish */
        const double *xk = x + 3 * nb[k];
        double d[3], r2, r, w;
        if (ct->body[nb[k]] == bL) continue;
        d[0] = xk[0] - xL[0];
        d[1] = xk[1] - xL[1];
        d[2] = xk[2] - xL[2];
        r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (r2 <= tol2 || r2 == 0.0) continue;
        r = sqrt(r2);
        w = wsum > 0.0 ? fabs(psi[k]) : 1.0;
        s[0] += w * d[0] / r;
        s[1] += w * d[1] / r;
        s[2] += w * d[2] / r;
    }
    sn = norm3(s);
    if (!(sn > 1e-10 * (wsum > 0.0 ? wsum : 1.0))) return 0;
    n[0] = s[0] / sn;
    n[1] = s[1] / sn;
    n[2] = s[2] / sn;
    return 1;
}

/* |W'(q)| of the cubic B-spline W(q) = 2/3 - 4q^2 + 4q^3 (q <= 1/2), 4/3 (1 - q)^3 (q <= 1). */
static double cubic_slope(double q)
{
    if (q <= 0.5) return 8.0 * q - 12.0 * q * q;
    if (q < 1.0) return 4.0 * (1.0 - q) * (1.0 - q);
    return 0.0;
}

/* Node k of L's row covers x_L (its shape value or gradient is not zero): the row may
 * hold candidates that do not. */
static int covers(const double *psi, const double *grad, int k)
{
    return psi[k] != 0.0 || grad[3 * k] != 0.0 || grad[3 * k + 1] != 0.0 || grad[3 * k + 2] != 0.0;
}

/* Node k of the list counts for the density normal: with a row (psi, grad), when it
 * covers x_L; without one (a candidate list), when it lies within R0 of x_L. */
static int density_member(const double *psi, const double *grad, double R0, int k, double r)
{
    return psi ? covers(psi, grad, k) : r < R0;
}

/* Kernel-density normal grad(rho_other - rho_own)/|...| (header) over the nodes of the
 * list that count (density_member).  Returns 1 when defined. */
static int density_sum(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                       const double *grad, double R0, int own_only, double n[3])
{
    const double *x = ct->x, *xL;
    double s[3] = {0.0, 0.0, 0.0}, wsum = 0.0, R = 0.0, sn;
    int k, bL = ct->body[L];
    if (!x) return 0;
    xL = x + 3 * L;
    for (k = 0; k < nnb && psi; k++) {
        const double *xk = x + 3 * nb[k];
        double d0 = xk[0] - xL[0], d1 = xk[1] - xL[1], d2 = xk[2] - xL[2];
        double r = sqrt(d0 * d0 + d1 * d1 + d2 * d2);
        if (density_member(psi, grad, R0, k, r) && r > R) R = r;
    }
    R = psi ? R * 1.0001 : R0;   /* a ball: its own radius (the normal then moves smoothly) */
    if (!(R > 0.0)) return 0;
    for (k = 0; k < nnb; k++) {
        const double *xk = x + 3 * nb[k];
        double d[3], r, w;
        d[0] = xk[0] - xL[0];
        d[1] = xk[1] - xL[1];
        d[2] = xk[2] - xL[2];
        r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!density_member(psi, grad, R0, k, r)) continue;
        if (r <= 0.0 || (own_only && ct->body[nb[k]] != bL)) continue;
        w = cubic_slope(r / R) * (ct->vol ? ct->vol[nb[k]] : 1.0);
        wsum += w;
        if (ct->body[nb[k]] == bL) w = -w;   /* - grad rho_own */
        s[0] += w * d[0] / r;
        s[1] += w * d[1] / r;
        s[2] += w * d[2] / r;
    }
    sn = norm3(s);
    if (!(sn > 1e-10 * wsum)) return 0;
    n[0] = s[0] / sn;
    n[1] = s[1] / sn;
    n[2] = s[2] / sn;
    return 1;
}

static int density_normal(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                          const double *grad, double n[3])
{
    return density_sum(ct, L, nnb, nb, psi, grad, 0.0, 0, n);
}

int nm_contact_density_normal_ball(const nm_contact *ct, int L, int ncand, const int *cand, double R0, int own_only,
                                   double n[3])
{
    return density_sum(ct, L, ncand, cand, NULL, NULL, R0, own_only, n);
}

/* The normal of ICONTACT's kind, or the other kind when that one is undefined
 * (*fallback = 1).  Returns 1 when a normal was found. */
static int pick_normal(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                       const double *grad, double n[3], int *fallback)
{
    int bL = ct->body[L];
    *fallback = 0;
    if (ct->normal_kind == NM_CNORMAL_DENSITY) {
        if (density_normal(ct, L, nnb, nb, psi, grad, n)) return 1;
        *fallback = 1;
        return levelset_normal(ct, bL, nnb, nb, grad, n);
    }
    if (ct->normal_kind == NM_CNORMAL_ORIENTATION || (ct->normal_kind == NM_CNORMAL_DEFAULT && ct->icontact == 3)) {
        if (orientation_normal(ct, L, nnb, nb, psi, n)) return 1;
        *fallback = 1;
        return levelset_normal(ct, bL, nnb, nb, grad, n);
    }
    if (levelset_normal(ct, bL, nnb, nb, grad, n)) return 1;
    *fallback = 1;
    return orientation_normal(ct, L, nnb, nb, psi, n);
}

int nm_contact_normal(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                      const double *grad, double n[3])
{
    int k, fallback;
    for (k = 0; k < nnb; k++)
        if (ct->body[nb[k]] != ct->body[L]) return pick_normal(ct, L, nnb, nb, psi, grad, n, &fallback);
    return 0;
}

/* Sum of f over the nodes of body B in the list, and of their weights |grad_k|. */
static void body_sums(const nm_contact *ct, int B, int nnb, const int *nb, const double *grad,
                      const double *f, double F[3], double *wsum, int *count)
{
    int k;
    F[0] = F[1] = F[2] = 0.0;
    *wsum = 0.0;
    *count = 0;
    for (k = 0; k < nnb; k++) {
        if (ct->body[nb[k]] != B) continue;
        F[0] += f[3 * k];
        F[1] += f[3 * k + 1];
        F[2] += f[3 * k + 2];
        *wsum += norm3(grad + 3 * k);
        (*count)++;
    }
}

/* Normal and tangential parts of F along n. */
static double split(const double F[3], const double n[3], double Ft[3])
{
    double fn = F[0] * n[0] + F[1] * n[1] + F[2] * n[2];
    Ft[0] = F[0] - fn * n[0];
    Ft[1] = F[1] - fn * n[1];
    Ft[2] = F[2] - fn * n[2];
    return fn;
}

/* A point whose row meets another body but is not projected (ICONTACT 1, or ICONTACT 2,
 * 3 without a frame): its forces stay the raw ones of natural kernel contact.  ICONTACT 1
 * records the normal and tangential parts of the force sent to each other body; an
 * undefined frame counts as skipped. */
void nm_contact_record_raw(nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                           const double *grad, const double *f)
{
    int bL = ct->body[L], k, j, nown = 0, other = 0, ok, fallback;
    double n[3];
    for (k = 0; k < nnb; k++) {
        if (ct->body[nb[k]] == bL) nown++;
        else other = 1;
    }
    if (!other) return;
    ct->st.points++;
    ok = pick_normal(ct, L, nnb, nb, psi, grad, n, &fallback);
    ct->st.fallbacks += fallback;
    if (!ok || nown == 0 || ct->icontact != 1) {
        ct->st.skipped++;
        return;
    }
    for (k = 0; k < nnb; k++) {   /* each other body once, in order of first appearance */
        int B = ct->body[nb[k]], seen = 0, cnt;
        double Fc[3], Ft[3], wB, fn;
        if (B == bL) continue;
        for (j = 0; j < k; j++)
            if (ct->body[nb[j]] == B) {
                seen = 1;
                break;
            }
        if (seen) continue;
        body_sums(ct, B, nnb, nb, grad, f, Fc, &wB, &cnt);
        fn = split(Fc, n, Ft);
        ct->st.pairs++;
        ct->st.fn_sum += fabs(fn);
        ct->st.ft_sum += norm3(Ft);
    }
}

double nm_contact_normal_force(const nm_contact *ct)
{
    return ct ? ct->st.fn_sum : 0.0;
}

double nm_contact_max_friction_ratio(const nm_contact *ct)
{
    return ct ? ct->st.ratio_max : 0.0;
}

void nm_contact_record_kinematic(nm_contact *ct, const double F[3], const double n[3], double beta, double mu)
{
    double Ft[3], fn = split(F, n, Ft), ft = beta * norm3(Ft), a;
    if (!ct) return;
    ct->st.points++;
    ct->st.pairs++;
    if (mu > 0.0 && beta < 1.0 && norm3(Ft) > 0.0) ct->st.slip++;
    ct->st.fn_sum += fabs(fn);
    ct->st.ft_sum += ft;
    if (mu > 0.0) {
        a = mu * fabs(fn) + 1e-12 * norm3(F);
        if (ft > 0.0 && ft / a > ct->st.ratio_max) ct->st.ratio_max = ft / a;
    }
}

void nm_contact_begin_step(nm_contact *ct)
{
    if (ct) memset(&ct->st, 0, sizeof ct->st);
}

void nm_contact_set_stats(nm_contact *ct, const nm_contact_stats *st)
{
    if (ct) ct->st = *st;
}

void nm_contact_get_stats(const nm_contact *ct, nm_contact_stats *st)
{
    if (ct)
        *st = ct->st;
    else
        memset(st, 0, sizeof *st);
}


/* ---- kinematic contact (ICONTACT 2, 3) ------------------------------------------------ */

int nm_contact_frame_at(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                        const double *grad, nm_contact_frame *fr)
{
    int k, bL = ct->body[L], other = 0;
    double ws = 0.0, mu_min = HUGE_VAL;
    for (k = 0; k < nnb; k++) {
        int B = ct->body[nb[k]];
        if (B == bL) {
            ws += psi[k];
        } else {
            double m = ct->mu[bL * ct->nbody + B];
            other = 1;
            if (m < mu_min) mu_min = m;
        }
    }
    if (!other || !(ws > 0.0)) return 0;
    if (!nm_contact_normal(ct, L, nnb, nb, psi, grad, fr->n)) return 0;
    fr->bL = bL;
    fr->wown = ws;
    fr->mu = mu_min;
    fr->dbar[0] = fr->dbar[1] = fr->dbar[2] = 0.0;
    return 1;
}

void nm_contact_own_increment(const nm_contact *ct, nm_contact_frame *fr, int nnb, const int *nb,
                              const double *psi, const double *d, const double *dprev)
{
    double dbar[3] = {0.0, 0.0, 0.0}, wown = fr->wown;   /* in locals: fr may alias nothing read here, */
    int k, i, bL = fr->bL;                              /* but the compiler cannot know it */
    for (k = 0; k < nnb; k++) {
        const double *dI = d + 3 * (size_t)nb[k], *pI = dprev + 3 * (size_t)nb[k];
        if (ct->body[nb[k]] != bL) continue;
        for (i = 0; i < 3; i++) dbar[i] += psi[k] * (dI[i] - pI[i]) / wown;
    }
    for (i = 0; i < 3; i++) fr->dbar[i] = dbar[i];
}

/* nm_contact_node_increment, static so that nm_contact_gradient's loop inlines it. */
static void node_increment(const nm_contact *ct, const nm_contact_frame *fr, double beta, int I, const double *d,
                           const double *dprev, double du[3])
{
    const double *dI = d + 3 * (size_t)I, *pI = dprev + 3 * (size_t)I;
    int i;
    for (i = 0; i < 3; i++) du[i] = dI[i] - pI[i];
    if (fr && ct->body[I] != fr->bL) {
        const double *n = fr->n, *dbar = fr->dbar;
        double rel[3], r;
        for (i = 0; i < 3; i++) rel[i] = du[i] - dbar[i];
        r = n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2];
        if (beta > 0.0)
            for (i = 0; i < 3; i++) du[i] = dbar[i] + r * n[i] + beta * (rel[i] - r * n[i]);
        else
            for (i = 0; i < 3; i++) du[i] = dbar[i] + r * n[i];
    }
}

void nm_contact_node_increment(const nm_contact *ct, const nm_contact_frame *fr, double beta, int I,
                               const double *d, const double *dprev, double du[3])
{
    node_increment(ct, fr, beta, I, d, dprev, du);
}

void nm_contact_gradient(const nm_contact *ct, const nm_contact_frame *fr, double beta, int nnb, const int *nb,
                         const double *grad, const double *d, const double *dprev, double G[9])
{
    double Gl[9];   /* the sums in locals (G may alias the inputs as far as the compiler knows) */
    int k, i;
    memset(Gl, 0, sizeof Gl);
    for (k = 0; k < nnb; k++) {
        const double *g = grad + 3 * k;
        double du[3];
        node_increment(ct, fr, beta, nb[k], d, dprev, du);
        for (i = 0; i < 3; i++) {
            Gl[3 * i + 0] += du[i] * g[0];
            Gl[3 * i + 1] += du[i] * g[1];
            Gl[3 * i + 2] += du[i] * g[2];
        }
    }
    memcpy(G, Gl, sizeof Gl);
}

/* sigma g for a Voigt stress S (xx yy zz xy yz xz), times V. */
static void stress_times(const double *S, double V, const double g[3], double out[3])
{
    out[0] = V * (S[0] * g[0] + S[3] * g[1] + S[5] * g[2]);
    out[1] = V * (S[3] * g[0] + S[1] * g[1] + S[4] * g[2]);
    out[2] = V * (S[5] * g[0] + S[4] * g[1] + S[2] * g[2]);
}

void nm_contact_other_force(const nm_contact *ct, int bL, int nnb, const int *nb, const double *grad,
                            const double *S, double V, double F[3])
{
    double go[3] = {0.0, 0.0, 0.0};
    int k;
    for (k = 0; k < nnb; k++)
        if (ct->body[nb[k]] != bL) {
            go[0] += grad[3 * k];
            go[1] += grad[3 * k + 1];
            go[2] += grad[3 * k + 2];
        }
    stress_times(S, V, go, F);
}

double nm_contact_coulomb_ratio(const double F[3], const double n[3], double beta, double mu)
{
    double fn = F[0] * n[0] + F[1] * n[1] + F[2] * n[2], t[3], tm;
    int i;
    for (i = 0; i < 3; i++) t[i] = F[i] - fn * n[i];
    tm = beta * sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (tm == 0.0) return 0.0;
    if (!(fn < 0.0)) return HUGE_VAL;
    return tm / (mu * (-fn));
}

double nm_contact_stick_fraction(const nm_contact *ct, const nm_contact_frame *fr, int nnb, const int *nb,
                                 const double *grad, const double *d, const double *dprev,
                                 nm_contact_trial_fn trial, nm_contact_trial *t)
{
    double lo = 0.0, hi = 1.0, G[9], F[3], sig[6], V;
    int it;
    for (it = 0; it < 40 && hi - lo >= 1e-6; it++) {
        double b = it == 0 ? 1.0 : 0.5 * (lo + hi);
        int ok;
        nm_contact_gradient(ct, fr, b, nnb, nb, grad, d, dprev, G);
        ok = trial(t, G, sig, &V) == NM_OK;
        if (!ok) nm_clear_error();          /* a trial may fail: look lower */
        if (ok) nm_contact_other_force(ct, fr->bL, nnb, nb, grad, sig, V, F);
        if (ok && nm_contact_coulomb_ratio(F, fr->n, b, fr->mu) <= 1.0) {
            lo = b;
            if (it == 0) break;             /* stick */
        } else {
            hi = b;
        }
    }
    return lo;
}

void nm_contact_project_share(const nm_contact *ct, const nm_contact_frame *fr, double beta, int J,
                              double st[3], double rest[3])
{
    const double *n = fr->n;
    double sn;
    int i;
    if (ct->body[J] == fr->bL) return;
    sn = st[0] * n[0] + st[1] * n[1] + st[2] * n[2];
    for (i = 0; i < 3; i++) {
        double t = st[i] - sn * n[i];
        if (rest) rest[i] += (1.0 - beta) * t;
        st[i] = sn * n[i] + beta * t;
    }
}

void nm_contact_share_rest(const nm_contact *ct, const nm_contact_frame *fr, int nnb, const int *nb,
                           const double *psi, const double rest[3], double *f, double *acc)
{
    int k, i;
    for (k = 0; k < nnb; k++)
        if (ct->body[nb[k]] == fr->bL) {
            double w = psi[k] / fr->wown;
            for (i = 0; i < 3; i++) {
                f[3 * k + i] += w * rest[i];
                if (acc) acc[3 * (size_t)k + i] += w * rest[i];
            }
        }
}

void nm_contact_project_forces(const nm_contact *ct, const nm_contact_frame *fr, double beta, int nnb,
                               const int *nb, const double *psi, const double *grad, const double *S, double V,
                               double *f)
{
    double t[3], tn;
    int k;
    for (k = 0; k < nnb; k++) nm_contact_project_share(ct, fr, beta, nb[k], f + 3 * k, NULL);
    nm_contact_other_force(ct, fr->bL, nnb, nb, grad, S, V, t);
    tn = t[0] * fr->n[0] + t[1] * fr->n[1] + t[2] * fr->n[2];
    for (k = 0; k < 3; k++) t[k] = (1.0 - beta) * (t[k] - tn * fr->n[k]);   /* (1 - beta) P_t V sigma g_o */
    nm_contact_share_rest(ct, fr, nnb, nb, psi, t, f, NULL);
}
