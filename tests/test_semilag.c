/* test_semilag.c - the semi-Lagrangian SNNI path (LSEMI = 1): enlarged-box candidate
 * lists against brute force on a moving cloud, the early re-search, SNNI's affine
 * exactness, the cell-volume update, the semi-Lagrangian wave bar and the sub-cell
 * stabilization of the odd-even mode.  Tolerances are stated where they are set. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "case.h"
#include "error.h"
#include "harness.h"
#include "support.h"
#include "mem.h"
#include "run.h"
#include "semilag.h"
#include "snni.h"
#include "solver.h"
#include "verify_bar.h"

/* ------------------------------------------------------------------ helpers */

static double urand(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)((*s >> 11) & 0xFFFFFFFFFFFFFUL) / 4503599627370496.0;
}

/* n = m^3 jittered lattice of spacing 1 in [0, m-1]^3, supports a, cell volume 1. */
static void make_cloud(int m, double jitter, double asz, double **X, double **a, double **ainv, double **h)
{
    int n = m * m * m, i, j, k, q = 0;
    unsigned long seed = 99;
    *X = malloc(3 * (size_t)n * sizeof(double));
    *a = malloc(3 * (size_t)n * sizeof(double));
    *ainv = malloc(3 * (size_t)n * sizeof(double));
    *h = malloc((size_t)n * sizeof(double));
    for (i = 0; i < m; i++)
        for (j = 0; j < m; j++)
            for (k = 0; k < m; k++, q++) {
                double p[3];
                int d;
                p[0] = i; p[1] = j; p[2] = k;
                for (d = 0; d < 3; d++) {
                    (*X)[3 * q + d] = p[d] + jitter * (urand(&seed) - 0.5);
                    (*a)[3 * q + d] = asz;
                    (*ainv)[3 * q + d] = 1.0 / asz;
                }
                (*h)[q] = 1.0;
            }
}

/* Brute-force row of point L: every node covering one of its 7 cell points, ascending. */
static int brute_row(const nm_kernel *kern, int n, const double *x, const double *a, const double *ainv,
                     const double *xc, double hL, int *out)
{
    double p[7][3];
    int I, q, cnt = 0;
    nm_snni_points(xc, hL, p);
    for (I = 0; I < n; I++) {
        int any = 0;
        for (q = 0; q < 7 && !any; q++) any = nm_snni_covers(kern, p[q], x + 3 * I, a + 3 * I, ainv + 3 * I);
        if (any) out[cnt++] = I;
    }
    return cnt;
}

/* The same for NSNI, whose one point is the particle itself. */
static int brute_point(const nm_kernel *kern, int n, const double *x, const double *a, const double *ainv,
                       const double *xc, int *out)
{
    int I, cnt = 0;
    for (I = 0; I < n; I++)
        if (nm_snni_covers(kern, xc, x + 3 * I, a + 3 * I, ainv + 3 * I)) out[cnt++] = I;
    return cnt;
}

static void write_control(const char *path, int nnode, int lsemi, int iboxsw, double scale, double E, double nu,
                          double rho, double tend, double dt, const char *vel)
{
    char text[4096];
    snprintf(text, sizeof text,
             "* RKPM Parameter\n# NORDER ISPLINE IDILA CMESH\n1 4 1 H\n# DCJP\n0.5 0.5 0.5\n"
             "* Logical Parameters\n%d 0 0 0 1 0 0\n%d\n"
             "* Output Control\n1000000 1 1 0 0 0 0 0\n"
             "* Node Group Definition\n1\n1 1 1 %d 1\n"
             "* Body Set\n1\n1 1 %.17g 0.0\n"
             "* Material Set\n1\n1 1 1\n1 %.17g %.17g %.17g 0.0\n"
             "* Time Integration\n0.0 %.17g %.17g\n0.5\n0 0\n0 0\n0 0 0\n"
             "* Initial Displacement\n0\n"
             "* Initial Velocity\n%s\n"
             "* End\n",
             lsemi, iboxsw, nnode, scale, E, nu, rho, tend, dt, vel);
    nm_test_write_file(path, text);
}


/* ------------------------------------------------------------------ candidate lists */

/* A 9^3 jittered cloud moves by a smooth random field for 300 steps (peak relative
 * displacement several spacings; cell sides breathe by +-10 %).  Every IBOXSW = 10 steps
 * (or earlier when the drift bound says so) the lists are searched; at EVERY step the
 * rows built from the candidates by nm_snni_row must equal the brute-force rows. */
NM_TEST(semilag_candidate_rows_equal_brute_force_on_moving_cloud)
{
    const int m = 9, n = m * m * m, iboxsw = 10, nsteps = 300;
    double *X, *a, *ainv, *h, *x, *v, *psi, *grad, dt = 0.02;
    int *nb, *ref, step, L, mismatches = 0, searches = 0, early = 0, since = 0, worst_step = -1;
    nm_rk rk;
    nm_slcand c;
    nm_snni_ws *ws;
    memset(&c, 0, sizeof c);
    CHECK(nm_rk_init(&rk, 1, 4) == 0, "rk");
    make_cloud(m, 0.2, 1.6, &X, &a, &ainv, &h);
    x = malloc(3 * (size_t)n * sizeof(double));
    v = malloc(3 * (size_t)n * sizeof(double));
    nb = malloc((size_t)n * sizeof(int));
    ref = malloc((size_t)n * sizeof(int));
    psi = malloc((size_t)n * sizeof(double));
    grad = malloc(3 * (size_t)n * sizeof(double));
    ws = nm_snni_ws_create(&rk, 64);
    for (step = 0; step <= nsteps; step++) {
        double t = step * dt;
        int i, due;
        for (i = 0; i < n; i++) {
            const double *P = X + 3 * i;
            /* smooth motion: shear-like waves of amplitude 0.8 (x), 0.6 (y), 0.7 (z) */
            x[3 * i] = P[0] + 0.8 * sin(0.45 * P[1] + 1.7 * t) * sin(0.3 * P[2] + 0.5);
            x[3 * i + 1] = P[1] + 0.6 * sin(0.55 * P[2] + 1.1 * t + 0.3 * P[0]);
            x[3 * i + 2] = P[2] + 0.7 * sin(0.35 * P[0] + 2.3 * t) * cos(0.25 * P[1]);
            v[3 * i] = 0.8 * 1.7 * cos(0.45 * P[1] + 1.7 * t) * sin(0.3 * P[2] + 0.5);
            v[3 * i + 1] = 0.6 * 1.1 * cos(0.55 * P[2] + 1.1 * t + 0.3 * P[0]);
            v[3 * i + 2] = 0.7 * 2.3 * cos(0.35 * P[0] + 2.3 * t) * cos(0.25 * P[1]);
            h[i] = 1.0 + 0.1 * sin(0.9 * t + 0.2 * P[0]);
        }
        due = step == 0 || since >= iboxsw;
        if (!due && nm_slcand_drift(&c, x, h) > c.margin) { due = 1; early++; }
        if (due) {
            CHECK(nm_slcand_search(&c, n, &rk.kern, x, a, h, nm_slcand_margin(n, v, h, dt, iboxsw)) == NM_OK,
                  "search: %s", nm_errmsg());
            searches++;
            since = 0;
        }
        since++;
        for (L = 0; L < n; L++) {
            int nc = c.rows.off[L + 1] - c.rows.off[L], nnb, nref, k, same;
            nref = brute_row(&rk.kern, n, x, a, ainv, x + 3 * L, h[L], ref);
            if (nm_snni_row(ws, x + 3 * L, h[L], nc, c.rows.idx + c.rows.off[L], x, a, ainv, nb, psi, grad,
                            NULL, &nnb, NULL) != NM_OK) {
                /* a singular moment matrix is not a list failure; the row is still filled */
                nm_clear_error();
            }
            same = nnb == nref;
            for (k = 0; same && k < nnb; k++) same = nb[k] == ref[k];
            if (!same) { mismatches++; if (worst_step < 0) worst_step = step; }
        }
    }
    CHECK(mismatches == 0, "%d rows differ from brute force (first at step %d)", mismatches, worst_step);
    CHECK(searches >= nsteps / iboxsw, "searches %d", searches);
    fprintf(stderr, "  moving cloud: %d searches (%d early) over %d steps, margin of the last %.3g\n",
            searches, early, nsteps, c.margin);
    nm_slcand_free(&c);
    nm_snni_ws_destroy(ws);
    free(X); free(a); free(ainv); free(h); free(x); free(v); free(nb); free(ref); free(psi); free(grad);
}

/* A single particle jumps by 3 margins between two searches: the drift bound exceeds
 * the margin (so the driver re-searches), the stale lists would have missed a covering
 * node, and the lists of the re-search are complete again. */
NM_TEST(semilag_large_jump_forces_early_search)
{
    const int m = 7, n = m * m * m;
    double *X, *a, *ainv, *h, *psi, *grad, margin = 0.1;
    int *nb, *ref, L, missed_stale = 0, missed_new = 0, jumper = (3 * m + 3) * m + 3;
    nm_rk rk;
    nm_slcand c;
    nm_snni_ws *ws;
    memset(&c, 0, sizeof c);
    nm_rk_init(&rk, 1, 4);
    make_cloud(m, 0.1, 1.6, &X, &a, &ainv, &h);
    nb = malloc((size_t)n * sizeof(int));
    ref = malloc((size_t)n * sizeof(int));
    psi = malloc((size_t)n * sizeof(double));
    grad = malloc(3 * (size_t)n * sizeof(double));
    ws = nm_snni_ws_create(&rk, 64);
    CHECK(nm_slcand_search(&c, n, &rk.kern, X, a, h, margin) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_slcand_drift(&c, X, h) <= margin, "no motion, drift %g", nm_slcand_drift(&c, X, h));
    X[3 * jumper] += 3.0 * margin + 1.0;           /* a jump of 1.3 spacings along x */
    CHECK(nm_slcand_drift(&c, X, h) > margin, "drift %g should exceed the margin %g", nm_slcand_drift(&c, X, h), margin);
    for (L = 0; L < n; L++) {                      /* the stale lists miss nodes */
        int nref = brute_row(&rk.kern, n, X, a, ainv, X + 3 * L, h[L], ref), k, j;
        for (k = 0; k < nref; k++) {
            int found = 0;
            for (j = c.rows.off[L]; j < c.rows.off[L + 1]; j++) found |= c.rows.idx[j] == ref[k];
            missed_stale += !found;
        }
    }
    CHECK(missed_stale > 0, "the jump should make the stale lists incomplete (test of the test)");
    CHECK(nm_slcand_search(&c, n, &rk.kern, X, a, h, margin) == NM_OK, "%s", nm_errmsg());
    for (L = 0; L < n; L++) {
        int nref = brute_row(&rk.kern, n, X, a, ainv, X + 3 * L, h[L], ref), nnb, k, same;
        nm_snni_row(ws, X + 3 * L, h[L], c.rows.off[L + 1] - c.rows.off[L], c.rows.idx + c.rows.off[L], X, a, ainv,
                    nb, psi, grad, NULL, &nnb, NULL);
        nm_clear_error();
        same = nnb == nref;
        for (k = 0; same && k < nnb; k++) same = nb[k] == ref[k];
        missed_new += !same;
    }
    CHECK(missed_new == 0, "%d rows incomplete after the re-search", missed_new);
    nm_slcand_free(&c);
    nm_snni_ws_destroy(ws);
    free(X); free(a); free(ainv); free(h); free(nb); free(ref); free(psi); free(grad);
}

/* The same through the solver: a particle of a semi-Lagrangian block is moved by two
 * spacings right after a search; the next force evaluation must search early (counted)
 * and every node covering a point of the integration must be among the candidates. */
NM_TEST(semilag_solver_searches_early_after_jump)
{
    char ctl[512], dir[512];
    nm_case cs;
    nm_solver s;
    nm_semilag_options o;
    int L, missing = 0, *ref;
    nm_semilag *sl;
    snprintf(ctl, sizeof ctl, "%s/sljump_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 216, 1, 50, 1.5, 1.0e9, 0.25, 1000.0, 1.0e-3, 1.0e-6, "0");
    CHECK(nm_test_make_case("sljump", "box 0 0 0 0.5 0.5 0.5 6 6 6\n", ctl, dir, sizeof dir) == 0, "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    memset(&o, 0, sizeof o);
    CHECK(nm_solver_init_ex(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, 1.0e-6, NM_BC_COEFFICIENT, &o) == NM_OK,
          "%s", nm_errmsg());
    sl = s.sl;
    CHECK(sl != NULL && sl->stats.early == 0, "semilag state");
    s.d[3 * 100] += 0.2;                       /* two spacings */
    CHECK(nm_force_semilag(&s, s.d, s.fint) == NM_OK, "%s", nm_errmsg());
    CHECK(sl->stats.early == 1, "early searches %d, expected 1", sl->stats.early);
    ref = malloc((size_t)cs.mdl.n * sizeof(int));
    for (L = 0; L < cs.mdl.n; L++) {
        /* the points of the integration: NSNI's candidates leave out SNNI's face points */
        int nref = sl->integ == NM_INTEG_NSNI
                 ? brute_point(&sl->rk.kern, sl->n, sl->st.x, sl->st.a, sl->st.ainv, sl->st.x + 3 * L, ref)
                 : brute_row(&sl->rk.kern, sl->n, sl->st.x, sl->st.a, sl->st.ainv, sl->st.x + 3 * L, sl->st.h[L], ref), k, j;
        for (k = 0; k < nref; k++) {
            int found = 0;
            for (j = sl->st.cand.rows.off[L]; j < sl->st.cand.rows.off[L + 1]; j++) found |= sl->st.cand.rows.idx[j] == ref[k];
            missing += !found;
        }
    }
    CHECK(missing == 0, "%d covering nodes missing from the candidates", missing);
    free(ref);
    nm_solver_free(&s);
    nm_case_free(&cs);
}

/* ------------------------------------------------------------------ SNNI accuracy */

/* NORDER 1: on an affine velocity field v = B x + v0 the smoothed velocity gradient
 * sum_I v_I (x) b_I(x_L) is B.  Linear reproduction holds at every cell point whose
 * moment matrix is regular, boundary points included, so the error is round-off
 * everywhere.  Bounds: interior 1e-11 and boundary 1e-9, relative to |B| (measured
 * about 1e-14 and 1e-13 on this jittered cloud). */
NM_TEST(snni_affine_velocity_gradient_exact)
{
    const int m = 8, n = m * m * m;
    const double B[9] = {0.3, -1.2, 0.7, 0.45, 0.1, -0.25, -0.8, 0.6, 0.2}, v0[3] = {1.0, -2.0, 0.5};
    double *X, *a, *ainv, *h, *vol, *v, err_in = 0.0, err_bd = 0.0, nB = 0.0;
    int L, k, i, j;
    nm_rk rk;
    nm_smooth sm;
    nm_rk_init(&rk, 1, 4);
    make_cloud(m, 0.3, 1.7, &X, &a, &ainv, &h);
    vol = malloc((size_t)n * sizeof(double));
    v = malloc(3 * (size_t)n * sizeof(double));
    for (L = 0; L < n; L++) {
        vol[L] = 0.9 + 0.2 * (double)(L % 5) / 4.0;   /* cells of different sizes */
        for (i = 0; i < 3; i++) {
            v[3 * L + i] = v0[i];
            for (j = 0; j < 3; j++) v[3 * L + i] += B[3 * i + j] * X[3 * L + j];
        }
    }
    for (i = 0; i < 9; i++) nB += B[i] * B[i];
    nB = sqrt(nB);
    CHECK(nm_snni_build(&rk, n, X, a, vol, 0, 0, 0.0, &sm) == NM_OK, "%s", nm_errmsg());
    for (L = 0; L < n; L++) {
        double G[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, e = 0.0;
        int bd = 0;
        for (k = sm.nb.off[L]; k < sm.nb.off[L + 1]; k++)
            for (i = 0; i < 3; i++)
                for (j = 0; j < 3; j++) G[3 * i + j] += v[3 * sm.nb.idx[k] + i] * sm.grad[3 * k + j];
        for (i = 0; i < 9; i++) e += (G[i] - B[i]) * (G[i] - B[i]);
        e = sqrt(e) / nB;
        for (i = 0; i < 3; i++) {
            double c = X[3 * L + i];
            if (c < 1.0 || c > m - 2.0) bd = 1;
        }
        if (bd) { if (e > err_bd) err_bd = e; }
        else if (e > err_in) err_in = e;
    }
    fprintf(stderr, "  SNNI affine gradient: interior error %.3g, boundary error %.3g (relative)\n", err_in, err_bd);
    CHECK(err_in < 1e-11, "interior error %.3g", err_in);
    CHECK(err_bd < 1e-9, "boundary error %.3g", err_bd);
    nm_smooth_free(&sm);
    free(X); free(a); free(ainv); free(h); free(vol); free(v);
}

/* The fast path (NORDER 1, rectangular) and the generic path (nm_rk_eval at the 7
 * points) give the same rows and values: the quartic and the cubic kernel, 1e-12. */
NM_TEST(snni_fast_path_matches_rk_eval)
{
    const int m = 6, n = m * m * m;
    double *X, *a, *ainv, *h, pts[7][3], maxd = 0.0;
    int deg, L;
    for (deg = 3; deg <= 4; deg++) {
        nm_rk rk;
        nm_snni_ws *ws;
        double psi[512], grad[1536], q[1536], work[20000], pv[7][512];
        int cand[512], nb[512], nnb, k, pt;
        nm_rk_init(&rk, 1, deg);
        make_cloud(m, 0.25, 1.8, &X, &a, &ainv, &h);
        ws = nm_snni_ws_create(&rk, 64);
        for (k = 0; k < n; k++) cand[k] = k;
        for (L = 0; L < n; L += 7) {
            double hL = 0.8 + 0.05 * (L % 4), inv;
            CHECK(nm_snni_row(ws, X + 3 * L, hL, n, cand, X, a, ainv, nb, psi, grad, q, &nnb, NULL) == NM_OK,
                  "%s", nm_errmsg());
            nm_snni_points(X + 3 * L, hL, pts);
            for (pt = 0; pt < 7; pt++)
                CHECK(nm_rk_eval(&rk, pts[pt], nnb, nb, X, a, pv[pt], NULL, 0, NULL, work) == NM_OK, "%s", nm_errmsg());
            for (k = 0; k < nnb; k++) {
                int d;
                maxd = fmax(maxd, fabs(psi[k] - pv[0][k]));
                for (d = 0; d < 3; d++) {
                    inv = 1.0 / (pts[2 + 2 * d][d] - pts[1 + 2 * d][d]);
                    maxd = fmax(maxd, fabs(grad[3 * k + d] - (pv[2 + 2 * d][k] - pv[1 + 2 * d][k]) * inv));
                    maxd = fmax(maxd, fabs(q[3 * k + d] - (pv[2 + 2 * d][k] - 2.0 * pv[0][k] + pv[1 + 2 * d][k]) * inv));
                }
            }
        }
        nm_snni_ws_destroy(ws);
        free(X); free(a); free(ainv); free(h);
    }
    CHECK(maxd < 1e-12, "fast and generic SNNI differ by %.3g", maxd);
}

/* ------------------------------------------------------------------ volume update */

/* A uniform expansion d = (lambda - 1) X applied in one step changes every cell
 * volume by det = lambda^3 exactly (to 1e-12), a second one compounds, and a simple
 * shear (det 1) leaves the volumes unchanged. */
NM_TEST(semilag_volume_follows_det_of_incremental_deformation)
{
    char ctl[512], dir[512];
    nm_case cs;
    nm_solver s;
    double lam1 = 1.01, lam2 = 0.97, err1 = 0.0, err2 = 0.0, err3 = 0.0;
    int L, n;
    snprintf(ctl, sizeof ctl, "%s/slvol_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 216, 1, 5, 1.5, 1.0e9, 0.25, 1000.0, 1.0e-3, 1.0e-6, "0");
    CHECK(nm_test_make_case("slvol", "box 0 0 0 0.5 0.5 0.5 6 6 6\njitter 0.2 3\n", ctl, dir, sizeof dir) == 0, "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    CHECK(nm_solver_init(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, 1.0e-6, NM_BC_COEFFICIENT) == NM_OK, "%s", nm_errmsg());
    n = s.n;
    for (L = 0; L < 3 * n; L++) s.d[L] = (lam1 - 1.0) * cs.mdl.X[L];
    CHECK(nm_force_semilag(&s, s.d, s.fint) == NM_OK, "%s", nm_errmsg());
    for (L = 0; L < n; L++) err1 = fmax(err1, fabs(s.sl->st.vol[L] / (s.sl->st.vol0[L] * lam1 * lam1 * lam1) - 1.0));
    for (L = 0; L < 3 * n; L++) s.d[L] = (lam1 * lam2 - 1.0) * cs.mdl.X[L];
    CHECK(nm_force_semilag(&s, s.d, s.fint) == NM_OK, "%s", nm_errmsg());
    for (L = 0; L < n; L++)
        err2 = fmax(err2, fabs(s.sl->st.vol[L] / (s.sl->st.vol0[L] * pow(lam1 * lam2, 3.0)) - 1.0));
    for (L = 0; L < n; L++) s.d[3 * L] += 0.02 * (s.d[3 * L + 1] + cs.mdl.X[3 * L + 1]);  /* x += 0.02 y */
    {
        double *before = malloc((size_t)n * sizeof(double));
        memcpy(before, s.sl->st.vol, (size_t)n * sizeof(double));
        CHECK(nm_force_semilag(&s, s.d, s.fint) == NM_OK, "%s", nm_errmsg());
        for (L = 0; L < n; L++) err3 = fmax(err3, fabs(s.sl->st.vol[L] / before[L] - 1.0));
        free(before);
    }
    fprintf(stderr, "  volume update: expansion %.3g, compounded %.3g, shear %.3g (relative)\n", err1, err2, err3);
    CHECK(err1 < 1e-12, "expansion: volume ratio error %.3g", err1);
    CHECK(err2 < 1e-12, "second step: volume ratio error %.3g", err2);
    CHECK(err3 < 1e-12, "simple shear: volume change %.3g", err3);
    nm_solver_free(&s);
    nm_case_free(&cs);
}

/* ------------------------------------------------------------------ wave bar */

/* Amplitude of the odd-even mode (-1)^ix of u_x in a DISP_*.OUT file of the bar
 * (node (ix*2 + iy)*2 + iz + 1 at X = 0.02 ix): mean of (-1)^ix (x - X); -1 if unread. */
static double bar_odd_even(const char *path)
{
    FILE *f = fopen(path, "r");
    char line[1024];
    double A = 0.0;
    int n = 0, count = 0;
    if (!f) return -1.0;
    if (!fgets(line, sizeof line, f) || sscanf(line, "%d", &n) != 1) { fclose(f); return -1.0; }
    while (fgets(line, sizeof line, f)) {
        int id, ix;
        double x;
        if (sscanf(line, "%d %lf", &id, &x) != 2) continue;
        ix = (id - 1) / 4;
        A += (ix % 2 ? -1.0 : 1.0) * (x - 0.02 * ix);
        count++;
    }
    fclose(f);
    return count == n && n > 0 ? fabs(A) / n : -1.0;
}

/* Run the wave-bar case in dir with the options ro (outdir dir/outK, blow-up 0.5, the
 * d'Alembert comparison): *eu = the free-end displacement error. */
static int slwave_run(const char *dir, int k, nm_run_options *ro, nm_run_report *rep, double *eu)
{
    nm_case cs;
    nm_barcheck bar;
    double e[2], ev[2];
    int rc;
    if (nm_test_load_case(dir, &cs) != NM_OK) return NM_ERR;
    snprintf(ro->outdir, sizeof ro->outdir, "%s/out%d", dir, k);
    ro->blowup_error = 0.5;
    if (nm_barcheck_init(&bar, &cs, NULL) != NM_OK) {
        nm_case_free(&cs);
        return NM_ERR;
    }
    ro->bar = &bar;
    rc = nm_run(&cs, ro, rep);
    nm_barcheck_errors(&bar, e, ev);
    *eu = e[0];
    ro->bar = NULL;
    nm_barcheck_free(&bar);
    nm_case_free(&cs);
    return rc;
}

/* The manual's wave bar (as test_solver.c's Lagrangian one) with LSEMI = 1 and
 * XVOL.dat, over one period.  The body scale is 1.5 (not 1.01): an SNNI face point lies
 * h/2 outside the two-node-thick bar and needs both node layers in its support.
 * Without stabilization the run is stable and its energy balance holds to 1e-3
 * (measured 2.2e-4), but the odd-even mode appears after the first reflection and the
 * free-end history is far from d'Alembert (measured 0.89): it is checked only to be
 * finite.  With the sub-cell stabilization (c = 1) the free end must be within 2 %
 * (measured 0.42 %) and the balance within 1e-4 (measured 2e-5).  The odd-even mode
 * (-1)^ix of u_x at the end of the period must be 10 times smaller with the
 * stabilization than without. */
NM_TEST(semilag_wave_bar_energy_balance_and_stabilization)
{
    char ctl[512], dir[512];
    /* the manual's SNNI without and with the sub-cell stabilization (elastic tangent, as
     * measured in docs/notes/semilag.md), and the default one-point NSNI integration */
    static const int integ[3] = {NM_INTEG_SNNI7, NM_INTEG_SNNI7, NM_INTEG_NSNI};
    static const int stabs[3] = {NM_STAB_NONE, NM_STAB_SUBCELL, NM_STAB_GRADIENT};
    static const int tans[3] = {NM_TAN_ELASTIC, NM_TAN_ELASTIC, NM_TAN_CURRENT};
    int stab;
    double err[3] = {0, 0, 0}, bal[3] = {0, 0, 0}, mode[3] = {0, 0, 0};
    snprintf(ctl, sizeof ctl, "%s/slwave_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 1004, 1, 20, 1.5, 29.0e6, 0.0, 0.73395e-3, 1.0e-4, 2.0e-8, "1\n1 1 1000 0 0");
    CHECK(nm_test_make_case("slwave", "box 0 0 0 5 0.02 0.02 251 2 2\nfix x=5 xyz\n", ctl, dir, sizeof dir) == 0,
          "prepro failed");
    for (stab = 0; stab <= 2; stab++) {
        nm_run_options ro;
        nm_run_report rep;
        double eu = 0.0;
        char disp[1200];
        memset(&ro, 0, sizeof ro);
        ro.dt = 2.0e-8;
        ro.integration = integ[stab];
        ro.stabilize = stabs[stab];
        ro.tangent = tans[stab];
        CHECK(slwave_run(dir, stab, &ro, &rep, &eu) == NM_OK, "stab %d: %s", stab, nm_errmsg());
        CHECK(rep.steps == 5000, "steps %d", rep.steps);
        CHECK(fabs(rep.final_time - 1.0e-4) < 1e-15, "final time %.17g", rep.final_time);
        CHECK(rep.semilag == 1 && rep.early_searches == 0, "semilag %d, early %d", rep.semilag, rep.early_searches);
        err[stab] = eu;
        snprintf(disp, sizeof disp, "%s/DISP_5000.OUT", ro.outdir);
        mode[stab] = bar_odd_even(disp);
        bal[stab] = rep.max_energy_error;
        if (stab) CHECK(rep.energy.stabilization > 0.0, "stabilization work %g", rep.energy.stabilization);
    }
    fprintf(stderr, "  semi-Lagrangian wave bar: free-end L2 error %.3g (SNNI) / %.3g (SNNI, sub-cell) / %.3g (NSNI), "
            "energy balance %.3g / %.3g / %.3g, odd-even amplitude %.3g / %.3g / %.3g\n", err[0], err[1], err[2],
            bal[0], bal[1], bal[2], mode[0], mode[1], mode[2]);
    CHECK(mode[0] >= 0.0 && mode[1] >= 0.0, "DISP_5000.OUT unread: %g %g", mode[0], mode[1]);
    CHECK(mode[1] < 0.1 * mode[0], "odd-even amplitude %.3g (sub-cell) vs %.3g (none)", mode[1], mode[0]);
    CHECK(isfinite(err[0]), "unstabilized error %g", err[0]);
    CHECK(bal[0] < 1e-3, "unstabilized energy balance %.3g", bal[0]);
    CHECK(err[1] < 0.02, "stabilized free-end error %.3g", err[1]);
    CHECK(bal[1] < 1e-4, "stabilized energy balance %.3g", bal[1]);
    CHECK(mode[2] >= 0.0 && mode[2] < 0.1 * mode[0], "odd-even amplitude %.3g (NSNI) vs %.3g (SNNI)", mode[2], mode[0]);
    CHECK(err[2] < 0.02, "NSNI free-end error %.3g", err[2]);
    CHECK(bal[2] < 1e-4, "NSNI energy balance %.3g", bal[2]);
}


/* The thin wave bar (126 x 2 x 2, h = 0.04) with the particle-mode control instead of the
 * gradient stabilization (VALIDATION.md 4c, session 5): without any stabilization the bar
 * goes unstable in tension after its rebound (a sawtooth of u_x grows from the fixed
 * end); the control at c = 0.3 holds it (free-end error measured 7.1e-3, the default's
 * 6.9e-3; its work 0.3 % of the internal work), at c = 0.03 it does not (measured 0.32:
 * printed, not asserted). */
NM_TEST(semilag_wave_bar_held_by_the_particle_mode_control)
{
    char ctl[512], dir[512];
    static const double coef[2] = {0.3, 0.03};
    double err[2] = {0, 0}, bal[2] = {0, 0}, share[2] = {0, 0};
    int k;
    snprintf(ctl, sizeof ctl, "%s/slwave_hg_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 504, 1, 20, 1.5, 29.0e6, 0.0, 0.73395e-3, 1.0e-4, 4.0e-8, "1\n1 1 1000 0 0");
    CHECK(nm_test_make_case("slwave_hg", "box 0 0 0 5 0.02 0.02 126 2 2\nfix x=5 xyz\n", ctl, dir, sizeof dir) == 0,
          "prepro failed");
    for (k = 0; k < 2; k++) {
        nm_run_options ro;
        nm_run_report rep;
        memset(&ro, 0, sizeof ro);
        ro.dt = 4.0e-8;
        ro.integration = NM_INTEG_NSNI;
        ro.stabilize = NM_STAB_NONE;
        ro.hourglass = coef[k];
        CHECK(slwave_run(dir, k, &ro, &rep, &err[k]) == NM_OK, "c = %g: %s", coef[k], nm_errmsg());
        bal[k] = rep.max_energy_error;
        share[k] = rep.energy.internal != 0.0 ? rep.energy.hourglass / rep.energy.internal : 0.0;
    }
    fprintf(stderr, "  thin wave bar, --stabilize=none: free-end error %.3g with --hourglass 0.3 (its work %.2g of the "
            "internal), %.3g with 0.03 (%.2g); energy balance %.2g, %.2g\n", err[0], share[0], err[1], share[1], bal[0], bal[1]);
    CHECK(err[0] < 0.02, "c = 0.3: free-end error %.3g", err[0]);
    CHECK(share[0] < 0.02, "c = 0.3: the control does %.3g of the internal work", share[0]);
    CHECK(bal[0] < 1e-3, "c = 0.3: energy balance %.3g", bal[0]);
}

/* Node id's velocity (DISP columns 7-9) from a DISP file; 0 when found. */
static int disp_velocity(const char *path, int id, double v[3])
{
    FILE *f = fopen(path, "r");
    char line[1024];
    int found = 0;
    if (!f) return -1;
    while (!found && fgets(line, sizeof line, f)) {
        int k, idid;
        double x[3], dmg;
        if (sscanf(line, "%d %lf %lf %lf %lf %d %lf %lf %lf", &k, &x[0], &x[1], &x[2], &dmg, &idid, &v[0], &v[1], &v[2]) == 9 &&
            k == id)
            found = 1;
    }
    fclose(f);
    return found ? 0 : -1;
}

/* A particle that leaves its body (force_semilag.c free_point): the corner of a free 4^3
 * elastic block is thrown off at 100 m/s (three times the dilatational speed); once its
 * support covers fewer than 4 nodes it has no integration point, carries no stress and
 * flies on at a constant velocity, and the run goes on (it used to stop with a singular
 * moment matrix).  The summary counts it; momentum and energy still balance. */
NM_TEST(semilag_particle_leaving_its_body_flies_on_free)
{
    char ctl[512], dir[512], text[4096], d10[1200], d20[1200];
    nm_case cs;
    nm_run_options ro;
    nm_run_report rep;
    double v10[3] = {0, 0, 0}, v20[3] = {0, 0, 0};
    int i;
    snprintf(ctl, sizeof ctl, "%s/free_ctl.dat", nm_test_tmpdir);
    snprintf(text, sizeof text,
             "* RKPM Parameter\n1 4 1 H\n0.1 0.1 0.1\n* Logical Parameters\n1 0 0 0 1 0 0\n5\n"
             "* Output Control\n10 1 1 0 0 0 0 0\n* Node Group Definition\n2\n1 1 1 64 1\n2 1 1 1 1\n"
             "* Body Set\n1\n1 1 2.0 0.0\n* Material Set\n1\n1 1 1\n1 1.0e6 0.25 1000.0 0.0\n"
             "* Time Integration\n0.0 2.0e-2 1.0e-3\n0.5\n0 0\n0 0\n0 0 0\n"
             "* Initial Displacement\n0\n* Initial Velocity\n1\n1 2 -100 -100 -100\n* End\n");
    nm_test_write_file(ctl, text);
    CHECK(nm_test_make_case("freept", "box 0 0 0 0.3 0.3 0.3 4 4 4\n", ctl, dir, sizeof dir) == 0, "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    memset(&ro, 0, sizeof ro);
    snprintf(ro.outdir, sizeof ro.outdir, "%s/out", dir);
    ro.blowup_error = 0.5;
    CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "run: %s", nm_errmsg());
    nm_case_free(&cs);
    snprintf(d10, sizeof d10, "%s/DISP_010.OUT", ro.outdir);
    snprintf(d20, sizeof d20, "%s/DISP_020.OUT", ro.outdir);
    CHECK(disp_velocity(d10, 1, v10) == 0 && disp_velocity(d20, 1, v20) == 0, "node 1 not in %s / %s", d10, d20);
    fprintf(stderr, "  free particle: first node %d at step %d, %d free at the end, %.0f point-steps; node 1 velocity "
            "(%.6g, %.6g, %.6g) at step 10, (%.6g, %.6g, %.6g) at step 20; energy balance %.2g\n",
            rep.free_first_node + 1, rep.free_first_step, rep.free_last, rep.free_steps, v10[0], v10[1], v10[2],
            v20[0], v20[1], v20[2], rep.max_energy_error);
    CHECK(rep.steps == 20, "steps %d", rep.steps);
    CHECK(rep.free_first_node == 0 && rep.free_last == 1, "free particles: first %d, at the end %d", rep.free_first_node,
          rep.free_last);
    for (i = 0; i < 3; i++)
        CHECK(v10[i] == v20[i] && v10[i] < -50.0, "node 1 not in free flight: v %g then %g", v10[i], v20[i]);
    CHECK(rep.max_energy_error < 1e-3, "energy balance %.3g", rep.max_energy_error);
}

