/* j2.c - J2 rate-independent plasticity, material type 3 (manual Table 3:
 * E, NU, BETA, H, YIELD, CE1, FTOL, RHO, DAMP = param[0..8]).
 *
 * Decoding of BETA/H/CE1 (docs/physics.md 4.2, decided; see docs/notes/j2.md):
 *   CE1 == 1  bilinear, combined linear hardening with mixing BETA in [0, 1]:
 *             K(e) = YIELD + BETA*H*e (isotropic), kinematic slope H_kin = (1-BETA)*H.
 *   CE1 != 1  power law K(e) = YIELD*(1 + (1-BETA)*H*e)^CE1, no kinematic hardening
 *             (manual eqs. 38-39: the Taylor deck gives (1 + 125 e)^0.1).
 * FTOL: relative yield-function tolerance, f <= FTOL*sqrt(2/3)*YIELD is elastic, and the
 * same bound stops the return-map iteration.
 *
 * Update (physics.md 4.3, Simo-Hughes radial return; Hughes-Winget frame, 5.5): the caller
 * hands the rotated sigma_n; the back stress is rotated here with ctx->Q.  Elastic
 * predictor, xi = dev(sig_tr) - alpha, f = ||xi|| - sqrt(2/3) K(e_n); if plastic, solve
 *   g(dg) = ||xi_tr|| - (2G + 2/3 H_kin) dg - sqrt(2/3) K(e_n + sqrt(2/3) dg) = 0
 * (closed form for the bilinear law, safeguarded Newton inside the bracket
 * [0, f/(2G + 2/3 H_kin)] for the power law), then s -= 2G dg n, alpha += 2/3 H_kin dg n,
 * e += sqrt(2/3) dg.  The pressure is elastic.
 *
 * History per point: [0] effective plastic strain e, [1..6] back stress alpha (Voigt,
 * deviatoric), [7] plastic multiplier dg of the last step (0 when elastic).
 * On NM_ERR (non-finite input, no convergence) sig and hist are left partly updated;
 * the caller stops the run.
 * Calls: nm_elastic_constants (elastic.c), libm.  No allocation. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "material.h"

/* indices into the history */
enum { J2_EPS = 0, J2_ALPHA = 1, J2_DG = 7, J2_NHIST = 8 };

#define J2_MAXIT 200

static const double SQRT23 = 0.81649658092772603273;  /* sqrt(2/3) */

/* K(e): flow stress (radius of the yield surface in von Mises measure). */
static double flow_stress(const nm_material *m, double e)
{
    if (m->k.j2.power) {
        double b = 1.0 + m->k.j2.c * e;
        /* pow(1, n) is exactly 1 (C99 F.9.4.4): a point that never yielded needs no pow() */
        return b == 1.0 ? m->k.j2.yield : m->k.j2.yield * pow(b, m->k.j2.ce1);
    }
    return m->k.j2.yield + m->k.j2.hiso * e;
}

/* K(e) and dK/de of the power law with one pow(): dK/de = CE1 c K / (1 + c e), finite
 * for e >= 0 since 1 + c e >= 1 (no singularity at e = 0 even for CE1 < 1). */
static double power_flow_and_slope(const nm_material *m, double e, double *dK)
{
    double c = m->k.j2.c, n = m->k.j2.ce1, b = 1.0 + c * e;
    double K = m->k.j2.yield * pow(b, n);
    *dK = n * c * K / b;
    return K;
}

static int j2_setup(nm_material *m, char *err, int errlen)
{
    const double *p = m->param;
    double beta = p[2], H = p[3], Y = p[4], ce1 = p[5], ftol = p[6];
    if (nm_elastic_constants(m, p[0], p[1], p[7], p[8], err, errlen) != NM_OK)
        return NM_ERR;
    if (!(Y > 0.0) || !isfinite(Y)) {
        snprintf(err, (size_t)errlen, "yield strength YIELD must be > 0, found %g", Y);
        return NM_ERR;
    }
    if (!(ftol >= 0.0 && ftol < 1.0)) {
        snprintf(err, (size_t)errlen, "yield-function tolerance FTOL must lie in [0, 1), found %g", ftol);
        return NM_ERR;
    }
    if (!isfinite(H)) {
        snprintf(err, (size_t)errlen, "hardening parameter H must be finite, found %g", H);
        return NM_ERR;
    }
    if (!isfinite(beta)) {
        snprintf(err, (size_t)errlen, "hardening parameter BETA must be finite, found %g", beta);
        return NM_ERR;
    }
    memset(&m->k, 0, sizeof m->k);
    m->k.j2.beta = beta;
    m->k.j2.H = H;
    m->k.j2.yield = Y;
    m->k.j2.ce1 = ce1;
    m->k.j2.ftol = ftol;
    m->k.j2.tolf = ftol * SQRT23 * Y;
    if (ce1 == 1.0) {
        /* bilinear, combined linear hardening */
        if (!(beta >= 0.0 && beta <= 1.0)) {
            snprintf(err, (size_t)errlen,
                     "hardening mixing parameter BETA must lie in [0, 1] for the bilinear law (CE1 = 1): "
                     "1 isotropic, 0 kinematic; found %g", beta);
            return NM_ERR;
        }
        if (!(H >= 0.0)) {
            snprintf(err, (size_t)errlen,
                     "hardening modulus H must be >= 0 for the bilinear law (CE1 = 1), found %g", H);
            return NM_ERR;
        }
        m->k.j2.power = 0;
        m->k.j2.hiso = beta * H;
        m->k.j2.hkin = (1.0 - beta) * H;
    } else {
        double c = (1.0 - beta) * H;
        if (!(ce1 > 0.0) || !isfinite(ce1)) {
            snprintf(err, (size_t)errlen,
                     "power-law exponent CE1 must be > 0 (CE1 = 1 selects the bilinear law), found %g", ce1);
            return NM_ERR;
        }
        if (!(c >= 0.0) || !isfinite(c)) {
            snprintf(err, (size_t)errlen,
                     "power law K = YIELD*(1 + (1-BETA)*H*e)^CE1 needs (1-BETA)*H >= 0, found BETA = %g, H = %g",
                     beta, H);
            return NM_ERR;
        }
        m->k.j2.power = 1;
        m->k.j2.c = c;
        m->k.j2.hiso = 0.0;
        m->k.j2.hkin = 0.0;
    }
    return NM_OK;
}

static void j2_init_history(const nm_material *m, double *hist)
{
    int i;
    (void)m;
    for (i = 0; i < J2_NHIST; i++) hist[i] = 0.0;
}

/* a <- Q a Q^T, symmetric a in Voigt order xx yy zz xy yz xz, Q row-major 3x3. */
static void rotate_sym(const double *Q, double a[6])
{
    double A[3][3], QA[3][3], R[3][3];
    int i, j, k;
    A[0][0] = a[0]; A[1][1] = a[1]; A[2][2] = a[2];
    A[0][1] = A[1][0] = a[3];
    A[1][2] = A[2][1] = a[4];
    A[0][2] = A[2][0] = a[5];
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0.0;
            for (k = 0; k < 3; k++) s += Q[3 * i + k] * A[k][j];
            QA[i][j] = s;
        }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0.0;
            for (k = 0; k < 3; k++) s += QA[i][k] * Q[3 * j + k];
            R[i][j] = s;
        }
    a[0] = R[0][0]; a[1] = R[1][1]; a[2] = R[2][2];
    a[3] = 0.5 * (R[0][1] + R[1][0]);
    a[4] = 0.5 * (R[1][2] + R[2][1]);
    a[5] = 0.5 * (R[0][2] + R[2][0]);
}

/* The back stress rotated with the step, alpha <- Q alpha Q^T.  A zero back stress (every
 * point of a law without kinematic hardening) rotates to +0 exactly (each entry a sum
 * that starts at +0.0 and adds signed zeros), so it is set to +0 without the products. */
static void rotate_back_stress(const double *Q, double alpha[6])
{
    int i, zero = 1;
    for (i = 0; i < 6; i++) zero &= alpha[i] == 0.0;
    if (!zero) {
        rotate_sym(Q, alpha);
        return;
    }
    for (i = 0; i < 6; i++) alpha[i] = 0.0;
}

/* ||a|| of a symmetric Voigt tensor (shear terms counted twice). */
static double norm_sym(const double a[6])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
                + 2.0 * (a[3] * a[3] + a[4] * a[4] + a[5] * a[5]));
}

/* Plastic multiplier of the power law: root of g on [0, hi], g(0) = f_tr > tol,
 * g(hi) <= 0, g decreasing.  Newton kept inside the bracket, bisection otherwise.
 * K_n = K(e_n) is known from the yield check, so the start at 0 costs no pow(). */
static int power_law_multiplier(const nm_material *m, double q_tr, double f_tr, double e_n,
                                double K_n, double hi, double *dg_out)
{
    double two_g = 2.0 * m->G, tol = m->k.j2.tolf;
    double c = m->k.j2.c, n = m->k.j2.ce1;
    double lo = 0.0, x, g, dK;
    int it;
    /* g is convex for CE1 < 1 (start left: Newton then rises monotonically to the root)
     * and concave for CE1 > 1 (start right). */
    if (n < 1.0) {
        x = 0.0;
        g = f_tr;
        dK = n * c * K_n / (1.0 + c * e_n);
    } else {
        x = hi;
        g = q_tr - two_g * x - SQRT23 * power_flow_and_slope(m, e_n + SQRT23 * x, &dK);
    }
    for (it = 0; it < J2_MAXIT; it++) {
        double xn;
        if (!isfinite(g)) return NM_ERR;
        if (fabs(g) <= tol) { *dg_out = x; return NM_OK; }
        if (g > 0.0) lo = x; else hi = x;
        xn = x + g / (two_g + (2.0 / 3.0) * dK);
        if (!(xn >= lo && xn <= hi)) xn = 0.5 * (lo + hi);
        if (fabs(xn - x) <= 4.0 * DBL_EPSILON * fabs(xn)) { *dg_out = xn; return NM_OK; }
        x = xn;
        g = q_tr - two_g * x - SQRT23 * power_flow_and_slope(m, e_n + SQRT23 * x, &dK);
    }
    return NM_ERR;
}

static int j2_update(const nm_material *m, const nm_matctx *ctx, const double deps[6],
                     double sig[6], double *hist)
{
    double *alpha = hist + J2_ALPHA;
    double tr = deps[0] + deps[1] + deps[2];
    double lam_tr = m->lambda * tr, two_g = 2.0 * m->G;
    double hkin = m->k.j2.hkin;
    double p3, xi[6], q_tr, f_tr, K_n, dg, e_n = hist[J2_EPS];
    int i;

    if (ctx && ctx->Q) rotate_back_stress(ctx->Q, alpha);

    /* elastic predictor */
    sig[0] += lam_tr + two_g * deps[0];
    sig[1] += lam_tr + two_g * deps[1];
    sig[2] += lam_tr + two_g * deps[2];
    sig[3] += two_g * deps[3];
    sig[4] += two_g * deps[4];
    sig[5] += two_g * deps[5];

    p3 = (sig[0] + sig[1] + sig[2]) / 3.0;
    for (i = 0; i < 6; i++) xi[i] = sig[i] - alpha[i];
    xi[0] -= p3; xi[1] -= p3; xi[2] -= p3;
    q_tr = norm_sym(xi);
    if (!isfinite(q_tr)) return NM_ERR;
    K_n = flow_stress(m, e_n);
    f_tr = q_tr - SQRT23 * K_n;
    hist[J2_DG] = 0.0;
    if (f_tr <= m->k.j2.tolf) return NM_OK;

    /* radial return */
    {
        double hi = f_tr / (two_g + (2.0 / 3.0) * hkin);
        double scale_s, scale_a;
        if (m->k.j2.power) {
            if (power_law_multiplier(m, q_tr, f_tr, e_n, K_n, hi, &dg) != NM_OK) return NM_ERR;
        } else {
            dg = f_tr / (two_g + (2.0 / 3.0) * m->k.j2.H);  /* g linear: exact */
        }
        scale_s = two_g * dg / q_tr;              /* 2G dg n = scale_s * xi */
        scale_a = (2.0 / 3.0) * hkin * dg / q_tr;
        for (i = 0; i < 6; i++) {
            sig[i] -= scale_s * xi[i];
            alpha[i] += scale_a * xi[i];
        }
        hist[J2_EPS] = e_n + SQRT23 * dg;
        hist[J2_DG] = dg;
    }
    return NM_OK;
}

static double j2_wave_speed(const nm_material *m, const double *hist)
{
    (void)hist;
    return m->c_dil;
}

static const nm_param_info j2_params[9] = {
    { "E", "Young's modulus", NM_PU_STRESS },
    { "NU", "Poisson's ratio", NM_PU_DIMLESS },
    { "BETA", "Yield surface hardening parameter", NM_PU_DIMLESS },
    { "H", "Yield surface hardening parameter", NM_PU_STRESS },
    { "YIELD", "Yield strength", NM_PU_STRESS },
    { "CE1", "Yield surface hardening parameter (1: bilinear, else power law)", NM_PU_DIMLESS },
    { "FTOL", "Tolerance for checking yield function", NM_PU_DIMLESS },
    { "RHO", "Density", NM_PU_DENSITY },
    { "DAMP", "Mass proportional damping", NM_PU_RATE } };

const nm_material_class nm_mat_j2 = {
    "J2 plasticity", NM_MAT_J2, "J2 plasticity, isotropic or kinematic hardening (Table 3)",
    9, j2_params, J2_NHIST, J2_EPS, -1, -1, 0, NULL,
    j2_setup, NULL, j2_init_history, j2_update, j2_wave_speed, NULL
};
