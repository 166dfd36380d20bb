/* neighbor.h - neighbour search by cell lists (bucket search), O(N).
 *
 * Node I covers a point x when x lies in I's kernel support (per-node half-widths
 * a[3I..3I+2], rectangular or spherical, see kernel.h).  The grid's bucket size is the
 * largest support extent, so a query visits the 27 buckets around x.  Results are
 * compressed rows (offset[n+1], index[]) built by a count pass and a fill pass, so
 * nothing can overflow; each row is sorted ascending (deterministic order).
 */
#ifndef NM_NEIGHBOR_H
#define NM_NEIGHBOR_H

#include "kernel.h"

typedef struct {
    int n;        /* rows */
    int *off;     /* [n+1] */
    int *idx;     /* [off[n]] */
} nm_csr;

typedef struct nm_grid nm_grid;

/* Bin n nodes at X[3n] with support half-widths a[3n] (a may be NULL for a pure point
 * grid; then cell = the given cell size).  cell <= 0 means "largest support extent". */
nm_grid *nm_grid_build(int n, const double *X, const double *a, const nm_kernel *k, double cell);
void nm_grid_destroy(nm_grid *g);

/* Nodes whose support covers x, ascending; writes at most max of them into out and
 * returns the total count (call again with a larger buffer if it exceeds max). */
int nm_grid_covering(const nm_grid *g, const double x[3], int *out, int max);

/* Nodes within Euclidean distance r of x (any r; visits as many buckets as needed),
 * ascending, same buffer convention. */
int nm_grid_within(const nm_grid *g, const double x[3], double r, int *out, int max);

/* For nq query points xq[3nq]: rows of nodes covering each point, ascending. */
int nm_csr_covering(const nm_grid *g, int nq, const double *xq, nm_csr *out);
/* The same rows in the grid's bucket order (deterministic; for callers that filter the
 * rows first and sort what is left with nm_sort_ints). */
int nm_csr_covering_unsorted(const nm_grid *g, int nq, const double *xq, nm_csr *out);
/* Ascending sort of n ints. */
void nm_sort_ints(int *v, int n);

void nm_csr_free(nm_csr *c);

#endif
