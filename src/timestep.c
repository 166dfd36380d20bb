/* timestep.c - see timestep.h.
 *
 * K w is applied matrix-free with the small-strain elastic operator of the SCNI
 * discretization: eps_L = sym(sum_I w_I (x) b_I(X_L)), sigma_L = lambda tr(eps) I + 2 G eps,
 * (K w)_I = sum_L V_L sigma_L b_I(X_L).  The Rayleigh quotient w.Kw / w.Mw of the power
 * iterate approaches omega_max^2 from below; iterations stop when it changes by less
 * than 1e-4 relative (at most 300).  The caller applies a safety factor. */
#include <math.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "timestep.h"

static void apply_stiffness(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                            const double *w, double *kw)
{
    int L, k, n = m->n;
    memset(kw, 0, 3 * (size_t)n * sizeof(double));
    for (L = 0; L < n; L++) {
        const nm_material *mat = &mats[m->mat[L]];
        double G[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, e[6], s[6], tr;
        for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) {
            const double *wi = w + 3 * sm->nb.idx[k], *g = sm->grad + 3 * k;
            int i;
            for (i = 0; i < 3; i++) {
                G[3 * i + 0] += wi[i] * g[0];
                G[3 * i + 1] += wi[i] * g[1];
                G[3 * i + 2] += wi[i] * g[2];
            }
        }
        e[0] = G[0]; e[1] = G[4]; e[2] = G[8];
        e[3] = 0.5 * (G[1] + G[3]); e[4] = 0.5 * (G[5] + G[7]); e[5] = 0.5 * (G[2] + G[6]);
        tr = mat->lambda * (e[0] + e[1] + e[2]);
        for (k = 0; k < 3; k++) s[k] = tr + 2.0 * mat->G * e[k];
        for (k = 3; k < 6; k++) s[k] = 2.0 * mat->G * e[k];
        for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) {
            const double *g = sm->grad + 3 * k;
            double *f = kw + 3 * sm->nb.idx[k], V = sm->vol[L];
            f[0] += V * (s[0] * g[0] + s[3] * g[1] + s[5] * g[2]);
            f[1] += V * (s[3] * g[0] + s[1] * g[1] + s[4] * g[2]);
            f[2] += V * (s[5] * g[0] + s[4] * g[1] + s[2] * g[2]);
        }
    }
}

static void remove_constrained(const nm_model *m, double *w)
{
    int k;
    for (k = 0; k < 3 * m->n; k++)
        if (m->dof[k] != NM_DOF_FREE) w[k] = 0.0;
}

static int power_iteration(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                           double *mode, nm_dtinfo *info);

int nm_stable_timestep(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                       nm_dtinfo *info)
{
    return power_iteration(sm, m, mats, NULL, info);
}

int nm_stable_timestep_warm(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                            double *mode, nm_dtinfo *info)
{
    return power_iteration(sm, m, mats, mode, info);
}

static int power_iteration(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                           double *mode, nm_dtinfo *info)
{
    int n = m->n, k, it, best = 0, warm = 0;
    double *w = nm_alloc(6 * (size_t)n, sizeof(double), "time-step power iteration");
    double *kw = w + 3 * (size_t)n;
    double lambda = 0.0, prev = -1.0, bestval = -1.0;
    unsigned long seed = 12345UL;
    if (mode)
        for (k = 0; k < 3 * n && !warm; k++) warm = mode[k] != 0.0;
    for (k = 0; k < 3 * n; k++) {   /* deterministic pseudo-random start, or the old mode */
        seed = seed * 1103515245UL + 12345UL;
        w[k] = warm ? mode[k] : (double)((seed >> 16) & 0x7fff) / 32768.0 - 0.5;
    }
    remove_constrained(m, w);
    for (it = 1; it <= 300; it++) {
        double wkw = 0.0, wmw = 0.0, norm = 0.0;
        apply_stiffness(sm, m, mats, w, kw);
        remove_constrained(m, kw);
        for (k = 0; k < 3 * n; k++) {
            double mk = m->mass[k / 3];
            wkw += w[k] * kw[k];
            wmw += mk * w[k] * w[k];
        }
        if (!(wmw > 0.0)) break;   /* everything constrained */
        lambda = wkw / wmw;
        for (k = 0; k < 3 * n; k++) {
            w[k] = kw[k] / m->mass[k / 3];
            norm += m->mass[k / 3] * w[k] * w[k];
        }
        if (!(norm > 0.0)) break;
        norm = 1.0 / sqrt(norm);
        for (k = 0; k < 3 * n; k++) w[k] *= norm;
        if (it > 20 && fabs(lambda - prev) <= 1e-4 * lambda) break;
        if (warm && it >= 5 && fabs(lambda - prev) <= 1e-3 * lambda) break;
        if (warm && it >= 20) break;   /* re-estimated often: a warm start needs few */
        prev = lambda;
    }
    if (mode) memcpy(mode, w, 3 * (size_t)n * sizeof(double));
    for (k = 0; k < n; k++) {
        double v = m->mass[k] * (w[3 * k] * w[3 * k] + w[3 * k + 1] * w[3 * k + 1] + w[3 * k + 2] * w[3 * k + 2]);
        if (v > bestval) { bestval = v; best = k; }
    }
    nm_free(w);
    if (!(lambda > 0.0) || !isfinite(lambda))
        return nm_fail(NULL, 0, "cannot estimate the stable time step: the stiffness operator has no positive mode "
                                "(lambda = %g); check materials and constraints", lambda);
    info->omega_max = sqrt(lambda);
    info->dt_crit = 2.0 / info->omega_max;
    info->node = best;
    info->iterations = it;
    return NM_OK;
}
