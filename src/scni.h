/* scni.h - stabilized conforming nodal integration (Chen et al. 2001), manual
 * eqs. 29-31: smoothed gradients by quadrature on the faces of the Voronoi cells.
 * Each polygonal face is split into triangles from its centroid and each triangle is
 * integrated with a 3-point rule (exact for quadratics), so a linear field is
 * differentiated exactly whenever the RK basis reproduces it (linear patch test). */
#ifndef NM_SCNI_H
#define NM_SCNI_H

#include "cells.h"
#include "smooth.h"

/* Build the smoothed data for n nodes at X[3n] with supports a[3n] on cells c.
 * want_rcond: fill s->rcond (costs a condition estimate per quadrature point).
 * An error names the node, its neighbour count and its support size. */
int nm_scni_build(const nm_rk *rk, int n, const double *X, const double *a,
                  const nm_cells *c, int want_rcond, nm_smooth *s);

#endif
