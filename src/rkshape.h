/* rkshape.h - reproducing kernel shape functions, manual eqs. 1-10 (and 13-18: the
 * semi-Lagrangian functions are the same construction on current coordinates).
 *
 *   Psi_I(x) = H^T(0) M^-1(x) H(x - x_I) phi_a(x - x_I)                    (eq. 10)
 *   M(x)     = sum_J H(x - x_J) H^T(x - x_J) phi_a(x - x_J)                (eq. 9)
 *
 * The monomial basis H is evaluated on (x - x_I)/s with a length scale s (the mean
 * support half-width of the neighbours) so that M is well scaled; this leaves Psi
 * unchanged.  Gradients use  b = M^-1 H(0),  M b_,i = -M_,i b.
 */
#ifndef NM_RKSHAPE_H
#define NM_RKSHAPE_H

#include "kernel.h"

typedef struct {
    int norder;       /* 0, 1 or 2 (NORDER) */
    int nbasis;       /* 1, 4 or 10 */
    nm_kernel kern;
} nm_rk;

/* Diagnostics of one evaluation, for error messages and --check statistics. */
typedef struct {
    double rcond;     /* reciprocal 1-norm condition number of the scaled moment matrix
                         (computed only when requested, else -1) */
    int fail_column;  /* Cholesky column that failed, -1 when none */
} nm_rkdiag;

int nm_rk_init(nm_rk *rk, int norder, int ispline);   /* 0 ok, -1 bad arguments */

/* Scratch space (doubles) needed by nm_rk_eval for nnb neighbours. */
int nm_rk_work_size(const nm_rk *rk, int nnb);

/* Shape functions at x over the nnb nodes nb[] (indices into X and a, 3 per node).
 * psi[k] = Psi_{nb[k]}(x); if dpsi != NULL, dpsi[3k+d] = d Psi / d x_d.
 * want_rcond: also estimate the condition number into diag->rcond.
 * Returns NM_OK, or NM_ERR with a message "moment matrix singular ..." that the caller
 * extends with the node's identity (the function does not know it). */
int nm_rk_eval(const nm_rk *rk, const double x[3], int nnb, const int *nb,
               const double *X, const double *a, double *psi, double *dpsi,
               int want_rcond, nm_rkdiag *diag, double *work);

#endif
