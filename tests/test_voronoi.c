/* test_voronoi.c - convex hulls (hull.c), Voronoi cells by clipping (voronoi.c) and the
 * boun.dat / data.id files (cells.c).
 *
 * Cells: volumes sum to the domain (box lattice, jittered lattice, ring cylinder, two
 * bodies), every cell is closed, a cube lattice gives cubes and half / quarter / eighth
 * boxes on the boundary, the wave bar of the manual (251 x 2 x 2 at 0.02) gives its
 * volumes and face areas, random points lie in exactly one cell.  Files: write -> read
 * round trip, the manual's Figure 29 layout, repeated trailing vertices, and located
 * errors for broken files. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "voronoi.h"
#include "hull.h"
#include "cells.h"
#include "error.h"
#include "mem.h"

static unsigned long vt_seed = 987654321UL;
static double vt_rand(void)   /* uniform in [0, 1) */
{
    vt_seed = (vt_seed * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return (double)vt_seed / 2147483648.0;
}

/* nx*ny*nz lattice at spacing h from origin o, x fastest. */
static double *lattice(int nx, int ny, int nz, double h, const double o[3])
{
    double *X = nm_alloc(3 * (size_t)nx * ny * nz, sizeof *X, "test lattice");
    int i, j, k, p = 0;
    for (k = 0; k < nz; k++)
        for (j = 0; j < ny; j++)
            for (i = 0; i < nx; i++) {
                X[3 * p] = o[0] + h * i;
                X[3 * p + 1] = o[1] + h * j;
                X[3 * p + 2] = o[2] + h * k;
                p++;
            }
    return X;
}

/* Largest closure error, and every volume and area positive, normals unit. */
static void check_cells_sane(const nm_cells *c, int n, const char *what)
{
    int L, f, worst, bad = 0;
    double e;
    CHECK(c->ncell == n, "%s: %d cells for %d nodes", what, c->ncell, n);
    for (L = 0; L < c->ncell; L++) {
        if (!(c->vol[L] > 0.0)) bad++;
        if (c->face_off[L + 1] - c->face_off[L] < 4) bad++;
    }
    CHECK(bad == 0, "%s: %d cells with a non-positive volume or fewer than 4 faces", what, bad);
    bad = 0;
    for (f = 0; f < c->nface; f++) {
        double q = c->normal[3 * f] * c->normal[3 * f] + c->normal[3 * f + 1] * c->normal[3 * f + 1]
                   + c->normal[3 * f + 2] * c->normal[3 * f + 2];
        if (!(c->area[f] > 0.0) || fabs(q - 1.0) > 1e-14) bad++;
        if (c->fv_off[f + 1] - c->fv_off[f] < 3) bad++;
    }
    CHECK(bad == 0, "%s: %d faces with a bad area, normal or vertex count", what, bad);
    e = nm_cells_max_closure_error(c, &worst);
    CHECK(e < 1e-13, "%s: cell %d not closed: |sum n A| / sum A = %g", what, worst + 1, e);
}

/* 1 when p lies inside cell L (all face planes, tolerance tl). */
static int in_cell(const nm_cells *c, int L, const double p[3], double tl)
{
    int f;
    for (f = c->face_off[L]; f < c->face_off[L + 1]; f++) {
        const double *v = c->vx + 3 * c->fv[c->fv_off[f]], *nn = c->normal + 3 * f;
        double s = nn[0] * (p[0] - v[0]) + nn[1] * (p[1] - v[1]) + nn[2] * (p[2] - v[2]);
        if (s > tl) return 0;
    }
    return 1;
}

/* Random points in the box [lo, hi]: count those not in exactly one cell. */
static int tiling_failures(const nm_cells *c, const double lo[3], const double hi[3], int npts, double tl)
{
    int q, L, d, bad = 0;
    for (q = 0; q < npts; q++) {
        double p[3];
        int hits = 0;
        for (d = 0; d < 3; d++) p[d] = lo[d] + (hi[d] - lo[d]) * vt_rand();
        for (L = 0; L < c->ncell; L++) hits += in_cell(c, L, p, tl);
        if (hits != 1) bad++;
    }
    return bad;
}

NM_TEST(hull_box_lattice_has_six_planes)
{
    double o[3] = { 0.0, 0.0, 0.0 }, *X = lattice(11, 7, 5, 0.1, o);
    nm_hull h;
    int i, axis_ok = 1;
    CHECK(nm_hull_build(X, 385, NULL, "body 1", &h) == NM_OK, "%s", nm_errmsg());
    CHECK(h.nplane == 6, "box lattice: %d planes, expected 6", h.nplane);
    for (i = 0; i < h.nplane; i++) {
        double m = fabs(h.n[3 * i]) + fabs(h.n[3 * i + 1]) + fabs(h.n[3 * i + 2]);
        if (fabs(m - 1.0) > 1e-15) axis_ok = 0;
    }
    CHECK(axis_ok, "box lattice: normals not axis-aligned");
    CHECK_NEAR(nm_hull_volume(&h, X) / 0.24, 1.0, 1e-13);
    nm_hull_free(&h);
    nm_free(X);
}

/* Ring cylinder: axis node, rings of 6k nodes at radius k*h, nl layers; the outer ring
 * (K = 6R nodes) makes the hull a regular K-gon prism. */
static double *ring_cylinder(int R, int nl, double h, double dz, int *n_out)
{
    int n = (1 + 3 * R * (R + 1)) * nl, p = 0, l, k, j;
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test cylinder");
    const double pi = 3.14159265358979323846;
    for (l = 0; l < nl; l++) {
        X[3 * p] = 0.0; X[3 * p + 1] = 0.0; X[3 * p + 2] = l * dz; p++;
        for (k = 1; k <= R; k++)
            for (j = 0; j < 6 * k; j++) {
                double t = 2.0 * pi * j / (6.0 * k);
                X[3 * p] = k * h * cos(t);
                X[3 * p + 1] = k * h * sin(t);
                X[3 * p + 2] = l * dz;
                p++;
            }
    }
    *n_out = n;
    return X;
}

NM_TEST(hull_ring_cylinder_is_a_prism)
{
    int n, R = 6, K = 36;
    double *X = ring_cylinder(R, 9, 0.1, 0.1, &n);
    const double pi = 3.14159265358979323846;
    double exact = 0.5 * K * (R * 0.1) * (R * 0.1) * sin(2.0 * pi / K) * 0.8;
    nm_hull h;
    CHECK(nm_hull_build(X, n, NULL, "body 1", &h) == NM_OK, "%s", nm_errmsg());
    CHECK(h.nplane == K + 2, "ring cylinder: %d planes, expected %d", h.nplane, K + 2);
    CHECK_NEAR(nm_hull_volume(&h, X) / exact, 1.0, 1e-13);
    nm_hull_free(&h);
    nm_free(X);
}

NM_TEST(hull_jittered_cloud_contains_all_points)
{
    int n = 3000, i, out = 0, facet_pts = 1;
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test cloud");
    nm_hull h;
    for (i = 0; i < 3 * n; i++) X[i] = vt_rand();
    CHECK(nm_hull_build(X, n, NULL, "body 1", &h) == NM_OK, "%s", nm_errmsg());
    for (i = 0; i < n; i++)
        if (nm_hull_excess(&h, X + 3 * i) > 1e-12) out++;
    CHECK(out == 0, "%d points outside their hull", out);
    /* every plane passes through its polygon's points: a supporting plane */
    for (i = 0; i < h.nplane; i++) {
        int k;
        for (k = h.poly_off[i]; k < h.poly_off[i + 1]; k++) {
            const double *x = X + 3 * h.poly[k];
            double s = h.n[3 * i] * x[0] + h.n[3 * i + 1] * x[1] + h.n[3 * i + 2] * x[2] - h.d[i];
            if (fabs(s) > 1e-12) facet_pts = 0;
        }
        if (h.poly_off[i + 1] - h.poly_off[i] < 3) facet_pts = 0;
    }
    CHECK(facet_pts, "a facet polygon is off its plane or has fewer than 3 points");
    /* Euler: V - E + F = 2 with E = sum of polygon sizes / 2 (V: distinct points) */
    {
        int *seen = nm_alloc((size_t)n, sizeof *seen, "test"), V = 0, E2 = 0;
        for (i = 0; i < h.poly_off[h.nplane]; i++) if (!seen[h.poly[i]]) { seen[h.poly[i]] = 1; V++; }
        E2 = h.poly_off[h.nplane];
        CHECK(E2 % 2 == 0 && V - E2 / 2 + h.nplane == 2, "Euler: V=%d E=%d/2 F=%d", V, E2, h.nplane);
        nm_free(seen);
    }
    nm_hull_free(&h);
    nm_free(X);
}

NM_TEST(hull_flat_body_is_an_error_naming_the_body)
{
    double o[3] = { 0.0, 0.0, 0.0 }, *X = lattice(5, 4, 1, 0.1, o), *Y;
    nm_hull h;
    int i;
    nm_clear_error();
    CHECK(nm_hull_build(X, 20, NULL, "body 3", &h) == NM_ERR, "coplanar points accepted");
    CHECK(strstr(nm_errmsg(), "body 3") && strstr(nm_errmsg(), "coplanar"), "message: %s", nm_errmsg());
    nm_clear_error();
    Y = lattice(6, 1, 1, 0.1, o);
    CHECK(nm_hull_build(Y, 6, NULL, "body 1", &h) == NM_ERR, "collinear points accepted");
    CHECK(strstr(nm_errmsg(), "collinear") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
    {   /* through the Voronoi build: body 2 of two is flat */
        double Z[3 * 28];
        nm_cells c;
        double *B = lattice(2, 2, 2, 0.1, o);
        memcpy(Z, B, sizeof(double) * 24);
        memcpy(Z + 24, X, sizeof(double) * 60);
        {
            int bb[28];
            for (i = 0; i < 28; i++) bb[i] = i < 8 ? 0 : 1;
            CHECK(nm_voronoi_build(28, Z, bb, &c) == NM_ERR, "flat body accepted");
            CHECK(strstr(nm_errmsg(), "body 2") != NULL, "message: %s", nm_errmsg());
        }
        nm_free(B);
        nm_clear_error();
    }
    nm_free(X);
    nm_free(Y);
}

NM_TEST(voronoi_cube_lattice_gives_cubes)
{
    const int nx = 11, ny = 7, nz = 5, n = nx * ny * nz;
    const double h = 0.1;
    double o[3] = { 0.0, 0.0, 0.0 }, *X = lattice(nx, ny, nz, h, o);
    nm_cells c;
    int i, j, k, bad_int = 0, bad_bnd = 0, bad_nbr = 0;
    CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell != n) { nm_free(X); return; }
    check_cells_sane(&c, n, "cube lattice");
    CHECK_NEAR(nm_cells_total_volume(&c) / (1.0 * 0.6 * 0.4), 1.0, 1e-12);
    for (k = 0; k < nz; k++)
        for (j = 0; j < ny; j++)
            for (i = 0; i < nx; i++) {
                int L = i + nx * (j + ny * k), f, nf = c.face_off[L + 1] - c.face_off[L];
                double fr = (i == 0 || i == nx - 1 ? 0.5 : 1.0) * (j == 0 || j == ny - 1 ? 0.5 : 1.0)
                            * (k == 0 || k == nz - 1 ? 0.5 : 1.0);
                int interior = fr == 1.0;
                if (fabs(c.vol[L] - fr * h * h * h) > 1e-12 * h * h * h) (*(interior ? &bad_int : &bad_bnd))++;
                if (nf != 6) (*(interior ? &bad_int : &bad_bnd))++;
                for (f = c.face_off[L]; f < c.face_off[L + 1]; f++) {
                    const double *nn = c.normal + 3 * f;
                    int d, ax = -1, sg = 0, expect;
                    double a_exp;
                    for (d = 0; d < 3; d++)
                        if (fabs(fabs(nn[d]) - 1.0) < 1e-12) { ax = d; sg = nn[d] > 0 ? 1 : -1; }
                    if (ax < 0 || fabs(nn[0]) + fabs(nn[1]) + fabs(nn[2]) - 1.0 > 1e-12) { (*(interior ? &bad_int : &bad_bnd))++; continue; }
                    /* area: the box's extent in the two other directions */
                    a_exp = 1.0;
                    {
                        int q[3] = { i, j, k }, m[3] = { nx, ny, nz };
                        for (d = 0; d < 3; d++)
                            if (d != ax) a_exp *= (q[d] == 0 || q[d] == m[d] - 1) ? 0.5 * h : h;
                        q[ax] += sg;
                        expect = (q[ax] < 0 || q[ax] >= m[ax]) ? -1 : q[0] + nx * (q[1] + ny * q[2]);
                    }
                    if (fabs(c.area[f] - a_exp) > 1e-12 * h * h) (*(interior ? &bad_int : &bad_bnd))++;
                    if (c.nbr[f] != expect) bad_nbr++;
                }
            }
    CHECK(bad_int == 0, "%d interior cells are not cubes of volume h^3 with 6 faces of area h^2", bad_int);
    CHECK(bad_bnd == 0, "%d boundary cells are not the clipped half/quarter/eighth boxes", bad_bnd);
    CHECK(bad_nbr == 0, "%d faces with a wrong neighbour node", bad_nbr);
    {
        double lo[3] = { 0.0, 0.0, 0.0 }, hi[3] = { 1.0, 0.6, 0.4 };
        int bad = tiling_failures(&c, lo, hi, 2000, 1e-13);
        CHECK(bad == 0, "%d of 2000 random points not in exactly one cell", bad);
    }
    nm_cells_free(&c);
    nm_free(X);
}

NM_TEST(voronoi_wave_bar_matches_manual)
{
    const int nx = 251, n = 4 * nx;
    double o[3] = { 0.0, 0.0, 0.0 }, *X = lattice(nx, 2, 2, 0.02, o);
    nm_cells c;
    int L, f, bad = 0, nv, K;
    char bp[512], dp[512];
    CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell != n) { nm_free(X); return; }
    check_cells_sane(&c, n, "wave bar");
    CHECK_NEAR(nm_cells_total_volume(&c) / 2.0e-3, 1.0, 1e-12);
    CHECK(c.nface == 6 * n, "wave bar: %d faces, expected %d", c.nface, 6 * n);
    for (L = 0; L < n; L++) {
        int i = L % nx, end = i == 0 || i == nx - 1;
        double A[6] = { 0, 0, 0, 0, 0, 0 };   /* -x +x -y +y -z +z */
        double ex = end ? 1e-4 : 2e-4;
        if (fabs(c.vol[L] - (end ? 1e-6 : 2e-6)) > 1e-18) bad++;
        for (f = c.face_off[L]; f < c.face_off[L + 1]; f++) {
            int d;
            for (d = 0; d < 3; d++)
                if (fabs(c.normal[3 * f + d]) > 0.5) A[2 * d + (c.normal[3 * f + d] > 0)] += c.area[f];
        }
        /* manual, Fig. 29: node 1 has six faces of 1e-4, node 2 ten of 1e-4 (+-y, +-z split in two) */
        if (fabs(A[0] - 1e-4) > 1e-16 || fabs(A[1] - 1e-4) > 1e-16) bad++;
        for (f = 2; f < 6; f++) if (fabs(A[f] - ex) > 1e-16) bad++;
    }
    CHECK(bad == 0, "wave bar: %d cell volumes or face areas differ from the manual's", bad);
    CHECK(nm_cells_write(&c, nm_test_path(bp, sizeof bp, "bar_boun.dat"), nm_test_path(dp, sizeof dp, "bar_data.id"),
                         &nv, &K) == NM_OK, "%s", nm_errmsg());
    CHECK(K == 4, "wave bar: %d vertices per face, the manual has 4", K);
    CHECK(nv == c.nvert, "nvert %d vs %d", nv, c.nvert);
    /* vertices: x planes at 0, 0.01, 0.03, ..., 4.99, 5 (252 of them) times a 3 x 3 grid */
    CHECK(nv == 252 * 9, "wave bar: %d vertices, expected %d (merged)", nv, 252 * 9);
    nm_cells_free(&c);
    nm_free(X);
}

/* Lattice with interior nodes jittered by up to +-amp*h and boundary nodes moved only
 * along their faces (so the hull stays the box). */
static double *jittered_box(int nx, int ny, int nz, double h, double amp)
{
    double o[3] = { 0.0, 0.0, 0.0 }, *X = lattice(nx, ny, nz, h, o);
    int m[3] = { nx, ny, nz }, p, d;
    for (p = 0; p < nx * ny * nz; p++) {
        int q[3] = { p % nx, (p / nx) % ny, p / (nx * ny) };
        for (d = 0; d < 3; d++) {
            int onb = q[d] == 0 || q[d] == m[d] - 1;
            if (!onb) X[3 * p + d] += amp * h * (2.0 * vt_rand() - 1.0);
        }
    }
    return X;
}

NM_TEST(voronoi_jittered_box_tiles_the_box)
{
    const int nx = 9, ny = 8, nz = 7, n = nx * ny * nz;
    const double h = 0.125;
    double *X = jittered_box(nx, ny, nz, h, 0.3);
    nm_cells c;
    double vbox = 8 * h * 7 * h * 6 * h;
    CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell != n) { nm_free(X); return; }
    check_cells_sane(&c, n, "jittered box");
    CHECK_NEAR(nm_cells_total_volume(&c) / vbox, 1.0, 1e-12);
    {
        double lo[3] = { 0.0, 0.0, 0.0 }, hi[3] = { 8 * h, 7 * h, 6 * h };
        int bad = tiling_failures(&c, lo, hi, 3000, 1e-12 * h);
        CHECK(bad == 0, "%d of 3000 random points not in exactly one cell", bad);
    }
    {   /* each node lies in its own cell */
        int L, bad = 0;
        for (L = 0; L < n; L++) if (!in_cell(&c, L, X + 3 * L, 1e-12)) bad++;
        CHECK(bad == 0, "%d nodes outside their own cell", bad);
    }
    {   /* symmetric neighbour faces: J's face towards L has L's area */
        int L, f, g, bad = 0;
        for (L = 0; L < n; L++)
            for (f = c.face_off[L]; f < c.face_off[L + 1]; f++) {
                int J = c.nbr[f], found = 0;
                if (J < 0) continue;
                for (g = c.face_off[J]; g < c.face_off[J + 1]; g++)
                    if (c.nbr[g] == L) { found = 1; if (fabs(c.area[g] - c.area[f]) > 1e-9 * h * h) bad++; }
                if (!found && c.area[f] > 1e-9 * h * h) bad++;
            }
        CHECK(bad == 0, "%d faces without a matching face in the neighbour cell", bad);
    }
    nm_cells_free(&c);
    nm_free(X);
}

NM_TEST(voronoi_fully_random_cloud_is_closed_and_fills_hull)
{
    int n = 600, i;
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test cloud");
    nm_cells c;
    nm_hull h;
    for (i = 0; i < 3 * n; i++) X[i] = vt_rand();
    CHECK(nm_hull_build(X, n, NULL, "body 1", &h) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell == n) {
        check_cells_sane(&c, n, "random cloud");
        CHECK_NEAR(nm_cells_total_volume(&c) / nm_hull_volume(&h, X), 1.0, 1e-12);
        nm_cells_free(&c);
    }
    nm_hull_free(&h);
    nm_free(X);
}

NM_TEST(voronoi_ring_cylinder_fills_its_hull)
{
    int n, R = 5, K = 30;
    double *X = ring_cylinder(R, 6, 0.1, 0.12, &n);
    const double pi = 3.14159265358979323846;
    double exact = 0.5 * K * (R * 0.1) * (R * 0.1) * sin(2.0 * pi / K) * 0.6;
    nm_cells c;
    nm_hull h;
    CHECK(nm_hull_build(X, n, NULL, "body 1", &h) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell == n) {
        check_cells_sane(&c, n, "ring cylinder");
        CHECK_NEAR(nm_cells_total_volume(&c) / exact, 1.0, 1e-12);
        CHECK_NEAR(nm_cells_total_volume(&c) / nm_hull_volume(&h, X), 1.0, 1e-12);
        {
            double lo[3] = { -0.5, -0.5, 0.0 }, hi[3] = { 0.5, 0.5, 0.6 };
            int q, L, bad = 0;
            for (q = 0; q < 2000; q++) {
                double p[3];
                int hits = 0, d;
                for (d = 0; d < 3; d++) p[d] = lo[d] + (hi[d] - lo[d]) * vt_rand();
                for (L = 0; L < c.ncell; L++) hits += in_cell(&c, L, p, 1e-13);
                if (hits != (nm_hull_excess(&h, p) < 0.0 ? 1 : 0)) bad++;
            }
            CHECK(bad == 0, "%d of 2000 random points: wrong number of cells (1 inside the hull, 0 outside)", bad);
        }
        nm_cells_free(&c);
    }
    nm_hull_free(&h);
    nm_free(X);
}

NM_TEST(voronoi_two_overlapping_bodies_stay_apart)
{
    /* body 1: 6x6x6 at 0.2 on [0,1]^3; body 2: 5x5x5 at 0.15 from (0.55,0.55,0.55),
     * overlapping body 1's corner */
    double o1[3] = { 0.0, 0.0, 0.0 }, o2[3] = { 0.55, 0.55, 0.55 };
    double *A = lattice(6, 6, 6, 0.2, o1), *Bx = lattice(5, 5, 5, 0.15, o2);
    int n = 216 + 125, i, L, f, cross = 0;
    double *X = nm_alloc(3 * (size_t)n, sizeof *X, "test two bodies");
    int *body = nm_alloc((size_t)n, sizeof *body, "test two bodies");
    nm_cells c;
    double v1 = 0.0, v2 = 0.0;
    memcpy(X, A, 3 * 216 * sizeof *X);
    memcpy(X + 3 * 216, Bx, 3 * 125 * sizeof *X);
    for (i = 0; i < n; i++) body[i] = i < 216 ? 0 : 1;
    CHECK(nm_voronoi_build(n, X, body, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell == n) {
        check_cells_sane(&c, n, "two bodies");
        for (L = 0; L < n; L++) {
            *(body[L] == 0 ? &v1 : &v2) += c.vol[L];
            for (f = c.face_off[L]; f < c.face_off[L + 1]; f++)
                if (c.nbr[f] >= 0 && body[c.nbr[f]] != body[L]) cross++;
        }
        CHECK(cross == 0, "%d faces between cells of different bodies", cross);
        CHECK_NEAR(v1, 1.0, 1e-12);
        CHECK_NEAR(v2 / (0.6 * 0.6 * 0.6), 1.0, 1e-12);
        CHECK_NEAR(nm_cells_total_volume(&c) / (1.0 + 0.216), 1.0, 1e-12);
        nm_cells_free(&c);
    }
    nm_free(A); nm_free(Bx); nm_free(X); nm_free(body);
}

NM_TEST(cells_write_read_round_trip)
{
    const int nx = 6, ny = 5, nz = 4, n = nx * ny * nz;
    double *X = jittered_box(nx, ny, nz, 0.1, 0.25);
    nm_cells c, r;
    char bp[512], dp[512];
    int nv, K, f, i, bad = 0;
    CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ncell != n) { nm_free(X); return; }
    nm_test_path(bp, sizeof bp, "rt_boun.dat");
    nm_test_path(dp, sizeof dp, "rt_data.id");
    CHECK(nm_cells_write(&c, bp, dp, &nv, &K) == NM_OK, "%s", nm_errmsg());
    CHECK(nv == c.nvert, "nvert %d vs %d", nv, c.nvert);
    CHECK(nm_cells_read(bp, dp, n, nv, K, &r) == NM_OK, "%s", nm_errmsg());
    if (r.ncell == n) {
        CHECK(r.nface == c.nface && r.nvert == c.nvert, "faces %d/%d vertices %d/%d", r.nface, c.nface, r.nvert, c.nvert);
        for (i = 0; i < n; i++) if (fabs(r.vol[i] - c.vol[i]) > 1e-15 * fabs(c.vol[i]) || r.face_off[i + 1] != c.face_off[i + 1]) bad++;
        for (f = 0; f < c.nface && f < r.nface; f++) {
            int d, m = c.fv_off[f + 1] - c.fv_off[f];
            if (fabs(r.area[f] - c.area[f]) > 1e-15 * c.area[f]) bad++;
            for (d = 0; d < 3; d++) if (fabs(r.normal[3 * f + d] - c.normal[3 * f + d]) > 1e-15) bad++;
            if (r.fv_off[f + 1] - r.fv_off[f] != m) bad++;
            else for (d = 0; d < m; d++) if (r.fv[r.fv_off[f] + d] != c.fv[c.fv_off[f] + d]) bad++;
            if (r.nbr[f] != -2) bad++;
        }
        for (i = 0; i < 3 * c.nvert; i++) if (r.vx[i] != c.vx[i]) bad++;
        CHECK(bad == 0, "round trip: %d differences", bad);
        CHECK(nm_cells_max_closure_error(&r, NULL) < 1e-13, "read cells not closed");
        nm_cells_free(&r);
    }
    /* nvert and nv_per_face checks against input_coor.dat's numbers */
    nm_clear_error();
    /* a vertex count that disagrees with input_coor.dat's last line is a warning naming
     * the file (the manual's own Fig. 21 / Fig. 27 pair disagrees); the file's count is used */
    {
        int w0 = nm_warn_count();
        CHECK(nm_cells_read(bp, dp, n, nv + 1, K, &r) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_warn_count() == w0 + 1 && strstr(nm_last_warning(), "rt_boun.dat:") != NULL,
              "warning: %s", nm_last_warning());
        CHECK(r.nvert == nv, "vertices read %d, expected %d", r.nvert, nv);
        nm_cells_free(&r);
    }
    nm_clear_error();
    CHECK(nm_cells_read(bp, dp, n, nv, K + 1, &r) == NM_ERR, "wrong vertices-per-face accepted");
    CHECK(strstr(nm_errmsg(), "rt_data.id:2:") != NULL, "message: %s", nm_errmsg());
    nm_clear_error();
    nm_cells_free(&c);
    nm_free(X);
}

NM_TEST(cells_read_manual_figure29_layout)
{
    nm_cells c;
    int L, f, bad = 0;
    CHECK(nm_cells_read("tests/data/cells/fig29_boun.dat", "tests/data/cells/fig29_data.id", 2, 12, 4, &c) == NM_OK,
          "%s", nm_errmsg());
    if (c.ncell != 2) return;
    CHECK(c.nface == 12 && c.nvert == 12, "faces %d vertices %d", c.nface, c.nvert);
    CHECK_NEAR(c.vol[0], 1e-6, 1e-15);
    CHECK_NEAR(c.vol[1], 1e-6, 1e-15);
    CHECK_NEAR(nm_cells_total_volume(&c), 2e-6, 1e-15);
    CHECK(nm_cells_max_closure_error(&c, NULL) < 1e-15, "Figure 29 cells not closed");
    for (L = 0; L < 2; L++)
        for (f = c.face_off[L]; f < c.face_off[L + 1]; f++) {
            /* the vertex list is counter-clockwise about the given normal, area matches */
            const int *v = c.fv + c.fv_off[f];
            int m = c.fv_off[f + 1] - c.fv_off[f], i, d;
            double N[3] = { 0, 0, 0 };
            for (i = 0; i < m; i++) {
                const double *a = c.vx + 3 * v[i], *b = c.vx + 3 * v[(i + 1) % m];
                N[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
                N[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
                N[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
            }
            for (d = 0; d < 3; d++) if (fabs(N[d] - c.normal[3 * f + d] * c.area[f]) > 1e-12) bad++;
            if (c.nbr[f] != -2 || m != 4) bad++;
        }
    CHECK(bad == 0, "%d Figure 29 faces inconsistent with their vertices", bad);
    nm_cells_free(&c);
    /* repeated trailing vertices: a tetrahedron written with 4 columns */
    CHECK(nm_cells_read("tests/data/cells/tet_boun.dat", "tests/data/cells/tet_data.id", 1, 4, 4, &c) == NM_OK,
          "%s", nm_errmsg());
    if (c.ncell == 1) {
        for (f = 0; f < 4; f++) CHECK(c.fv_off[f + 1] - c.fv_off[f] == 3, "face %d has %d vertices", f + 1, c.fv_off[f + 1] - c.fv_off[f]);
        CHECK(nm_cells_max_closure_error(&c, NULL) < 2e-6, "tetrahedron closure %g", nm_cells_max_closure_error(&c, NULL));
        nm_cells_free(&c);
    }
}

/* Write text to the scratch file and expect reading it (with the Fig. 29 vertices) to
 * fail with a message containing want. */
static void expect_bad_dataid(const char *name, const char *text, int ncell, const char *want)
{
    char dp[512], full[600];
    nm_cells c;
    nm_test_path(dp, sizeof dp, name);
    CHECK(nm_test_write_file(dp, text) == 0, "cannot write %s", dp);
    nm_clear_error();
    CHECK(nm_cells_read("tests/data/cells/fig29_boun.dat", dp, ncell, 12, 4, &c) == NM_ERR, "%s: broken file accepted", name);
    snprintf(full, sizeof full, "%s:%s", dp, want);
    CHECK(strstr(nm_errmsg(), full) != NULL, "%s: expected '%s' in: %s", name, full, nm_errmsg());
    nm_clear_error();
}

NM_TEST(cells_read_broken_files_give_file_line_errors)
{
    char *good = nm_test_read_file("tests/data/cells/fig29_data.id");
    char *t;
    size_t len;
    CHECK(good != NULL, "cannot read the Figure 29 example");
    if (!good) return;
    len = strlen(good);
    t = malloc(len + 64);
    /* wrong face count: cell 1 claims 7 faces, line 8 is cell 2's header */
    strcpy(t, good);
    t[strchr(t, '\n') - t - 1] = '7';
    expect_bad_dataid("bad_count.id", t, 2, "8: cell 1: expected face 7 of 7");
    /* vertex number out of range on line 3 */
    strcpy(t, good);
    {
        char *p = strstr(t, "1 7 10 4");
        memcpy(p, "1 7 13 4", 8);
    }
    expect_bad_dataid("bad_vertex.id", t, 2, "3: cell 1 face 2: vertex number 13 out of range 1..12");
    /* letters for a number on line 4 */
    strcpy(t, good);
    {
        char *p = strstr(t, "1 0.000000E+00 0.100000E+01");
        memcpy(p + 2, "abcdefghijkl", 12);
    }
    expect_bad_dataid("bad_letters.id", t, 2, "4: face normal x: expected a number, found 'abcdefghijkl'");
    /* truncated after cell 2's third face (line 11) */
    strcpy(t, good);
    {
        int lines = 0;
        char *p = t;
        while (*p && lines < 11) { if (*p == '\n') lines++; p++; }
        *p = '\0';
    }
    expect_bad_dataid("truncated.id", t, 2, "11: cell 2: expected face 4 of 6, found the end of the file");
    /* a cell missing entirely */
    expect_bad_dataid("short.id", t, 3, "11: cell 2: expected face 4 of 6");
    /* fewer cells than nodes */
    expect_bad_dataid("fewer.id", good, 3, "15: cell 3 of 3: expected a line 'node volume nfaces', found 'total number of edges = 12' (the file holds 2 cells)");
    /* more cells than nodes */
    expect_bad_dataid("extra.id", good, 1, "8: expected a line 'total ...'");
    /* wrong total face count */
    strcpy(t, good);
    {
        char *p = strstr(t, "= 12");
        memcpy(p, "= 13", 4);
    }
    expect_bad_dataid("bad_total.id", t, 2, "15: total number of faces: the file lists 12 faces, the line says 13");
    /* a normal that is not of unit length */
    strcpy(t, good);
    {
        char *p = strstr(t, "1 0.100000E+01");
        memcpy(p, "1 0.200000E+01", 14);
    }
    expect_bad_dataid("bad_normal.id", t, 2, "2: cell 1 face 1: expected a unit normal");
    /* too few vertex columns */
    strcpy(t, good);
    {
        char *p = strstr(t, " 2 5 11 8");
        memmove(p, p + 2, strlen(p + 2) + 1);
    }
    expect_bad_dataid("bad_columns.id", t, 2, "2: cell 1 face 1: expected node, normal, area and 4 vertex numbers");
    free(t);
    free(good);
    {   /* boun.dat with a letter */
        char bp[512];
        nm_cells c;
        nm_test_path(bp, sizeof bp, "bad_boun.dat");
        nm_test_write_file(bp, "0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.x 0.0\n0.0 0.0 1.0\n");
        nm_clear_error();
        CHECK(nm_cells_read(bp, "tests/data/cells/tet_data.id", 1, 4, 4, &c) == NM_ERR, "bad boun.dat accepted");
        CHECK(strstr(nm_errmsg(), "bad_boun.dat:3: vertex y: expected a number, found '1.x'") != NULL, "message: %s", nm_errmsg());
        nm_clear_error();
    }
}

NM_TEST(voronoi_nearly_degenerate_lattices_stay_closed)
{
    /* jitter far below, near and above the clip tolerance (1e-9 of the spacing): the
     * vertices where 8 cells meet split into tiny features or are snapped */
    static const double amps[] = { 1e-13, 1e-10, 1e-9, 1e-8, 1e-7, 1e-5 };
    const int nx = 7, n = nx * nx * nx;
    const double h = 1.0 / 6.0;
    int a;
    for (a = 0; a < (int)(sizeof amps / sizeof amps[0]); a++) {
        size_t m0 = nm_mem_current();
        double *X = jittered_box(nx, nx, nx, h, amps[a]);
        nm_cells c;
        char what[64];
        snprintf(what, sizeof what, "lattice jittered by %g h", amps[a]);
        CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s: %s", what, nm_errmsg());
        if (c.ncell == n) {
            check_cells_sane(&c, n, what);
            CHECK(fabs(nm_cells_total_volume(&c) - 1.0) < 1e-12, "%s: total volume %.17g, expected 1",
                  what, nm_cells_total_volume(&c));
            if (amps[a] < 1e-9) CHECK(c.nface == 6 * n, "%s: %d faces, expected the lattice's %d", what, c.nface, 6 * n);
            nm_cells_free(&c);
        }
        nm_free(X);
        CHECK(nm_mem_current() == m0, "%s: %ld bytes not freed", what, (long)(nm_mem_current() - m0));
    }
}

NM_TEST(voronoi_coincident_nodes_are_an_error)
{
    double o[3] = { 0.0, 0.0, 0.0 }, *X = lattice(3, 3, 3, 0.5, o);
    nm_cells c;
    size_t m0 = nm_mem_current();
    X[3 * 13] = X[3 * 12];   /* node 14 onto node 13 */
    X[3 * 13 + 1] = X[3 * 12 + 1];
    X[3 * 13 + 2] = X[3 * 12 + 2];
    nm_clear_error();
    CHECK(nm_voronoi_build(27, X, NULL, &c) == NM_ERR, "coincident nodes accepted");
    CHECK(strstr(nm_errmsg(), "nodes 13 and 14 coincide") != NULL, "message: %s", nm_errmsg());
    CHECK(nm_mem_current() == m0, "%ld bytes not freed on the error path", (long)(nm_mem_current() - m0));
    nm_clear_error();
    nm_free(X);
}

/* Rotate x by a about z, then by b about x. */
static void rotate2(double *x, double a, double b)
{
    double c = cos(a), s = sin(a), y0 = c * x[0] - s * x[1], y1 = s * x[0] + c * x[1];
    x[0] = y0; x[1] = y1;
    c = cos(b); s = sin(b);
    y0 = c * x[1] - s * x[2]; y1 = s * x[1] + c * x[2];
    x[1] = y0; x[2] = y1;
}

/* Euler characteristic V - E + F of the hull's facet polygons (2 for a closed hull). */
static int hull_euler(const nm_hull *h, int n)
{
    int *seen = nm_alloc((size_t)n, sizeof *seen, "test"), V = 0, i;
    for (i = 0; i < h->poly_off[h->nplane]; i++) if (!seen[h->poly[i]]) { seen[h->poly[i]] = 1; V++; }
    nm_free(seen);
    return V - h->poly_off[h->nplane] / 2 + h->nplane;
}

NM_TEST(hull_and_cells_of_rotated_lattices)
{
    /* a rotated cube lattice (coplanar points with inexact coordinates) and the lattice
     * points of a ball, rotated (many small coplanar facets) */
    int shape;
    for (shape = 0; shape < 2; shape++) {
        const int R = 4;
        int n = 0, i, j, k;
        double *X = nm_alloc(3 * (size_t)(2 * R + 1) * (2 * R + 1) * (2 * R + 1), sizeof *X, "test");
        nm_hull h;
        nm_cells c;
        for (i = -R; i <= R; i++)
            for (j = -R; j <= R; j++)
                for (k = -R; k <= R; k++) {
                    if (shape == 1 && i * i + j * j + k * k > R * R) continue;
                    X[3 * n] = 0.1 * i; X[3 * n + 1] = 0.1 * j; X[3 * n + 2] = 0.1 * k;
                    rotate2(X + 3 * n, 0.3, 0.7);
                    n++;
                }
        CHECK(nm_hull_build(X, n, NULL, "body 1", &h) == NM_OK, "%s", nm_errmsg());
        CHECK(hull_euler(&h, n) == 2, "shape %d: facet polygons do not close (Euler %d)", shape, hull_euler(&h, n));
        if (shape == 0) {
            CHECK(h.nplane == 6, "rotated box: %d planes", h.nplane);
            CHECK_NEAR(nm_hull_volume(&h, X) / (0.8 * 0.8 * 0.8), 1.0, 1e-13);
        }
        CHECK(nm_voronoi_build(n, X, NULL, &c) == NM_OK, "%s", nm_errmsg());
        if (c.ncell == n) {
            check_cells_sane(&c, n, shape ? "lattice ball" : "rotated box");
            CHECK_NEAR(nm_cells_total_volume(&c) / nm_hull_volume(&h, X), 1.0, 1e-12);
            nm_cells_free(&c);
        }
        nm_hull_free(&h);
        nm_free(X);
    }
}
