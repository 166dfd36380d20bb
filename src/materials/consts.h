/* consts.h - the typed derived constants of each material model (members of the union
 * nm_material.k in material.h).  Each struct is filled by its model's setup and read only
 * by that model's file; a new model adds its struct here and a member to the union.
 * All values in SI (the AFC's CONVERT already applied). */
#ifndef NM_MATERIALS_CONSTS_H
#define NM_MATERIALS_CONSTS_H

/* J2 plasticity, type 3 (j2.c): Table 3 decoded (docs/notes/j2.md). */
typedef struct {
    double beta, H, yield, ce1, ftol;
    int power;          /* 1: power law (CE1 != 1), 0: bilinear */
    double hiso, hkin;  /* bilinear isotropic and kinematic slopes */
    double c;           /* power law: (1 - BETA) H */
    double tolf;        /* FTOL sqrt(2/3) YIELD */
} nm_j2_const;

/* Drucker-Prager with damage, type 2 (drucker_prager.c). */
typedef struct {
    double B, XH, XK, A, BB;
    int damage_law;     /* option dp_damage_law: 0 threshold-exponential, 1 weibull, 2 saturating */
    int damage_apply;   /* option dp_damage_apply: 0 cohesion, 1 effective-stress */
} nm_dp_const;

/* AFC macroscale / multiscale, types 4 and 5 (afc.c, afc_parts.c, midm.c).
 * A reconstruction (docs/physics.md 1.3, docs/notes/materials.md). */
typedef struct {
    /* Table 4 in SI */
    double G, C1, C2, C3, C4, C5, Q1, Q2, PMIN, C6, C7, C, D, S, C9, C10, D1, AN;
    double psi0;        /* TXETXCR */
    double precrit, hmin, Fc;
    int idam, ifail;
    int multiscale;     /* type 5 */
    /* derived */
    double Ke;          /* elastic bulk modulus C6/C7 */
    double E;           /* Young's modulus from Ke and G (MIDM) */
    /* options (names in afc.c; defaults in README and docs/notes/materials.md) */
    int c3_role;        /* 0 rate (R = 1 + C3 ln(rate)), 1 none */
    int c4_role;        /* 0 pressure (+ C4 P on the surfaces), 1 none */
    int c5_role;        /* 0 residual (C5 the residual asymptote), 1 cap (C5 caps the intact surface) */
    int c10_role;       /* 0 lock-strain (K_u linear in mu_max up to C10), 1 exponent */
    int precrit_role;   /* 0 linear (psi rises to 1 at P = PRECRIT), 1 none */
    int hmin_role;      /* 0 floor (h = max(h, HMIN)), 1 ignore */
    int viscosity;      /* 0 off (the CorTuf run), 1 on */
    int pmin_damage;    /* 0 scaled (cut-off -PMIN (1 - D)), 1 constant */
    double eps_f_min;   /* floor of the strain to failure (HJC EFMIN) */
    double rate0;       /* reference strain rate of the C3 law, 1/s */
    double gc;          /* MIDM fracture energy G_c, J/m^2 */
    int midm_law;       /* 0 exponential (energy-bridged), 1 griffith (dilute cell, physics.md 2.3) */
    int midm_cutoff;    /* type 5: 0 nominal (PMIN on the degraded stress), 1 effective */
    int midm_surface;   /* type 5: 0 nominal (the surface bounds the degraded stress), 1 effective */
    int midm_ligament;  /* type 5: 0 bounded (a cracked point's principal stresses <= (1 - d_t) Fc,
                         * crack-opening strain kept, closed at no stress), 1 unbounded (the split
                         * of sessions 6-8) */
} nm_afc_const;

#endif
