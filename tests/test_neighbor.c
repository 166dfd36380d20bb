/* test_neighbor.c - bucket search (neighbor.c) against brute force: covering queries
 * with random rectangular and spherical supports, distance queries for several radii,
 * degenerate clouds (one node, a plane, a line, coincident nodes, far-away queries),
 * the bounded bucket count of a sparse cloud, and the CSR rows. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "neighbor.h"
#include "error.h"
#include "mem.h"

/* small deterministic generator (no dependence on the libc rand) */
static unsigned long nb_seed = 12345UL;
static double urand(void)
{
    nb_seed = (nb_seed * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return (double)nb_seed / 2147483648.0;
}

static int brute_covering(int n, const double *X, const double *a, const nm_kernel *k,
                          const double x[3], int *out)
{
    int i, c = 0;
    for (i = 0; i < n; i++) {
        double z[3];
        z[0] = x[0] - X[3 * i]; z[1] = x[1] - X[3 * i + 1]; z[2] = x[2] - X[3 * i + 2];
        if (nm_in_support(k, z, a + 3 * i)) out[c++] = i;
    }
    return c;
}

static int brute_within(int n, const double *X, const double x[3], double r, int *out)
{
    int i, c = 0;
    for (i = 0; i < n; i++) {
        double z0 = x[0] - X[3 * i], z1 = x[1] - X[3 * i + 1], z2 = x[2] - X[3 * i + 2];
        if (z0 * z0 + z1 * z1 + z2 * z2 <= r * r) out[c++] = i;
    }
    return c;
}

static int same_list(const int *a, int na, const int *b, int nb)
{
    int i;
    if (na != nb) return 0;
    for (i = 0; i < na; i++) if (a[i] != b[i]) return 0;
    return 1;
}

/* Compare covering queries at nq random points in the box lo..hi (enlarged by pad). */
static int check_covering(int n, const double *X, const double *a, const nm_kernel *k,
                          double cell, int nq, const double lo[3], const double hi[3], double pad)
{
    nm_grid *g = nm_grid_build(n, X, a, k, cell);
    int *got = nm_alloc((size_t)n + 1, sizeof *got, "test");
    int *ref = nm_alloc((size_t)n + 1, sizeof *ref, "test");
    int q, d, bad = 0, total = 0;
    if (!g) { nm_free(got); nm_free(ref); return -1; }
    for (q = 0; q < nq; q++) {
        double x[3];
        int ng, nr;
        for (d = 0; d < 3; d++) x[d] = lo[d] - pad + (hi[d] - lo[d] + 2 * pad) * urand();
        if (q % 7 == 0 && n > 0) memcpy(x, X + 3 * (q % n), sizeof x);  /* exactly at a node */
        ng = nm_grid_covering(g, x, got, n + 1);
        nr = brute_covering(n, X, a, k, x, ref);
        if (!same_list(got, ng, ref, nr)) bad++;
        total += nr;
    }
    nm_grid_destroy(g);
    nm_free(got); nm_free(ref);
    return total == 0 && nq > 0 && n > 0 ? -2 : bad;   /* -2: the test saw nothing */
}

static void random_cloud(int n, double *X, double *a, const double ext[3], double amin, double amax)
{
    int i, d;
    for (i = 0; i < n; i++)
        for (d = 0; d < 3; d++) {
            X[3 * i + d] = ext[d] * urand();
            if (a) a[3 * i + d] = amin + (amax - amin) * urand();
        }
}

NM_TEST(neighbor_covering_rect_equals_brute_force)
{
    int n = 700, ispline;
    double ext[3] = {2.0, 1.0, 0.5}, lo[3] = {0, 0, 0};
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test");
    double *a = nm_alloc(3 * (size_t)n, sizeof *a, "test");
    for (ispline = 1; ispline <= 5; ispline += 2) {
        nm_kernel k;
        int bad;
        CHECK(nm_kernel_from_ispline(ispline, &k) == 0, "ispline %d", ispline);
        random_cloud(n, X, a, ext, 0.02, 0.3);
        bad = check_covering(n, X, a, &k, 0.0, 400, lo, ext, 0.4);
        CHECK(bad == 0, "ispline %d: %d queries differ from brute force", ispline, bad);
        /* an explicit, smaller cell size must give the same answers */
        bad = check_covering(n, X, a, &k, 0.07, 200, lo, ext, 0.4);
        CHECK(bad == 0, "ispline %d, cell 0.07: %d queries differ", ispline, bad);
    }
    nm_free(X); nm_free(a);
}

NM_TEST(neighbor_covering_spherical_equals_brute_force)
{
    int n = 600, ispline;
    double ext[3] = {1.0, 1.5, 0.8}, lo[3] = {0, 0, 0};
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test");
    double *a = nm_alloc(3 * (size_t)n, sizeof *a, "test");
    for (ispline = 6; ispline <= 10; ispline += 2) {
        nm_kernel k;
        int bad;
        CHECK(nm_kernel_from_ispline(ispline, &k) == 0, "ispline %d", ispline);
        random_cloud(n, X, a, ext, 0.03, 0.35);
        bad = check_covering(n, X, a, &k, 0.0, 400, lo, ext, 0.5);
        CHECK(bad == 0, "ispline %d: %d queries differ from brute force", ispline, bad);
    }
    nm_free(X); nm_free(a);
}

NM_TEST(neighbor_within_equals_brute_force)
{
    int n = 500, q, ir;
    double ext[3] = {1.0, 2.0, 0.3};
    double radii[6] = {0.0, 1e-3, 0.05, 0.2, 0.9, 10.0};
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test");
    double *a = nm_alloc(3 * (size_t)n, sizeof *a, "test");
    int *got = nm_alloc((size_t)n, sizeof *got, "test");
    int *ref = nm_alloc((size_t)n, sizeof *ref, "test");
    nm_kernel k;
    nm_grid *g;
    nm_kernel_from_ispline(3, &k);
    random_cloud(n, X, a, ext, 0.05, 0.1);
    g = nm_grid_build(n, X, a, &k, 0.0);
    CHECK(g != NULL, "build: %s", nm_errmsg());
    for (ir = 0; ir < 6 && g; ir++) {
        int bad = 0;
        for (q = 0; q < 100; q++) {
            double x[3];
            int ng, nr;
            x[0] = -0.5 + 2.0 * urand(); x[1] = -0.5 + 3.0 * urand(); x[2] = -0.5 + 1.3 * urand();
            if (q % 5 == 0) memcpy(x, X + 3 * q, sizeof x);
            ng = nm_grid_within(g, x, radii[ir], got, n);
            nr = brute_within(n, X, x, radii[ir], ref);
            if (!same_list(got, ng, ref, nr)) bad++;
        }
        CHECK(bad == 0, "r = %g: %d queries differ from brute force", radii[ir], bad);
    }
    /* a point grid (no supports) with a given cell size answers distance queries */
    nm_grid_destroy(g);
    g = nm_grid_build(n, X, NULL, NULL, 0.04);
    CHECK(g != NULL, "point grid: %s", nm_errmsg());
    if (g) {
        double x[3] = {0.5, 1.0, 0.15};
        int ng = nm_grid_within(g, x, 0.3, got, n), nr = brute_within(n, X, x, 0.3, ref);
        CHECK(same_list(got, ng, ref, nr), "point grid: %d vs %d", ng, nr);
        CHECK(nm_grid_covering(g, x, got, n) == 0, "point grid covers nothing");
        CHECK(nm_grid_within(g, x, -1.0, got, n) == 0, "negative radius");
    }
    nm_grid_destroy(g);
    nm_free(X); nm_free(a); nm_free(got); nm_free(ref);
}

NM_TEST(neighbor_degenerate_clouds)
{
    nm_kernel k, ks;
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    double X[3 * 200], a[3 * 200];
    int i, bad;
    nm_kernel_from_ispline(3, &k);
    nm_kernel_from_ispline(8, &ks);

    /* one node */
    X[0] = 0.3; X[1] = 0.4; X[2] = 0.5; a[0] = a[1] = a[2] = 0.2;
    bad = check_covering(1, X, a, &k, 0.0, 100, X, X, 0.5);
    CHECK(bad == 0, "one node, rectangular: %d", bad);
    bad = check_covering(1, X, a, &ks, 0.0, 100, X, X, 0.5);
    CHECK(bad == 0, "one node, spherical: %d", bad);

    /* all nodes on the plane z = 0.25, queries above and below it */
    for (i = 0; i < 200; i++) {
        X[3 * i] = urand(); X[3 * i + 1] = urand(); X[3 * i + 2] = 0.25;
        a[3 * i] = a[3 * i + 1] = 0.1 + 0.1 * urand(); a[3 * i + 2] = 0.05 + 0.2 * urand();
    }
    bad = check_covering(200, X, a, &k, 0.0, 300, lo, hi, 0.3);
    CHECK(bad == 0, "plane, rectangular: %d", bad);
    bad = check_covering(200, X, a, &ks, 0.0, 300, lo, hi, 0.3);
    CHECK(bad == 0, "plane, spherical: %d", bad);

    /* all nodes on a line along y */
    for (i = 0; i < 200; i++) {
        X[3 * i] = 0.5; X[3 * i + 1] = 10.0 * urand(); X[3 * i + 2] = -1.0;
        a[3 * i] = a[3 * i + 1] = a[3 * i + 2] = 0.02 + 0.1 * urand();
    }
    {
        double llo[3] = {0.5, 0.0, -1.0}, lhi[3] = {0.5, 10.0, -1.0};
        bad = check_covering(200, X, a, &k, 0.0, 300, llo, lhi, 0.1);
        CHECK(bad == 0, "line, rectangular: %d", bad);
        bad = check_covering(200, X, a, &ks, 0.0, 300, llo, lhi, 0.1);
        CHECK(bad == 0, "line, spherical: %d", bad);
    }

    /* coincident nodes: every node covers the common point */
    for (i = 0; i < 50; i++) {
        X[3 * i] = 1.0; X[3 * i + 1] = 2.0; X[3 * i + 2] = 3.0;
        a[3 * i] = a[3 * i + 1] = a[3 * i + 2] = 0.1 * (1 + i % 3);
    }
    {
        nm_grid *g = nm_grid_build(50, X, a, &k, 0.0);
        double x[3] = {1.0, 2.0, 3.0}, far[3] = {1e300, -1e300, 3.0};
        int out[50], c;
        CHECK(g != NULL, "coincident: %s", nm_errmsg());
        c = nm_grid_covering(g, x, out, 50);
        CHECK(c == 50, "coincident: %d of 50 cover the point", c);
        for (i = 0; i < c && i < 50; i++) CHECK(out[i] == i, "row not ascending at %d", i);
        CHECK(nm_grid_covering(g, far, out, 50) == 0, "far query");
        CHECK(nm_grid_within(g, far, 1.0, out, 50) == 0, "far distance query");
        CHECK(nm_grid_within(g, x, 0.0, out, 50) == 50, "r = 0 at the common point");
        nm_grid_destroy(g);
        bad = check_covering(50, X, a, &k, 0.0, 100, x, x, 0.4);
        CHECK(bad == 0, "coincident: %d", bad);
    }

    /* empty cloud */
    {
        nm_grid *g = nm_grid_build(0, X, a, &k, 0.0);
        double x[3] = {0, 0, 0};
        int out[1];
        CHECK(g != NULL, "empty cloud builds");
        CHECK(nm_grid_covering(g, x, out, 1) == 0, "empty cloud covers nothing");
        nm_grid_destroy(g);
    }
    /* a bad coordinate is an error, not a crash */
    X[4] = nan("");
    CHECK(nm_grid_build(50, X, a, &k, 0.0) == NULL, "NaN coordinate accepted");
    CHECK(strstr(nm_errmsg(), "node 2") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
}

NM_TEST(neighbor_sparse_cloud_bounded_buckets)
{
    /* nodes 1e6 apart with supports 1e-3: an unbounded grid would need ~1e27 buckets */
    double X[3 * 8], a[3 * 8];
    nm_kernel k;
    size_t before;
    nm_grid *g;
    int i, out[8];
    nm_kernel_from_ispline(2, &k);
    for (i = 0; i < 8; i++) {
        X[3 * i] = 1e6 * (i & 1); X[3 * i + 1] = 1e6 * ((i >> 1) & 1); X[3 * i + 2] = 1e6 * (i >> 2);
        a[3 * i] = a[3 * i + 1] = a[3 * i + 2] = 1e-3;
    }
    before = nm_mem_current();
    g = nm_grid_build(8, X, a, &k, 0.0);
    CHECK(g != NULL, "build: %s", nm_errmsg());
    CHECK(nm_mem_current() - before < 4096, "grid holds %lu bytes for 8 nodes",
          (unsigned long)(nm_mem_current() - before));
    for (i = 0; i < 8 && g; i++) {
        double x[3];
        int c;
        memcpy(x, X + 3 * i, sizeof x);
        x[0] += 5e-4;
        c = nm_grid_covering(g, x, out, 8);
        CHECK(c == 1 && out[0] == i, "node %d: %d covering", i, c);
    }
    nm_grid_destroy(g);
}

NM_TEST(neighbor_csr_rows_sorted_and_complete)
{
    int n = 400, nq = 300, q, j;
    double ext[3] = {1.0, 1.0, 1.0};
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test");
    double *a = nm_alloc(3 * (size_t)n, sizeof *a, "test");
    double *xq = nm_alloc(3 * (size_t)nq, sizeof *xq, "test");
    int *ref = nm_alloc((size_t)n, sizeof *ref, "test");
    int small[2];
    nm_kernel k;
    nm_grid *g;
    nm_csr c;
    nm_kernel_from_ispline(4, &k);
    random_cloud(n, X, a, ext, 0.05, 0.25);
    for (q = 0; q < 3 * nq; q++) xq[q] = -0.2 + 1.4 * urand();
    g = nm_grid_build(n, X, a, &k, 0.0);
    CHECK(nm_csr_covering(g, nq, xq, &c) == NM_OK, "%s", nm_errmsg());
    CHECK(c.n == nq && c.off[0] == 0, "n %d off0 %d", c.n, c.off[0]);
    for (q = 0; q < nq; q++) {
        int m = c.off[q + 1] - c.off[q];
        int nr = brute_covering(n, X, a, &k, xq + 3 * q, ref);
        CHECK(m >= 0, "row %d length %d", q, m);
        for (j = 1; j < m; j++)
            CHECK(c.idx[c.off[q] + j - 1] < c.idx[c.off[q] + j], "row %d not ascending", q);
        CHECK(same_list(c.idx + c.off[q], m, ref, nr), "row %d: %d entries, brute force %d", q, m, nr);
        /* a too-small buffer still reports the full count */
        if (nr > 2) CHECK(nm_grid_covering(g, xq + 3 * q, small, 2) == nr, "count with small buffer");
    }
    nm_csr_free(&c);
    CHECK(c.off == NULL && c.idx == NULL, "freed");
    nm_grid_destroy(g);
    nm_free(X); nm_free(a); nm_free(xq); nm_free(ref);
}
