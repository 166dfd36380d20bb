/* force.c - internal force of the Lagrangian RKPM discretization with SCNI.
 *
 * Updated-Lagrangian kinematics with Lagrangian shape functions (manual eq. 12): the
 * smoothed gradients b_I(X_L) were built once on the initial configuration (scni.c), so
 *     F_L = I + sum_I d_I (x) b_I(X_L)                       (F_ij = delta_ij + d_iI b_jI)
 * and the spatial gradient is b_I F^-1 (eq. 12).  The internal force of eq. 27,
 *     f_I = sum_L B_I^T(x_L) sigma_L V_L,
 * written with eq. 12 and V_L = J_L V0_L, is the same as
 *     f_iI = sum_L V0_L P_ij(L) b_jI(X_L),   P = J sigma F^-T,
 * which is what is computed: pass 1 (strain and stress) gathers F at every point and
 * updates the stress; pass 2 (force assembly) scatters P b to the nodes in a fixed order
 * (deterministic).
 */
#include <math.h>
#include <string.h>
#include "error.h"
#include "kinematics.h"
#include "solver.h"
#include "timers.h"

/* F = I + sum_k d_{nb[k]} (x) grad_k over row L. */
static void gather_deformation_gradient(const nm_smooth *sm, int L, const double *d, double F[9])
{
    int k, i;
    memset(F, 0, 9 * sizeof(double));
    for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) {
        const double *dI = d + 3 * sm->nb.idx[k];
        const double *g = sm->grad + 3 * k;
        for (i = 0; i < 3; i++) {
            F[3 * i + 0] += dI[i] * g[0];
            F[3 * i + 1] += dI[i] * g[1];
            F[3 * i + 2] += dI[i] * g[2];
        }
    }
    F[0] += 1.0;
    F[4] += 1.0;
    F[8] += 1.0;
}

/* Hughes-Winget update of point L from F_old (stored) to F_new. */
static int update_point(nm_solver *s, int L, const double Fnew[9])
{
    const nm_material *mat = &s->mats[s->mdl->mat[L]];
    double *Fold = s->F + 9 * L;
    double *sig = s->sig + 6 * L, *eps = s->eps + 6 * L;
    double deps[6], Q[9];
    nm_matctx ctx;
    int k;
    double J = Fnew[0] * (Fnew[4] * Fnew[8] - Fnew[5] * Fnew[7])
             - Fnew[1] * (Fnew[3] * Fnew[8] - Fnew[5] * Fnew[6])
             + Fnew[2] * (Fnew[3] * Fnew[7] - Fnew[4] * Fnew[6]);
    if (!(J > 0.0))
        return nm_fail(NULL, 0, "inverted volume at node %d (step %d, t = %.6g): det F = %.6g",
                       L + 1, s->step, s->t, J);
    if (nm_hw_increment(Fold, Fnew, deps, Q) != 0)
        return nm_fail(NULL, 0, "singular mid-step deformation gradient at node %d (step %d)",
                       L + 1, s->step);
    nm_rotate_voigt(Q, sig);
    nm_rotate_voigt(Q, eps);
    for (k = 0; k < 6; k++) eps[k] += deps[k];
    ctx.dt = s->dt;
    ctx.J = J;
    ctx.h = cbrt(s->sm->vol[L]);
    ctx.Q = Q;
    if (mat->cls->update(mat, &ctx, deps, sig, s->hist ? s->hist + s->hist_off[L] : NULL) != NM_OK)
        return nm_fail(NULL, 0, "material update failed at node %d (step %d, t = %.6g)",
                       L + 1, s->step, s->t);
    for (k = 0; k < 6; k++)
        if (!isfinite(sig[k]))
            return nm_fail(NULL, 0, "non-finite stress at node %d (step %d, t = %.6g)",
                           L + 1, s->step, s->t);
    memcpy(Fold, Fnew, 9 * sizeof(double));
    return NM_OK;
}

static void scatter_forces(const nm_smooth *sm, int n, const double *P, double *fint)
{
    int L, k;
    memset(fint, 0, 3 * (size_t)n * sizeof(double));
    for (L = 0; L < n; L++) {
        const double *PL = P + 9 * L;
        double V0 = sm->vol[L];
        for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) {
            const double *g = sm->grad + 3 * k;
            double *f = fint + 3 * sm->nb.idx[k];
            f[0] += V0 * (PL[0] * g[0] + PL[1] * g[1] + PL[2] * g[2]);
            f[1] += V0 * (PL[3] * g[0] + PL[4] * g[1] + PL[5] * g[2]);
            f[2] += V0 * (PL[6] * g[0] + PL[7] * g[1] + PL[8] * g[2]);
        }
    }
}

int nm_force_lagrangian(nm_solver *s, const double *d, double *fint)
{
    int L;
    nm_timer_start(NM_T_STRESS);
    for (L = 0; L < s->n; L++) {
        double Fnew[9];
        gather_deformation_gradient(s->sm, L, d, Fnew);
        if (update_point(s, L, Fnew) != NM_OK) {
            nm_timer_stop(NM_T_STRESS);
            return NM_ERR;
        }
        nm_piola_from_cauchy(s->F + 9 * L, s->sig + 6 * L, s->P + 9 * L);
    }
    nm_timer_stop(NM_T_STRESS);
    nm_timer_start(NM_T_FORCE);
    scatter_forces(s->sm, s->n, s->P, fint);
    nm_timer_stop(NM_T_FORCE);
    return NM_OK;
}
