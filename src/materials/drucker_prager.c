/* drucker_prager.c - Drucker-Prager geomaterial with damage, material type 2 (manual
 * Table 2: E, NU, B, XH, XK, A, BB, RHO, DAMP = param[0..8]; NMAP's Sub_pmod01.f).
 *
 * The manual gives only the parameter names; the equations are docs/physics.md section 3
 * (DP: textbook; the parameter mapping and the damage function: reconstructions, see
 * docs/notes/materials.md).  Stress positive in tension, I1 = tr sigma, J2 = 1/2 s:s.
 *
 *   yield (physics.md 3.2)    f = B I1 + sqrt(J2) - k,   k = (1 - Dc) (XK + XH lambda)
 *   associated flow           d eps_p = d lambda (B I + s / (2 sqrt(J2)))
 *   cone return               d lambda = f_tr / (G + 9 K B^2 + (1 - Dc) XH)
 *                             s = s_tr (1 - G d lambda / sqrt(J2_tr)),  I1 = I1_tr - 9 K B d lambda
 *   apex return (when sqrt(J2_tr) < G d lambda): s = 0,
 *                             d lambda = (B I1_tr - k_n) / (9 K B^2 + (1 - Dc) XH),
 *                             I1 = I1_tr - 9 K B d lambda   (= k / B, the apex)
 *   equivalent plastic strain eps_p = sum sqrt(2/3 d eps_p : d eps_p)
 *                             (cone: d lambda sqrt(2 B^2 + 1/3))
 *   damage (physics.md 3.3, option dp_damage_law):
 *       threshold-exponential (default)  D = 1 - exp(-BB <eps_p - A>)
 *       weibull                          D = 1 - exp(-(eps_p / A)^BB)
 *       saturating                       D = A (1 - exp(-BB eps_p))
 *   damage applied (option dp_damage_apply):
 *       cohesion (default)   Dc = D_n: the cone shrinks to the cohesionless frictional cone
 *       effective-stress     Dc = 0; sigma = (1 - D) sigma_eff, sigma_eff kept in the history
 *                            and rotated with ctx->Q (Hughes-Winget)
 * Damage lags the return by one step (explicit practice).  D is monotone (eps_p only
 * grows) and in [0, 1]; it goes to DISP column 5.
 *
 * History per point: [0] eps_p, [1] lambda, [2] D, [3] return of the last step (0 elastic,
 * 1 cone, 2 apex), [4..9] sigma_eff (effective-stress option only).
 * Calls: nm_elastic_constants (elastic.c), nm_rotate_voigt (kinematics.h), libm. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "kinematics.h"
#include "material.h"

enum { DP_EPS = 0, DP_LAM = 1, DP_D = 2, DP_MODE = 3, DP_SEFF = 4, DP_NHIST = 10 };

static const nm_param_info dp_params[9] = {
    { "E", "Young's modulus", NM_PU_STRESS },
    { "NU", "Poisson's ratio", NM_PU_DIMLESS },
    { "B", "Yield surface parameter", NM_PU_DIMLESS },
    { "XH", "Yield surface parameter", NM_PU_STRESS },
    { "XK", "Yield surface parameter", NM_PU_STRESS },
    { "A", "Parameter for damage accumulation function", NM_PU_DIMLESS },
    { "BB", "Parameter for damage accumulation function", NM_PU_DIMLESS },
    { "RHO", "Density", NM_PU_DENSITY },
    { "DAMP", "Mass proportional damping", NM_PU_RATE } };

static const nm_option_info dp_options[2] = {
    { "dp_damage_law", "threshold-exponential|weibull|saturating", "threshold-exponential",
      "damage accumulation function of A and BB (physics.md 3.3)" },
    { "dp_damage_apply", "cohesion|effective-stress", "cohesion",
      "damage shrinks the cohesion k, or scales the whole stress" } };

/* D(eps_p) of the chosen damage accumulation function, in [0, 1]. */
static double dp_damage(const nm_dp_const *c, double e)
{
    double d;
    switch (c->damage_law) {
    case 1:  d = 1.0 - exp(-pow(e / c->A, c->BB)); break;
    case 2:  d = c->A * (1.0 - exp(-c->BB * e)); break;
    default: d = e > c->A ? 1.0 - exp(-c->BB * (e - c->A)) : 0.0; break;
    }
    return d < 0.0 ? 0.0 : d > 1.0 ? 1.0 : d;
}

static int dp_check(const nm_dp_const *c, char *err, int errlen)
{
    if (c->damage_law == 1 && !(c->A > 0.0)) {
        snprintf(err, (size_t)errlen, "damage parameter A must be > 0 for dp_damage_law=weibull, found %g", c->A);
        return NM_ERR;
    }
    if (c->damage_law == 2 && !(c->A <= 1.0)) {
        snprintf(err, (size_t)errlen, "damage parameter A must be <= 1 for dp_damage_law=saturating, found %g", c->A);
        return NM_ERR;
    }
    return NM_OK;
}

static int dp_setup(nm_material *m, char *err, int errlen)
{
    const double *p = m->param;
    nm_dp_const *c = &m->k.dp;
    if (nm_elastic_constants(m, p[0], p[1], p[7], p[8], err, errlen) != NM_OK) return NM_ERR;
    memset(c, 0, sizeof *c);
    c->B = p[2]; c->XH = p[3]; c->XK = p[4]; c->A = p[5]; c->BB = p[6];
    /* B = 2 sin(phi) / (sqrt(3) (3 - sin(phi))) <= 1/sqrt(3) at phi = 90 degrees */
    if (!(c->B >= 0.0 && c->B <= 0.57735026918962576)) {
        snprintf(err, (size_t)errlen, "friction parameter B must lie in [0, 1/sqrt(3)] (friction angle 0-90 degrees), found %g", c->B);
        return NM_ERR;
    }
    if (!(c->XH >= 0.0) || !isfinite(c->XH)) {
        snprintf(err, (size_t)errlen, "hardening modulus XH must be finite and >= 0, found %g", c->XH);
        return NM_ERR;
    }
    if (!(c->XK >= 0.0) || !isfinite(c->XK)) {
        snprintf(err, (size_t)errlen, "cohesion XK must be finite and >= 0, found %g", c->XK);
        return NM_ERR;
    }
    if (!(c->A >= 0.0) || !isfinite(c->A)) {
        snprintf(err, (size_t)errlen, "damage parameter A must be finite and >= 0, found %g", c->A);
        return NM_ERR;
    }
    if (!(c->BB >= 0.0) || !isfinite(c->BB)) {
        snprintf(err, (size_t)errlen, "damage parameter BB must be finite and >= 0, found %g", c->BB);
        return NM_ERR;
    }
    return dp_check(c, err, errlen);
}

static int dp_set_option(nm_material *m, const char *name, const char *value, char *err, int errlen)
{
    int k;
    nm_dp_const *c = &m->k.dp;
    for (k = 0; k < 2; k++)
        if (strcmp(name, dp_options[k].name) == 0) break;
    if (k == 2) {
        snprintf(err, (size_t)errlen, "unknown option '%s' (Drucker-Prager: dp_damage_law, dp_damage_apply)", name);
        return NM_ERR;
    }
    {
        int v = nm_option_choice(dp_options[k].choices, value);
        if (v < 0) {
            snprintf(err, (size_t)errlen, "option %s: expected one of %s, found '%s'", name, dp_options[k].choices, value);
            return NM_ERR;
        }
        if (k == 0) c->damage_law = v; else c->damage_apply = v;
    }
    return dp_check(c, err, errlen);
}

static void dp_init_history(const nm_material *m, double *hist)
{
    int i;
    (void)m;
    for (i = 0; i < DP_NHIST; i++) hist[i] = 0.0;
}

/* The return map on the stress s (in: rotated sigma_n, out: sigma_{n+1}); returns the
 * equivalent plastic strain increment, sets *dlam and *mode. */
static double dp_return(const nm_material *m, double kn, double hc, const double deps[6],
                        double s[6], double *dlam, int *mode)
{
    const nm_dp_const *c = &m->k.dp;
    double G = m->G, K = m->K, lam_tr = m->lambda * (deps[0] + deps[1] + deps[2]);
    double I1, p3, dev[6], rj2, f, tol, dl, dI1;
    int i;
    for (i = 0; i < 3; i++) s[i] += lam_tr + 2.0 * G * deps[i];
    for (i = 3; i < 6; i++) s[i] += 2.0 * G * deps[i];
    I1 = s[0] + s[1] + s[2];
    p3 = I1 / 3.0;
    for (i = 0; i < 6; i++) dev[i] = s[i];
    for (i = 0; i < 3; i++) dev[i] -= p3;
    rj2 = sqrt(0.5 * (dev[0] * dev[0] + dev[1] * dev[1] + dev[2] * dev[2])
               + dev[3] * dev[3] + dev[4] * dev[4] + dev[5] * dev[5]);
    f = c->B * I1 + rj2 - kn;
    tol = 1e-12 * (fabs(kn) + fabs(c->B * I1) + rj2);
    *dlam = 0.0;
    *mode = 0;
    if (!(f > tol)) return 0.0;
    dl = f / (G + 9.0 * K * c->B * c->B + hc);
    if (rj2 - G * dl >= 0.0 || !(c->B > 0.0)) {
        /* cone return: radial in the deviatoric plane, volumetric by the dilatancy B */
        double scale = rj2 > 0.0 ? 1.0 - G * dl / rj2 : 0.0;
        I1 -= 9.0 * K * c->B * dl;
        for (i = 0; i < 6; i++) s[i] = scale * dev[i];
        for (i = 0; i < 3; i++) s[i] += I1 / 3.0;
        *dlam = dl;
        *mode = 1;
        return dl * sqrt(2.0 * c->B * c->B + 1.0 / 3.0);
    }
    /* apex return: s = 0, B I1 = k(lambda_n + dl) */
    dl = (c->B * I1 - kn) / (9.0 * K * c->B * c->B + hc);
    dI1 = 9.0 * K * c->B * dl;
    I1 -= dI1;
    for (i = 0; i < 6; i++) s[i] = 0.0;
    for (i = 0; i < 3; i++) s[i] = I1 / 3.0;
    *dlam = dl;
    *mode = 2;
    {
        /* plastic strain: the whole trial deviator dev/(2G), |.|^2 = 2 J2/(4 G^2), and
         * the volumetric part dev_v = dI1/(3K) = 3 B dl, |dev_v I/3|^2 = dev_v^2/3 */
        double ev = dI1 / (3.0 * K), ee = 2.0 * rj2 * rj2 / (4.0 * G * G);
        return sqrt(2.0 / 3.0 * (ee + ev * ev / 3.0));
    }
}

static int dp_update(const nm_material *m, const nm_matctx *ctx, const double deps[6],
                     double sig[6], double *hist)
{
    const nm_dp_const *c = &m->k.dp;
    double dn = hist[DP_D], dc = c->damage_apply == 0 ? dn : 0.0;
    double kn = (1.0 - dc) * (c->XK + c->XH * hist[DP_LAM]);
    double hc = (1.0 - dc) * c->XH, s[6], dl, de, d;
    int i, mode;
    for (i = 0; i < 6; i++)
        if (!isfinite(deps[i])) return NM_ERR;
    if (c->damage_apply == 1) {
        if (ctx && ctx->Q) nm_rotate_voigt(ctx->Q, hist + DP_SEFF);
        for (i = 0; i < 6; i++) s[i] = hist[DP_SEFF + i];
    } else {
        for (i = 0; i < 6; i++) s[i] = sig[i];
    }
    de = dp_return(m, kn, hc, deps, s, &dl, &mode);
    hist[DP_EPS] += de;
    hist[DP_LAM] += dl;
    hist[DP_MODE] = mode;
    d = dp_damage(c, hist[DP_EPS]);
    if (d < dn) d = dn;              /* irreversible */
    hist[DP_D] = d;
    if (c->damage_apply == 1) {
        for (i = 0; i < 6; i++) {
            hist[DP_SEFF + i] = s[i];
            sig[i] = (1.0 - d) * s[i];
        }
    } else {
        for (i = 0; i < 6; i++) sig[i] = s[i];
    }
    return NM_OK;
}

static double dp_wave_speed(const nm_material *m, const double *hist)
{
    (void)hist;
    return m->c_dil;
}

const nm_material_class nm_mat_drucker_prager = {
    "Drucker-Prager with damage", NM_MAT_DRUCKER_PRAGER,
    "Drucker-Prager geomaterial with damage (Table 2)",
    9, dp_params, DP_NHIST, DP_EPS, DP_D, -1, 2, dp_options,
    dp_setup, dp_set_option, dp_init_history, dp_update, dp_wave_speed, NULL
};
