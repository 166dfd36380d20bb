/* test_partition.c - recursive coordinate bisection (partition.h), the rank map and the
 * per-node gather order (parallel.h, distribute.h) of the distributed force assembly. */
#include <string.h>
#include "distribute.h"
#include "harness.h"
#include "mem.h"
#include "partition.h"

/* An 8 x 6 x 4 lattice, spacing 1, with weight 1 + x (heavier to the right). */
static void lattice(double *x, double *w, int *n)
{
    int i, j, k, m = 0;
    for (k = 0; k < 4; k++)
        for (j = 0; j < 6; j++)
            for (i = 0; i < 8; i++, m++) {
                x[3 * m] = i;
                x[3 * m + 1] = j;
                x[3 * m + 2] = k;
                w[m] = 1.0 + i;
            }
    *n = m;
}

NM_TEST(rcb_balances_weights_and_is_deterministic)
{
    double x[3 * 192], w[192];
    int n, p, part[192], again[192], np;
    lattice(x, w, &n);
    for (np = 1; np <= 5; np++) {
        double sum[5] = {0, 0, 0, 0, 0}, total = 0.0, top = 0.0;
        nm_partition_rcb(n, x, w, np, -1, part);
        nm_partition_rcb(n, x, w, np, -1, again);
        CHECK(memcmp(part, again, sizeof part) == 0, "%d parts: two cuts differ", np);
        for (p = 0; p < n; p++) {
            CHECK(part[p] >= 0 && part[p] < np, "point %d in part %d of %d", p, part[p], np);
            sum[part[p]] += w[p];
            total += w[p];
        }
        for (p = 0; p < np; p++) if (sum[p] > top) top = sum[p];
        /* a cut can miss its target by at most one plane's worth of the heaviest points */
        CHECK(top * np / total < 1.25, "%d parts: imbalance %g", np, top * np / total);
        CHECK(fabs(nm_partition_imbalance(n, w, np, part) - top * np / total) < 1e-12, "imbalance helper");
    }
}

NM_TEST(rcb_weights_move_the_cut)
{
    double x[3 * 192], w[192];
    int n, p, part[192], left = 0, right = 0;
    lattice(x, w, &n);
    nm_partition_rcb(n, x, w, 2, -1, part);   /* the cut is across x (longest), right of the middle count */
    for (p = 0; p < n; p++) {
        if (part[p] == 0) left++;
        else right++;
    }
    CHECK(left > right, "heavier points to the right: %d left, %d right", left, right);
    nm_partition_rcb(n, x, NULL, 2, -1, part);
    for (p = 0, left = 0; p < n; p++) left += part[p] == 0;
    CHECK(left == n / 2, "unit weights: %d of %d on the left", left, n);
}

NM_TEST(rcb_empty_rank_hook)
{
    double x[3 * 192], w[192];
    int n, p, part[192], count[3] = {0, 0, 0};
    lattice(x, w, &n);
    nm_partition_rcb(n, x, w, 3, 1, part);
    for (p = 0; p < n; p++) count[part[p]]++;
    CHECK(count[1] == 0 && count[0] > 0 && count[2] > 0, "parts %d %d %d", count[0], count[1], count[2]);
}

NM_TEST(rank_map_lists_rows_in_ascending_order)
{
    int owner[7] = {2, 0, 2, 1, 0, 2, 0}, r, j, count;
    const int *mine;
    nm_par_map m;
    nm_par_map_build(&m, 7, owner, 3);
    CHECK(m.off[0] == 0 && m.off[1] == 3 && m.off[2] == 4 && m.off[3] == 7, "offsets %d %d %d %d",
          m.off[0], m.off[1], m.off[2], m.off[3]);
    for (r = 0; r < 3; r++)
        for (j = m.off[r]; j < m.off[r + 1]; j++) {
            CHECK(m.owner[m.rows[j]] == r, "row %d listed under rank %d", m.rows[j], r);
            CHECK(j == m.off[r] || m.rows[j] > m.rows[j - 1], "rank %d rows not ascending", r);
        }
    mine = nm_par_map_mine(&m, &count);   /* one process: rank 0 */
    CHECK(count == 3 && mine[0] == 1 && mine[1] == 4 && mine[2] == 6, "rank 0 rows");
    nm_par_map_free(&m);
}

/* The gather visits, for each node, exactly the entries that hold it, in ascending point
 * order: the order of the scatter it replaced (so the sums are the same bytes). */
NM_TEST(dist_transpose_is_the_scatter_order)
{
    int off[5] = {0, 3, 5, 8, 10}, idx[10] = {0, 1, 3, 1, 2, 0, 2, 3, 1, 3};
    nm_csr rows;
    nm_dist d;
    double x[12] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0};
    int I, t, seen[10];
    rows.n = 4;
    rows.off = off;
    rows.idx = idx;
    nm_dist_init(&d, 4, x, NULL);
    nm_dist_transpose(&d, &rows, 4);
    memset(seen, 0, sizeof seen);
    for (I = 0; I < 4; I++)
        for (t = d.tr.off[I]; t < d.tr.off[I + 1]; t++) {
            int k = d.tent[t], L = d.tr.idx[t];
            CHECK(idx[k] == I, "entry %d is node %d, listed under %d", k, idx[k], I);
            CHECK(k >= off[L] && k < off[L + 1], "entry %d not in row %d", k, L);
            CHECK(t == d.tr.off[I] || L > d.tr.idx[t - 1], "node %d: points not ascending", I);
            seen[k]++;
        }
    for (t = 0; t < 10; t++) CHECK(seen[t] == 1, "entry %d seen %d times", t, seen[t]);
    CHECK(nm_dist_mine(&d, 3) && !nm_dist_measuring(&d), "one rank owns all, measures nothing");
    nm_dist_free(&d);
}
