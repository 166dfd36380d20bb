/* partition.c - partition.h: recursive coordinate bisection. */
#include <string.h>
#include "mem.h"
#include "partition.h"

typedef struct {
    const double *x, *w;
    int *idx, *tmp;
    int *part;
} rcb_ctx;

/* Stable merge sort of idx[0..n) by coordinate axis (index as the tie-break, since the
 * input is in ascending index order and the sort is stable). */
static void sort_by_axis(rcb_ctx *c, int *idx, int n, int axis)
{
    int h = n / 2, i = 0, j = h, k = 0;
    if (n < 2) return;
    sort_by_axis(c, idx, h, axis);
    sort_by_axis(c, idx + h, n - h, axis);
    while (i < h && j < n) {
        if (c->x[3 * idx[j] + axis] < c->x[3 * idx[i] + axis]) c->tmp[k++] = idx[j++];
        else c->tmp[k++] = idx[i++];
    }
    while (i < h) c->tmp[k++] = idx[i++];
    while (j < n) c->tmp[k++] = idx[j++];
    memcpy(idx, c->tmp, (size_t)n * sizeof(int));
}

static double weight(const rcb_ctx *c, int L) { return c->w ? c->w[L] : 1.0; }

/* The axis of the largest extent of the points idx[0..n). */
static int longest_axis(const rcb_ctx *c, const int *idx, int n)
{
    double lo[3], hi[3];
    int i, d, best = 0;
    for (d = 0; d < 3; d++) lo[d] = hi[d] = n > 0 ? c->x[3 * idx[0] + d] : 0.0;
    for (i = 1; i < n; i++)
        for (d = 0; d < 3; d++) {
            double v = c->x[3 * idx[i] + d];
            if (v < lo[d]) lo[d] = v;
            if (v > hi[d]) hi[d] = v;
        }
    for (d = 1; d < 3; d++)
        if (hi[d] - lo[d] > hi[best] - lo[best]) best = d;
    return best;
}

/* Parts first .. first+np-1 for the points idx[0..n): cut where the running weight
 * reaches np_low/np of the total. */
static void bisect(rcb_ctx *c, int *idx, int n, int first, int np)
{
    int i, cut, nlow = np / 2;
    double total = 0.0, run = 0.0, target;
    if (np == 1) {
        for (i = 0; i < n; i++) c->part[idx[i]] = first;
        return;
    }
    sort_by_axis(c, idx, n, longest_axis(c, idx, n));
    for (i = 0; i < n; i++) total += weight(c, idx[i]);
    target = total * (double)nlow / (double)np;
    for (cut = 0; cut < n; cut++) {   /* the cut closest to the target */
        double next = run + weight(c, idx[cut]);
        if (next > target && next - target > target - run) break;
        run = next;
    }
    bisect(c, idx, cut, first, nlow);
    bisect(c, idx + cut, n - cut, first + nlow, np - nlow);
}

void nm_partition_rcb(int n, const double *x, const double *w, int nparts, int empty, int *part)
{
    rcb_ctx c;
    int i;
    if (n <= 0) return;
    c.x = x;
    c.w = w;
    c.part = part;
    c.idx = nm_alloc(2 * (size_t)n, sizeof(int), "bisection order");
    c.tmp = c.idx + n;
    for (i = 0; i < n; i++) c.idx[i] = i;
    if (nparts > 1 && empty >= 0 && empty < nparts) {
        bisect(&c, c.idx, n, 0, nparts - 1);
        for (i = 0; i < n; i++)
            if (part[i] >= empty) part[i]++;
    } else {
        bisect(&c, c.idx, n, 0, nparts);
    }
    nm_free(c.idx);
}

double nm_partition_imbalance(int n, const double *w, int nparts, const int *part)
{
    double *sum = nm_alloc((size_t)nparts, sizeof(double), "part weights"), total = 0.0, top = 0.0;
    int i;
    for (i = 0; i < n; i++) sum[part[i]] += w ? w[i] : 1.0;
    for (i = 0; i < nparts; i++) {
        total += sum[i];
        if (sum[i] > top) top = sum[i];
    }
    nm_free(sum);
    return total > 0.0 ? top * (double)nparts / total : 1.0;
}
