/* parallel.c - serial implementation of parallel.h.  This file alone will hold the MPI
 * calls of the distributed force assembly (make MPI=1). */
#include "parallel.h"

int nm_par_init(int *argc, char ***argv) { (void)argc; (void)argv; return 0; }
void nm_par_finalize(void) {}
int nm_par_rank(void) { return 0; }
int nm_par_size(void) { return 1; }
int nm_par_built_with_mpi(void) { return 0; }
void nm_par_sum(double *x, int n) { (void)x; (void)n; }
