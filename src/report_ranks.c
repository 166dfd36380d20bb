/* report_ranks.c - report_ranks.h. */
#include <stdlib.h>
#include "distribute.h"
#include "mem.h"
#include "parallel.h"
#include "report_ranks.h"
#include "timers.h"

enum { C_POINTS, C_SEARCH, C_SHAPE, C_STRESS, C_FORCE, C_COMM, C_LOOP, C_BYTES, C_N };

static struct {
    int have;
    double points, total, imb_model, imb_measured;
} note;

void nm_ranks_note(const nm_solver *s)
{
    int count = s->n;
    note.have = 1;
    note.total = (double)s->n;
    if (s->dist) {
        (void)nm_par_map_mine(&s->dist->map, &count);
        note.total = (double)s->dist->n;
        note.imb_model = s->dist->imbalance_model;
        note.imb_measured = s->dist->imbalance_measured;
    }
    note.points = (double)count;
}

static void print_rank(FILE *f, int r, const double *v, double total)
{
    fprintf(f, "  rank %3d %9.0f %6.1f %% %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f %10.3g\n", r, v[C_POINTS],
            total > 0.0 ? 100.0 * v[C_POINTS] / total : 0.0, v[C_SEARCH], v[C_SHAPE], v[C_STRESS],
            v[C_FORCE], v[C_COMM], v[C_LOOP], v[C_BYTES]);
}

/* Largest over mean of the ranks' busy time (search + shape + stress + assembly). */
static double busy_imbalance(const double *all, int size)
{
    double top = 0.0, sum = 0.0;
    int r;
    for (r = 0; r < size; r++) {
        const double *v = all + (size_t)r * C_N;
        double busy = v[C_SEARCH] + v[C_SHAPE] + v[C_STRESS] + v[C_FORCE];
        sum += busy;
        if (busy > top) top = busy;
    }
    return sum > 0.0 ? top * (double)size / sum : 1.0;
}

void nm_ranks_print(FILE *f, double loop)
{
    int size = nm_par_size(), r;
    double mine[C_N], *all, slowest = 0.0;
    const char *serial = getenv("NMAP_SERIAL_LOOP_SECONDS");
    if (!nm_par_built_with_mpi()) return;
    mine[C_POINTS] = note.points;
    mine[C_SEARCH] = nm_timer_total(NM_T_NEIGHBOR);
    mine[C_SHAPE] = nm_timer_total(NM_T_SHAPE);
    mine[C_STRESS] = nm_timer_total(NM_T_STRESS);
    mine[C_FORCE] = nm_timer_total(NM_T_FORCE);
    mine[C_COMM] = nm_par_comm_seconds();
    mine[C_LOOP] = loop;
    mine[C_BYTES] = nm_par_comm_bytes();
    all = nm_alloc((size_t)size * C_N, sizeof(double), "rank report");
    nm_par_allgather(mine, C_N, all);
    fprintf(f, "ranks: %d (MPI); integration points, their share, seconds in neighbour search, shape functions,\n"
               "  stress, assembly, communication and the whole time loop, bytes received:\n", size);
    for (r = 0; r < size; r++) {
        print_rank(f, r, all + (size_t)r * C_N, note.total);
        if (all[(size_t)r * C_N + C_LOOP] > slowest) slowest = all[(size_t)r * C_N + C_LOOP];
    }
    fprintf(f, "load imbalance (largest / mean busy time): %.3f; predicted by the cut: %.3f on the cost model, "
               "%.3f on the measured costs\n", busy_imbalance(all, size), note.imb_model, note.imb_measured);
    if (serial && atof(serial) > 0.0 && slowest > 0.0)
        fprintf(f, "parallel efficiency: serial time loop %.4g s / (%d x %.4g s) = %.1f %%\n", atof(serial), size,
                slowest, 100.0 * atof(serial) / ((double)size * slowest));
    nm_free(all);
}
