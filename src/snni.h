/* snni.h - stabilized non-conforming nodal integration (SNNI, manual Fig. 14, eqs. 29-31)
 * on the current configuration, for the semi-Lagrangian path.
 *
 * Point L's smoothing cell is the cube of side h_L centred on x_L (axis-aligned).  The
 * boundary integral of eq. 31 is taken with one point per face, at the face centre
 * x_L +- (h_L/2) e_d (physics.md 5.2), so with A_f = h^2 and V = h^3
 *     b_Id(x_L) = (1/V_L) sum_f Psi_I(x_f) n_fd A_f = (Psi_I(x_L + h/2 e_d) - Psi_I(x_L - h/2 e_d)) / h
 * and Psi_I(x_L) is kept for nodal values and contact.  The 7 points of a cell are
 * evaluated together; node I is in L's row when its support covers at least one of them.
 *
 * Sub-cell operator (for the optional stabilization, force_semilag.c): splitting the cube
 * into two halves along d, the half-cell gradients along d are (Psi(+d) - Psi(0))/(h/2)
 * and (Psi(0) - Psi(-d))/(h/2); their half difference
 *     q_Id = (Psi_I(x_L + h/2 e_d) - 2 Psi_I(x_L) + Psi_I(x_L - h/2 e_d)) / h
 * is what the stabilization penalizes.  sum_I q_Id p(x_I) = 0 for every linear p.
 *
 * Coverage: node I covers point p when |(p_d - x_Id) * ainv_Id| < 1 in every direction
 * (rectangular; ainv = 1/a) or |p - x_I| < a_I (spherical, nm_in_support).
 * nm_snni_covers is that test, so that a brute-force reference uses the very same one.
 */
#ifndef NM_SNNI_H
#define NM_SNNI_H

#include "rkshape.h"
#include "smooth.h"

typedef struct nm_snni_ws nm_snni_ws;

/* Workspace for rows of up to cap candidates (grows on demand; no allocation when the
 * capacity suffices).  NULL on a bad kernel. */
nm_snni_ws *nm_snni_ws_create(const nm_rk *rk, int cap);
void nm_snni_ws_destroy(nm_snni_ws *w);

/* 1 when node I (position xI, half-widths aI, inverse half-widths ainvI) covers p. */
int nm_snni_covers(const nm_kernel *k, const double p[3], const double xI[3],
                   const double aI[3], const double ainvI[3]);

/* The 7 evaluation points of a cell: p[0] = centre, p[1 + 2d] = centre - h/2 e_d,
 * p[2 + 2d] = centre + h/2 e_d. */
void nm_snni_points(const double xc[3], double h, double p[7][3]);

/* Row of point L (cell centre xc, side h) over the ncand candidate nodes cand[]
 * (ascending).  x, a, ainv: positions, half-widths and their inverses of all nodes
 * [3n].  Writes the row (ascending, a subset of cand) into nb[], Psi_I(x_L) into psi[],
 * b_I into grad[3k] and, when q != NULL, the sub-cell operator into q[3k]; *nnb its
 * length.  The output arrays need room for ncand entries.  If rcond != NULL it
 * receives the smallest reciprocal condition number of the 7 moment matrices (costly).
 * NM_ERR when a moment matrix is singular (message names the point, not the node). */
int nm_snni_row(nm_snni_ws *w, const double xc[3], double h, int ncand, const int *cand,
                const double *x, const double *a, const double *ainv,
                int *nb, double *psi, double *grad, double *q, int *nnb, double *rcond);

/* Smoothed data of n points at x [3n] with cell volumes vol [n] (side vol^(1/3)) from a
 * fresh neighbour search: the initial configuration's operator (time step, --check
 * statistics, tests), SNNI's 7-point gradients, or with one_point the implicit gradients
 * of the one-point NSNI rows (nsni.h), with their gradient stabilization of coefficient
 * stab_coef for the stable step when stab_coef > 0 (s->hess, s->stab_w).  s->vol holds
 * the volumes. */
int nm_snni_build(const nm_rk *rk, int n, const double *x, const double *a, const double *vol,
                  int want_rcond, int one_point, double stab_coef, nm_smooth *s);

#endif
