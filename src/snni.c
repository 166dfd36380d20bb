/* snni.c - SNNI smoothed gradients on the current configuration (see snni.h), manual
 * eqs. 13-18 (RK shape functions on current coordinates) and 29-31 (smoothing), Fig. 14.
 *
 * Fast path (NORDER 1, rectangular kernel, the Taylor bar's setting).  For the 7 points
 * p of L's cell, with z = x_L - x_I and the offsets o_p = p - x_L:
 *  - the window of node I at p is the product of three 1-D splines; along direction d
 *    the points use only the offsets -h/2, 0, +h/2, so 9 one-dimensional evaluations
 *    give all 21 factors;
 *  - the moment matrices are accumulated about the shared offset z (basis H(z/s)):
 *        m_p = sum_I phi_I(p) H(z_I/s) H(z_I/s)^T,
 *    the true M_p = T m_p T^T with H((z + o_p)/s) = T H(z/s), so that
 *        Psi_I(p) = phi_I(p) H(z_I/s)^T c_p,   c_p = m_p^-1 (1, -o_p/s)
 *    (T^-1 e_0 = (1, -o/s)): one pass over the row accumulates all 7 matrices (10 entries
 *    each), then 7 Cholesky solves of size 4, then one pass for the values;
 *  - the 1-D splines are evaluated without branches from a table of the pieces of the
 *    cardinal B-spline (truncated-power form, kernel.c's functions), so a random
 *    position in the support costs no mispredicted branch.
 * Other kernels and orders (spherical supports, NORDER 0 or 2) use nm_rk_eval at each of
 * the 7 points over the row (the generic path).
 *
 * Calls: rkshape.c (nm_rk_eval), kernel.c (nm_support_factor, nm_in_support),
 * linalg.c (Cholesky), neighbor.c (nm_grid_* for nm_snni_build), mem.c, error.c.
 */
#include <math.h>
#include <string.h>
#include "error.h"
#include "linalg.h"
#include "mem.h"
#include "neighbor.h"
#include "snni.h"

#define SNNI_PIVOT_TOL 1e-12   /* as rkshape.c: pivot below 1e-12 of the largest diagonal */
#define SNNI_NCOEF 6           /* polynomial coefficients per piece (degree <= 5) */
#define SNNI_MAXPIECE 4        /* pieces of a degree-5 spline on u >= 0, plus a zero piece */

typedef struct {
    double hk;       /* knot units per unit of t: (k+1)/2 */
    double shift;    /* 0.5 for even degree (knots at half-integers), 0 for odd */
    double umax;     /* clamp of u (keeps the piece index small) */
    int np;          /* pieces on [0, hk); piece np is identically zero */
    double c[(SNNI_MAXPIECE + 1) * SNNI_NCOEF];   /* highest power first, in r = u - j */
} spline_tab;

struct nm_snni_ws {
    nm_rk rk;
    int fast;          /* NORDER 1 and rectangular */
    spline_tab tab;
    int cap;
    double *phi;       /* [7 cap] windows at the 7 points, point-major */
    double *zs;        /* [3 cap] scaled offsets z/s */
    double *psi7;      /* [7 cap] shape values at the 7 points (generic path) */
    double *work;      /* nm_rk_eval scratch (generic path) */
    int *row;          /* [cap] row nodes (generic path) */
};

static double binom(int n, int k)
{
    double r = 1.0;
    int i;
    for (i = 1; i <= k; i++) r = r * (double)(n - k + i) / (double)i;
    return r;
}

/* Piece j of B_k on u >= 0 as a polynomial in r = u - j: from the truncated-power form
 * B_k(s) = 1/k! sum_i (-1)^i C(k+1, i) (s + (k+1)/2 - i)_+^k, keeping the terms that are
 * positive on the whole piece, each expanded binomially in r. */
static void build_table(int k, spline_tab *t)
{
    double fact = 1.0;
    int i, j, m;
    for (i = 2; i <= k; i++) fact *= (double)i;
    t->hk = 0.5 * (double)(k + 1);
    t->shift = (k % 2 == 0) ? 0.5 : 0.0;
    t->np = (int)floor(t->hk + t->shift);
    t->umax = t->hk + 1.0;
    memset(t->c, 0, sizeof t->c);
    for (j = 0; j < t->np; j++) {
        double *c = t->c + j * SNNI_NCOEF;
        for (i = 0; i <= k + 1; i++) {
            double ci = (double)j + t->hk - (double)i;     /* term (r + ci)^k */
            double sgn = (i % 2 == 0 ? 1.0 : -1.0) * binom(k + 1, i) / fact;
            if (ci - t->shift < 0.0) continue;             /* zero on this piece */
            for (m = 0; m <= k; m++)                       /* coefficient of r^m */
                c[SNNI_NCOEF - 1 - m] += sgn * binom(k, m) * pow(ci, (double)(k - m));
        }
    }
}

/* w(t) of the 1-D kernel scaled to the support [-1, 1]; 0 for |t| >= 1. */
static double spline_eval(const spline_tab *t, double tt)
{
    double u = fabs(tt) * t->hk, r;
    const double *c;
    int j;
    if (!(u < t->umax)) u = t->umax;
    j = (int)(u + t->shift);
    if (j > t->np) j = t->np;
    r = u - (double)j;
    c = t->c + j * SNNI_NCOEF;
    return ((((c[0] * r + c[1]) * r + c[2]) * r + c[3]) * r + c[4]) * r + c[5];
}

static int grow(nm_snni_ws *w, int need)
{
    int cap = w->cap > 0 ? w->cap : 64;
    while (cap < need) cap *= 2;
    if (cap == w->cap) return NM_OK;
    nm_free(w->phi); nm_free(w->zs); nm_free(w->psi7); nm_free(w->work); nm_free(w->row);
    w->cap = cap;
    w->phi = nm_alloc(7 * (size_t)cap, sizeof(double), "SNNI windows");
    w->zs = nm_alloc(3 * (size_t)cap, sizeof(double), "SNNI offsets");
    w->psi7 = nm_alloc(7 * (size_t)cap, sizeof(double), "SNNI point values");
    w->work = nm_alloc((size_t)nm_rk_work_size(&w->rk, cap), sizeof(double), "SNNI RK scratch");
    w->row = nm_alloc((size_t)cap, sizeof(int), "SNNI row");
    return NM_OK;
}

nm_snni_ws *nm_snni_ws_create(const nm_rk *rk, int cap)
{
    nm_snni_ws *w;
    if (!rk || rk->kern.degree < 1 || rk->kern.degree > 5) {
        nm_fail(NULL, 0, "SNNI: expected a B-spline kernel of degree 1..5");
        return NULL;
    }
    w = nm_alloc(1, sizeof *w, "SNNI workspace");
    w->rk = *rk;
    w->fast = rk->norder == 1 && !rk->kern.spherical;
    build_table(rk->kern.degree, &w->tab);
    grow(w, cap > 0 ? cap : 64);
    return w;
}

void nm_snni_ws_destroy(nm_snni_ws *w)
{
    if (!w) return;
    nm_free(w->phi); nm_free(w->zs); nm_free(w->psi7); nm_free(w->work); nm_free(w->row);
    nm_free(w);
}

int nm_snni_covers(const nm_kernel *k, const double p[3], const double xI[3],
                   const double aI[3], const double ainvI[3])
{
    double z[3];
    z[0] = p[0] - xI[0];
    z[1] = p[1] - xI[1];
    z[2] = p[2] - xI[2];
    if (k->spherical) return nm_in_support(k, z, aI);
    return fabs(z[0] * ainvI[0]) < 1.0 && fabs(z[1] * ainvI[1]) < 1.0 && fabs(z[2] * ainvI[2]) < 1.0;
}

void nm_snni_points(const double xc[3], double h, double p[7][3])
{
    int q, d;
    for (q = 0; q < 7; q++)
        for (d = 0; d < 3; d++) p[q][d] = xc[d];
    for (d = 0; d < 3; d++) {
        p[1 + 2 * d][d] = xc[d] - 0.5 * h;
        p[2 + 2 * d][d] = xc[d] + 0.5 * h;
    }
}

static int singular_point(const double p[3], int cnt, const nm_rk *rk)
{
    return nm_fail(NULL, 0, "SNNI: moment matrix singular at the cell point (%.9g, %.9g, %.9g): "
                   "%d nodes cover the point, NORDER %d needs at least %d with a non-degenerate spread",
                   p[0], p[1], p[2], cnt, rk->norder, rk->nbasis);
}

/* Combine the 7 point values of row entry k into psi, grad and q. */
static void combine(const double v[7], const double inv[3], double *psi, double *grad, double *q)
{
    int d;
    *psi = v[0];
    for (d = 0; d < 3; d++) grad[d] = (v[2 + 2 * d] - v[1 + 2 * d]) * inv[d];
    if (q)
        for (d = 0; d < 3; d++) q[d] = (v[2 + 2 * d] - 2.0 * v[0] + v[1 + 2 * d]) * inv[d];
}

static int row_fast(nm_snni_ws *w, const double xc[3], double p[7][3], const double inv[3], double h,
                    int ncand, const int *cand, const double *x, const double *ainv,
                    int *nb, double *psi, double *grad, double *q, int *nnb, double *rcond)
{
    const spline_tab *T = &w->tab;
    double *phi = w->phi, *zs = w->zs;
    double m[7][10], cvec[7][4];
    double invs = 1.0 / h;
    int cap = w->cap, k, r = 0, pt, i, cnt[7] = {0, 0, 0, 0, 0, 0, 0};

    /* pass 1: windows at the 7 points (9 one-dimensional splines), row membership */
    for (k = 0; k < ncand; k++) {
        int I = cand[k];
        const double *xi = x + 3 * (size_t)I, *ai = ainv + 3 * (size_t)I;
        double wm[3], w0[3], wp[3];
        int cm[3], c0[3], cp[3], cov[7], any = 0, d;
        for (d = 0; d < 3; d++) {
            double tm = (p[1 + 2 * d][d] - xi[d]) * ai[d];
            double t0 = (xc[d] - xi[d]) * ai[d];
            double tp = (p[2 + 2 * d][d] - xi[d]) * ai[d];
            cm[d] = fabs(tm) < 1.0;
            c0[d] = fabs(t0) < 1.0;
            cp[d] = fabs(tp) < 1.0;
            wm[d] = spline_eval(T, tm);
            w0[d] = spline_eval(T, t0);
            wp[d] = spline_eval(T, tp);
        }
        cov[0] = c0[0] & c0[1] & c0[2];
        cov[1] = cm[0] & c0[1] & c0[2];
        cov[2] = cp[0] & c0[1] & c0[2];
        cov[3] = c0[0] & cm[1] & c0[2];
        cov[4] = c0[0] & cp[1] & c0[2];
        cov[5] = c0[0] & c0[1] & cm[2];
        cov[6] = c0[0] & c0[1] & cp[2];
        for (pt = 0; pt < 7; pt++) { any |= cov[pt]; cnt[pt] += cov[pt]; }
        if (!any) continue;
        {
            double w12 = w0[1] * w0[2], w02 = w0[0] * w0[2], w01 = w0[0] * w0[1];
            phi[0 * cap + r] = w0[0] * w12;
            phi[1 * cap + r] = wm[0] * w12;
            phi[2 * cap + r] = wp[0] * w12;
            phi[3 * cap + r] = wm[1] * w02;
            phi[4 * cap + r] = wp[1] * w02;
            phi[5 * cap + r] = wm[2] * w01;
            phi[6 * cap + r] = wp[2] * w01;
        }
        zs[3 * r] = (xc[0] - xi[0]) * invs;
        zs[3 * r + 1] = (xc[1] - xi[1]) * invs;
        zs[3 * r + 2] = (xc[2] - xi[2]) * invs;
        nb[r++] = I;
    }
    *nnb = r;
    for (pt = 0; pt < 7; pt++)
        if (cnt[pt] < 4) return singular_point(p[pt], cnt[pt], &w->rk);

    /* pass 2: the 7 moment matrices about z (packed lower triangle, rows 1, x, y, z) */
    memset(m, 0, sizeof m);
    for (k = 0; k < r; k++) {
        double zx = zs[3 * k], zy = zs[3 * k + 1], zz = zs[3 * k + 2];
        double qv[10];
        qv[0] = 1.0; qv[1] = zx; qv[2] = zx * zx; qv[3] = zy; qv[4] = zy * zx; qv[5] = zy * zy;
        qv[6] = zz; qv[7] = zz * zx; qv[8] = zz * zy; qv[9] = zz * zz;
        for (pt = 0; pt < 7; pt++) {
            double f = phi[pt * cap + k];
            double *mp = m[pt];
            mp[0] += f;          mp[1] += f * qv[1]; mp[2] += f * qv[2]; mp[3] += f * qv[3];
            mp[4] += f * qv[4];  mp[5] += f * qv[5]; mp[6] += f * qv[6]; mp[7] += f * qv[7];
            mp[8] += f * qv[8];  mp[9] += f * qv[9];
        }
    }

    /* 7 solves m_p c_p = (1, -o_p/s) */
    if (rcond) *rcond = 1e300;
    for (pt = 0; pt < 7; pt++) {
        double L[16], A[16];
        const double *mp = m[pt];
        int info, d;
        L[0] = mp[0];
        L[4] = mp[1]; L[5] = mp[2];
        L[8] = mp[3]; L[9] = mp[4]; L[10] = mp[5];
        L[12] = mp[6]; L[13] = mp[7]; L[14] = mp[8]; L[15] = mp[9];
        if (rcond) {
            int a, b;
            for (a = 0; a < 4; a++)
                for (b = 0; b <= a; b++) A[4 * a + b] = A[4 * b + a] = L[4 * a + b];
        }
        info = nm_chol_factor(4, L, SNNI_PIVOT_TOL);
        if (info != 0) return singular_point(p[pt], cnt[pt], &w->rk);
        if (rcond) {
            double rc = nm_chol_rcond(4, A, L);
            if (rc < *rcond) *rcond = rc;
        }
        cvec[pt][0] = 1.0;
        for (d = 0; d < 3; d++) cvec[pt][1 + d] = -(p[pt][d] - xc[d]) * invs;
        nm_chol_solve(4, L, cvec[pt]);
    }

    /* pass 3: Psi at the 7 points, combined into psi, grad, q */
    for (k = 0; k < r; k++) {
        double zx = zs[3 * k], zy = zs[3 * k + 1], zz = zs[3 * k + 2], v[7];
        for (pt = 0; pt < 7; pt++) {
            const double *c = cvec[pt];
            v[pt] = phi[pt * cap + k] * (c[0] + c[1] * zx + c[2] * zy + c[3] * zz);
        }
        combine(v, inv, psi + k, grad + 3 * k, q ? q + 3 * k : NULL);
    }
    (void)i;
    return NM_OK;
}

static int row_generic(nm_snni_ws *w, double p[7][3], const double inv[3], int ncand, const int *cand,
                       const double *x, const double *a, const double *ainv,
                       int *nb, double *psi, double *grad, double *q, int *nnb, double *rcond)
{
    const nm_kernel *kern = &w->rk.kern;
    int cap = w->cap, k, r = 0, pt;
    for (k = 0; k < ncand; k++) {
        int I = cand[k], any = 0;
        for (pt = 0; pt < 7 && !any; pt++)
            any = nm_snni_covers(kern, p[pt], x + 3 * (size_t)I, a + 3 * (size_t)I, ainv + 3 * (size_t)I);
        if (any) nb[r++] = I;
    }
    *nnb = r;
    if (rcond) *rcond = 1e300;
    for (pt = 0; pt < 7; pt++) {
        nm_rkdiag diag;
        if (nm_rk_eval(&w->rk, p[pt], r, nb, x, a, w->psi7 + (size_t)pt * cap, NULL,
                       rcond != NULL, &diag, w->work) != NM_OK)
            return nm_fail(NULL, 0, "SNNI: cell point (%.9g, %.9g, %.9g), %d row nodes",
                           p[pt][0], p[pt][1], p[pt][2], r);
        if (rcond && diag.rcond >= 0.0 && diag.rcond < *rcond) *rcond = diag.rcond;
    }
    for (k = 0; k < r; k++) {
        double v[7];
        for (pt = 0; pt < 7; pt++) v[pt] = w->psi7[(size_t)pt * cap + k];
        combine(v, inv, psi + k, grad + 3 * k, q ? q + 3 * k : NULL);
    }
    return NM_OK;
}

int nm_snni_row(nm_snni_ws *w, const double xc[3], double h, int ncand, const int *cand,
                const double *x, const double *a, const double *ainv,
                int *nb, double *psi, double *grad, double *q, int *nnb, double *rcond)
{
    double p[7][3], inv[3];
    int d;
    *nnb = 0;
    if (!(h > 0.0) || !isfinite(h))
        return nm_fail(NULL, 0, "SNNI: cell side %g at (%.9g, %.9g, %.9g), expected > 0", h, xc[0], xc[1], xc[2]);
    if (ncand > w->cap) grow(w, ncand);
    nm_snni_points(xc, h, p);
    /* the face distance actually spanned by the rounded points: b = sum Psi n A / V for
     * the box with these sides */
    for (d = 0; d < 3; d++) inv[d] = 1.0 / (p[2 + 2 * d][d] - p[1 + 2 * d][d]);
    if (w->fast)
        return row_fast(w, xc, p, inv, h, ncand, cand, x, ainv, nb, psi, grad, q, nnb, rcond);
    return row_generic(w, p, inv, ncand, cand, x, a, ainv, nb, psi, grad, q, nnb, rcond);
}

int nm_snni_build(const nm_rk *rk, int n, const double *x, const double *a, const double *vol,
                  int want_rcond, nm_smooth *s)
{
    nm_snni_ws *w = NULL;
    nm_grid *g = NULL;
    double *ae = NULL, *ainv = NULL, hmax = 0.0;
    int *cand = NULL, ccap = 256, L, i, rc = NM_OK;
    size_t cap = 0, nnz = 0;

    if (!s) return nm_fail(NULL, 0, "SNNI: no output");
    memset(s, 0, sizeof *s);
    if (!rk || n < 1 || !x || !a || !vol)
        return nm_fail(NULL, 0, "SNNI: expected shape-function settings, n >= 1 nodes, supports and volumes");
    for (i = 0; i < n; i++) {
        if (!(vol[i] > 0.0) || !isfinite(vol[i]))
            return nm_fail(NULL, 0, "SNNI: node %d has volume %g, expected > 0 (XVOL.dat)", i + 1, vol[i]);
        if (cbrt(vol[i]) > hmax) hmax = cbrt(vol[i]);
    }
    /* supports enlarged by half the largest cell: the nodes covering any point of a cell
     * cover its centre with the enlarged support (a superset, filtered in nm_snni_row) */
    ae = nm_alloc(3 * (size_t)n, sizeof(double), "SNNI enlarged supports");
    ainv = nm_alloc(3 * (size_t)n, sizeof(double), "SNNI inverse supports");
    for (i = 0; i < 3 * n; i++) {
        if (!(a[i] > 0.0)) {
            rc = nm_fail(NULL, 0, "SNNI: node %d has support half-width %g, expected > 0", i / 3 + 1, a[i]);
            goto done;
        }
        ae[i] = (a[i] + 0.5 * hmax) * (1.0 + 1e-9);
        ainv[i] = 1.0 / a[i];
    }
    g = nm_grid_build(n, x, ae, &rk->kern, 0.0);
    w = nm_snni_ws_create(rk, 256);
    if (!g || !w) { rc = NM_ERR; goto done; }
    cand = nm_alloc((size_t)ccap, sizeof(int), "SNNI candidates");
    cap = 64 * (size_t)n;
    s->nb.n = n;
    s->nb.off = nm_alloc((size_t)n + 1, sizeof(int), "SNNI rows");
    s->nb.idx = nm_alloc(cap, sizeof(int), "SNNI row nodes");
    s->psi = nm_alloc(cap, sizeof(double), "SNNI nodal shape values");
    s->grad = nm_alloc(3 * cap, sizeof(double), "SNNI smoothed gradients");
    s->vol = nm_alloc((size_t)n, sizeof(double), "SNNI cell volumes");
    if (want_rcond) s->rcond = nm_alloc((size_t)n, sizeof(double), "SNNI rcond");
    for (L = 0; L < n; L++) {
        int nc = nm_grid_covering(g, x + 3 * (size_t)L, cand, ccap), nnb;
        double rcmin;
        if (nc > ccap) {
            while (ccap < nc) ccap *= 2;
            nm_free(cand);
            cand = nm_alloc((size_t)ccap, sizeof(int), "SNNI candidates");
            nc = nm_grid_covering(g, x + 3 * (size_t)L, cand, ccap);
        }
        if (nnz + (size_t)nc > cap) {
            while (nnz + (size_t)nc > cap) cap *= 2;
            s->nb.idx = nm_realloc(s->nb.idx, cap, sizeof(int), "SNNI row nodes");
            s->psi = nm_realloc(s->psi, cap, sizeof(double), "SNNI nodal shape values");
            s->grad = nm_realloc(s->grad, 3 * cap, sizeof(double), "SNNI smoothed gradients");
        }
        s->vol[L] = vol[L];
        if (nm_snni_row(w, x + 3 * (size_t)L, cbrt(vol[L]), nc, cand, x, a, ainv, s->nb.idx + nnz,
                        s->psi + nnz, s->grad + 3 * nnz, NULL, &nnb, want_rcond ? &rcmin : NULL) != NM_OK) {
            rc = nm_fail(NULL, 0, "SNNI: node %d at (%.9g, %.9g, %.9g), cell side %g, support (%g, %g, %g)",
                         L + 1, x[3 * L], x[3 * L + 1], x[3 * L + 2], cbrt(vol[L]), a[3 * L], a[3 * L + 1], a[3 * L + 2]);
            break;
        }
        if (want_rcond) s->rcond[L] = rcmin;
        nnz += (size_t)nnb;
        if (nnz > 2147483647u) { rc = nm_fail(NULL, 0, "SNNI: more than 2^31-1 row entries (node %d)", L + 1); break; }
        s->nb.off[L + 1] = (int)nnz;
    }
done:
    nm_free(ae);
    nm_free(ainv);
    nm_free(cand);
    nm_grid_destroy(g);
    nm_snni_ws_destroy(w);
    if (rc != NM_OK) { nm_smooth_free(s); return NM_ERR; }
    if (nnz == 0) nnz = 1;
    s->nb.idx = nm_realloc(s->nb.idx, nnz, sizeof(int), "SNNI row nodes");
    s->psi = nm_realloc(s->psi, nnz, sizeof(double), "SNNI nodal shape values");
    s->grad = nm_realloc(s->grad, 3 * nnz, sizeof(double), "SNNI smoothed gradients");
    return NM_OK;
}
