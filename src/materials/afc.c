/* afc.c - the AFC concrete model, material types 4 (macroscale) and 5 (multiscale, with
 * the MIDM tension damage), manual Table 4 (27 values, order below), NMAP's
 * AFC_model_macro.f / AFC_model_multi.f / AFC_function.f.
 *
 * THE AFC MODEL HERE IS A RECONSTRUCTION (docs/physics.md 1.3 and 2; the ERDC report
 * TR-10-51 that defines it is not public).  The pieces are one function each in
 * afc_parts.c and midm.c (declared with their equations in afc.h); every uncertain choice
 * is a named option below, defaults in README and docs/notes/materials.md.
 *
 * CONVERT (parameter 27) multiplies the stresses (G C1 C2 C5 PMIN C6 C C9 D S Fc PRECRIT)
 * and divides the inverse pressures (D1 AN); C3 C4 C7 C10 Q1 Q2 TXETXCR HMIN are
 * dimensionless, RHO (kg/m^3) and DAMP (1/s) are used as given (the CorTuf deck gives them
 * in SI next to psi stresses).  nm_material_si_params does this from the table's unit kinds.
 *
 * Update of one point (physics.md 1.4):
 *   1. mu = 1/J - 1 (ctx->J; without it, mu advanced by exp(-tr deps));
 *   2. EOS with compaction and unloading, tension cut-off -> P, plastic d mu_p;
 *   3. deviatoric trial s = dev(sigma_eff,n) + 2 G dev(deps), q = sqrt(3/2 s:s);
 *   4. flow stress sigma_f = sigma_d(P, D_n) r(theta, psi(P)) R(rate); if q > sigma_f,
 *      s *= sigma_f / q (radial, keeps theta) and d eps_p = (q - sigma_f)/(3G); type 5 with
 *      d_t > 0 (midm_surface=nominal): s *= alpha with the degraded stress on the surface
 *      (d_t from the strain is computed first);
 *   5. D += (d eps_p + d mu_p) / eps_f(P) when IDAM = 1 (lagged one step), D <= 1;
 *   6. sigma_eff = s - P I; type 4: sigma = sigma_eff.  Type 5: kappa = max(kappa, largest
 *      principal total strain), d_t = MIDM(kappa, h); midm_ligament=bounded (default, session
 *      9): the principal stresses cut at (1 - d_t) Fc by a Rankine return whose inelastic
 *      strain is the crack opening eps_cr (history; taken off the EOS volume, and closed at
 *      no stress before compression is carried, step 3), d_t = nm_midm_ligament_damage;
 *      unbounded (sessions 6-8): sigma = (1 - d_t) sigma_eff+ + sigma_eff-;
 *      the tension cut-off then acts on the pressure of this nominal stress
 *      (midm_cutoff=nominal, default: the MIDM carries the tension softening, PMIN stays
 *      the largest hydrostatic tension) or on the effective EOS as in type 4
 *      (midm_cutoff=effective);
 *   7. viscosity q (option, off by default as in the CorTuf run) added to P: sigma -= q I.
 * History per point (AFC_*) below: plastic strain, D, mu_max, mu, d_t, kappa, P, q_visc,
 * von Mises, mu_p, and for type 5 sigma_eff, the total strain and the crack-opening strain
 * (all three rotated with ctx->Q).  Shear damage D -> DISP column 5; tension damage d_t
 * (type 5) -> DISP column 10; von Mises -> SIGEP column 14 (output_nmap.c from sigma).
 * Calls: afc_parts.c, midm.c, nm_elastic_constants, nm_rotate_voigt, libm. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "kinematics.h"
#include "material.h"
#include "materials/afc.h"

enum { AFC_EPS = 0, AFC_D = 1, AFC_MUMAX = 2, AFC_MU = 3, AFC_DT = 4, AFC_KAPPA = 5,
       AFC_P = 6, AFC_Q = 7, AFC_VM = 8, AFC_MUP = 9, AFC_SEFF = 10, AFC_ETOT = 16,
       AFC_ECR = 22, AFC_NHIST = 28 };

enum { P_G, P_C1, P_C2, P_C3, P_C4, P_C5, P_Q1, P_Q2, P_PMIN, P_C6, P_C7, P_C, P_D, P_S,
       P_C9, P_C10, P_D1, P_AN, P_TXE, P_PRECRIT, P_HMIN, P_RHO, P_DAMP, P_FC, P_IDAM,
       P_IFAIL, P_CONVERT, P_N };

static const nm_param_info afc_params[P_N] = {
    { "G", "Shear modulus", NM_PU_STRESS },
    { "C1", "Failure surface parameter", NM_PU_STRESS },
    { "C2", "Failure surface parameter", NM_PU_STRESS },
    { "C3", "Failure surface parameter", NM_PU_DIMLESS },
    { "C4", "Failure surface parameter", NM_PU_DIMLESS },
    { "C5", "Failure surface parameter", NM_PU_STRESS },
    { "Q1", "Artificial bulk viscosity parameter", NM_PU_DIMLESS },
    { "Q2", "Artificial bulk viscosity parameter", NM_PU_DIMLESS },
    { "PMIN", "Maximum allowable tensile pressure", NM_PU_STRESS },
    { "C6", "Equation of state parameter", NM_PU_STRESS },
    { "C7", "Equation of state parameter", NM_PU_DIMLESS },
    { "C", "Equation of state parameter", NM_PU_STRESS },
    { "D", "Equation of state parameter", NM_PU_STRESS },
    { "S", "Equation of state parameter", NM_PU_STRESS },
    { "C9", "Equation of state parameter", NM_PU_STRESS },
    { "C10", "Equation of state parameter", NM_PU_DIMLESS },
    { "D1", "Damage evolution equation parameter", NM_PU_INV_STRESS },
    { "AN", "Failure surface parameter", NM_PU_INV_STRESS },
    { "TXETXCR", "Extension failure surface parameter", NM_PU_DIMLESS },
    { "PRECRIT", "Extension failure surface parameter", NM_PU_STRESS },
    { "HMIN", "Artificial bulk viscosity parameter", NM_PU_DIMLESS },
    { "RHO", "Density", NM_PU_DENSITY },
    { "DAMP", "Mass proportional damping", NM_PU_RATE },
    { "Fc", "Tensile strength parameter (multiscale model)", NM_PU_STRESS },
    { "IDAM", "Compute damage (0 no, 1 yes)", NM_PU_FLAG },
    { "IFAIL", "Apply damage to failure surface (0 no, 1 yes)", NM_PU_FLAG },
    { "CONVERT", "Unit conversion multiplier", NM_PU_CONVERT } };

enum { O_C3, O_C4, O_C5, O_C10, O_PRECRIT, O_HMIN, O_VISC, O_PMIND, O_EPSF, O_RATE0, O_GC, O_MIDM,
       O_MCUT, O_MSURF, O_MLIG, O_N };

static const nm_option_info afc_options[O_N] = {
    { "c3_role", "rate|none", "rate", "C3 as the rate coefficient R = 1 + C3 ln(rate/rate0)" },
    { "c4_role", "pressure|none", "pressure", "C4 as a linear pressure hardening + C4 P of both surfaces" },
    { "c5_role", "residual|cap", "residual", "C5 as the residual asymptote, or a cap of the intact surface" },
    { "c10_role", "lock-strain|exponent", "lock-strain", "C10 as the full-compaction strain of K_u, or an exponent" },
    { "precrit_role", "linear|none", "linear", "psi rises linearly to 1 at P = PRECRIT, or stays TXETXCR" },
    { "hmin_role", "floor|ignore", "floor", "HMIN as the smallest viscosity length, or not used" },
    { "viscosity", "off|on", "off", "artificial bulk viscosity Q1, Q2 (not used in the CorTuf run)" },
    { "pmin_damage", "scaled|constant", "scaled", "tension cut-off PMIN (1 - D), or PMIN" },
    { "eps_f_min", NULL, "0.01", "floor of the strain to failure D1 (P + PMIN)" },
    { "rate0", NULL, "1", "reference strain rate of the C3 law, 1/s" },
    { "midm_gc", NULL, "100", "MIDM fracture energy G_c, J/m^2 (not an NMAP input)" },
    { "midm_law", "exponential|griffith", "exponential", "MIDM damage curve of the cell" },
    { "midm_cutoff", "nominal|effective", "nominal", "type 5: PMIN cuts the nominal (degraded) or the effective pressure" },
    { "midm_surface", "nominal|effective", "nominal", "type 5: the strength surface bounds the nominal (degraded) or the effective stress" },
    { "midm_ligament", "bounded|unbounded", "bounded", "type 5: a cracked point's principal stresses <= (1 - d_t) Fc, crack opening kept and closed at no stress; or the split of an unbounded effective stress" } };

static int fail(char *err, int errlen, const char *name, const char *what, double v)
{
    snprintf(err, (size_t)errlen, "%s must be %s, found %g", name, what, v);
    return NM_ERR;
}

/* The options at their defaults. */
static void afc_default_options(nm_afc_const *c)
{
    c->c3_role = 0;
    c->c4_role = 0;
    c->c5_role = 0;
    c->c10_role = 0;
    c->precrit_role = 0;
    c->hmin_role = 0;
    c->viscosity = 0;
    c->pmin_damage = 0;
    c->eps_f_min = 0.01;
    c->rate0 = 1.0;
    c->gc = 100.0;
    c->midm_law = 0;
    c->midm_cutoff = 0;
    c->midm_surface = 0;
    c->midm_ligament = 0;
}

static int afc_setup_common(nm_material *m, int multiscale, char *err, int errlen)
{
    double p[P_N], E, nu, K, G;
    nm_afc_const *c = &m->k.afc;
    int j;
    for (j = 0; j < P_N; j++)
        if (!isfinite(m->param[j]))
            return fail(err, errlen, afc_params[j].name, "finite", m->param[j]);
    if (!(m->param[P_CONVERT] > 0.0)) return fail(err, errlen, "CONVERT", "> 0", m->param[P_CONVERT]);
    nm_material_si_params(m, p);
    memset(c, 0, sizeof *c);
    c->G = p[P_G]; c->C1 = p[P_C1]; c->C2 = p[P_C2]; c->C3 = p[P_C3]; c->C4 = p[P_C4];
    c->C5 = p[P_C5]; c->Q1 = p[P_Q1]; c->Q2 = p[P_Q2]; c->PMIN = p[P_PMIN]; c->C6 = p[P_C6];
    c->C7 = p[P_C7]; c->C = p[P_C]; c->D = p[P_D]; c->S = p[P_S]; c->C9 = p[P_C9];
    c->C10 = p[P_C10]; c->D1 = p[P_D1]; c->AN = p[P_AN]; c->psi0 = p[P_TXE];
    c->precrit = p[P_PRECRIT]; c->hmin = p[P_HMIN]; c->Fc = p[P_FC];
    c->multiscale = multiscale;
    afc_default_options(c);
    if (!(c->G > 0.0)) return fail(err, errlen, "shear modulus G", "> 0", c->G);
    if (!(c->C2 >= 0.0)) return fail(err, errlen, "C2", ">= 0", c->C2);
    if (!(c->C1 > c->C2)) return fail(err, errlen, "C1", "> C2 (a positive unconfined strength C1 - C2)", c->C1);
    if (!(c->C3 >= 0.0)) return fail(err, errlen, "C3", ">= 0", c->C3);
    if (!(c->C4 >= 0.0)) return fail(err, errlen, "C4", ">= 0", c->C4);
    if (!(c->C5 >= 0.0)) return fail(err, errlen, "C5", ">= 0", c->C5);
    if (!(c->Q1 >= 0.0)) return fail(err, errlen, "Q1", ">= 0", c->Q1);
    if (!(c->Q2 >= 0.0)) return fail(err, errlen, "Q2", ">= 0", c->Q2);
    if (!(c->PMIN >= 0.0)) return fail(err, errlen, "PMIN", ">= 0", c->PMIN);
    if (!(c->C6 > 0.0)) return fail(err, errlen, "crush pressure C6", "> 0", c->C6);
    if (!(c->C7 > 0.0 && c->C7 < 1.0)) return fail(err, errlen, "crush strain C7", "in (0, 1)", c->C7);
    if (!(c->C > 0.0)) return fail(err, errlen, "compaction slope C", "> 0", c->C);
    if (!(c->C9 > 0.0)) return fail(err, errlen, "compacted bulk modulus C9", "> 0", c->C9);
    if (!(c->C10 > c->C7)) return fail(err, errlen, "C10", "> C7 (full compaction beyond crush)", c->C10);
    if (!(c->D1 > 0.0)) return fail(err, errlen, "D1", "> 0", c->D1);
    if (!(c->AN > 0.0)) return fail(err, errlen, "AN", "> 0", c->AN);
    if (!(c->psi0 >= 0.5 && c->psi0 <= 1.0))
        return fail(err, errlen, "TXETXCR", "in [0.5, 1] (the Willam-Warnke surface is convex only there)", c->psi0);
    if (!(c->precrit > 0.0)) return fail(err, errlen, "PRECRIT", "> 0", c->precrit);
    if (!(c->hmin >= 0.0)) return fail(err, errlen, "HMIN", ">= 0", c->hmin);
    if (multiscale ? !(c->Fc > 0.0) : !(c->Fc >= 0.0))
        return fail(err, errlen, "tensile strength Fc", multiscale ? "> 0 (multiscale model)" : ">= 0", c->Fc);
    if (!(p[P_IDAM] == 0.0 || p[P_IDAM] == 1.0)) return fail(err, errlen, "IDAM", "0 or 1", p[P_IDAM]);
    if (!(p[P_IFAIL] == 0.0 || p[P_IFAIL] == 1.0)) return fail(err, errlen, "IFAIL", "0 or 1", p[P_IFAIL]);
    c->idam = p[P_IDAM] == 1.0;
    c->ifail = p[P_IFAIL] == 1.0;
    /* elastic moduli: K = C6/C7 (physics.md 1.2), E and nu from K and G */
    K = c->C6 / c->C7;
    G = c->G;
    c->Ke = K;
    E = 9.0 * K * G / (3.0 * K + G);
    nu = (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G));
    c->E = E;
    if (nm_elastic_constants(m, E, nu, p[P_RHO], p[P_DAMP], err, errlen) != NM_OK) return NM_ERR;
    m->G = G;
    m->K = K;
    m->lambda = K - 2.0 * G / 3.0;
    m->c_dil = sqrt((K + 4.0 * G / 3.0) / m->rho);
    return NM_OK;
}

static int afc_macro_setup(nm_material *m, char *err, int errlen) { return afc_setup_common(m, 0, err, errlen); }
static int afc_multi_setup(nm_material *m, char *err, int errlen) { return afc_setup_common(m, 1, err, errlen); }

static int afc_set_option(nm_material *m, const char *name, const char *value, char *err, int errlen)
{
    nm_afc_const *c = &m->k.afc;
    int k, v = 0;
    double x = 0.0;
    for (k = 0; k < O_N; k++)
        if (strcmp(name, afc_options[k].name) == 0) break;
    if (k == O_N) {
        snprintf(err, (size_t)errlen, "unknown AFC option '%s' (c3_role c4_role c5_role c10_role precrit_role hmin_role "
                 "viscosity pmin_damage eps_f_min rate0 midm_gc midm_law midm_cutoff midm_surface midm_ligament)", name);
        return NM_ERR;
    }
    if (afc_options[k].choices) {
        v = nm_option_choice(afc_options[k].choices, value);
        if (v < 0) {
            snprintf(err, (size_t)errlen, "option %s: expected one of %s, found '%s'", name, afc_options[k].choices, value);
            return NM_ERR;
        }
    } else {
        char *end;
        x = strtod(value, &end);
        if (end == value || *end || !(x > 0.0) || !isfinite(x)) {
            snprintf(err, (size_t)errlen, "option %s: expected a positive number, found '%s'", name, value);
            return NM_ERR;
        }
    }
    switch (k) {
    case O_C3: c->c3_role = v; break;
    case O_C4: c->c4_role = v; break;
    case O_C5: c->c5_role = v; break;
    case O_C10: c->c10_role = v; break;
    case O_PRECRIT: c->precrit_role = v; break;
    case O_HMIN: c->hmin_role = v; break;
    case O_VISC: c->viscosity = v; break;
    case O_PMIND: c->pmin_damage = v; break;
    case O_EPSF: c->eps_f_min = x; break;
    case O_RATE0: c->rate0 = x; break;
    case O_GC: c->gc = x; break;
    case O_MIDM: c->midm_law = v; break;
    case O_MCUT: c->midm_cutoff = v; break;
    case O_MSURF: c->midm_surface = v; break;
    default: c->midm_ligament = v; break;
    }
    return NM_OK;
}

static void afc_init_history(const nm_material *m, double *hist)
{
    int i;
    (void)m;
    for (i = 0; i < AFC_NHIST; i++) hist[i] = 0.0;
}

/* K_t (in d P / d ln V measure) and the wave speed of the present state: the stiffest
 * branch the point can take next (loading slope, unloading modulus, elastic). */
static void afc_tangent(const nm_material *m, const double *hist, double *K_t, double *G_t)
{
    const nm_afc_const *c = &m->k.afc;
    double k = c->Ke, mu = 0.0;
    if (hist) {
        double mu_max = hist[AFC_MUMAX], ku = nm_afc_unload_modulus(c, mu_max), sl;
        mu = hist[AFC_MU];
        sl = nm_afc_eos_load_slope(c, mu > mu_max ? mu : mu_max);
        if (ku > k) k = ku;
        if (sl > k) k = sl;
    }
    *K_t = (1.0 + mu) * k;
    *G_t = c->G;
}

static double afc_wave_speed(const nm_material *m, const double *hist)
{
    double K_t, G_t, mu = hist ? hist[AFC_MU] : 0.0;
    afc_tangent(m, hist, &K_t, &G_t);
    return sqrt((K_t + 4.0 * G_t / 3.0) / (m->rho * (1.0 + mu)));
}

/* an upper bound of the largest eigenvalue of a symmetric Voigt tensor (Gershgorin) */
static double gershgorin_max(const double a[6])
{
    double r0 = a[0] + fabs(a[3]) + fabs(a[5]), r1 = a[1] + fabs(a[3]) + fabs(a[4]);
    double r2 = a[2] + fabs(a[4]) + fabs(a[5]);
    return r0 > r1 ? (r0 > r2 ? r0 : r2) : (r1 > r2 ? r1 : r2);
}

/* a lower bound of the smallest eigenvalue of a symmetric Voigt tensor (Gershgorin) */
static double gershgorin_min(const double a[6])
{
    double r0 = a[0] - fabs(a[3]) - fabs(a[5]), r1 = a[1] - fabs(a[3]) - fabs(a[4]);
    double r2 = a[2] - fabs(a[4]) - fabs(a[5]);
    return r0 < r1 ? (r0 < r2 ? r0 : r2) : (r1 < r2 ? r1 : r2);
}

static double von_mises_of(const double a[6])
{
    double x = a[0] - a[1], y = a[1] - a[2], z = a[2] - a[0];
    return sqrt(0.5 * (x * x + y * y + z * z) + 3.0 * (a[3] * a[3] + a[4] * a[4] + a[5] * a[5]));
}

/* The slope dP/dmu of the EOS branch at mu_lig (tension: the unloading line). */
static double eos_branch_slope(const nm_afc_const *c, double mu_lig, double mu_max)
{
    if (mu_max <= c->C7) return c->Ke;
    return mu_lig >= mu_max ? nm_afc_eos_load_slope(c, mu_max) : nm_afc_unload_modulus(c, mu_max);
}

/* A return on principal values w_k (frame n_k) of an isotropic elastic law (bulk K, shear
 * G; C_kk = K + 4G/3, C_kj = K - 2G/3): the inelastic strain sum_k g_k n_k n_k, g_k in
 * [lo_k, hi_k] (one bound 0), that brings each active direction to its target,
 * w_k - sum_j C_kj g_j = t_k (active: cand[k]).  A g_k past its non-zero bound is held
 * there and the rest solved again; then a g_k past 0 drops out.  w <- the returned values.
 * On the active set (a I + b 1 1^T) g = r, a = 2G, b = K - 2G/3 (Sherman-Morrison). */
static void principal_return(double K, double G, double w[3], const double t[3], const double lo[3],
                             const double hi[3], int cand[3], double g[3])
{
    double a = 2.0 * G, b = K - 2.0 * G / 3.0, sg;
    int k, it, act[3], fix[3] = { 0, 0, 0 };
    for (k = 0; k < 3; k++) { g[k] = 0.0; act[k] = cand[k]; }
    for (it = 0; it < 8; it++) {
        double r[3] = { 0.0, 0.0, 0.0 }, sr = 0.0, fsum = 0.0;
        int n = 0, again = 0;
        for (k = 0; k < 3; k++) if (fix[k]) fsum += g[k];
        for (k = 0; k < 3; k++)
            if (act[k]) {
                r[k] = w[k] - t[k] - b * fsum;
                sr += r[k];
                n++;
            }
        if (n == 0) break;
        for (k = 0; k < 3; k++)
            if (act[k]) g[k] = (r[k] - b * sr / (a + n * b)) / a;
        for (k = 0; k < 3; k++) {
            double nb = lo[k] + hi[k];
            if (act[k] && ((nb < 0.0 && g[k] < nb) || (nb > 0.0 && g[k] > nb))) {
                g[k] = nb; act[k] = 0; fix[k] = 1; again = 1;
            }
        }
        if (again) {
            for (k = 0; k < 3; k++) if (cand[k] && !fix[k]) act[k] = 1;
            continue;
        }
        for (k = 0; k < 3; k++) {
            double nb = lo[k] + hi[k];
            if (act[k] && ((nb < 0.0 && g[k] > 0.0) || (nb > 0.0 && g[k] < 0.0))) {
                g[k] = 0.0; act[k] = cand[k] = 0; again = 1;
            }
        }
        if (!again) break;
    }
    sg = g[0] + g[1] + g[2];
    for (k = 0; k < 3; k++) w[k] -= a * g[k] + b * sg;
}

/* midm_ligament=bounded, the Rankine cut of a cracked point (docs/notes/materials.md):
 * principal values e_k <= bnd = (1 - d_t) Fc, by the associated return of principal_return
 * (the crack opens normal to the cut directions, g_k >= 0; a direction pushed past bnd by
 * the others' return joins).  g: the crack opening of the cut. */
static void rankine_cut(double K, double G, double bnd, double e[3], double g[3])
{
    double e0[3], t[3], lo[3] = { 0.0, 0.0, 0.0 }, hi[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL };
    int k, pass, cand[3] = { 0, 0, 0 };
    for (k = 0; k < 3; k++) { e0[k] = e[k]; t[k] = bnd; g[k] = 0.0; }
    for (pass = 0; pass < 3; pass++) {
        int more = 0;
        for (k = 0; k < 3; k++)
            if (!cand[k] && e[k] > bnd * (1.0 + 1e-14) + 1e-300) { cand[k] = 1; more = 1; }
        if (!more) break;
        for (k = 0; k < 3; k++) e[k] = e0[k];
        principal_return(K, G, e, t, lo, hi, cand, g);
    }
}

/* midm_ligament=bounded, crack closure (docs/notes/materials.md): a crack closes at no
 * stress.  In the principal frame n_k of the trial effective stress se, the crack opening
 * normal to n_k is o_k = n_k . ecr . n_k (ecr: the crack-opening strain, history).  Each
 * compressed direction with an open crack closes, g_k in [-o_k, 0], its stress brought to
 * 0 (principal_return); a crack closed past its opening carries the rest as compression.
 * ecr += sum_k g_k n_k n_k, kept positive semi-definite. */
static void crack_close(double K, double G, double se[6], double ecr[6])
{
    double w[3], V[9], o[3], g[3], t[3] = { 0.0, 0.0, 0.0 }, hi[3] = { 0.0, 0.0, 0.0 }, lo[3], d[6];
    int k, cand[3];
    if (gershgorin_min(se) >= 0.0) return;   /* no compressed direction */
    nm_sym_eigen(se, w, V);
    if (!(w[0] < 0.0)) return;
    for (k = 0; k < 3; k++) {
        double x = V[k], y = V[3 + k], z = V[6 + k];
        o[k] = ecr[0] * x * x + ecr[1] * y * y + ecr[2] * z * z
               + 2.0 * (ecr[3] * x * y + ecr[4] * y * z + ecr[5] * x * z);
        cand[k] = w[k] < 0.0 && o[k] > 0.0;
        lo[k] = cand[k] ? -o[k] : 0.0;
    }
    if (!cand[0] && !cand[1] && !cand[2]) return;
    principal_return(K, G, w, t, lo, hi, cand, g);
    nm_sym_compose(w, V, se);
    nm_sym_compose(g, V, d);
    for (k = 0; k < 6; k++) d[k] += ecr[k];
    nm_sym_eigen(d, w, V);
    for (k = 0; k < 3; k++) if (w[k] < 0.0) w[k] = 0.0;
    nm_sym_compose(w, V, ecr);
}

/* midm_ligament=bounded, d_t > 0 (docs/notes/materials.md): the MIDM softening carried as
 * the cracked tensile strength of the point, its principal stresses <= (1 - d_t) Fc
 * (rankine_cut; d_t from nm_midm_ligament_damage, so that uniaxial tension follows the
 * law's (1 - d) E kappa); the cut opens the crack, ecr += sum g_k n_k n_k.  The cut stress
 * is both the kept (effective) and the carried one: no split, and no stress is stored
 * beyond what the crack carries.  ws, Vs: the principal frame of the deviator
 * (se = s - P I), NULL: found from se. */
static void bounded_ligament(const nm_afc_const *c, double K, const double *ws, const double *Vs,
                             double P, double dt, const double se[6], double sig[6], double *hist)
{
    double e[3], V[9], g[3], a[6];
    int k;
    if (ws) {
        for (k = 0; k < 3; k++) e[k] = ws[k] - P;
        for (k = 0; k < 9; k++) V[k] = Vs[k];
    } else {
        nm_sym_eigen(se, e, V);
    }
    rankine_cut(K, c->G, (1.0 - dt) * c->Fc, e, g);
    if (g[0] > 0.0 || g[1] > 0.0 || g[2] > 0.0) {
        nm_sym_compose(g, V, a);
        for (k = 0; k < 6; k++) hist[AFC_ECR + k] += a[k];
    }
    nm_sym_compose(e, V, hist + AFC_SEFF);
    for (k = 0; k < 6; k++) sig[k] = hist[AFC_SEFF + k];
}

/* The principal values of the nominal stress of alpha s - P I (type 5): alpha s - P I has
 * the eigenvectors of the deviator s, so its principal values are alpha w_k - P (w the
 * principal values of s); midm_ligament=unbounded degrades them, (1 - d_t) e+ + e-;
 * bounded cuts them at the cracked strength (1 - d_t) Fc (bounded_ligament). */
static void nominal_principal(const nm_afc_const *c, double Kb, const double w[3], double P, double dt,
                              double alpha, double n[3])
{
    double e[3], g[3];
    int k;
    for (k = 0; k < 3; k++) e[k] = alpha * w[k] - P;
    if (c->midm_ligament == 1) {
        nm_midm_degrade_principal(e, dt, n);
        return;
    }
    if (dt > 0.0) rankine_cut(Kb, c->G, (1.0 - dt) * c->Fc, e, g);
    for (k = 0; k < 3; k++) n[k] = e[k];
}

/* q_nom - sigma_f(P_nom) of the nominal stress of nominal_principal (midm_surface=nominal),
 * from its principal values (von Mises and the Lode angle are invariants). */
static double nominal_excess(const nm_afc_const *c, double Kb, const double w[3], double P, double dt,
                             double D, double R, double alpha)
{
    double n[3], dev[6] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 }, pn, sf, x, y, z;
    int k;
    nominal_principal(c, Kb, w, P, dt, alpha, n);
    pn = -(n[0] + n[1] + n[2]) / 3.0;
    for (k = 0; k < 3; k++) dev[k] = n[k] + pn;
    sf = nm_afc_strength_damaged(c, pn, D)
         * nm_afc_lode_factor(acos(nm_afc_lode_xi(dev)) / 3.0, nm_afc_extension_ratio(c, pn)) * R;
    if (sf < 0.0) sf = 0.0;
    x = n[0] - n[1]; y = n[1] - n[2]; z = n[2] - n[0];
    return sqrt(0.5 * (x * x + y * y + z * z)) - sf;
}

/* midm_surface=nominal with d_t > 0: alpha in [0, 1] with q_nom(alpha) = sigma_f(P_nom(alpha))
 * (Illinois; g(0) <= 0 since alpha = 0 leaves an isotropic stress), 1 when the trial
 * nominal stress is inside the surface; w the principal values of the deviator. */
static double nominal_scale(const nm_afc_const *c, double Kb, const double w[3], double q, double P,
                            double dt, double D, double R)
{
    double ga, gb, a = 0.0, b = 1.0, x = 1.0, gx;
    int it;
    gb = nominal_excess(c, Kb, w, P, dt, D, R, 1.0);
    if (!(gb > 0.0)) return 1.0;
    ga = nominal_excess(c, Kb, w, P, dt, D, R, 0.0);
    x = 0.0;
    for (it = 0; it < 60 && ga < 0.0; it++) {
        x = b - gb * (b - a) / (gb - ga);
        gx = nominal_excess(c, Kb, w, P, dt, D, R, x);
        if (fabs(gx) <= 1e-12 * (q + c->C1) || fabs(b - a) <= 1e-15) break;
        if ((gx > 0.0) == (gb > 0.0)) { ga *= 0.5; } else { a = b; ga = gb; }
        b = x;
        gb = gx;
    }
    return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
}

static int afc_update(const nm_material *m, const nm_matctx *ctx, const double deps[6],
                      double sig[6], double *hist)
{
    const nm_afc_const *c = &m->k.afc;
    double tr = deps[0] + deps[1] + deps[2], mu, mu_lig, P, dmu_p, s[6], se[6], p3, q, xi, theta;
    double rate = 0.0, sf, dep = 0.0, D = hist[AFC_D], de2, R, dt = 0.0, ws[3], Vs[9], Kb = 0.0;
    int i, frame = 0, lig = c->multiscale && c->midm_ligament == 0;
    for (i = 0; i < 6; i++)
        if (!isfinite(deps[i]) || !isfinite(sig[i])) return NM_ERR;
    /* 1. volumetric state */
    if (ctx && ctx->J > 0.0) mu = 1.0 / ctx->J - 1.0;
    else mu = (1.0 + hist[AFC_MU]) * exp(-tr) - 1.0;
    hist[AFC_MU] = mu;
    /* 2. EOS, of the ligament's volume (type 5, midm_ligament=bounded: the crack-opening
     * volume tr ecr taken off, J_lig = J exp(-tr ecr)) */
    mu_lig = mu;
    if (lig) {
        if (ctx && ctx->Q) nm_rotate_voigt(ctx->Q, hist + AFC_ECR);
        mu_lig = (1.0 + mu) * exp(hist[AFC_ECR] + hist[AFC_ECR + 1] + hist[AFC_ECR + 2]) - 1.0;
    }
    if (c->multiscale && c->midm_cutoff == 0) P = nm_afc_eos_uncut(c, mu_lig, &hist[AFC_MUMAX], &dmu_p);
    else P = nm_afc_eos(c, mu_lig, &hist[AFC_MUMAX], D, &dmu_p);
    hist[AFC_MUP] += dmu_p;
    /* 3. deviatoric trial from the effective stress */
    if (c->multiscale) {
        if (ctx && ctx->Q) nm_rotate_voigt(ctx->Q, hist + AFC_SEFF);
        for (i = 0; i < 6; i++) se[i] = hist[AFC_SEFF + i];
    } else {
        for (i = 0; i < 6; i++) se[i] = sig[i];
    }
    p3 = (se[0] + se[1] + se[2]) / 3.0;
    for (i = 0; i < 6; i++) s[i] = se[i] + 2.0 * c->G * deps[i];
    for (i = 0; i < 3; i++) s[i] -= p3 + 2.0 * c->G * tr / 3.0;
    if (lig) {
        /* an open crack closes before the ligament carries compression */
        double *ecr = hist + AFC_ECR;
        Kb = (1.0 + mu_lig) * eos_branch_slope(c, mu_lig, hist[AFC_MUMAX]);
        if (ecr[0] != 0.0 || ecr[1] != 0.0 || ecr[2] != 0.0 || ecr[3] != 0.0 || ecr[4] != 0.0 || ecr[5] != 0.0) {
            for (i = 0; i < 6; i++) se[i] = s[i];
            for (i = 0; i < 3; i++) se[i] -= P;
            crack_close(Kb, c->G, se, ecr);
            P = -(se[0] + se[1] + se[2]) / 3.0;
            for (i = 0; i < 6; i++) s[i] = se[i];
            for (i = 0; i < 3; i++) s[i] += P;
        }
    }
    q = sqrt(1.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
             + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
    /* MIDM tension damage (type 5) first: it depends on the strain only */
    if (c->multiscale) {
        double L = ctx && ctx->h > 0.0 ? ctx->h : 0.0, w[3], V[9];
        double *et = hist + AFC_ETOT;
        if (!(L > 0.0)) return NM_ERR;    /* the MIDM needs the cell size */
        if (ctx && ctx->Q) nm_rotate_voigt(ctx->Q, et);
        for (i = 0; i < 6; i++) et[i] += deps[i];
        /* mode I: the largest principal strain; skipped when Gershgorin's bound shows
         * it cannot exceed kappa (then kappa would not change: the same result) */
        if (gershgorin_max(et) > hist[AFC_KAPPA]) {
            nm_sym_eigen(et, w, V);
            if (w[2] > hist[AFC_KAPPA]) hist[AFC_KAPPA] = w[2];
        }
        dt = nm_midm_damage(c, hist[AFC_KAPPA], L);
        if (c->midm_ligament == 0) dt = nm_midm_ligament_damage(c, dt, hist[AFC_KAPPA]);
        if (dt < hist[AFC_DT]) dt = hist[AFC_DT];
        hist[AFC_DT] = dt;
    }
    /* 4. flow stress and radial return */
    de2 = 0.0;
    for (i = 0; i < 3; i++) de2 += (deps[i] - tr / 3.0) * (deps[i] - tr / 3.0);
    for (i = 3; i < 6; i++) de2 += 2.0 * deps[i] * deps[i];
    if (ctx && ctx->dt > 0.0) rate = sqrt(2.0 / 3.0 * de2) / ctx->dt;
    R = nm_afc_rate_factor(c, rate);
    if (c->multiscale && c->midm_surface == 0 && dt > 0.0) {
        /* the surface bounds the carried (degraded) stress: scale the effective deviator
         * by alpha, in the principal frame of s (one eigen-decomposition) */
        double x;
        nm_sym_eigen(s, ws, Vs);
        frame = 1;
        x = nominal_scale(c, Kb, ws, q, P, dt, D, R);
        if (x < 1.0) {
            for (i = 0; i < 6; i++) s[i] *= x;
            for (i = 0; i < 3; i++) ws[i] *= x;
            dep = (1.0 - x) * q / (3.0 * c->G);
            q *= x;
        }
    } else {
        xi = nm_afc_lode_xi(s);
        theta = acos(xi) / 3.0;
        sf = nm_afc_strength_damaged(c, P, D) * nm_afc_lode_factor(theta, nm_afc_extension_ratio(c, P)) * R;
        if (sf < 0.0) sf = 0.0;
        if (q > sf) {
            double scale = sf / q;
            for (i = 0; i < 6; i++) s[i] *= scale;
            dep = (q - sf) / (3.0 * c->G);
            q = sf;
        }
    }
    hist[AFC_EPS] += dep;
    /* 6. effective and nominal stress */
    for (i = 0; i < 6; i++) se[i] = s[i];
    for (i = 0; i < 3; i++) se[i] -= P;
    if (c->multiscale) {
        double s1;
        if (lig && dt > 0.0) {
            bounded_ligament(c, Kb, frame ? ws : NULL, frame ? Vs : NULL, P, dt, se, sig, hist);
        } else if (frame) {   /* se = s - P I has the frame of s */
            double n[3];
            for (i = 0; i < 6; i++) hist[AFC_SEFF + i] = se[i];
            nominal_principal(c, Kb, ws, P, dt, 1.0, n);
            nm_sym_compose(n, Vs, sig);
        } else if (dt > 0.0) {
            for (i = 0; i < 6; i++) hist[AFC_SEFF + i] = se[i];
            nm_midm_degrade(se, dt, sig, &s1);
        } else {
            for (i = 0; i < 6; i++) hist[AFC_SEFF + i] = se[i];
            for (i = 0; i < 6; i++) sig[i] = se[i];
        }
        if (c->midm_cutoff == 0) {
            /* PMIN on the nominal pressure */
            double pn = -(sig[0] + sig[1] + sig[2]) / 3.0, T = nm_afc_tension_cutoff(c, D);
            if (pn < -T)
                for (i = 0; i < 3; i++) sig[i] += T + pn;
            P = -(sig[0] + sig[1] + sig[2]) / 3.0;
        }
        q = von_mises_of(sig);
    } else {
        for (i = 0; i < 6; i++) sig[i] = se[i];
    }
    hist[AFC_VM] = q;
    /* 5. shear damage (lagged), from the carried pressure */
    if (c->idam) {
        D += (dep + dmu_p) / nm_afc_strain_to_failure(c, P);
        if (D > 1.0) D = 1.0;
        hist[AFC_D] = D;
    }
    hist[AFC_P] = P;
    /* 7. artificial bulk viscosity */
    hist[AFC_Q] = 0.0;
    if (c->viscosity && ctx && ctx->dt > 0.0) {
        double J = 1.0 / (1.0 + mu), qv;
        qv = nm_afc_viscosity(c, m->rho / J, ctx->h, afc_wave_speed(m, hist), tr / ctx->dt);
        for (i = 0; i < 3; i++) sig[i] -= qv;
        hist[AFC_Q] = qv;
    }
    return NM_OK;
}

const nm_material_class nm_mat_afc_macro = {
    "AFC macroscale", NM_MAT_AFC_MACRO, "AFC model, macroscale (Table 4; reconstruction)",
    P_N, afc_params, AFC_NHIST, AFC_EPS, AFC_D, -1, O_N, afc_options,
    afc_macro_setup, afc_set_option, afc_init_history, afc_update, afc_wave_speed, afc_tangent
};

const nm_material_class nm_mat_afc_multi = {
    "AFC multiscale", NM_MAT_AFC_MULTI, "AFC model, multiscale (Table 4; reconstruction)",
    P_N, afc_params, AFC_NHIST, AFC_EPS, AFC_D, AFC_DT, O_N, afc_options,
    afc_multi_setup, afc_set_option, afc_init_history, afc_update, afc_wave_speed, afc_tangent
};
