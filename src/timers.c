/* timers.c - see timers.h. */
#include "platform.h"
#include "timers.h"

static double started[NM_T_COUNT];
static double total[NM_T_COUNT];
static int running[NM_T_COUNT];

static const char *const names[NM_T_COUNT] = {
#define NM_PHASE_NAME(id, name) name,
    NM_PHASES(NM_PHASE_NAME)
#undef NM_PHASE_NAME
};

void nm_timer_start(nm_phase p)
{
    started[p] = nm_wall_seconds();
    running[p] = 1;
}

void nm_timer_stop(nm_phase p)
{
    if (!running[p]) return;   /* a stop without a start (e.g. a kernel called from a test) */
    total[p] += nm_wall_seconds() - started[p];
    running[p] = 0;
}

int nm_timer_switch(nm_phase from, nm_phase to)
{
    if (!running[from]) return 0;
    nm_timer_stop(from);
    nm_timer_start(to);
    return 1;
}
double nm_timer_total(nm_phase p) { return total[p]; }
const char *nm_timer_name(nm_phase p) { return names[p]; }

void nm_timers_reset(void)
{
    int i;
    for (i = 0; i < NM_T_COUNT; i++) {
        started[i] = total[i] = 0.0;
        running[i] = 0;
    }
}
