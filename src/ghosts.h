/* ghosts.h - the Lagrangian path's Piola stresses sent to the ranks that read them
 * (issue 12, docs/notes/mpi.md "The ghost points' exchange").
 *
 * The gather of node I (distribute.h) reads P of every point whose row holds I.  Rank q
 * therefore needs, of the points other ranks own, only those whose rows hold one of q's
 * nodes (node I goes with point I): its ghost points.  The rows (SCNI, built once) and
 * the cut are replicated, so every rank derives every list itself: rank r sends rank q
 * the P of its points whose rows hold a node of q, ascending; q knows what comes.  The
 * lists are rebuilt when the cut changes.  Nothing else reads the other ranks' P. */
#ifndef NM_GHOSTS_H
#define NM_GHOSTS_H

#include "neighbor.h"
#include "parallel.h"

typedef struct {
    int cut;                  /* the cut the lists were built for (-1: none) */
    int nranks;
    int *send_off, *send;     /* [nranks + 1]: this rank's points for rank q, ascending */
    int *recv_off, *recv;     /* [nranks + 1]: rank q's points this rank receives */
    double *sbuf, *rbuf;      /* packs: stride doubles per point and one flag per rank */
    size_t cap;
} nm_ghosts;

/* (Re)build the lists for cut number `cut` of map m over the rows (n points). */
void nm_ghosts_build(nm_ghosts *g, const nm_par_map *m, const nm_csr *rows, int cut);
/* Every rank has filled data (stride doubles per point) for its own points; afterwards
 * each rank also holds them for its ghost points.  rc's agreement rides in the same
 * exchange (nm_par_agree's contract).  Returns NM_OK or NM_ERR on every rank. */
int nm_ghosts_share_agree(nm_ghosts *g, const nm_par_map *m, double *data, int stride, int rc);
/* Bytes this rank receives in one nm_ghosts_share_agree: 8 (stride x ghost points +
 * ranks - 1). */
double nm_ghosts_bytes(const nm_ghosts *g, int stride);
void nm_ghosts_free(nm_ghosts *g);

#endif
