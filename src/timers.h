/* timers.h - per-phase wall-clock accounting for the run summary.  The phase list is
 * one X-macro so names and enum cannot drift (CoMD's style). */
#ifndef NM_TIMERS_H
#define NM_TIMERS_H

#define NM_PHASES(X) \
    X(INPUT,    "input and checks")      \
    X(VORONOI,  "Voronoi cells")         \
    X(NEIGHBOR, "neighbour search")      \
    X(SHAPE,    "shape functions")       \
    X(TIMESTEP, "stable-step estimate")  \
    X(STRESS,   "strain and stress")     \
    X(FORCE,    "force assembly")        \
    X(UPDATE,   "time integration")      \
    X(OUTPUT,   "output")

typedef enum {
#define NM_PHASE_ENUM(id, name) NM_T_##id,
    NM_PHASES(NM_PHASE_ENUM)
#undef NM_PHASE_ENUM
    NM_T_COUNT
} nm_phase;

void nm_timer_start(nm_phase p);
void nm_timer_stop(nm_phase p);
double nm_timer_total(nm_phase p);       /* seconds */
/* If phase `from` is running, stop it and start `to` (returns 1); else do nothing (0).
 * Lets a kernel charge a sub-step (e.g. neighbour queries inside the shape-function
 * build) to its own phase without double counting. */
int nm_timer_switch(nm_phase from, nm_phase to);
const char *nm_timer_name(nm_phase p);
void nm_timers_reset(void);

#endif
