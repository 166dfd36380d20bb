/* parallel.h - the only interface to MPI.  In the default (serial) build every function
 * has a working serial body; `make MPI=1` (a later issue) compiles parallel.c against
 * <mpi.h>.  Physics files call these and never include <mpi.h>. */
#ifndef NM_PARALLEL_H
#define NM_PARALLEL_H

int nm_par_init(int *argc, char ***argv);
void nm_par_finalize(void);
int nm_par_rank(void);
int nm_par_size(void);
int nm_par_built_with_mpi(void);
/* Sum n doubles across ranks in place (serial: nothing to do). */
void nm_par_sum(double *x, int n);

#endif
