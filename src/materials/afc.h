/* afc.h - the pieces of the AFC concrete model (types 4 and 5), each a pure function of
 * the typed constants (SI, CONVERT applied) so that a test or a user holding the AFC
 * report (Adley et al., ERDC/GSL TR-10-51) can check or replace one of them.
 *
 * THE AFC EQUATIONS ARE A RECONSTRUCTION (docs/physics.md 1.3; the report is not
 * public): the form of each piece below is inferred from the manual's parameter names,
 * units and the CorTuf values.  Pressure P = -tr(sigma)/3 positive in compression,
 * mu = rho/rho0 - 1 = 1/J - 1 compression positive.
 */
#ifndef NM_MATERIALS_AFC_H
#define NM_MATERIALS_AFC_H

#include "materials/consts.h"

/* EOS virgin loading curve P_load(mu) (physics.md 1.3.1 items 1-2):
 *   mu <= C7: Ke mu;   mu > C7: C6 + C x + D x^2 + S x^3, x = mu - C7. */
double nm_afc_eos_load(const nm_afc_const *c, double mu);
/* Its slope dP/dmu. */
double nm_afc_eos_load_slope(const nm_afc_const *c, double mu);
/* Unloading modulus K_u(mu_max) (1.3.1 item 3): Ke for mu_max <= C7, else
 *   lock-strain (default): Ke + (C9 - Ke) min(1, (mu_max - C7)/(C10 - C7))
 *   exponent:              Ke + (C9 - Ke) (1 - C7/mu_max)^C10 */
double nm_afc_unload_modulus(const nm_afc_const *c, double mu_max);
/* Tension cut-off T >= 0, P >= -T (1.3.1 item 4): PMIN (1 - D) (pmin_damage=scaled,
 * default) or PMIN (constant). */
double nm_afc_tension_cutoff(const nm_afc_const *c, double D);
/* EOS with compaction and unloading: P(mu) from the state mu_max (updated), the
 * cut-off applied; *dmu_p = the plastic volumetric strain increment (>= 0, only on the
 * compaction branch): mu_p(mu_max) = mu_max - P_load(mu_max)/K_u(mu_max). */
double nm_afc_eos(const nm_afc_const *c, double mu, double *mu_max, double D, double *dmu_p);
/* Volumetric strain at zero pressure on the unloading line of mu_max (0 below crush). */
double nm_afc_plastic_mu(const nm_afc_const *c, double mu_max);
/* The same without the tension cut-off (type 5, midm_cutoff=nominal). */
double nm_afc_eos_uncut(const nm_afc_const *c, double mu, double *mu_max, double *dmu_p);

/* Intact compressive-meridian strength (1.3.2): C1 - C2 exp(-AN P) (+ C4 max(P, 0)
 * with c4_role=pressure, default), floored at 0. */
double nm_afc_strength_intact(const nm_afc_const *c, double P);
/* Residual strength: C5 (1 - exp(-AN P)) (+ C4 max(P, 0)), floored at 0 (c5_role=residual,
 * default); c5_role=cap: the intact strength is capped at C5 (HJC's S_max) and the residual
 * is the intact strength less the cohesion C1 - C2 (HJC's A(1 - D) + B P^N). */
double nm_afc_strength_residual(const nm_afc_const *c, double P);
/* Damaged strength: sigma_u - D (sigma_u - sigma_r) when IFAIL = 1, sigma_u otherwise. */
double nm_afc_strength_damaged(const nm_afc_const *c, double P, double D);

/* Lode coordinate xi = cos(3 theta) = (3 sqrt3 / 2) J3 / J2^(3/2) of a deviator s
 * (Voigt), clamped to [-1, 1]: +1 triaxial extension, -1 triaxial compression (tension
 * positive); 0 for s = 0. */
double nm_afc_lode_xi(const double s[6]);
/* Willam-Warnke elliptic factor r(theta, psi), theta in [0, pi/3]: r(0) = psi (TXE),
 * r(pi/3) = 1 (TXC); convex for 0.5 <= psi <= 1. */
double nm_afc_lode_factor(double theta, double psi);
/* Extension ratio psi(P): precrit_role=linear (default) psi0 + (1 - psi0) min(1, max(P,0)/PRECRIT);
 * none: psi0. */
double nm_afc_extension_ratio(const nm_afc_const *c, double P);
/* Rate factor R = 1 + C3 ln(max(rate/rate0, 1)) (c3_role=rate, default); 1 for none. */
double nm_afc_rate_factor(const nm_afc_const *c, double rate);
/* Strain to failure eps_f(P) = max(D1 (P + PMIN), eps_f_min) (1.3.3). */
double nm_afc_strain_to_failure(const nm_afc_const *c, double P);
/* Artificial bulk viscosity q (1.3.5), added to P; 0 unless viscosity=on and tr D < 0:
 * q = rho h (Q2 h trD^2 - Q1 c trD), h = max(h, HMIN) (hmin_role=floor, default). */
double nm_afc_viscosity(const nm_afc_const *c, double rho, double h, double csound, double trD);

/* MIDM tension damage d_t(kappa) of a cell of size L (physics.md 2.3-2.4, reconstruction):
 * kappa = history maximum of the largest principal strain (mode I), threshold
 * kappa0 = Fc / E.  midm_law=exponential (default): energy-bridged,
 *     d = 1 - (kappa0/kappa) exp(-(kappa - kappa0)/kappa_f),  kappa_f = G_c/(L Fc) - kappa0/2,
 * so that the energy dissipated per unit volume to complete failure is G_c / L;
 * griffith: the dilute single-crack cell of physics.md 2.3, severed (d = 1) when the
 * crack reaches the cell size. */
double nm_midm_damage(const nm_afc_const *c, double kappa, double L);
/* midm_ligament=bounded: the tension damage of the cracked strength (1 - d~) Fc that bounds
 * the principal stresses, d~ = 1 - (1 - d) kappa / kappa0 in [0, 1], so that uniaxial
 * tension (1 - d~) Fc equals the law's (1 - d) E kappa (docs/notes/materials.md). */
double nm_midm_ligament_damage(const nm_afc_const *c, double d, double kappa);
/* kappa_f of the exponential law (<= 0: the cell is too large for G_c, brittle). */
double nm_midm_softening_strain(const nm_afc_const *c, double L);
/* sigma <- (1 - d) sigma+ + sigma- (principal split; closed cracks carry compression);
 * *s1 = largest principal value of the input. */
void nm_midm_degrade(const double sig_eff[6], double d, double out[6], double *s1);
/* The same on principal values: f_i = (1 - d) w_i for w_i > 0, w_i otherwise. */
void nm_midm_degrade_principal(const double w[3], double d, double f[3]);
/* out = sum_i f_i v_i v_i^T (Voigt), v_i = column i of V. */
void nm_sym_compose(const double f[3], const double V[9], double out[6]);
/* Eigenvalues (ascending) and eigenvectors (columns of V, row-major) of a symmetric
 * Voigt tensor, cyclic Jacobi. */
void nm_sym_eigen(const double s[6], double w[3], double V[9]);

#endif
