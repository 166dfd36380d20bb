/* elastic.c - linear elastic material, type 1 (manual Table 1: E, NU, RHO, DAMP).
 *
 * Hypoelastic update in the Hughes-Winget rotated frame (force.c rotates sigma_n):
 *     sigma_{n+1} = sigma_rot + lambda tr(deps) I + 2 G deps
 * with tensor shear components in deps.  No history variables. */
#include <math.h>
#include <stdio.h>
#include "error.h"
#include "material.h"


int nm_elastic_constants(nm_material *m, double E, double nu, double rho, double damp,
                         char *err, int errlen)
{
    if (!(E > 0.0)) { snprintf(err, (size_t)errlen, "Young's modulus E must be > 0, found %g", E); return NM_ERR; }
    if (!(nu > -1.0 && nu < 0.5)) { snprintf(err, (size_t)errlen, "Poisson's ratio NU must lie in (-1, 0.5), found %g", nu); return NM_ERR; }
    if (!(rho > 0.0)) { snprintf(err, (size_t)errlen, "density RHO must be > 0, found %g", rho); return NM_ERR; }
    if (!(damp >= 0.0)) { snprintf(err, (size_t)errlen, "damping DAMP must be >= 0, found %g", damp); return NM_ERR; }
    m->E = E;
    m->nu = nu;
    m->rho = rho;
    m->damp = damp;
    m->G = E / (2.0 * (1.0 + nu));
    m->K = E / (3.0 * (1.0 - 2.0 * nu));
    m->lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    m->c_dil = sqrt((m->lambda + 2.0 * m->G) / rho);
    return NM_OK;
}

static int elastic_setup(nm_material *m, char *err, int errlen)
{
    /* Table 1 order: E, NU, RHO, DAMP */
    return nm_elastic_constants(m, m->param[0], m->param[1], m->param[2], m->param[3], err, errlen);
}

static int elastic_update(const nm_material *m, const nm_matctx *ctx, const double deps[6],
                          double sig[6], double *hist)
{
    double lam_tr = m->lambda * (deps[0] + deps[1] + deps[2]);
    double g2 = 2.0 * m->G;
    (void)ctx;
    (void)hist;
    sig[0] += lam_tr + g2 * deps[0];
    sig[1] += lam_tr + g2 * deps[1];
    sig[2] += lam_tr + g2 * deps[2];
    sig[3] += g2 * deps[3];
    sig[4] += g2 * deps[4];
    sig[5] += g2 * deps[5];
    return NM_OK;
}

static double elastic_wave_speed(const nm_material *m, const double *hist)
{
    (void)hist;
    return m->c_dil;
}

static const nm_param_info elastic_params[4] = {
    { "E", "Young's modulus", NM_PU_STRESS },
    { "NU", "Poisson's ratio", NM_PU_DIMLESS },
    { "RHO", "Density", NM_PU_DENSITY },
    { "DAMP", "Mass proportional damping", NM_PU_RATE } };

const nm_material_class nm_mat_elastic = {
    "linear elastic", NM_MAT_ELASTIC, "linear elastic (Table 1)",
    4, elastic_params, 0, -1, -1, -1, 0, NULL,
    elastic_setup, NULL, NULL, elastic_update, elastic_wave_speed, NULL
};
