/* semilag_split.h - the semi-Lagrangian force assembly split by node owner (issue 12,
 * docs/notes/mpi.md "The split assembly").
 *
 * With more than one rank each point's row parts (f_int, the stabilization's part, the
 * particle-mode control's two parts, per row entry; force_semilag.c keeps them at the
 * point's candidate offsets in sl->wk.gx) are summed per node by the node's owner only
 * (node I goes with point I, s->dist->map): each rank sends every other rank the entries
 * of its own rows that fall on that rank's nodes (nm_par_exchange), each rank sums its
 * nodes over the points in ascending order from 0.0 (the serial order, so the serial
 * bits), and the node sums are shared (one nm_par_share_rows).  Not used at a stable-step
 * re-estimate, whose capture needs every row on every rank (force_semilag.c shares
 * them all then). */
#ifndef NM_SEMILAG_SPLIT_H
#define NM_SEMILAG_SPLIT_H

#include "parallel.h"
#include "semilag.h"

/* Pack, for each other rank, the entries of this rank's rows (the points of m it owns,
 * row L at off[L] of sl->wk.gx, sl->wk.gx.len[L] entries) whose nodes it owns; the bytes
 * for rank q in sl->wk.gx.scount[q] (the caller tells the other ranks).  empty: nothing
 * (this rank failed in its point loop, its rows are incomplete; the run stops). */
void nm_slsplit_pack(nm_semilag *sl, const nm_par_map *m, const int *off, int empty);
/* Send the packs and receive the others', sl->wk.gx.rcount[q] bytes from rank q (set by
 * the caller from the counts the other ranks told it). */
void nm_slsplit_send(nm_semilag *sl);
/* f_int (and sl->st.fstab, sl->st.fhg) of this rank's nodes: for L = 0 .. n-1 the entries
 * on them of L's row (own rows from sl->wk.gx, the others from the exchange), added in
 * ascending L to the zeroed sums.  Returns the bytes of the records received, by the
 * formula of docs/notes/mpi.md evaluated as they are read. */
double nm_slsplit_accumulate(nm_semilag *sl, const nm_par_map *m, const int *off, double *fint);
/* Then every node's sums shared by its owner, each rank's ne doubles extra riding along
 * (into all_extra, nm_par_share_rows_extra).  Returns the bytes received by the formula,
 * the extras aside. */
double nm_slsplit_share(nm_semilag *sl, nm_par_map *m, double *fint, const double *extra, int ne, double *all_extra);

#endif
