/* voronoi.h - the project's own 3-D Voronoi construction for SCNI (manual eqs. 29-31,
 * Fig. 13).
 *
 * Each node's cell is built by clipping a starting box with the bisecting half-spaces
 * {x : (x - x_L).(x_J - x_L) <= |x_J - x_L|^2 / 2} of its neighbours J of the same
 * body, taken in order of distance until the security radius (twice the distance to
 * the cell's farthest vertex) is passed, so the cell is exact.  The cell is then
 * clipped to the domain: the convex hull of the body's nodes.  A non-convex body is
 * filled to its hull (the cells of nodes near a re-entrant boundary extend over the gap);
 * --check and the build report the total cell volume so the user can see it.
 */
#ifndef NM_VORONOI_H
#define NM_VORONOI_H

#include "cells.h"

/* Build cells for n nodes X[3n]; body[n] groups nodes into separately tiled bodies
 * (cells never cross bodies).  Fills c (all fields, nbr included). */
int nm_voronoi_build(int n, const double *X, const int *body, nm_cells *c);

#endif
