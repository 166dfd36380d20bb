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
 *  - a centre test (one multiply per axis) drops the candidates that cannot cover any of
 *    the 7 points before any spline is evaluated; the 1-D splines use the mirror
 *    truncated-power form (no branch on the piece), and the row and the per-point lists
 *    of covering entries are appended without branches, so a random position in the
 *    support costs no mispredicted branch.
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
#include "nsni.h"
#include "snni.h"

#define SNNI_PIVOT_TOL 1e-12   /* as rkshape.c: pivot below 1e-12 of the largest diagonal */

typedef struct {
    int deg;         /* B-spline degree k */
    int np;          /* terms of the mirror truncated-power form */
    double hk;       /* knot units per unit of t: (k+1)/2 */
    double knot[3];  /* hk - i */
    double wt[3];    /* (-1)^i C(k+1, i) / k! */
} spline_tab;

struct nm_snni_ws {
    nm_rk rk;
    int fast;          /* NORDER 1 and rectangular */
    spline_tab tab;
    int cap;
    double *phi;       /* [8 cap] windows at the 7 points, entry-major (8 per entry) */
    double *qv;        /* [10 cap] products 1, z, zz of the scaled offsets per entry */
    int *lst;          /* [7 cap] per point: the entries covering it */
    int *surv;         /* [cap] candidates that pass the centre test */
    double *tv, *wv;   /* [9 cap] the 1-D arguments t and spline values of the survivors */
    double *psi7;      /* [7 cap] shape values at the 7 points (generic path) */
    double *work;      /* nm_rk_eval scratch (generic path) */
};

static double binom(int n, int k)
{
    double r = 1.0;
    int i;
    for (i = 1; i <= k; i++) r = r * (double)(n - k + i) / (double)i;
    return r;
}

/* The centred cardinal B-spline of kernel.c in its mirror truncated-power form: for
 * u = |s| >= 0,  B_k(u) = 1/k! sum_{i < (k+1)/2} (-1)^i C(k+1, i) ((k+1)/2 - i - u)_+^k
 * (at most 3 terms for k <= 5), which needs no branch on the piece. */
static void build_table(int k, spline_tab *t)
{
    double fact = 1.0;
    int i;
    for (i = 2; i <= k; i++) fact *= (double)i;
    t->deg = k;
    t->hk = 0.5 * (double)(k + 1);
    t->np = 0;
    for (i = 0; (double)i < t->hk && i < 3; i++) {
        t->knot[i] = t->hk - (double)i;
        t->wt[i] = (i % 2 == 0 ? 1.0 : -1.0) * binom(k + 1, i) / fact;
        t->np++;
    }
}

static double ipow(double x, int k)
{
    double x2 = x * x;
    switch (k) {
    case 1: return x;
    case 2: return x2;
    case 3: return x2 * x;
    case 4: return x2 * x2;
    default: return x2 * x2 * x;
    }
}

/* max(x, 0) without a branch (exact: x + |x| = 2x or 0) */
static double positive_part(double x)
{
    return 0.5 * (x + fabs(x));
}

/* w(t) of the 1-D kernel scaled to the support [-1, 1] at the m values t[] (0 for
 * |t| >= 1), one flat branch-free loop per degree (the compiler vectorizes it).
 * Degrees 3 and 4 are written out. */
static void spline_many(const spline_tab *T, int m, const double *t, double *w)
{
    int j, i;
    switch (T->deg) {
    case 4:
        for (j = 0; j < m; j++) {
            double u = fabs(t[j]) * 2.5;
            double a = positive_part(2.5 - u), b = positive_part(1.5 - u), c = positive_part(0.5 - u);
            a *= a; b *= b; c *= c;
            w[j] = (1.0 / 24.0) * (a * a) - (5.0 / 24.0) * (b * b) + (10.0 / 24.0) * (c * c);
        }
        return;
    case 3:
        for (j = 0; j < m; j++) {
            double u = fabs(t[j]) * 2.0;
            double a = positive_part(2.0 - u), b = positive_part(1.0 - u);
            w[j] = (1.0 / 6.0) * (a * a * a) - (4.0 / 6.0) * (b * b * b);
        }
        return;
    default:
        for (j = 0; j < m; j++) {
            double u = fabs(t[j]) * T->hk, s = 0.0;
            for (i = 0; i < T->np; i++) s += T->wt[i] * ipow(positive_part(T->knot[i] - u), T->deg);
            w[j] = s;
        }
        return;
    }
}

static int grow(nm_snni_ws *w, int need)
{
    int cap = w->cap > 0 ? w->cap : 64;
    while (cap < need) cap *= 2;
    if (cap == w->cap) return NM_OK;
    nm_free(w->phi); nm_free(w->qv); nm_free(w->lst); nm_free(w->surv); nm_free(w->psi7); nm_free(w->work);
    nm_free(w->tv); nm_free(w->wv);
    w->cap = cap;
    w->tv = nm_alloc(9 * (size_t)cap, sizeof(double), "SNNI spline arguments");
    w->wv = nm_alloc(9 * (size_t)cap, sizeof(double), "SNNI spline values");
    w->phi = nm_alloc(8 * (size_t)cap, sizeof(double), "SNNI windows");
    w->qv = nm_alloc(10 * (size_t)cap, sizeof(double), "SNNI offset products");
    w->lst = nm_alloc(7 * (size_t)cap, sizeof(int), "SNNI point lists");
    w->surv = nm_alloc((size_t)cap, sizeof(int), "SNNI candidates");
    w->psi7 = nm_alloc(7 * (size_t)cap, sizeof(double), "SNNI point values");
    w->work = nm_alloc((size_t)nm_rk_work_size(&w->rk, cap), sizeof(double), "SNNI RK scratch");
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
    nm_free(w->phi); nm_free(w->qv); nm_free(w->lst); nm_free(w->surv); nm_free(w->psi7); nm_free(w->work);
    nm_free(w->tv); nm_free(w->wv);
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

/* Cholesky solve of the 4x4 moment matrix m (packed lower rows 1, x, y, z) for b in
 * place, with linalg.c's pivot test; returns 0, or -1 when singular. */
static int chol4_solve(const double m[10], double b[4])
{
    double a00 = m[0], a10 = m[1], a11 = m[2], a20 = m[3], a21 = m[4], a22 = m[5];
    double a30 = m[6], a31 = m[7], a32 = m[8], a33 = m[9];
    double dmax = a00, th, l00, l10, l11, l20, l21, l22, l30, l31, l32, l33, d, y0, y1, y2, y3;
    if (a11 > dmax) dmax = a11;
    if (a22 > dmax) dmax = a22;
    if (a33 > dmax) dmax = a33;
    th = SNNI_PIVOT_TOL * dmax;
    if (!(a00 > th) || !(a00 > 0.0)) return -1;
    l00 = sqrt(a00);
    l10 = a10 / l00; l20 = a20 / l00; l30 = a30 / l00;
    d = a11 - l10 * l10;
    if (!(d > th) || !(d > 0.0)) return -1;
    l11 = sqrt(d);
    l21 = (a21 - l20 * l10) / l11;
    l31 = (a31 - l30 * l10) / l11;
    d = a22 - l20 * l20 - l21 * l21;
    if (!(d > th) || !(d > 0.0)) return -1;
    l22 = sqrt(d);
    l32 = (a32 - l30 * l20 - l31 * l21) / l22;
    d = a33 - l30 * l30 - l31 * l31 - l32 * l32;
    if (!(d > th) || !(d > 0.0)) return -1;
    l33 = sqrt(d);
    y0 = b[0] / l00;
    y1 = (b[1] - l10 * y0) / l11;
    y2 = (b[2] - l20 * y0 - l21 * y1) / l22;
    y3 = (b[3] - l30 * y0 - l31 * y1 - l32 * y2) / l33;
    b[3] = y3 / l33;
    b[2] = (y2 - l32 * b[3]) / l22;
    b[1] = (y1 - l21 * b[2] - l31 * b[3]) / l11;
    b[0] = (y0 - l10 * b[1] - l20 * b[2] - l30 * b[3]) / l00;
    return 0;
}

/* Windows of the surviving candidates at the 7 points (9 one-dimensional splines
 * each), the row and the per-point lists. */
static int row_windows(nm_snni_ws *w, const double xc[3], double p[7][3], double invs, int ns,
                       const int *cand, const double *x, const double *ainv, int *nb, int cnt[7])
{
    const spline_tab *T = &w->tab;
    double *phi = w->phi, *qv = w->qv;
    int *lst = w->lst, cap = w->cap, j, r = 0, pt;
    for (pt = 0; pt < 7; pt++) cnt[pt] = 0;
    /* the 9 arguments of every survivor, tv[9j + 3d + 0, 1, 2] = t at the offsets -h/2,
     * 0, +h/2 along d, then all splines in one flat loop */
    for (j = 0; j < ns; j++) {
        int I = cand[w->surv[j]], d;
        const double *xi = x + 3 * (size_t)I, *ai = ainv + 3 * (size_t)I;
        double *tv = w->tv + 9 * (size_t)j;
        for (d = 0; d < 3; d++) {
            tv[3 * d] = (p[1 + 2 * d][d] - xi[d]) * ai[d];
            tv[3 * d + 1] = (xc[d] - xi[d]) * ai[d];
            tv[3 * d + 2] = (p[2 + 2 * d][d] - xi[d]) * ai[d];
        }
    }
    spline_many(T, 9 * ns, w->tv, w->wv);
    for (j = 0; j < ns; j++) {
        int I = cand[w->surv[j]];
        const double *xi = x + 3 * (size_t)I;
        const double *tv = w->tv + 9 * (size_t)j, *wv = w->wv + 9 * (size_t)j;
        double zx, zy, zz, *ph = phi + 8 * (size_t)r, *q = qv + 10 * (size_t)r;
        int cv[9], cov[7], any, d;
        for (d = 0; d < 9; d++) cv[d] = fabs(tv[d]) < 1.0;
        cov[0] = cv[1] & cv[4] & cv[7];
        cov[1] = cv[0] & cv[4] & cv[7];
        cov[2] = cv[2] & cv[4] & cv[7];
        cov[3] = cv[1] & cv[3] & cv[7];
        cov[4] = cv[1] & cv[5] & cv[7];
        cov[5] = cv[1] & cv[4] & cv[6];
        cov[6] = cv[1] & cv[4] & cv[8];
        any = cov[0] | cov[1] | cov[2] | cov[3] | cov[4] | cov[5] | cov[6];
        {
            double w12 = wv[4] * wv[7], w02 = wv[1] * wv[7], w01 = wv[1] * wv[4];
            ph[0] = wv[1] * w12;
            ph[1] = wv[0] * w12;
            ph[2] = wv[2] * w12;
            ph[3] = wv[3] * w02;
            ph[4] = wv[5] * w02;
            ph[5] = wv[6] * w01;
            ph[6] = wv[8] * w01;
            ph[7] = 0.0;
        }
        zx = (xc[0] - xi[0]) * invs;
        zy = (xc[1] - xi[1]) * invs;
        zz = (xc[2] - xi[2]) * invs;
        q[0] = 1.0; q[1] = zx; q[2] = zx * zx; q[3] = zy; q[4] = zy * zx; q[5] = zy * zy;
        q[6] = zz; q[7] = zz * zx; q[8] = zz * zy; q[9] = zz * zz;
        for (pt = 0; pt < 7; pt++) {       /* branch-free appends */
            lst[pt * cap + cnt[pt]] = r;
            cnt[pt] += cov[pt];
        }
        nb[r] = I;
        r += any;
    }
    return r;
}

static int row_fast(nm_snni_ws *w, const double xc[3], double p[7][3], const double inv[3], double h,
                    int ncand, const int *cand, const double *x, const double *ainv,
                    int *nb, double *psi, double *grad, double *q, int *nnb, double *rcond)
{
    double m[7][10], cT[4][8];
    double invs = 1.0 / h, half = 0.5 * h;
    int cap = w->cap, k, r, ns = 0, pt, cnt[7], e;

    /* pass 1: centre test.  A point offset along d has the centre's coordinates on the
     * other axes, so a node covers some point only if it passes |t0| < 1 on at least two
     * axes and |z| < a + h/2 on all three (with a little slack for the rounded points). */
    for (k = 0; k < ncand; k++) {
        const double *xi = x + 3 * (size_t)cand[k], *ai = ainv + 3 * (size_t)cand[k];
        double t0 = fabs((xc[0] - xi[0]) * ai[0]), t1 = fabs((xc[1] - xi[1]) * ai[1]);
        double t2 = fabs((xc[2] - xi[2]) * ai[2]);
        int nfail = (t0 >= 1.0) + (t1 >= 1.0) + (t2 >= 1.0);
        int near = t0 < (1.0 + half * ai[0]) * (1.0 + 1e-9) && t1 < (1.0 + half * ai[1]) * (1.0 + 1e-9)
                && t2 < (1.0 + half * ai[2]) * (1.0 + 1e-9);
        w->surv[ns] = k;
        ns += (nfail <= 1) & near;
    }
    /* pass 2: windows, the row (ascending: the survivors keep the candidates' order) */
    r = row_windows(w, xc, p, invs, ns, cand, x, ainv, nb, cnt);
    *nnb = r;
    for (pt = 0; pt < 7; pt++)
        if (cnt[pt] < 4) return singular_point(p[pt], cnt[pt], &w->rk);

    /* pass 3: the 7 moment matrices about z over the entries covering each point */
    for (pt = 0; pt < 7; pt++) {
        double acc[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
        const int *l = w->lst + pt * cap;
        int nl = cnt[pt], j;
        for (j = 0; j < nl; j++) {
            double f = w->phi[8 * (size_t)l[j] + pt];
            const double *qq = w->qv + 10 * (size_t)l[j];
            for (e = 0; e < 10; e++) acc[e] += f * qq[e];
        }
        for (e = 0; e < 10; e++) m[pt][e] = acc[e];
    }

    /* 7 solves m_p c_p = (1, -o_p/s) */
    if (rcond) *rcond = 1e300;
    for (e = 0; e < 4; e++) cT[e][7] = 0.0;
    for (pt = 0; pt < 7; pt++) {
        double c[4];
        int d;
        c[0] = 1.0;
        for (d = 0; d < 3; d++) c[1 + d] = -(p[pt][d] - xc[d]) * invs;
        if (chol4_solve(m[pt], c) != 0) return singular_point(p[pt], cnt[pt], &w->rk);
        if (rcond) {
            double A[16], L[16];
            int a, b;
            static const int pk[4][4] = {{0, 1, 3, 6}, {1, 2, 4, 7}, {3, 4, 5, 8}, {6, 7, 8, 9}};
            for (a = 0; a < 4; a++)
                for (b = 0; b < 4; b++) A[4 * a + b] = L[4 * a + b] = m[pt][pk[a][b]];
            if (nm_chol_factor(4, L, SNNI_PIVOT_TOL) == 0) {
                double rc = nm_chol_rcond(4, A, L);
                if (rc < *rcond) *rcond = rc;
            }
        }
        for (e = 0; e < 4; e++) cT[e][pt] = c[e];
    }

    /* pass 4: Psi at the 7 points, combined into psi, grad, q */
    for (k = 0; k < r; k++) {
        const double *qq = w->qv + 10 * (size_t)k, *ph = w->phi + 8 * (size_t)k;
        double zx = qq[1], zy = qq[3], zz = qq[6], v[8];
        int d;
        for (pt = 0; pt < 8; pt++) v[pt] = ph[pt] * (cT[0][pt] + cT[1][pt] * zx + cT[2][pt] * zy + cT[3][pt] * zz);
        psi[k] = v[0];
        for (d = 0; d < 3; d++) grad[3 * k + d] = (v[2 + 2 * d] - v[1 + 2 * d]) * inv[d];
        if (q)
            for (d = 0; d < 3; d++) q[3 * k + d] = (v[2 + 2 * d] - 2.0 * v[0] + v[1 + 2 * d]) * inv[d];
    }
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
                  int want_rcond, int one_point, double stab_coef, nm_smooth *s)
{
    nm_snni_ws *w = NULL;
    nm_nsni_ws *w1 = NULL;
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
    if (one_point) w1 = nm_nsni_ws_create(rk, 256);
    else w = nm_snni_ws_create(rk, 256);
    if (!g || (!w && !w1)) { rc = NM_ERR; goto done; }
    cand = nm_alloc((size_t)ccap, sizeof(int), "SNNI candidates");
    cap = 64 * (size_t)n;
    s->nb.n = n;
    s->nb.off = nm_alloc((size_t)n + 1, sizeof(int), "SNNI rows");
    s->nb.idx = nm_alloc(cap, sizeof(int), "SNNI row nodes");
    s->psi = nm_alloc(cap, sizeof(double), "SNNI nodal shape values");
    s->grad = nm_alloc(3 * cap, sizeof(double), "SNNI smoothed gradients");
    s->vol = nm_alloc((size_t)n, sizeof(double), "SNNI cell volumes");
    if (one_point && stab_coef > 0.0) {
        s->hess = nm_alloc(6 * cap, sizeof(double), "NSNI stabilization rows");
        s->stab_w = nm_alloc((size_t)n, sizeof(double), "NSNI stabilization weights");
    }
    if (want_rcond) s->rcond = nm_alloc((size_t)n, sizeof(double), "SNNI rcond");
    for (L = 0; L < n; L++) {
        int nc = nm_grid_covering(g, x + 3 * (size_t)L, cand, ccap), nnb, rcl;
        double rcmin;
        if (nc > ccap) {
            while (ccap < nc) ccap *= 2;
            nm_free(cand);
            cand = nm_alloc((size_t)ccap, sizeof(int), "SNNI candidates");
            nc = nm_grid_covering(g, x + 3 * (size_t)L, cand, ccap);
        }
        if (nnz + (size_t)nc > cap) {
            /* grow to the extrapolation of the mean row so far (plus 10 %), not by
             * doubling: the arrays hold 36 bytes an entry, and a doubled block is what
             * set the peak memory of a semi-Lagrangian run */
            size_t est = nnz + (size_t)nc + (size_t)(1.1 * (double)(n - L - 1) * (double)(nnz + (size_t)nc) / (double)(L + 1));
            cap = est > cap + cap / 4 ? est : cap + cap / 4;
            s->nb.idx = nm_realloc(s->nb.idx, cap, sizeof(int), "SNNI row nodes");
            s->psi = nm_realloc(s->psi, cap, sizeof(double), "SNNI nodal shape values");
            s->grad = nm_realloc(s->grad, 3 * cap, sizeof(double), "SNNI smoothed gradients");
            if (s->hess) s->hess = nm_realloc(s->hess, 6 * cap, sizeof(double), "NSNI stabilization rows");
        }
        s->vol[L] = vol[L];
        if (s->stab_w) s->stab_w[L] = stab_coef * vol[L] * cbrt(vol[L]) * cbrt(vol[L]) / 12.0;
        if (one_point)
            rcl = nm_nsni_row(w1, x + 3 * (size_t)L, cbrt(vol[L]), nc, cand, x, a, ainv, s->nb.idx + nnz,
                              s->psi + nnz, s->grad + 3 * nnz, stab_coef > 0.0 ? s->hess + 6 * nnz : NULL, &nnb,
                              want_rcond ? &rcmin : NULL);
        else
            rcl = nm_snni_row(w, x + 3 * (size_t)L, cbrt(vol[L]), nc, cand, x, a, ainv, s->nb.idx + nnz,
                              s->psi + nnz, s->grad + 3 * nnz, NULL, &nnb, want_rcond ? &rcmin : NULL);
        if (rcl != NM_OK) {
            rc = nm_fail(NULL, 0, "%s: node %d at (%.9g, %.9g, %.9g), cell side %g, support (%g, %g, %g)",
                         one_point ? "NSNI" : "SNNI", L + 1, x[3 * L], x[3 * L + 1], x[3 * L + 2], cbrt(vol[L]), a[3 * L], a[3 * L + 1], a[3 * L + 2]);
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
    nm_nsni_ws_destroy(w1);
    if (rc != NM_OK) { nm_smooth_free(s); return NM_ERR; }
    if (nnz == 0) nnz = 1;
    s->nb.idx = nm_realloc(s->nb.idx, nnz, sizeof(int), "SNNI row nodes");
    s->psi = nm_realloc(s->psi, nnz, sizeof(double), "SNNI nodal shape values");
    s->grad = nm_realloc(s->grad, 3 * nnz, sizeof(double), "SNNI smoothed gradients");
    if (s->hess) s->hess = nm_realloc(s->hess, 6 * nnz, sizeof(double), "NSNI stabilization rows");
    return NM_OK;
}
