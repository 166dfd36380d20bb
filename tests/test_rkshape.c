/* test_rkshape.c - RK shape functions (src/rkshape.c, manual eqs. 6-10) on irregular
 * 3-D clouds: the reproducing conditions and their first derivatives for every kernel
 * (ISPLINE 1-10) and basis (NORDER 0-2); failure on singular moment matrices; and the
 * small dense linear algebra of src/linalg.c against hand examples.  Uses its own LCG. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "error.h"
#include "kernel.h"
#include "linalg.h"
#include "rkshape.h"

static unsigned long long lcg_state = 987654321u;
static double urand(void)            /* uniform in [0, 1) */
{
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(lcg_state >> 11) * (1.0 / 9007199254740992.0);
}

/* ---- linear algebra ------------------------------------------------------------- */

NM_TEST(linalg_cholesky_hand_example) {
    /* A = [4 2; 2 3] = L L^T with L = [2 0; 1 sqrt(2)]; upper triangle is not read */
    double a[4] = { 4, -99, 2, 3 }, b[2] = { 8, 7 };
    CHECK(nm_chol_factor(2, a, 1e-12) == 0, "factor failed");
    CHECK_NEAR(a[0], 2.0, 1e-15);
    CHECK_NEAR(a[2], 1.0, 1e-15);
    CHECK_NEAR(a[3], sqrt(2.0), 1e-15);
    CHECK(a[1] == 0.0, "upper triangle of L not zero: %g", a[1]);
    nm_chol_solve(2, a, b);               /* 4x + 2y = 8, 2x + 3y = 7 */
    CHECK_NEAR(b[0], 1.25, 1e-15);
    CHECK_NEAR(b[1], 1.5, 1e-15);
}

NM_TEST(linalg_cholesky_random_spd) {
    double B[100], A[100], L[100], x[10], rhs[10], y[10];
    int n, i, j, k;
    for (n = 1; n <= NM_LA_MAX; n++) {
        for (i = 0; i < n * n; i++) B[i] = 2.0 * urand() - 1.0;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = (i == j) ? 0.5 : 0.0;
                for (k = 0; k < n; k++) s += B[i * n + k] * B[j * n + k];
                A[i * n + j] = s;
            }
        for (i = 0; i < n; i++) x[i] = 2.0 * urand() - 1.0;
        for (i = 0; i < n; i++) {
            rhs[i] = 0.0;
            for (j = 0; j < n; j++) rhs[i] += A[i * n + j] * x[j];
        }
        memcpy(L, A, sizeof(double) * (size_t)(n * n));
        CHECK(nm_chol_factor(n, L, 1e-12) == 0, "n=%d: factor failed", n);
        memcpy(y, rhs, sizeof(double) * (size_t)n);
        nm_chol_solve(n, L, y);
        for (i = 0; i < n; i++) CHECK(fabs(y[i] - x[i]) < 1e-10, "n=%d x[%d] %g vs %g", n, i, y[i], x[i]);
        {
            double r = nm_chol_rcond(n, A, L);
            CHECK(r > 0.0 && r <= 1.0, "n=%d: rcond %g", n, r);
        }
    }
}

NM_TEST(linalg_rcond_hand_examples) {
    double d[9] = { 1, 0, 0, 0, 2, 0, 0, 0, 4 }, l[9];
    double t[9] = { 2, -1, 0, -1, 2, -1, 0, -1, 2 };
    double p[4] = { 2, -1, -1, 2 }, lp[4];
    memcpy(l, d, sizeof d);
    CHECK(nm_chol_factor(3, l, 1e-12) == 0, "diag factor");
    CHECK_NEAR(nm_chol_rcond(3, d, l), 0.25, 1e-15);      /* 1 / (4 * 1) */
    memcpy(lp, p, sizeof p);
    CHECK(nm_chol_factor(2, lp, 1e-12) == 0, "2x2 factor");
    CHECK_NEAR(nm_chol_rcond(2, p, lp), 1.0 / 3.0, 1e-15); /* |A|=3, |A^-1|=1 */
    memcpy(l, t, sizeof t);
    CHECK(nm_chol_factor(3, l, 1e-12) == 0, "tridiag factor");
    CHECK_NEAR(nm_chol_rcond(3, t, l), 0.125, 1e-14);     /* |A|=4, |A^-1|=2 */
}

NM_TEST(linalg_cholesky_pivot_check) {
    double s[4] = { 1, 1, 1, 1 }, ind[4] = { 1, 2, 2, 1 };
    double tiny[9] = { 1, 0, 0, 0, 1e-13, 0, 0, 0, 1 }, w[9];
    double big[4] = { 1e20, 0, 0, 1e6 };
    CHECK(nm_chol_factor(2, s, 1e-12) == -2, "singular matrix accepted");
    CHECK(nm_chol_factor(2, ind, 1e-12) == -2, "indefinite matrix accepted");
    memcpy(w, tiny, sizeof tiny);
    CHECK(nm_chol_factor(3, w, 1e-12) == -2, "pivot 1e-13 accepted at tol 1e-12");
    memcpy(w, tiny, sizeof tiny);
    CHECK(nm_chol_factor(3, w, 1e-14) == 0, "pivot 1e-13 rejected at tol 1e-14");
    /* relative to the largest diagonal, not absolute */
    CHECK(nm_chol_factor(2, big, 1e-12) == -2, "pivot 1e-14 relative accepted");
}

NM_TEST(linalg_3x3_helpers) {
    const double m[9] = { 2, 1, 0, 1, 3, 1, 0, 1, 4 };
    const double q[9] = { 1, 2, 3, 4, 5, 6, 7, 8, 10 };
    const double sing[9] = { 1, 2, 3, 2, 4, 6, 1, 0, 1 };
    double inv[9], c[9];
    int i, j;
    CHECK_NEAR(nm_det3(m), 18.0, 1e-14);                 /* 2*11 - 1*4 + 0 */
    CHECK_NEAR(nm_det3(q), -3.0, 1e-14);
    CHECK(nm_inv3(q, inv) == 0, "inv3 failed");
    nm_mul3(q, inv, c);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) CHECK_NEAR(c[3 * i + j], i == j ? 1.0 : 0.0, 1e-13);
    nm_mul3(inv, q, c);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) CHECK_NEAR(c[3 * i + j], i == j ? 1.0 : 0.0, 1e-13);
    CHECK(nm_inv3(sing, inv) == -1, "singular matrix inverted");
    nm_mul3(m, q, c);                                     /* row 0: 2*r0(q) + r1(q) */
    CHECK_NEAR(c[0], 6, 0); CHECK_NEAR(c[1], 9, 0); CHECK_NEAR(c[2], 12, 0);
    CHECK_NEAR(c[8], 0 * 3 + 1 * 6 + 4 * 10, 0);
    nm_mul3t(m, q, c);                                    /* c_ij = m_i . q_j */
    CHECK_NEAR(c[0], 2 * 1 + 1 * 2, 0);
    CHECK_NEAR(c[1], 2 * 4 + 1 * 5, 0);
    CHECK_NEAR(c[5], 1 * 7 + 3 * 8 + 1 * 10, 0);
    CHECK_NEAR(c[7], 0 * 4 + 1 * 5 + 4 * 6, 0);
    nm_mul3(m, m, c);                                     /* aliasing of c and a is safe */
    memcpy(inv, m, sizeof m);
    nm_mul3(inv, inv, inv);
    for (i = 0; i < 9; i++) CHECK_NEAR(inv[i], c[i], 0);
}

/* ---- RK shape functions -------------------------------------------------------- */

#define NL 7                                  /* lattice points per direction */
#define NN (NL * NL * NL)

typedef struct {
    double X[3 * NN];
    double a[3 * NN];
} cloud;

/* Jittered unit lattice, shifted off the origin, with random per-node, per-direction
 * support half-widths in [amin, amax] (spherical: radius a[3I]). */
static void make_cloud(cloud *c, double amin, double amax)
{
    int i, j, k, d, n = 0;
    for (k = 0; k < NL; k++)
        for (j = 0; j < NL; j++)
            for (i = 0; i < NL; i++, n++) {
                c->X[3 * n + 0] = 1.5 + i + 0.6 * (urand() - 0.5);
                c->X[3 * n + 1] = -2.0 + j + 0.6 * (urand() - 0.5);
                c->X[3 * n + 2] = 0.5 + k + 0.6 * (urand() - 0.5);
                for (d = 0; d < 3; d++) c->a[3 * n + d] = amin + (amax - amin) * urand();
            }
}

static int covering(const nm_kernel *k, const cloud *c, const double x[3], int *nb)
{
    int n, cnt = 0;
    for (n = 0; n < NN; n++) {
        double z[3];
        z[0] = x[0] - c->X[3 * n]; z[1] = x[1] - c->X[3 * n + 1]; z[2] = x[2] - c->X[3 * n + 2];
        if (nm_in_support(k, z, c->a + 3 * n)) nb[cnt++] = n;
    }
    return cnt;
}

static double ipow(double v, int e)
{
    double r = 1.0;
    while (e-- > 0) r *= v;
    return r;
}

/* x^alpha and its derivative in direction dir */
static double mono(const double x[3], const int e[3])
{
    return ipow(x[0], e[0]) * ipow(x[1], e[1]) * ipow(x[2], e[2]);
}
static double dmono(const double x[3], const int e[3], int dir)
{
    int f[3];
    if (e[dir] == 0) return 0.0;
    f[0] = e[0]; f[1] = e[1]; f[2] = e[2];
    f[dir]--;
    return e[dir] * mono(x, f);
}

static int worst_logged = 0;

/* Reproducing conditions eqs. 6-7 and their derivatives at npt random points. */
static void check_reproduction(int ispline, int norder, double amin, double amax, int npt,
                               double *min_rcond)
{
    static cloud c;
    nm_rk rk;
    int nb[NN], p, e0, e1, e2, nfail = 0;
    double psi[NN], dpsi[3 * NN];
    double *work;
    nm_rkdiag diag;

    CHECK(nm_rk_init(&rk, norder, ispline) == 0, "init %d %d", norder, ispline);
    make_cloud(&c, amin, amax);
    work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, NN));
    for (p = 0; p < npt; p++) {
        double x[3], sum_d[3] = { 0, 0, 0 };
        int nnb, k, d, rc;
        /* interior of the lattice, away from its boundary layer */
        x[0] = 1.5 + 2.0 + 2.0 * urand();
        x[1] = -2.0 + 2.0 + 2.0 * urand();
        x[2] = 0.5 + 2.0 + 2.0 * urand();
        nnb = covering(&rk.kern, &c, x, nb);
        rc = nm_rk_eval(&rk, x, nnb, nb, c.X, c.a, psi, dpsi, 1, &diag, work);
        CHECK(rc == NM_OK, "ISPLINE %d NORDER %d x=(%g,%g,%g) nnb=%d: %s",
              ispline, norder, x[0], x[1], x[2], nnb, nm_errmsg());
        if (rc != NM_OK) { nm_clear_error(); if (++nfail > 3) break; continue; }
        CHECK(diag.rcond > 0.0 && diag.rcond <= 1.0 + 1e-14, "rcond %.17g", diag.rcond);
        CHECK(diag.fail_column == -1, "fail_column %d on success", diag.fail_column);
        if (diag.rcond < *min_rcond) *min_rcond = diag.rcond;
        for (k = 0; k < nnb; k++)
            for (d = 0; d < 3; d++) sum_d[d] += dpsi[3 * k + d];
        for (e0 = 0; e0 <= norder; e0++)
            for (e1 = 0; e0 + e1 <= norder; e1++)
                for (e2 = 0; e0 + e1 + e2 <= norder; e2++) {
                    int e[3];
                    double s6 = 0.0, s7 = 0.0, ds[3] = { 0, 0, 0 }, ex;
                    e[0] = e0; e[1] = e1; e[2] = e2;
                    for (k = 0; k < nnb; k++) {
                        const double *xi = c.X + 3 * nb[k];
                        double rel[3], m = mono(xi, e);
                        rel[0] = x[0] - xi[0]; rel[1] = x[1] - xi[1]; rel[2] = x[2] - xi[2];
                        s6 += psi[k] * m;                         /* eq. 6 */
                        s7 += psi[k] * mono(rel, e);              /* eq. 7 */
                        for (d = 0; d < 3; d++) ds[d] += dpsi[3 * k + d] * m;
                    }
                    ex = mono(x, e);
                    if (fabs(s6 - ex) > 1e-10 * (fabs(ex) > 1 ? fabs(ex) : 1) && worst_logged < 5) {
                        worst_logged++;
                        fprintf(stderr, "  ISPLINE %d NORDER %d e=(%d,%d,%d) nnb=%d rcond=%.3g\n",
                                ispline, norder, e0, e1, e2, nnb, diag.rcond);
                    }
                    CHECK_NEAR(s6, ex, 1e-10);
                    CHECK_NEAR(s7, (e0 + e1 + e2 == 0) ? 1.0 : 0.0, 1e-10);
                    for (d = 0; d < 3; d++) CHECK_NEAR(ds[d], dmono(x, e, d), 1e-10);
                }
        /* sum Psi = 1 exactly implies sum of gradients = 0 */
        for (d = 0; d < 3; d++) CHECK(fabs(sum_d[d]) < 1e-10, "sum dPsi/dx_%d = %g", d, sum_d[d]);
    }
    free(work);
}

NM_TEST(rk_reproduces_all_kernels_and_orders) {
    int ispline, norder;
    for (norder = 0; norder <= 2; norder++) {
        double min_rcond = 1.0;
        for (ispline = 1; ispline <= 10; ispline++) {
            /* half-widths in [2, 3] node spacings: enough neighbours for a quadratic
             * basis also with the spherical and high-degree (narrow-peaked) kernels */
            check_reproduction(ispline, norder, 2.0, 3.0, 40, &min_rcond);
        }
        CHECK(min_rcond > 1e-8, "NORDER %d: min rcond %g", norder, min_rcond);
    }
}

NM_TEST(rk_reproduces_with_small_linear_supports) {
    /* linear basis with supports of 1.5-2 spacings (the usual working range) */
    int ispline;
    double min_rcond = 1.0;
    for (ispline = 1; ispline <= 10; ispline++) {
        check_reproduction(ispline, 1, 1.5, 2.0, 40, &min_rcond);
    }
}

NM_TEST(rk_shape_gradient_vs_finite_difference) {
    static cloud c;
    nm_rk rk;
    int nb[NN], ispline, p;
    double psi[NN], dpsi[3 * NN], pp[NN], pm[NN], *work;
    make_cloud(&c, 2.0, 3.0);
    for (ispline = 2; ispline <= 10; ispline++) {
        if (ispline == 6) continue;                   /* degree-1 kernels have kinks */
        nm_rk_init(&rk, 2, ispline);
        work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, NN));
        for (p = 0; p < 5; p++) {
            double x[3];
            int nnb, k, d, rc;
            x[0] = 3.5 + 2.0 * urand(); x[1] = 2.0 * urand(); x[2] = 2.5 + 2.0 * urand();
            nnb = covering(&rk.kern, &c, x, nb);
            rc = nm_rk_eval(&rk, x, nnb, nb, c.X, c.a, psi, dpsi, 0, NULL, work);
            CHECK(rc == NM_OK, "eval: %s", nm_errmsg());
            for (d = 0; d < 3; d++) {
                const double h = 1e-6;
                double xp[3], xm[3];
                memcpy(xp, x, sizeof x); memcpy(xm, x, sizeof x);
                xp[d] += h; xm[d] -= h;
                /* same neighbour list: a node leaving its support just gets phi = 0 */
                rc = nm_rk_eval(&rk, xp, nnb, nb, c.X, c.a, pp, NULL, 0, NULL, work);
                rc |= nm_rk_eval(&rk, xm, nnb, nb, c.X, c.a, pm, NULL, 0, NULL, work);
                CHECK(rc == NM_OK, "eval: %s", nm_errmsg());
                for (k = 0; k < nnb; k++) {
                    double fd = (pp[k] - pm[k]) / (2 * h);
                    CHECK(fabs(fd - dpsi[3 * k + d]) < 1e-6 * (1 + fabs(fd)),
                          "ISPLINE %d node %d d=%d: dpsi %.10g fd %.10g",
                          ispline, nb[k], d, dpsi[3 * k + d], fd);
                }
            }
        }
        free(work);
    }
}

NM_TEST(rk_rcond_only_when_asked) {
    static cloud c;
    nm_rk rk;
    nm_rkdiag diag;
    int nb[NN], nnb;
    double psi[NN], psi2[NN], x[3] = { 4.6, 1.1, 3.3 }, *work;
    make_cloud(&c, 2.0, 2.5);
    nm_rk_init(&rk, 1, 3);
    work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, NN));
    nnb = covering(&rk.kern, &c, x, nb);
    CHECK(nm_rk_eval(&rk, x, nnb, nb, c.X, c.a, psi, NULL, 0, &diag, work) == NM_OK, "%s", nm_errmsg());
    CHECK(diag.rcond == -1.0, "rcond %g without request", diag.rcond);
    CHECK(nm_rk_eval(&rk, x, nnb, nb, c.X, c.a, psi2, NULL, 1, &diag, work) == NM_OK, "%s", nm_errmsg());
    CHECK(diag.rcond > 1e-6 && diag.rcond <= 1.0, "rcond %g", diag.rcond);
    {   /* values independent of the request, and of whether gradients are wanted */
        int k;
        double dpsi[3 * NN];
        for (k = 0; k < nnb; k++) CHECK(psi[k] == psi2[k], "psi[%d] differs", k);
        CHECK(nm_rk_eval(&rk, x, nnb, nb, c.X, c.a, psi2, dpsi, 0, NULL, work) == NM_OK, "eval");
        for (k = 0; k < nnb; k++) CHECK(psi[k] == psi2[k], "psi[%d] differs with dpsi", k);
    }
    free(work);
}

NM_TEST(rk_unit_shape_scaling_invariance) {
    /* Psi depends on the geometry only through x/L: scale the cloud and supports */
    static cloud c, c2;
    nm_rk rk;
    int nb[NN], nnb, k, i;
    double psi[NN], psi2[NN], dpsi[3 * NN], dpsi2[3 * NN], x[3] = { 4.2, 0.7, 2.9 }, x2[3];
    double *work;
    const double L = 1e-3;
    make_cloud(&c, 2.0, 2.5);
    for (i = 0; i < 3 * NN; i++) { c2.X[i] = L * c.X[i]; c2.a[i] = L * c.a[i]; }
    for (i = 0; i < 3; i++) x2[i] = L * x[i];
    nm_rk_init(&rk, 2, 8);
    work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, NN));
    nnb = covering(&rk.kern, &c, x, nb);
    CHECK(nm_rk_eval(&rk, x, nnb, nb, c.X, c.a, psi, dpsi, 0, NULL, work) == NM_OK, "eval");
    CHECK(nm_rk_eval(&rk, x2, nnb, nb, c2.X, c2.a, psi2, dpsi2, 0, NULL, work) == NM_OK, "eval");
    for (k = 0; k < nnb; k++) {
        CHECK_NEAR(psi2[k], psi[k], 1e-11);
        for (i = 0; i < 3; i++) CHECK_NEAR(dpsi2[3 * k + i] * L, dpsi[3 * k + i], 1e-10);
    }
    free(work);
}

NM_TEST(rk_singular_coplanar_linear) {
    /* a 5 x 5 grid in the plane z = 0: the z column of a linear basis vanishes */
    double X[3 * 25], a[3 * 25], psi[25], dpsi[75], x[3] = { 2.1, 1.7, 0.0 }, *work;
    int nb[25], i, j, n = 0, rc;
    nm_rk rk;
    nm_rkdiag diag;
    for (j = 0; j < 5; j++)
        for (i = 0; i < 5; i++, n++) {
            X[3 * n] = i + 0.1 * urand(); X[3 * n + 1] = j + 0.1 * urand(); X[3 * n + 2] = 0.0;
            a[3 * n] = a[3 * n + 1] = a[3 * n + 2] = 2.5;
            nb[n] = n;
        }
    nm_rk_init(&rk, 1, 3);
    work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, 25));
    nm_clear_error();
    rc = nm_rk_eval(&rk, x, 25, nb, X, a, psi, dpsi, 1, &diag, work);
    CHECK(rc == NM_ERR, "coplanar cloud accepted");
    CHECK(diag.fail_column == 3, "fail_column %d, expected 3 (z)", diag.fail_column);
    CHECK(strstr(nm_errmsg(), "moment matrix singular") != NULL, "message: %s", nm_errmsg());
    CHECK(strstr(nm_errmsg(), "25 neighbours") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
    /* the constant basis is fine on the same cloud */
    nm_rk_init(&rk, 0, 3);
    rc = nm_rk_eval(&rk, x, 25, nb, X, a, psi, dpsi, 0, &diag, work);
    CHECK(rc == NM_OK, "constant basis on a plane: %s", nm_errmsg());
    nm_clear_error();
    free(work);
}

NM_TEST(rk_singular_quadratic_two_layers) {
    /* 3 x 3 x 2 nodes: 18 >= 10 neighbours, but only two distinct z, so at z = 0.5
     * the scaled zz column is a constant multiple of the constant column */
    double X[3 * 18], a[3 * 18], psi[18], dpsi[54], x[3] = { 1.0, 1.0, 0.5 }, *work;
    int nb[18], i, j, k, n = 0, rc;
    nm_rk rk;
    nm_rkdiag diag;
    for (k = 0; k < 2; k++)
        for (j = 0; j < 3; j++)
            for (i = 0; i < 3; i++, n++) {
                X[3 * n] = i; X[3 * n + 1] = j; X[3 * n + 2] = k;
                a[3 * n] = a[3 * n + 1] = a[3 * n + 2] = 2.2;
                nb[n] = n;
            }
    nm_rk_init(&rk, 2, 8);
    work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, 18));
    nm_clear_error();
    rc = nm_rk_eval(&rk, x, 18, nb, X, a, psi, dpsi, 0, &diag, work);
    CHECK(rc == NM_ERR, "two layers accepted by the quadratic basis");
    CHECK(diag.fail_column == 6, "fail_column %d, expected 6 (zz)", diag.fail_column);
    CHECK(strstr(nm_errmsg(), "moment matrix singular") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
    /* the linear basis is fine on the same nodes */
    nm_rk_init(&rk, 1, 8);
    rc = nm_rk_eval(&rk, x, 18, nb, X, a, psi, dpsi, 0, &diag, work);
    CHECK(rc == NM_OK, "linear basis on two layers: %s", nm_errmsg());
    nm_clear_error();
    free(work);
}

NM_TEST(rk_singular_too_few_neighbours) {
    double X[12] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1 }, a[12], psi[4], dpsi[12], *work;
    double x[3] = { 0.2, 0.2, 0.2 };
    int nb[4] = { 0, 1, 2, 3 }, i, rc;
    nm_rk rk;
    nm_rkdiag diag;
    for (i = 0; i < 12; i++) a[i] = 1.5;
    nm_rk_init(&rk, 1, 3);
    work = malloc(sizeof(double) * (size_t)nm_rk_work_size(&rk, 4));
    nm_clear_error();
    rc = nm_rk_eval(&rk, x, 3, nb, X, a, psi, dpsi, 0, &diag, work);
    CHECK(rc == NM_ERR, "3 neighbours accepted by a linear basis");
    CHECK(diag.fail_column == 3, "fail_column %d", diag.fail_column);
    CHECK(strstr(nm_errmsg(), "moment matrix singular") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
    /* 4 neighbours of a tetrahedron suffice, and then Psi interpolates linearly */
    rc = nm_rk_eval(&rk, x, 4, nb, X, a, psi, dpsi, 0, &diag, work);
    CHECK(rc == NM_OK, "tetrahedron: %s", nm_errmsg());
    CHECK_NEAR(psi[0], 0.4, 1e-13);        /* barycentric coordinates of x */
    CHECK_NEAR(psi[1], 0.2, 1e-13);
    CHECK_NEAR(psi[3], 0.2, 1e-13);
    /* neighbours listed but outside the support do not count */
    a[9] = a[10] = a[11] = 0.1;
    rc = nm_rk_eval(&rk, x, 4, nb, X, a, psi, dpsi, 0, &diag, work);
    CHECK(rc == NM_ERR, "node outside its support counted");
    CHECK(strstr(nm_errmsg(), "3 with phi > 0") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
    free(work);
}
