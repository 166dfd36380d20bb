/* hull.h - 3-D convex hull of a point set, as the set of its facet planes.
 *
 * Used by voronoi.c: the cells of a body are clipped to the convex hull of the body's
 * nodes.  Lattices have many coplanar points (a box face, the side of a cylinder made
 * of rings), so each facet is a maximal plane: every point within the tolerance of it
 * belongs to it, and no two planes of the result coincide.  The facet polygon (the 2-D
 * hull of the points in the plane, counter-clockwise seen from outside, collinear
 * points dropped) is kept for the volume and for tests.
 */
#ifndef NM_HULL_H
#define NM_HULL_H

typedef struct {
    int nplane;
    double *n;        /* [3*nplane] outward unit normals */
    double *d;        /* [nplane] offsets: a point x is inside when n.x <= d */
    int *poly_off;    /* [nplane+1] */
    int *poly;        /* [poly_off[nplane]] point numbers (into the X given to build) */
    double tol;       /* distance tolerance used: 1e-10 times the bounding-box diagonal */
    double lo[3], hi[3];   /* bounding box of the points */
} nm_hull;

/* Hull of the np points X[3*idx[k]] (k < np), or of X[0..3np-1] when idx is NULL.
 * label names the point set in messages ("body 2").  Points that are all coplanar,
 * collinear or coincident (zero volume) are an error naming label. */
int nm_hull_build(const double *X, int np, const int *idx, const char *label, nm_hull *h);

/* Volume enclosed by the facet polygons (divergence theorem). */
double nm_hull_volume(const nm_hull *h, const double *X);

/* Largest n.x - d over the planes: <= 0 inside, > 0 outside (the distance to the
 * nearest violated plane's side). */
double nm_hull_excess(const nm_hull *h, const double x[3]);

void nm_hull_free(nm_hull *h);

#endif
