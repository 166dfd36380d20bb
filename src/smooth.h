/* smooth.h - smoothed shape-function data at the nodal integration points, shared by
 * SCNI (Voronoi cells, scni.c) and SNNI (cuboid cells, snni.c).
 *
 * For integration point L (= node L) and each node I whose shape function is non-zero
 * on L's cell:
 *     psi  = Psi_I(x_L)                                  (value at the node)
 *     grad = b_I(x_L) = (1/V_L) sum_faces int_face Psi_I n dGamma        (eq. 31)
 * stored as compressed rows (row L lists I ascending).
 */
#ifndef NM_SMOOTH_H
#define NM_SMOOTH_H

#include "neighbor.h"
#include "rkshape.h"

typedef struct {
    nm_csr nb;        /* row L: nodes I with non-zero smoothed gradient at L */
    double *psi;      /* [nnz] Psi_I(x_L) */
    double *grad;     /* [3*nnz] smoothed gradient b_I(x_L) */
    double *vol;      /* [n] integration weight V_L (cell volume) */
    double *rcond;    /* [n] smallest reciprocal condition number met on L's cell, or NULL */
    /* optional: the gradient stabilization of the one-point NSNI rows (nsni.h), for the
     * stable-step estimate: the symmetrized derivatives of the implicit gradients [6*nnz]
     * and per point the weight c V h^2 / 12 [n]; NULL when the rows carry none */
    double *hess;
    double *stab_w;
} nm_smooth;

void nm_smooth_free(nm_smooth *s);

#endif
