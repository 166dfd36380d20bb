/* report.h - what a run prints: the --check statistics, the time-step decision, and the
 * end-of-run summary (wall time per phase, node-steps per second, memory, modules). */
#ifndef NM_REPORT_H
#define NM_REPORT_H

#include <stdio.h>
#include "case.h"
#include "run.h"

#define NMAP_C_VERSION "0.1.0"

/* Statistics of the discretization (neighbour counts, moment-matrix conditioning, stable
 * step, memory) as --check prints them. */
void nm_report_check(FILE *f, const nm_case *cs, double dt_used, int nstep);
/* The step to use: TIMS's, reduced to safety * dt_crit when above it (with a message). */
double nm_choose_timestep(FILE *log, const nm_case *cs, double safety, int *nstep);
/* End-of-run summary. */
void nm_report_summary(FILE *f, const nm_case *cs, const nm_run_report *rep, double wall_total);
/* One line per module: which the scene used and which it did not allocate or run. */
void nm_report_modules(FILE *f, const nm_case *cs);

#endif
