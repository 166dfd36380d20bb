/* report_ranks.h - the run summary's lines for the distributed build (parallel.h): each
 * rank's share of the integration points and its time in neighbour search, shape
 * functions, stress, assembly and communication, the load imbalance, and the parallel
 * efficiency against a serial time loop given in NMAP_SERIAL_LOOP_SECONDS.  Printed only
 * by a build with MPI (the serial summary is unchanged). */
#ifndef NM_REPORT_RANKS_H
#define NM_REPORT_RANKS_H

#include <stdio.h>
#include "solver.h"

/* Keep this rank's point count and the cuts' predicted imbalance (before the solver is
 * freed). */
void nm_ranks_note(const nm_solver *s);
/* Collective: every rank calls it; rank 0 prints.  loop = this rank's time-loop seconds. */
void nm_ranks_print(FILE *f, double loop);

#endif
