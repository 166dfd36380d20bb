/* contact.c - kernel contact between bodies (manual ch. 5, eqs. 32-37; physics.md 5.4).
 *
 * Two hooks called by the semi-Lagrangian force assembly at every integration point L:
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
 * nm_contact_adjust (frictional kernel contact, ICONTACT = 2, 3).  The contribution f_k
 * that L adds to node k is an internal force (m a = f_ext - f_int).  For every other body
 * B present in L's list, with the outward normal n of L's body:
 *     F_c = sum_{k in B} f_k,   F_n = (F_c.n) n,   F_t = F_c - F_n
 *     F_c.n >= 0 (tension across the interface, or nothing): F_c' = 0   (release)
 *     else F_c' = F_n + F_t min(1, mu |F_n| / |F_t|)                    (Coulomb cap)
 *     dF = F_c' - F_c  is added to B's nodes with weights w_k / sum_B w, and subtracted
 *     from L's own-body nodes with weights w_k / sum_own w,  w_k = |grad_k| (> 0 for every
 *     node of the list, which holds the nodes with a non-zero smoothed gradient),
 * so the sum of L's contributions is unchanged (momentum conserved exactly up to round-off).
 * mu = mean of the two bodies' FRIC_COEFF (manual ch. 3); mu = 0 is frictionless.
 * Normals:
 *   ICONTACT 2, level set (eqs. 35-37): phi = sum_k psi_k C_k, C = +1 for L's body and -1
 *     for any other; n = -grad phi/|grad phi| with the smoothed gradient grad phi =
 *     sum_k grad_k C_k (eq. 37).  Undefined when |grad phi| <= 1e-10 sum_k |grad_k|.
 *   ICONTACT 3, nodal orientation: n = normalized sum over the other-body nodes k of L's
 *     list of |psi_k| (x_k - x_L)/|x_k - x_L| (the kernel-weighted mean direction from L
 *     to the other body; equal weights if every psi_k is 0; coincident nodes skipped).
 *     Needs the positions (nm_contact_set_positions).
 *   Each falls back to the other when undefined (counted in stats.fallbacks); with neither,
 *   f is left unchanged (stats.skipped).
 * ICONTACT = 1 changes nothing; adjust only records the normal force (level-set normal)
 * for the statistics, and no friction ratio.
 *
 * Statistics per step (after the adjustment, recomputed from the adjusted f): sum of
 * |F_n|, sum of |F_t|, and the largest |F_t| / (mu |F_n| + 1e-12 (|F_c| + |F_c'|)), the
 * small term being a round-off allowance so that a released pair (both zero up to
 * round-off) and a frictionless pair (F_t = 0 up to round-off) count as <= 1.
 *
 * Calls mem.c and error.c only.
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
    int bL = ct->body[L], k;
    const double *xL = x + 3 * L;
    double tol2 = ct->tol[bL] * ct->tol[bL];
    for (k = 0; k < ncand; k++) {
        int J = cand[k];
        double d[3], r2, r, vn, n[3], sn;
        if (ct->body[J] == bL) {
            keep[k] = 1;
            continue;
        }
        d[0] = xL[0] - x[3 * J];
        d[1] = xL[1] - x[3 * J + 1];
        d[2] = xL[2] - x[3 * J + 2];
        r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (r2 <= tol2) {       /* coincident: interpenetrated, keep the gap element */
            keep[k] = 1;
            continue;
        }
        r = sqrt(r2);
        n[0] = d[0] / r;
        n[1] = d[1] / r;
        n[2] = d[2] / r;
        vn = 0.0;
        if (v)
            vn = (v[3 * L] - v[3 * J]) * n[0] + (v[3 * L + 1] - v[3 * J + 1]) * n[1]
               + (v[3 * L + 2] - v[3 * J + 2]) * n[2];
        sn = sig_prev ? normal_stress(sig_prev + 6 * L, n) : 0.0;
        keep[k] = (unsigned char)(sn < -ct->stress_tol || (vn < 0.0 && sn <= ct->stress_tol));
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

/* The normal of ICONTACT's kind, or the other kind when that one is undefined
 * (*fallback = 1).  Returns 1 when a normal was found. */
static int pick_normal(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                       const double *grad, double n[3], int *fallback)
{
    int bL = ct->body[L];
    *fallback = 0;
    if (ct->icontact == 3) {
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

/* f_k += scale * w_k * dF for the nodes of body B (w_k = |grad_k|, or 1 when every weight
 * of B is zero: then scale is 1/count). */
static void spread(const nm_contact *ct, int B, int nnb, const int *nb, const double *grad,
                   int equal, double scale, const double dF[3], double *f)
{
    int k;
    for (k = 0; k < nnb; k++) {
        double w;
        if (ct->body[nb[k]] != B) continue;
        w = scale * (equal ? 1.0 : norm3(grad + 3 * k));
        f[3 * k] += w * dF[0];
        f[3 * k + 1] += w * dF[1];
        f[3 * k + 2] += w * dF[2];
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

/* Contact of L with the nodes of body B in its list: split, release or cap, put back. */
static void adjust_pair(nm_contact *ct, int bL, int B, int nnb, const int *nb, const double *grad,
                        const double n[3], double wown, int nown, double *f)
{
    double Fc[3], Ft[3], Fnew[3], dF[3], wB, fn, ftn, ratio, mu, big, a;
    int nB, d;
    body_sums(ct, B, nnb, nb, grad, f, Fc, &wB, &nB);
    fn = split(Fc, n, Ft);
    ct->st.pairs++;
    if (ct->icontact == 1) {            /* natural contact: statistics only */
        ct->st.fn_sum += fabs(fn);
        ct->st.ft_sum += norm3(Ft);
        return;
    }
    mu = ct->mu[bL * ct->nbody + B];
    if (fn >= 0.0) {                    /* tension across the interface: release */
        if (fn > 0.0) ct->st.tension++;
        Fnew[0] = Fnew[1] = Fnew[2] = 0.0;
    } else {
        double cap = mu * (-fn), ftm = norm3(Ft), s = 1.0;
        if (ftm > cap) {                /* slip: Coulomb cap */
            s = ftm > 0.0 ? cap / ftm : 0.0;
            ct->st.slip++;
        }
        for (d = 0; d < 3; d++) Fnew[d] = fn * n[d] + s * Ft[d];
    }
    for (d = 0; d < 3; d++) dF[d] = Fnew[d] - Fc[d];
    spread(ct, B, nnb, nb, grad, !(wB > 0.0), wB > 0.0 ? 1.0 / wB : 1.0 / nB, dF, f);
    for (d = 0; d < 3; d++) dF[d] = -dF[d];
    spread(ct, bL, nnb, nb, grad, !(wown > 0.0), wown > 0.0 ? 1.0 / wown : 1.0 / nown, dF, f);

    /* statistics from the adjusted contributions */
    big = norm3(Fc) + norm3(Fnew);
    body_sums(ct, B, nnb, nb, grad, f, Fnew, &wB, &nB);
    fn = split(Fnew, n, Ft);
    ftn = norm3(Ft);
    ct->st.fn_sum += fabs(fn);
    ct->st.ft_sum += ftn;
    a = mu * fabs(fn) + 1e-12 * big;
    ratio = ftn > 0.0 ? (a > 0.0 ? ftn / a : HUGE_VAL) : 0.0;
    if (ratio > ct->st.ratio_max) ct->st.ratio_max = ratio;
}

void nm_contact_adjust(nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                       const double *grad, const double *v, double *f)
{
    int bL = ct->body[L], k, j, nown = 0, other = 0, ok, fallback;
    double n[3], wown = 0.0;
    (void)v;
    for (k = 0; k < nnb; k++) {
        if (ct->body[nb[k]] == bL) {
            nown++;
            wown += norm3(grad + 3 * k);
        } else {
            other = 1;
        }
    }
    if (!other) return;
    ct->st.points++;
    ok = pick_normal(ct, L, nnb, nb, psi, grad, n, &fallback);
    ct->st.fallbacks += fallback;
    if (!ok || nown == 0) {    /* no direction, or nowhere to put the reaction */
        ct->st.skipped++;
        return;
    }
    /* each other body once, in order of first appearance in the list */
    for (k = 0; k < nnb; k++) {
        int B = ct->body[nb[k]], seen = 0;
        if (B == bL) continue;
        for (j = 0; j < k; j++)
            if (ct->body[nb[j]] == B) {
                seen = 1;
                break;
            }
        if (!seen) adjust_pair(ct, bL, B, nnb, nb, grad, n, wown, nown, f);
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

void nm_contact_get_stats(const nm_contact *ct, nm_contact_stats *st)
{
    if (ct)
        *st = ct->st;
    else
        memset(st, 0, sizeof *st);
}
