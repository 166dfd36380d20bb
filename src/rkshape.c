/* rkshape.c - reproducing kernel shape functions and their gradients, manual eqs. 1-10
 * (Chen et al. 1996).  Calls kernel.c (windows), linalg.c (Cholesky) and error.c.
 *
 * With the scaled monomial basis H_J = H((x - x_J)/s) (eq. 5, order NORDER, ordered
 * 1, x, y, z, xx, yy, zz, xy, yz, xz) and phi_J = phi_a(x - x_J) (eq. 3):
 *     M   = sum_J H_J H_J^T phi_J                        (eq. 9)
 *     b   = M^-1 H(0),  H(0) = e_0                       (eq. 8)
 *     Psi_J = b^T H_J phi_J = c_J phi_J,  c_J = H_J^T b  (eq. 10)
 * Scaling the basis by s multiplies M by a diagonal matrix on both sides and leaves Psi
 * unchanged; s (the mean support half-width of the neighbours) makes M of order one.
 *
 * Gradients (i = x, y, z), with H_J,i = dH_J/dx_i = (1/s) dH/dh_i at h = (x - x_J)/s.
 * Differentiating M b = e_0 gives M b_,i = -M_,i b, and
 *     M_,i b  = sum_J H_J,i Psi_J + sum_J H_J d_iJ phi_J + sum_J H_J c_J phi_J,i,
 *     Psi_J,i = H_J^T b_,i phi_J + d_iJ phi_J + c_J phi_J,i,     d_iJ = H_J,i^T b.
 * Two of these terms simplify exactly, because the entries of dH/dh_i are monomials
 * of order < NORDER, i.e. entries of H itself:
 *  (a) the Psi_J reproduce them (eq. 7), so sum_J H_J,i Psi_J = (1/s) dH/dh_i (0)
 *      = e_(1+i) / s  (0 for NORDER 0);
 *  (b) d_iJ = H_J^T beta_i for a fixed vector beta_i, so sum_J H_J d_iJ phi_J = M beta_i
 *      adds -beta_i to b_,i, whose share in Psi_J,i, -H_J^T beta_i phi_J, cancels the
 *      d_iJ phi_J term.  Hence, with  g_i = -M^-1 (e_(1+i)/s + sum_J H_J c_J phi_J,i),
 *     Psi_J,i = (H_J^T g_i) phi_J + c_J phi_J,i
 * (g_i = b_,i + beta_i).  Cost per call: one pass over the neighbours for M (lower
 * triangle only, nb(nb+1)/2 products each), one Cholesky factorization, 1 + 3
 * triangular solve pairs, and two O(nnb nb) passes for the gradients.
 *
 * Scratch layout of work[] (doubles), see nm_rk_work_size:
 *     H[nnb*nb]  phi[nnb]  dphi[3*nnb]  c[nnb]  L[nb*nb]  M[nb*nb]  b[nb]  r[3*nb]
 */
#include <stdio.h>
#include "rkshape.h"
#include "linalg.h"
#include "error.h"

/* Cholesky pivot threshold relative to the largest diagonal of the scaled moment
 * matrix: a smaller pivot means M is singular to working accuracy (about 12 digits of
 * cancellation, leaving at most ~4 significant digits in Psi). */
#define NM_RK_PIVOT_TOL 1e-12

static const char *const basis_name[NM_LA_MAX] = {
    "1", "x", "y", "z", "xx", "yy", "zz", "xy", "yz", "xz"
};

int nm_rk_init(nm_rk *rk, int norder, int ispline)
{
    static const int nbasis_of_order[3] = { 1, 4, 10 };
    if (norder < 0 || norder > 2) return -1;
    if (nm_kernel_from_ispline(ispline, &rk->kern) != 0) return -1;
    rk->norder = norder;
    rk->nbasis = nbasis_of_order[norder];
    return 0;
}

int nm_rk_work_size(const nm_rk *rk, int nnb)
{
    int nb = rk->nbasis;
    if (nnb < 0) nnb = 0;
    return nnb * (nb + 5) + 2 * nb * nb + 4 * nb;
}

/* Monomials of eq. 5 at the scaled offset h. */
static void basis_values(int norder, const double h[3], double *H)
{
    H[0] = 1.0;
    if (norder < 1) return;
    H[1] = h[0]; H[2] = h[1]; H[3] = h[2];
    if (norder < 2) return;
    H[4] = h[0] * h[0]; H[5] = h[1] * h[1]; H[6] = h[2] * h[2];
    H[7] = h[0] * h[1]; H[8] = h[1] * h[2]; H[9] = h[0] * h[2];
}

static double dot(int n, const double *u, const double *v)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++) s += u[i] * v[i];
    return s;
}

int nm_rk_eval(const nm_rk *rk, const double x[3], int nnb, const int *nb_idx,
               const double *X, const double *a, double *psi, double *dpsi,
               int want_rcond, nm_rkdiag *diag, double *work)
{
    const int nb = rk->nbasis, norder = rk->norder;
    double *H = work;
    double *phi = H + (size_t)nnb * nb;
    double *dphi = phi + nnb;
    double *c = dphi + 3 * (size_t)nnb;
    double *L = c + nnb;
    double *M = L + nb * nb;
    double *b = M + nb * nb;
    double *r = b + nb;
    double s = 0.0, inv_s;
    int i, j, k, info, npos = 0;

    if (diag) { diag->rcond = -1.0; diag->fail_column = -1; }
    if (nnb < nb) {
        /* rank M <= nnb: column nnb is the first one that cannot get a pivot */
        if (diag) diag->fail_column = nnb;
        return nm_fail(NULL, 0, "moment matrix singular at (%.6g, %.6g, %.6g): %d "
                       "neighbours, fewer than the %d basis functions of NORDER %d",
                       x[0], x[1], x[2], nnb, nb, norder);
    }

    /* length scale of the basis: mean over the neighbours of the largest half-width
     * (the radius for a spherical support) */
    for (k = 0; k < nnb; k++) {
        const double *aj = a + 3 * (size_t)nb_idx[k];
        double m = aj[0];
        if (!rk->kern.spherical) {
            if (aj[1] > m) m = aj[1];
            if (aj[2] > m) m = aj[2];
        }
        s += m;
    }
    s /= (double)nnb;
    if (!(s > 0.0))
        return nm_fail(NULL, 0, "moment matrix at (%.6g, %.6g, %.6g): support sizes "
                       "must be positive, mean half-width is %g", x[0], x[1], x[2], s);
    inv_s = 1.0 / s;

    /* pass 1: windows, basis, and the lower triangle of M (eq. 9), accumulated in
     * locals (packed by rows) so that the compiler can keep them in registers */
    {
        double m[NM_LA_MAX * (NM_LA_MAX + 1) / 2];
        int np = nb * (nb + 1) / 2, q;
        for (q = 0; q < np; q++) m[q] = 0.0;
        for (k = 0; k < nnb; k++) {
            const double *xj = X + 3 * (size_t)nb_idx[k];
            double z[3], h[3], hk[NM_LA_MAX], pk, *Hk = H + (size_t)k * nb;
            z[0] = x[0] - xj[0]; z[1] = x[1] - xj[1]; z[2] = x[2] - xj[2];
            pk = nm_window(&rk->kern, z, a + 3 * (size_t)nb_idx[k],
                           dpsi ? dphi + 3 * (size_t)k : NULL);
            phi[k] = pk;
            h[0] = z[0] * inv_s; h[1] = z[1] * inv_s; h[2] = z[2] * inv_s;
            basis_values(norder, h, hk);
            for (i = 0; i < nb; i++) Hk[i] = hk[i];
            if (!(pk > 0.0)) continue;
            npos++;
            if (nb == 4) {                      /* linear basis, hk[0] = 1 */
                double w1 = hk[1] * pk, w2 = hk[2] * pk, w3 = hk[3] * pk;
                m[0] += pk;
                m[1] += w1; m[2] += w1 * hk[1];
                m[3] += w2; m[4] += w2 * hk[1]; m[5] += w2 * hk[2];
                m[6] += w3; m[7] += w3 * hk[1]; m[8] += w3 * hk[2]; m[9] += w3 * hk[3];
            } else {
                for (i = 0, q = 0; i < nb; i++) {
                    double w = hk[i] * pk;
                    for (j = 0; j <= i; j++, q++) m[q] += w * hk[j];
                }
            }
        }
        for (i = 0, q = 0; i < nb; i++)
            for (j = 0; j <= i; j++, q++) L[i * nb + j] = m[q];
    }
    if (want_rcond) {
        for (i = 0; i < nb; i++)
            for (j = 0; j <= i; j++) M[i * nb + j] = M[j * nb + i] = L[i * nb + j];
    }

    info = nm_chol_factor(nb, L, NM_RK_PIVOT_TOL);
    if (info != 0) {
        int col = -1 - info;
        if (diag) diag->fail_column = col;
        return nm_fail(NULL, 0, "moment matrix singular or badly conditioned at "
                       "(%.6g, %.6g, %.6g): %d neighbours (%d with phi > 0), pivot %d "
                       "(basis function %s) of %d below %g of the largest diagonal, "
                       "NORDER %d, ISPLINE %d",
                       x[0], x[1], x[2], nnb, npos, col, basis_name[col], nb,
                       NM_RK_PIVOT_TOL, norder,
                       rk->kern.degree + (rk->kern.spherical ? 5 : 0));
    }
    if (want_rcond && diag) diag->rcond = nm_chol_rcond(nb, M, L);

    /* b = M^-1 H(0)  (eq. 8) */
    b[0] = 1.0;
    for (i = 1; i < nb; i++) b[i] = 0.0;
    nm_chol_solve(nb, L, b);

    /* pass 2: Psi_J = (H_J^T b) phi_J  (eq. 10) */
    for (k = 0; k < nnb; k++) {
        c[k] = dot(nb, H + (size_t)k * nb, b);
        psi[k] = c[k] * phi[k];
    }
    if (!dpsi) return NM_OK;

    /* r_i = M_,i b without its d-terms (they cancel, see the top comment):
     * r_i = e_(1+i) / s + sum_J H_J c_J phi_J,i */
    for (i = 0; i < 3 * nb; i++) r[i] = 0.0;
    if (norder > 0)
        for (i = 0; i < 3; i++) r[i * nb + 1 + i] = inv_s;
    for (k = 0; k < nnb; k++) {
        const double *Hk = H + (size_t)k * nb, *g = dphi + 3 * (size_t)k;
        double *rx = r, *ry = r + nb, *rz = r + 2 * nb;
        double wx = c[k] * g[0], wy = c[k] * g[1], wz = c[k] * g[2];
        if (!(phi[k] > 0.0)) continue;
        for (j = 0; j < nb; j++) {
            rx[j] += Hk[j] * wx; ry[j] += Hk[j] * wy; rz[j] += Hk[j] * wz;
        }
    }
    /* g_i = -M^-1 r_i (stored in r) */
    for (i = 0; i < 3; i++) {
        double *ri = r + i * nb;
        nm_chol_solve(nb, L, ri);
        for (j = 0; j < nb; j++) ri[j] = -ri[j];
    }

    /* pass 3: Psi_J,i = (H_J^T g_i) phi_J + c_J phi_J,i */
    for (k = 0; k < nnb; k++) {
        const double *Hk = H + (size_t)k * nb, *g = dphi + 3 * (size_t)k;
        if (!(phi[k] > 0.0)) {
            dpsi[3 * k] = dpsi[3 * k + 1] = dpsi[3 * k + 2] = 0.0;
            continue;
        }
        for (i = 0; i < 3; i++)
            dpsi[3 * k + i] = dot(nb, Hk, r + i * nb) * phi[k] + c[k] * g[i];
    }
    return NM_OK;
}
