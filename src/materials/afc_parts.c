/* afc_parts.c - the pieces of the AFC concrete model: equation of state, strength
 * surfaces, Lode (third-invariant) factor, rate factor, strain to failure, artificial
 * bulk viscosity (the MIDM tension damage is midm.c).  Declarations and the equations in afc.h; the reconstruction and its
 * uncertain choices in docs/physics.md 1.3 and docs/notes/materials.md.
 *
 * THIS IS A RECONSTRUCTION of the ERDC AFC model (the defining report is not public).
 * Each function is one equation so that it can be corrected on its own.
 * Calls: libm only. */
#include <math.h>
#include "materials/afc.h"


/* physics.md 1.3.1, items 1-2: elastic to the crush point (C7, C6), then the cubic
 * compaction curve shifted to the crush point (continuous there). */
double nm_afc_eos_load(const nm_afc_const *c, double mu)
{
    double x;
    if (mu <= c->C7) return c->Ke * mu;
    x = mu - c->C7;
    return c->C6 + x * (c->C + x * (c->D + x * c->S));
}

double nm_afc_eos_load_slope(const nm_afc_const *c, double mu)
{
    double x;
    if (mu <= c->C7) return c->Ke;
    x = mu - c->C7;
    return c->C + x * (2.0 * c->D + 3.0 * x * c->S);
}

/* physics.md 1.3.1, item 3: the unloading modulus rises from Ke at crush to C9 at full
 * compaction (the role of C10 is an option). */
double nm_afc_unload_modulus(const nm_afc_const *c, double mu_max)
{
    double w;
    if (mu_max <= c->C7) return c->Ke;
    if (c->c10_role == 1) {
        w = pow(1.0 - c->C7 / mu_max, c->C10);
    } else {
        w = (mu_max - c->C7) / (c->C10 - c->C7);
        if (w > 1.0) w = 1.0;
    }
    return c->Ke + (c->C9 - c->Ke) * w;
}

/* physics.md 1.3.1, item 4: P >= -T, T = PMIN (1 - D) (HJC) or PMIN. */
double nm_afc_tension_cutoff(const nm_afc_const *c, double D)
{
    double t = c->pmin_damage == 0 ? c->PMIN * (1.0 - D) : c->PMIN;
    return t > 0.0 ? t : 0.0;
}

/* permanent volumetric strain at zero pressure after compaction to mu_max */
double nm_afc_plastic_mu(const nm_afc_const *c, double mu_max)
{
    if (mu_max <= c->C7) return 0.0;
    return mu_max - nm_afc_eos_load(c, mu_max) / nm_afc_unload_modulus(c, mu_max);
}

/* physics.md 1.3.1: virgin loading when mu >= mu_max beyond crush (mu_max follows),
 * otherwise the unloading/reloading line of slope K_u(mu_max) through P_load(mu_max);
 * below crush (never compacted) the elastic line.  Barotropic: no energy term (item 5). */
double nm_afc_eos_uncut(const nm_afc_const *c, double mu, double *mu_max, double *dmu_p)
{
    double P, mp0 = nm_afc_plastic_mu(c, *mu_max);
    if (mu > *mu_max) *mu_max = mu;
    if (*mu_max <= c->C7) {
        P = c->Ke * mu;
    } else if (mu >= *mu_max) {
        P = nm_afc_eos_load(c, mu);
    } else {
        P = nm_afc_eos_load(c, *mu_max) - nm_afc_unload_modulus(c, *mu_max) * (*mu_max - mu);
    }
    *dmu_p = nm_afc_plastic_mu(c, *mu_max) - mp0;
    if (*dmu_p < 0.0) *dmu_p = 0.0;
    return P;
}

double nm_afc_eos(const nm_afc_const *c, double mu, double *mu_max, double D, double *dmu_p)
{
    double P = nm_afc_eos_uncut(c, mu, mu_max, dmu_p), T = nm_afc_tension_cutoff(c, D);
    return P < -T ? -T : P;
}

/* the C4 term of c4_role=pressure: a linear pressure hardening, compression only */
static double c4_term(const nm_afc_const *c, double P)
{
    return c->c4_role == 0 && P > 0.0 ? c->C4 * P : 0.0;
}

/* physics.md 1.3.2: sigma_u(P) = C1 - C2 exp(-AN P); CorTuf: 108 MPa at P = 0. */
double nm_afc_strength_intact(const nm_afc_const *c, double P)
{
    double s = c->C1 - c->C2 * exp(-c->AN * P) + c4_term(c, P);
    if (c->c5_role == 1 && s > c->C5) s = c->C5;      /* C5 as HJC's S_max cap */
    return s > 0.0 ? s : 0.0;
}

/* physics.md 1.3.2: sigma_r(P) = C5 (1 - exp(-AN P)), 0 at P <= 0 (c5_role=residual);
 * c5_role=cap: the intact surface less its cohesion. */
double nm_afc_strength_residual(const nm_afc_const *c, double P)
{
    double s;
    if (c->c5_role == 1)      /* cap: damage removes the cohesion C1 - C2 (HJC's A(1 - D)) */
        s = nm_afc_strength_intact(c, P) - (c->C1 - c->C2);
    else
        s = c->C5 * (1.0 - exp(-c->AN * P)) + c4_term(c, P);
    return s > 0.0 ? s : 0.0;
}

/* physics.md 1.3.2: sigma_d = sigma_u - D (sigma_u - sigma_r) (IFAIL = 1). */
double nm_afc_strength_damaged(const nm_afc_const *c, double P, double D)
{
    double su = nm_afc_strength_intact(c, P), sr;
    if (!c->ifail) return su;
    sr = nm_afc_strength_residual(c, P);
    if (sr > su) sr = su;
    return su - D * (su - sr);
}

/* xi = (3 sqrt(3)/2) J3 / J2^(3/2), J2 = s:s/2, J3 = det s. */
double nm_afc_lode_xi(const double s[6])
{
    double j2 = 0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
              + s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
    double j3 = s[0] * (s[1] * s[2] - s[4] * s[4]) - s[3] * (s[3] * s[2] - s[4] * s[5])
              + s[5] * (s[3] * s[4] - s[1] * s[5]);
    double xi;
    if (!(j2 > 0.0)) return 0.0;
    xi = 1.5 * sqrt(3.0) * j3 / (j2 * sqrt(j2));
    return xi > 1.0 ? 1.0 : xi < -1.0 ? -1.0 : xi;
}

/* Willam-Warnke (1975) elliptic interpolation between the meridians:
 *   r = [2(1-psi^2) cos t + (2 psi - 1) sqrt(4(1-psi^2) cos^2 t + 5 psi^2 - 4 psi)]
 *       / [4(1-psi^2) cos^2 t + (1 - 2 psi)^2]                    (physics.md 1.3.2) */
double nm_afc_lode_factor(double theta, double psi)
{
    double ct = cos(theta), a = 1.0 - psi * psi;
    double rad = 4.0 * a * ct * ct + 5.0 * psi * psi - 4.0 * psi;
    double num = 2.0 * a * ct + (2.0 * psi - 1.0) * sqrt(rad > 0.0 ? rad : 0.0);
    double den = 4.0 * a * ct * ct + (1.0 - 2.0 * psi) * (1.0 - 2.0 * psi);
    return den > 0.0 ? num / den : 1.0;
}

/* psi(P) (PRECRIT's role, physics.md 1.3.2, low confidence). */
double nm_afc_extension_ratio(const nm_afc_const *c, double P)
{
    double w;
    if (c->precrit_role == 1 || !(c->precrit > 0.0)) return c->psi0;
    w = (P > 0.0 ? P : 0.0) / c->precrit;
    if (w > 1.0) w = 1.0;
    return c->psi0 + (1.0 - c->psi0) * w;
}

/* HJC-type rate factor with C3 as its coefficient (physics.md 1.3.2, low confidence). */
double nm_afc_rate_factor(const nm_afc_const *c, double rate)
{
    double x;
    if (c->c3_role == 1 || !(rate > 0.0)) return 1.0;
    x = rate / c->rate0;
    return x > 1.0 ? 1.0 + c->C3 * log(x) : 1.0;
}

/* physics.md 1.3.3: eps_f = D1 (P + PMIN), floored (HJC's EFMIN). */
double nm_afc_strain_to_failure(const nm_afc_const *c, double P)
{
    double e = c->D1 * (P + c->PMIN);
    return e > c->eps_f_min ? e : c->eps_f_min;
}

/* physics.md 1.3.5: EPIC-type linear + quadratic bulk viscosity in compression. */
double nm_afc_viscosity(const nm_afc_const *c, double rho, double h, double csound, double trD)
{
    double hh = h;
    if (!c->viscosity || !(trD < 0.0)) return 0.0;
    if (c->hmin_role == 0 && c->hmin > hh) hh = c->hmin;
    return rho * hh * (c->Q2 * hh * trD * trD - c->Q1 * csound * trD);
}
