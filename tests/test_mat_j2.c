/* test_mat_j2.c - single-point tests of the J2 plasticity model (src/mat_j2.c, type 3).
 *
 * A point is driven by many small strain increments and compared with closed forms
 * derived in docs/notes/j2.md: uniaxial strain (monotonic and reversed, isotropic /
 * kinematic / mixed bilinear hardening and the power law), pure shear, consistency with
 * the yield surface on non-radial paths, rotation of the back stress with ctx->Q,
 * objectivity, the Taylor-bar and CorTuf-projectile deck lines, and bad parameters. */
#include <math.h>
#include <string.h>
#include "harness.h"
#include "error.h"
#include "material.h"
#include "mem.h"

#define NH 8            /* history length the tests expect (checked) */

/* |a - b| <= tol * max(|b|, floor) */
#define CHECK_REL(a, b, tol, floor) do { double ra_ = (a), rb_ = (b); \
        double rs_ = fabs(rb_) > (floor) ? fabs(rb_) : (floor); \
        CHECK(fabs(ra_ - rb_) <= (tol) * rs_, "%s = %.17g, expected %.17g (rel tol %g)", \
              #a, ra_, rb_, (double)(tol)); } while (0)

typedef struct {
    nm_material m;
    double sig[6];
    double hist[NH];
    double eps[6];      /* accumulated strain (tensor shears) */
} point;

static const double S23 = 0.81649658092772603273;   /* sqrt(2/3) */

static int point_init(point *pt, const double p[9], char *err, int errlen)
{
    int i;
    memset(pt, 0, sizeof *pt);
    pt->m.cls = &nm_mat_j2;
    pt->m.set_id = 1;
    for (i = 0; i < 9; i++) pt->m.param[i] = p[i];
    if (nm_mat_j2.setup(&pt->m, err, errlen) != NM_OK) return NM_ERR;
    nm_mat_j2.init_history(&pt->m, pt->hist);
    return NM_OK;
}

static int point_step(point *pt, const double d[6], const double *Q)
{
    nm_matctx ctx;
    int i;
    ctx.dt = 1e-6; ctx.J = 1.0; ctx.h = 1e-3; ctx.Q = Q;
    for (i = 0; i < 6; i++) pt->eps[i] += d[i];
    return nm_mat_j2.update(&pt->m, &ctx, d, pt->sig, pt->hist);
}

/* uniaxial-strain component drive: n equal steps of d along component c */
static int drive(point *pt, int c, double d, int n)
{
    double de[6] = { 0, 0, 0, 0, 0, 0 };
    int k;
    de[c] = d;
    for (k = 0; k < n; k++)
        if (point_step(pt, de, NULL) != NM_OK) return NM_ERR;
    return NM_OK;
}

/* ---- the test's own hardening law (independent of mat_j2.c) ---- */
typedef struct { double G, Kb, Y, H, beta, ce1, c; int power; } law;

static law law_of(const double p[9])
{
    law L;
    L.G = p[0] / (2.0 * (1.0 + p[1]));
    L.Kb = p[0] / (3.0 * (1.0 - 2.0 * p[1]));
    L.beta = p[2]; L.H = p[3]; L.Y = p[4]; L.ce1 = p[5];
    L.power = p[5] != 1.0;
    L.c = (1.0 - p[2]) * p[3];
    return L;
}

/* monotonic flow stress q = K(e) + (kinematic shift): both bilinear readings give Y + H e */
static double law_flow(const law *L, double e)
{
    if (L->power) return L->Y * pow(1.0 + L->c * e, L->ce1);
    return L->Y + L->H * e;
}

/* root e >= 0 of a*... : solve A - B e = law_flow(e) by bisection (A > Y) */
static double solve_e(const law *L, double A, double B)
{
    double lo = 0.0, hi = A / B;
    int k;
    if (A - law_flow(L, 0.0) <= 0.0) return 0.0;
    for (k = 0; k < 300; k++) {
        double mid = 0.5 * (lo + hi);
        if (A - B * mid - law_flow(L, mid) > 0.0) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* closed form, monotonic uniaxial strain eps: G(2 eps - 3 e) = K(e) */
static void uniaxial_strain_exact(const law *L, double eps, double *sxx, double *syy, double *e)
{
    double ee = solve_e(L, 2.0 * L->G * eps, 3.0 * L->G);
    double q = L->G * (2.0 * eps - 3.0 * ee);
    *e = ee;
    *sxx = L->Kb * eps + 2.0 * q / 3.0;
    *syy = L->Kb * eps - q / 3.0;
}

/* closed form, pure shear with engineering strain gam: sqrt3 G gam - 3 G e = K(e) */
static void shear_exact(const law *L, double gam, double *tau, double *e)
{
    double ee = solve_e(L, sqrt(3.0) * L->G * gam, 3.0 * L->G);
    *e = ee;
    *tau = L->G * (gam - sqrt(3.0) * ee);
}

/* ---- parameter sets: E NU BETA H YIELD CE1 FTOL RHO DAMP ---- */
static const double P_ISO[9]   = { 200e9, 0.3, 1.0, 5e9, 0.3e9, 1.0, 1e-12, 7800, 0 };
static const double P_KIN[9]   = { 200e9, 0.3, 0.0, 5e9, 0.3e9, 1.0, 1e-12, 7800, 0 };
static const double P_MIX[9]   = { 200e9, 0.3, 0.5, 5e9, 0.3e9, 1.0, 1e-12, 7800, 0 };
static const double P_PERF[9]  = { 200e9, 0.3, 1.0, 0.0, 0.3e9, 1.0, 1e-12, 7800, 0 };
static const double P_TAYLOR[9] = { 78.2E9, 0.3, -124, 1.0, 0.29E9, 0.1, 0.001, 2700, 0 };
static const double P_TAYLOR_TIGHT[9] = { 78.2E9, 0.3, -124, 1.0, 0.29E9, 0.1, 1e-12, 2700, 0 };
static const double P_CONVEX[9] = { 200e9, 0.3, 0.0, 10.0, 0.3e9, 2.5, 1e-12, 7800, 0 };
static const double P_POWPERF[9] = { 200e9, 0.3, 1.0, 1.0, 0.3e9, 0.5, 1e-12, 7800, 0 };  /* c = 0 */
static const double P_CORTUF[9] = { 0.2E12, 0.26, 0.0, 0.25E10, 0.24E10, 1.0, 0.1E-5, 0.780573E4, 0.0001 };

NM_TEST(j2_class_layout) {
    point pt;
    char err[256] = "";
    int i, rc = point_init(&pt, P_ISO, err, (int)sizeof err);
    CHECK(rc == NM_OK, "setup: %s", err);
    CHECK(nm_mat_j2.type == NM_MAT_J2, "type %d", nm_mat_j2.type);
    CHECK(nm_mat_j2.nparam == 9, "nparam %d", nm_mat_j2.nparam);
    CHECK(nm_mat_j2.nhist == NH, "nhist %d", nm_mat_j2.nhist);
    CHECK(nm_mat_j2.hist_eps_p == 0, "hist_eps_p %d", nm_mat_j2.hist_eps_p);
    CHECK(nm_mat_j2.hist_damage_shear == -1 && nm_mat_j2.hist_damage_tension == -1, "damage indices");
    CHECK(nm_material_class_of(NM_MAT_J2) == &nm_mat_j2, "registry");
    for (i = 0; i < NH; i++) CHECK(pt.hist[i] == 0.0, "hist[%d] = %g", i, pt.hist[i]);
}

/* (a) monotonic uniaxial strain against the closed form */
static void check_uniaxial(const double p[9], double tol, const char *what)
{
    point pt;
    char err[256] = "";
    law L = law_of(p);
    double eps_y = L.Y / (2.0 * L.G);
    int n = 4000, k, plastic = 0;
    double d = 25.0 * eps_y / n * 1.000123;   /* yield falls inside a step */
    CHECK(point_init(&pt, p, err, (int)sizeof err) == NM_OK, "%s: %s", what, err);
    for (k = 0; k < n; k++) {
        double sxx, syy, e;
        if (drive(&pt, 0, d, 1) != NM_OK) { CHECK(0, "%s: update failed at step %d", what, k); return; }
        uniaxial_strain_exact(&L, pt.eps[0], &sxx, &syy, &e);
        if (e > 0.0) plastic++;
        if (k % 97 == 0 || k == n - 1) {
            CHECK_REL(pt.sig[0], sxx, tol, L.Y);
            CHECK_REL(pt.sig[1], syy, tol, L.Y);
            CHECK_REL(pt.sig[2], syy, tol, L.Y);
            CHECK_REL(pt.hist[0], e, tol, 1e-3 * eps_y);
            CHECK(fabs(pt.sig[3]) + fabs(pt.sig[4]) + fabs(pt.sig[5]) == 0.0, "%s: shear", what);
        }
        if (pt.eps[0] < eps_y * (1.0 - 1e-9))
            CHECK(pt.hist[0] == 0.0, "%s: plastic before yield at eps %g", what, pt.eps[0]);
    }
    CHECK(plastic > n / 2, "%s: only %d plastic steps", what, plastic);
}

NM_TEST(j2_uniaxial_strain_bilinear_isotropic) { check_uniaxial(P_ISO, 1e-9, "iso"); }
NM_TEST(j2_uniaxial_strain_bilinear_kinematic) { check_uniaxial(P_KIN, 1e-9, "kin"); }
NM_TEST(j2_uniaxial_strain_bilinear_mixed)     { check_uniaxial(P_MIX, 1e-9, "mix"); }
NM_TEST(j2_uniaxial_strain_perfect)            { check_uniaxial(P_PERF, 1e-9, "perfect"); }
NM_TEST(j2_uniaxial_strain_power_law)          { check_uniaxial(P_TAYLOR_TIGHT, 1e-8, "taylor"); }
NM_TEST(j2_uniaxial_strain_power_law_convex)   { check_uniaxial(P_CONVEX, 1e-8, "ce1=2.5"); }
NM_TEST(j2_uniaxial_strain_power_law_flat)     { check_uniaxial(P_POWPERF, 1e-9, "c=0"); }

/* the back stress of the kinematic case is what shifts the surface: q - alpha_q = Y */
NM_TEST(j2_uniaxial_strain_back_stress) {
    point pt;
    char err[256] = "";
    law L = law_of(P_KIN);
    double sxx, syy, e, aq;
    CHECK(point_init(&pt, P_KIN, err, (int)sizeof err) == NM_OK, "%s", err);
    drive(&pt, 0, 1e-5, 2000);
    uniaxial_strain_exact(&L, pt.eps[0], &sxx, &syy, &e);
    aq = 1.5 * pt.hist[1];                  /* alpha in the q measure */
    CHECK_REL(aq, L.H * e, 1e-9, L.Y);
    CHECK_REL(pt.hist[2], -0.5 * pt.hist[1], 1e-12, 1.0);
    CHECK_REL(pt.hist[1] + pt.hist[2] + pt.hist[3], 0.0, 1e-6, 1.0);
    /* isotropic: no back stress at all */
    CHECK(point_init(&pt, P_ISO, err, (int)sizeof err) == NM_OK, "%s", err);
    drive(&pt, 0, 1e-5, 2000);
    CHECK(pt.hist[1] == 0.0 && pt.hist[4] == 0.0, "iso alpha %g", pt.hist[1]);
}

/* (b) pure shear */
static void check_shear(const double p[9], double tol, const char *what)
{
    point pt;
    char err[256] = "";
    law L = law_of(p);
    double gam_y = L.Y / (sqrt(3.0) * L.G);
    int n = 3000, k;
    double d = 0.5 * 30.0 * gam_y / n * 0.99987;   /* tensor shear increment */
    CHECK(point_init(&pt, p, err, (int)sizeof err) == NM_OK, "%s: %s", what, err);
    for (k = 0; k < n; k++) {
        double tau, e, gam;
        if (drive(&pt, 3, d, 1) != NM_OK) { CHECK(0, "%s: update failed", what); return; }
        gam = 2.0 * pt.eps[3];
        shear_exact(&L, gam, &tau, &e);
        if (k % 89 == 0 || k == n - 1) {
            CHECK_REL(pt.sig[3], tau, tol, L.Y);
            CHECK_REL(pt.hist[0], e, tol, 1e-3 * gam_y);
            CHECK(fabs(pt.sig[0]) + fabs(pt.sig[1]) + fabs(pt.sig[2]) <= 1e-12 * L.Y,
                  "%s: normal stress %g %g %g", what, pt.sig[0], pt.sig[1], pt.sig[2]);
            CHECK(pt.sig[4] == 0.0 && pt.sig[5] == 0.0, "%s: other shears", what);
        }
        if (gam < gam_y * (1.0 - 1e-9)) CHECK(pt.hist[0] == 0.0, "%s: early yield", what);
    }
    /* on the plastic branch sqrt(3) tau = flow stress (isotropic: K(e)) */
    if (!L.power && L.beta == 1.0) CHECK_REL(sqrt(3.0) * pt.sig[3], L.Y + L.H * pt.hist[0], tol, L.Y);
    if (L.power) CHECK_REL(sqrt(3.0) * pt.sig[3], law_flow(&L, pt.hist[0]), tol, L.Y);
}

NM_TEST(j2_pure_shear_isotropic) { check_shear(P_ISO, 1e-9, "iso"); }
NM_TEST(j2_pure_shear_kinematic) { check_shear(P_KIN, 1e-9, "kin"); }
NM_TEST(j2_pure_shear_power_law) { check_shear(P_TAYLOR_TIGHT, 1e-8, "taylor"); }

/* (c) non-radial path with rotations: the stress stays on the surface to FTOL */
static double yield_fn(const point *pt, const law *L)
{
    double s[6], p3 = (pt->sig[0] + pt->sig[1] + pt->sig[2]) / 3.0, K, nn;
    int i;
    for (i = 0; i < 6; i++) s[i] = pt->sig[i] - pt->hist[1 + i];
    s[0] -= p3; s[1] -= p3; s[2] -= p3;
    nn = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
    K = L->power ? law_flow(L, pt->hist[0]) : L->Y + L->beta * L->H * pt->hist[0];
    return nn - S23 * K;
}

static void rot_z(double th, double Q[9])
{
    double c = cos(th), s = sin(th);
    Q[0] = c; Q[1] = -s; Q[2] = 0; Q[3] = s; Q[4] = c; Q[5] = 0; Q[6] = 0; Q[7] = 0; Q[8] = 1;
}

/* a <- Q a Q^T (test's own) */
static void rot_voigt(const double Q[9], double a[6])
{
    double A[9], T[9], R[9];
    int i, j, k;
    A[0] = a[0]; A[4] = a[1]; A[8] = a[2];
    A[1] = A[3] = a[3]; A[5] = A[7] = a[4]; A[2] = A[6] = a[5];
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) {
        T[3 * i + j] = 0; for (k = 0; k < 3; k++) T[3 * i + j] += Q[3 * i + k] * A[3 * k + j]; }
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) {
        R[3 * i + j] = 0; for (k = 0; k < 3; k++) R[3 * i + j] += T[3 * i + k] * Q[3 * j + k]; }
    a[0] = R[0]; a[1] = R[4]; a[2] = R[8]; a[3] = R[1]; a[4] = R[5]; a[5] = R[2];
}

static void check_on_surface(const double p[9], const char *what)
{
    point pt;
    char err[256] = "";
    law L = law_of(p);
    double tolf = p[6] * S23 * L.Y, eps_y = L.Y / (2.0 * L.G);
    double e_prev = 0.0;
    int k, nplastic = 0, rc;
    CHECK(point_init(&pt, p, err, (int)sizeof err) == NM_OK, "%s: %s", what, err);
    for (k = 0; k < 3000; k++) {
        double t = 0.01 * k, d[6], Q[9], f;
        d[0] = eps_y * 0.05 * cos(t);
        d[1] = eps_y * 0.03 * sin(1.3 * t);
        d[2] = -eps_y * 0.02 * cos(0.7 * t);
        d[3] = eps_y * 0.04 * sin(t);
        d[4] = eps_y * 0.02 * cos(2.1 * t);
        d[5] = eps_y * 0.01;
        rot_z(0.002 * sin(0.5 * t), Q);
        rot_voigt(Q, pt.sig);               /* what the caller does */
        rc = point_step(&pt, d, Q);
        CHECK(rc == NM_OK, "%s: step %d failed", what, k);
        if (rc != NM_OK) return;
        f = yield_fn(&pt, &L);
        if (pt.hist[7] > 0.0) {
            nplastic++;
            CHECK(fabs(f) <= tolf + 1e-12 * L.Y, "%s: step %d plastic, f = %g > tol %g", what, k, f, tolf);
        } else {
            CHECK(f <= tolf + 1e-12 * L.Y, "%s: step %d elastic, f = %g", what, k, f);
        }
        CHECK(pt.hist[0] >= e_prev, "%s: e decreased", what);
        CHECK(fabs(pt.hist[1] + pt.hist[2] + pt.hist[3]) <= 1e-9 * L.Y, "%s: alpha not deviatoric", what);
        e_prev = pt.hist[0];
    }
    CHECK(nplastic > 300, "%s: only %d plastic steps", what, nplastic);
}

NM_TEST(j2_stays_on_yield_surface_power_law) { check_on_surface(P_TAYLOR, "taylor ftol 1e-3"); }
NM_TEST(j2_stays_on_yield_surface_mixed)     { check_on_surface(P_MIX, "mixed"); }
NM_TEST(j2_stays_on_yield_surface_kinematic) { check_on_surface(P_CORTUF, "cortuf"); }

/* pressure is elastic: p = K tr(eps) on any path without rotation */
NM_TEST(j2_pressure_elastic) {
    point pt;
    char err[256] = "";
    law L = law_of(P_TAYLOR_TIGHT);
    double d[6] = { 3e-4, -1e-4, 0.5e-4, 2e-4, 0, -1e-4 };
    int k;
    CHECK(point_init(&pt, P_TAYLOR_TIGHT, err, (int)sizeof err) == NM_OK, "%s", err);
    for (k = 0; k < 200; k++) point_step(&pt, d, NULL);
    CHECK(pt.hist[0] > 0.01, "e = %g", pt.hist[0]);
    CHECK_REL((pt.sig[0] + pt.sig[1] + pt.sig[2]) / 3.0, L.Kb * (pt.eps[0] + pt.eps[1] + pt.eps[2]), 1e-10, L.Y);
}

/* (d) reverse loading in uniaxial strain: re-yield point and reverse branch */
static void check_reverse(const double p[9], const char *what)
{
    point pt;
    char err[256] = "";
    law L = law_of(p);
    double eps_y = L.Y / (2.0 * L.G), e1, q1, qr, eps1, epsr, d;
    double b = L.beta;
    int n = 2000, k, found = 0;
    CHECK(point_init(&pt, p, err, (int)sizeof err) == NM_OK, "%s: %s", what, err);
    drive(&pt, 0, 10.0 * eps_y / n, n);
    eps1 = pt.eps[0];
    e1 = pt.hist[0];
    q1 = pt.sig[0] - pt.sig[1];
    CHECK_REL(q1, L.Y + L.H * e1, 1e-9, L.Y);
    /* re-yield: q_r = alpha_q1 - (Y + beta H e1) */
    qr = (1.0 - b) * L.H * e1 - (L.Y + b * L.H * e1);
    epsr = eps1 - (q1 - qr) / (2.0 * L.G);
    d = -30.0 * eps_y / (3 * n) * 1.0007;
    for (k = 0; k < 3 * n; k++) {
        double start = pt.eps[0], e_before = pt.hist[0];
        drive(&pt, 0, d, 1);
        if (!found && pt.hist[0] > e_before) {
            found = 1;
            CHECK(pt.eps[0] <= epsr * (1 + 1e-12) + 1e-15 && start >= epsr * (1 - 1e-12) - 1e-15,
                  "%s: re-yield in step [%.10g, %.10g], expected at %.10g", what, start, pt.eps[0], epsr);
        }
        if (pt.eps[0] > epsr + 1e-9 * eps_y)
            CHECK(pt.hist[0] == e1, "%s: flow before re-yield at eps %g", what, pt.eps[0]);
        if (pt.eps[0] < epsr && k % 53 == 0) {
            double de = ((1.0 - 2.0 * b) * L.H * e1 - L.Y - L.G * (2.0 * pt.eps[0] - 3.0 * e1)) / (3.0 * L.G + L.H);
            double q = L.G * (2.0 * pt.eps[0] - 3.0 * (e1 - de));
            double pm = L.Kb * pt.eps[0];
            CHECK_REL(pt.hist[0], e1 + de, 1e-9, eps_y);
            CHECK_REL(pt.sig[0], pm + 2.0 * q / 3.0, 1e-9, L.Y);
            CHECK_REL(pt.sig[1], pm - q / 3.0, 1e-9, L.Y);
        }
    }
    CHECK(found, "%s: never re-yielded", what);
}

/* Load in uniaxial strain to 1.5 % (15000 x 1e-6), then unload in steps of 1e-7 until
 * the point yields again: *q1 the stress difference at the top, *qmin the last elastic
 * one before re-yield; returns 0 if it never re-yields within 400000 steps. */
static int reverse_to_reyield(const double *P, double *q1, double *qmin)
{
    point pt;
    char err[256] = "";
    int k;
    *qmin = 1e300;
    point_init(&pt, P, err, (int)sizeof err);
    drive(&pt, 0, 1e-6, 15000);
    *q1 = pt.sig[0] - pt.sig[1];
    for (k = 0; k < 400000; k++) {
        double e0 = pt.hist[0];
        drive(&pt, 0, -1e-7, 1);
        if (pt.hist[0] > e0) return 1;
        *qmin = pt.sig[0] - pt.sig[1];
    }
    return 0;
}

NM_TEST(j2_reverse_isotropic_reyields_at_minus_flow) {
    law L = law_of(P_ISO);
    double q1, qmin;
    check_reverse(P_ISO, "iso");
    /* direct statement: the elastic unloading range is 2 q1 */
    CHECK(reverse_to_reyield(P_ISO, &q1, &qmin), "never re-yielded");
    CHECK(fabs(qmin - (-q1)) <= 2.0 * L.G * 1e-7 + 1e-6 * L.Y, "iso re-yield q %g, expected %g", qmin, -q1);
}

NM_TEST(j2_reverse_kinematic_bauschinger) {
    law L = law_of(P_KIN);
    double q1, qmin;
    check_reverse(P_KIN, "kin");
    CHECK(reverse_to_reyield(P_KIN, &q1, &qmin), "never re-yielded");
    CHECK(fabs(qmin - (q1 - 2.0 * L.Y)) <= 2.0 * L.G * 1e-7 + 1e-6 * L.Y,
          "kin re-yield q %g, expected q1 - 2Y = %g", qmin, q1 - 2.0 * L.Y);
    /* Bauschinger: reverse yield below the virgin yield stress in magnitude */
    CHECK(q1 > 1.1 * L.Y && qmin > -L.Y + 0.05 * (q1 - L.Y), "no Bauschinger effect: q1 %g, re-yield q %g", q1, qmin);
}

NM_TEST(j2_reverse_mixed) { check_reverse(P_MIX, "mix"); }
NM_TEST(j2_reverse_perfect_plastic) { check_reverse(P_PERF, "perfect"); }

/* power law reversal: isotropic, re-yield at -K(e1) */
NM_TEST(j2_reverse_power_law) {
    point pt;
    char err[256] = "";
    law L = law_of(P_TAYLOR_TIGHT);
    double q1, qr, eps1, epsr, eps_y = L.Y / (2.0 * L.G);
    int k, found = 0;
    CHECK(point_init(&pt, P_TAYLOR_TIGHT, err, (int)sizeof err) == NM_OK, "%s", err);
    drive(&pt, 0, 20.0 * eps_y / 1000, 1000);
    q1 = pt.sig[0] - pt.sig[1];
    CHECK_REL(q1, law_flow(&L, pt.hist[0]), 1e-9, L.Y);
    eps1 = pt.eps[0];
    qr = -q1;
    epsr = eps1 - (q1 - qr) / (2.0 * L.G);
    for (k = 0; k < 4000 && !found; k++) {
        double start = pt.eps[0], e0 = pt.hist[0];
        drive(&pt, 0, -eps_y / 500, 1);
        if (pt.hist[0] > e0) {
            found = 1;
            CHECK(pt.eps[0] <= epsr && start >= epsr, "re-yield in [%g, %g], expected %g", start, pt.eps[0], epsr);
        }
    }
    CHECK(found, "never re-yielded");
}

/* (e) the Taylor-bar deck: K(e) = 0.29e9 (1 + 125 e)^0.1 */
static void check_taylor_point(const double p[9], double e_t, double K_t, double tol_e, double tol_q)
{
    point pt;
    char err[256] = "";
    law L = law_of(p);
    double eps = (K_t / L.G + 3.0 * e_t) / 2.0;   /* uniaxial strain reaching e_t */
    int n = 20000;
    CHECK(point_init(&pt, p, err, (int)sizeof err) == NM_OK, "%s", err);
    CHECK(drive(&pt, 0, eps / n, n) == NM_OK, "drive");
    CHECK(fabs(pt.hist[0] - e_t) <= tol_e, "e = %.12g, expected %.12g", pt.hist[0], e_t);
    CHECK(fabs((pt.sig[0] - pt.sig[1]) - K_t) <= tol_q, "q = %.12g, expected K = %.12g", pt.sig[0] - pt.sig[1], K_t);
}

NM_TEST(j2_taylor_deck_power_law) {
    static const double e_t[3] = { 0.01, 0.1, 1.0 };
    /* 0.29e9 * (1 + 125 e)^0.1, computed independently */
    static const double K_t[3] = { 314496813.6473326, 376210900.4242674, 470365058.617514 };
    law L = law_of(P_TAYLOR);
    point pt;
    char err[256] = "";
    int i;
    for (i = 0; i < 3; i++) {
        /* the deck's FTOL = 1e-3: flow stress to 1e-3 YIELD, e to that over 3G */
        check_taylor_point(P_TAYLOR, e_t[i], K_t[i], 1.2e-3 * L.Y / (3.0 * L.G), 1.2e-3 * L.Y);
        check_taylor_point(P_TAYLOR_TIGHT, e_t[i], K_t[i], 1e-9 * e_t[i], 1e-9 * K_t[i]);
    }
    CHECK(point_init(&pt, P_TAYLOR, err, (int)sizeof err) == NM_OK, "%s", err);
    CHECK_REL(nm_mat_j2.wave_speed(&pt.m, pt.hist), 6244.0855206029955, 1e-12, 1.0);
    CHECK_REL(pt.m.G, 78.2e9 / 2.6, 1e-14, 1.0);
}

/* (f) the CorTuf projectile deck: bilinear kinematic, H = 2.5 GPa, Y = 2.4 GPa */
NM_TEST(j2_cortuf_projectile_deck) {
    point pt;
    char err[256] = "";
    law L = law_of(P_CORTUF);
    double q1, qmin = 1e300;
    int k;
    CHECK(point_init(&pt, P_CORTUF, err, (int)sizeof err) == NM_OK, "%s", err);
    CHECK_REL(pt.m.rho, 7805.73, 1e-14, 1.0);
    CHECK_REL(pt.m.damp, 1e-4, 1e-14, 1e-4);
    drive(&pt, 0, 1e-5, 3000);           /* eps = 0.03 */
    q1 = pt.sig[0] - pt.sig[1];
    CHECK_REL(q1, 2.4e9 + 2.5e9 * pt.hist[0], 1e-5, 1e9);
    CHECK_REL(1.5 * pt.hist[1], 2.5e9 * pt.hist[0], 1e-5, 1e9);   /* all hardening kinematic */
    for (k = 0; k < 400000; k++) {
        double e0 = pt.hist[0];
        drive(&pt, 0, -1e-7, 1);
        if (pt.hist[0] > e0) break;
        qmin = pt.sig[0] - pt.sig[1];
    }
    CHECK(k < 400000, "never re-yielded");
    CHECK(fabs(qmin - (q1 - 4.8e9)) <= 2.0 * L.G * 1e-7 + 1e-5 * L.Y,
          "re-yield q %g, expected q1 - 2*2.4e9 = %g", qmin, q1 - 4.8e9);
    check_uniaxial(P_CORTUF, 1e-5, "cortuf");
    check_shear(P_CORTUF, 1e-5, "cortuf");
}

/* rotation of the back stress with ctx->Q */
NM_TEST(j2_back_stress_rotates_with_Q) {
    point pt, ref;
    char err[256] = "";
    double Q[9], d0[6] = { 0, 0, 0, 0, 0, 0 }, alpha[6];
    double c = cos(0.3), s = sin(0.3), ca = cos(0.5), sa = sin(0.5), Rz[9], Rx[9];
    int i, j, k;
    CHECK(point_init(&pt, P_KIN, err, (int)sizeof err) == NM_OK, "%s", err);
    {
        double d[6] = { 2e-5, -0.5e-5, 0, 1.5e-5, 0.7e-5, 0 };
        for (k = 0; k < 400; k++) point_step(&pt, d, NULL);
    }
    CHECK(pt.hist[0] > 0.0 && pt.hist[7] > 0.0, "not plastic");
    /* general rotation Q = Rz Rx */
    Rz[0] = c; Rz[1] = -s; Rz[2] = 0; Rz[3] = s; Rz[4] = c; Rz[5] = 0; Rz[6] = 0; Rz[7] = 0; Rz[8] = 1;
    Rx[0] = 1; Rx[1] = 0; Rx[2] = 0; Rx[3] = 0; Rx[4] = ca; Rx[5] = -sa; Rx[6] = 0; Rx[7] = sa; Rx[8] = ca;
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) {
        Q[3 * i + j] = 0; for (k = 0; k < 3; k++) Q[3 * i + j] += Rz[3 * i + k] * Rx[3 * k + j]; }
    ref = pt;
    for (i = 0; i < 6; i++) alpha[i] = pt.hist[1 + i];
    rot_voigt(Q, alpha);
    rot_voigt(Q, pt.sig);
    CHECK(point_step(&pt, d0, Q) == NM_OK, "step");
    for (i = 0; i < 6; i++) CHECK_REL(pt.hist[1 + i], alpha[i], 1e-12, 1e6);
    CHECK(pt.hist[0] == ref.hist[0], "rigid rotation caused plastic flow: e %g -> %g", ref.hist[0], pt.hist[0]);
    /* control: without Q the back stress would lag behind and flow would (wrongly) occur */
    pt = ref;
    rot_voigt(Q, pt.sig);
    point_step(&pt, d0, NULL);
    CHECK(pt.hist[0] > ref.hist[0], "control case did not flow (test cannot detect a missing rotation)");
}

/* objectivity: the same path in a rotated frame gives rotated results */
NM_TEST(j2_isotropy_rotated_frame) {
    point a, b;
    char err[256] = "";
    double Q[9], d[6], db[6], sa[6], al[6];
    int k, i;
    rot_z(0.7, Q);
    CHECK(point_init(&a, P_MIX, err, (int)sizeof err) == NM_OK, "%s", err);
    CHECK(point_init(&b, P_MIX, err, (int)sizeof err) == NM_OK, "%s", err);
    for (k = 0; k < 600; k++) {
        d[0] = 1e-5 * cos(0.01 * k); d[1] = 2e-6; d[2] = -1e-6; d[3] = 1e-5 * sin(0.013 * k); d[4] = 3e-6; d[5] = -2e-6;
        for (i = 0; i < 6; i++) db[i] = d[i];
        rot_voigt(Q, db);
        point_step(&a, d, NULL);
        point_step(&b, db, NULL);
    }
    for (i = 0; i < 6; i++) { sa[i] = a.sig[i]; al[i] = a.hist[1 + i]; }
    rot_voigt(Q, sa);
    rot_voigt(Q, al);
    CHECK(a.hist[0] > 0.0, "not plastic");
    CHECK_REL(b.hist[0], a.hist[0], 1e-10, 1e-12);
    for (i = 0; i < 6; i++) {
        CHECK_REL(b.sig[i], sa[i], 1e-10, 1e8);
        CHECK_REL(b.hist[1 + i], al[i], 1e-10, 1e8);
    }
}

/* (g) bad parameters name the parameter */
static void check_bad(const double p[9], const char *word)
{
    point pt;
    char err[256] = "";
    int rc = point_init(&pt, p, err, (int)sizeof err);
    CHECK(rc == NM_ERR, "accepted parameters expected to fail on %s", word);
    CHECK(strstr(err, word) != NULL, "message '%s' does not name %s", err, word);
}

NM_TEST(j2_bad_parameters) {
    double p[9];
    memcpy(p, P_ISO, sizeof p); p[0] = 0.0;   check_bad(p, "E ");
    memcpy(p, P_ISO, sizeof p); p[0] = -1e9;  check_bad(p, "E ");
    memcpy(p, P_ISO, sizeof p); p[1] = 0.5;   check_bad(p, "NU");
    memcpy(p, P_ISO, sizeof p); p[4] = 0.0;   check_bad(p, "YIELD");
    memcpy(p, P_ISO, sizeof p); p[4] = -3e8;  check_bad(p, "YIELD");
    memcpy(p, P_ISO, sizeof p); p[2] = 2.0;   check_bad(p, "BETA");
    memcpy(p, P_ISO, sizeof p); p[2] = -0.1;  check_bad(p, "BETA");
    memcpy(p, P_ISO, sizeof p); p[3] = -1e9;  check_bad(p, "H ");
    memcpy(p, P_ISO, sizeof p); p[6] = -1e-3; check_bad(p, "FTOL");
    memcpy(p, P_ISO, sizeof p); p[7] = 0.0;   check_bad(p, "RHO");
    memcpy(p, P_ISO, sizeof p); p[8] = -1.0;  check_bad(p, "DAMP");
    memcpy(p, P_TAYLOR, sizeof p); p[5] = 0.0;  check_bad(p, "CE1");
    memcpy(p, P_TAYLOR, sizeof p); p[5] = -0.1; check_bad(p, "CE1");
    memcpy(p, P_TAYLOR, sizeof p); p[2] = 2.0;  check_bad(p, "BETA");   /* (1-BETA)H < 0 */
    memcpy(p, P_TAYLOR, sizeof p); p[4] = NAN;  check_bad(p, "YIELD");
}

/* through the registry: the message names the set, the model and the parameter */
NM_TEST(j2_bad_parameters_through_registry) {
    static nm_matset ms;
    nm_control c;
    nm_material *mats = NULL;
    int i, rc;
    memset(&c, 0, sizeof c);
    memset(&ms, 0, sizeof ms);
    strcpy(c.path, "NMAP_Input.dat");
    ms.id = 7; ms.type = NM_MAT_J2; ms.group = 1; ms.nparam = 9; ms.line = 40; ms.param_line = 41;
    for (i = 0; i < 9; i++) ms.param[i] = P_TAYLOR[i];
    ms.param[4] = 0.0;
    c.nmat = 1; c.mat = &ms;
    nm_clear_error();
    rc = nm_materials_setup(&c, &mats);
    CHECK(rc == NM_ERR && mats == NULL, "accepted YIELD = 0");
    CHECK(strstr(nm_errmsg(), "YIELD") && strstr(nm_errmsg(), "set 7") && strstr(nm_errmsg(), ":41:"),
          "message: %s", nm_errmsg());
    nm_clear_error();
    ms.param[4] = 0.29e9;
    rc = nm_materials_setup(&c, &mats);
    CHECK(rc == NM_OK && mats && mats[0].cls == &nm_mat_j2, "good deck refused: %s", nm_errmsg());
    nm_free(mats);
}

/* a non-finite strain increment is refused, not propagated */
NM_TEST(j2_nonfinite_increment_fails) {
    point pt;
    char err[256] = "";
    double d[6] = { 0, 0, 0, 0, 0, 0 };
    d[3] = NAN;
    CHECK(point_init(&pt, P_TAYLOR, err, (int)sizeof err) == NM_OK, "%s", err);
    CHECK(point_step(&pt, d, NULL) == NM_ERR, "NaN increment accepted");
}

/* the return is exact on radial paths whatever the step size: one huge step */
NM_TEST(j2_single_large_step_exact) {
    static const double *sets[4] = { P_TAYLOR_TIGHT, P_CONVEX, P_MIX, P_POWPERF };
    static const double amount[4] = { 2.0, 0.05, 0.5, 0.5 };
    int s;
    for (s = 0; s < 4; s++) {
        point pt;
        char err[256] = "";
        law L = law_of(sets[s]);
        double sxx, syy, e;
        CHECK(point_init(&pt, sets[s], err, (int)sizeof err) == NM_OK, "%s", err);
        CHECK(drive(&pt, 0, amount[s], 1) == NM_OK, "set %d: update failed", s);
        uniaxial_strain_exact(&L, pt.eps[0], &sxx, &syy, &e);
        CHECK_REL(pt.sig[0], sxx, 1e-9, L.Y);
        CHECK_REL(pt.sig[1], syy, 1e-9, L.Y);
        CHECK_REL(pt.hist[0], e, 1e-9, 1e-6);
    }
}
