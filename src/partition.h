/* partition.h - recursive coordinate bisection of weighted points (Berger and Bokhari
 * 1987): the point set is cut across its longest extent where the running weight reaches
 * the share of the parts on the low side, and each side is cut again, until there are
 * nparts parts of (nearly) equal weight.  Deterministic: ties in the coordinate are
 * broken by the point index.  Used by the distributed force assembly (parallel.h). */
#ifndef NM_PARTITION_H
#define NM_PARTITION_H

/* part[L] in 0 .. nparts-1 for the n points at x[3n] with weights w[n] (w NULL: unit
 * weights; weights must be >= 0).  When empty names a part (0 .. nparts-1) and nparts > 1,
 * that part gets no point and the others share them (a decomposition in which one rank
 * owns nothing; -1: none). */
void nm_partition_rcb(int n, const double *x, const double *w, int nparts, int empty, int *part);

/* The largest part weight over the mean part weight (1 = perfect balance). */
double nm_partition_imbalance(int n, const double *w, int nparts, const int *part);

#endif
