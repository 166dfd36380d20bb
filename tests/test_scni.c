/* test_scni.c - SCNI smoothed gradients (scni.c, manual eqs. 29-31): the linear patch
 * test at every node (boundary nodes included) for several kernels, partition of unity
 * of the nodal values, the integration constraint against an independent boundary
 * quadrature, and the error path.  The cells are built here by hand (boxes of a
 * lattice, clipped to the domain) so the test does not depend on voronoi.c; with a
 * jittered cloud the boxes still tile the domain, which is all SCNI needs. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "scni.h"
#include "voronoi.h"
#include "error.h"
#include "mem.h"

static unsigned long sc_seed = 987654321UL;
static double sc_rand(void)                 /* uniform in [0, 1) */
{
    sc_seed = (sc_seed * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return (double)sc_seed / 2147483648.0;
}

typedef struct {
    int n, nx, ny, nz;
    double h;
    double *X;      /* [3n] */
    double *a;      /* [3n] */
    nm_cells c;
} lattice;

static void lattice_free(lattice *m)
{
    nm_free(m->X); nm_free(m->a);
    nm_free(m->c.vol); nm_free(m->c.face_off); nm_free(m->c.normal); nm_free(m->c.area);
    nm_free(m->c.nbr); nm_free(m->c.fv_off); nm_free(m->c.fv); nm_free(m->c.vx);
    memset(m, 0, sizeof *m);
}

/* Box-cell bounds of lattice index i of nx (spacing h): midway to the neighbours,
 * clipped to the domain [0, (nx-1) h]. */
static void box_bounds(int i, int nx, double h, double *lo, double *hi)
{
    *lo = i == 0 ? 0.0 : (i - 0.5) * h;
    *hi = i == nx - 1 ? (nx - 1) * h : (i + 0.5) * h;
}

/* nx*ny*nz nodes at spacing h, interior nodes moved by up to +-jitter*h per direction;
 * cell L = the lattice box of node L (8 vertices of its own, 6 faces, counter-clockwise
 * seen from outside).  Supports are filled later. */
static void lattice_build(lattice *m, int nx, int ny, int nz, double h, double jitter)
{
    /* vertex corners (bits x, y, z) of each face, counter-clockwise seen from outside */
    static const int face_corner[6][4] = {
        {0, 4, 6, 2}, {1, 3, 7, 5},      /* -x, +x */
        {0, 1, 5, 4}, {2, 6, 7, 3},      /* -y, +y */
        {0, 2, 3, 1}, {4, 5, 7, 6}       /* -z, +z */
    };
    int i, j, k, f, v, d;
    int dims[3];
    nm_cells *c = &m->c;
    memset(m, 0, sizeof *m);
    m->nx = nx; m->ny = ny; m->nz = nz; m->h = h;
    dims[0] = nx; dims[1] = ny; dims[2] = nz;
    m->n = nx * ny * nz;
    m->X = nm_alloc(3 * (size_t)m->n, sizeof *m->X, "test nodes");
    m->a = nm_alloc(3 * (size_t)m->n, sizeof *m->a, "test supports");
    c->ncell = m->n;
    c->nface = 6 * m->n;
    c->nvert = 8 * m->n;
    c->vol = nm_alloc((size_t)m->n, sizeof *c->vol, "test cells");
    c->face_off = nm_alloc((size_t)m->n + 1, sizeof *c->face_off, "test cells");
    c->normal = nm_alloc(3 * (size_t)c->nface, sizeof *c->normal, "test cells");
    c->area = nm_alloc((size_t)c->nface, sizeof *c->area, "test cells");
    c->nbr = nm_alloc((size_t)c->nface, sizeof *c->nbr, "test cells");
    c->fv_off = nm_alloc((size_t)c->nface + 1, sizeof *c->fv_off, "test cells");
    c->fv = nm_alloc(4 * (size_t)c->nface, sizeof *c->fv, "test cells");
    c->vx = nm_alloc(3 * (size_t)c->nvert, sizeof *c->vx, "test cells");
    for (k = 0; k < nz; k++)
        for (j = 0; j < ny; j++)
            for (i = 0; i < nx; i++) {
                int L = (k * ny + j) * nx + i, idx[3];
                double lo[3], hi[3], len[3];
                idx[0] = i; idx[1] = j; idx[2] = k;
                for (d = 0; d < 3; d++) {
                    int interior = idx[d] > 0 && idx[d] < dims[d] - 1;
                    box_bounds(idx[d], dims[d], h, &lo[d], &hi[d]);
                    len[d] = hi[d] - lo[d];
                    m->X[3 * L + d] = idx[d] * h
                        + (interior ? jitter * h * (2.0 * sc_rand() - 1.0) : 0.0);
                }
                c->vol[L] = len[0] * len[1] * len[2];
                c->face_off[L + 1] = 6 * (L + 1);
                for (v = 0; v < 8; v++)
                    for (d = 0; d < 3; d++)
                        c->vx[3 * (8 * L + v) + d] = (v >> d) & 1 ? hi[d] : lo[d];
                for (f = 0; f < 6; f++) {
                    int F = 6 * L + f, axis = f / 2, plus = f % 2;
                    int nidx[3];
                    c->fv_off[F + 1] = 4 * (F + 1);
                    for (v = 0; v < 4; v++) c->fv[4 * F + v] = 8 * L + face_corner[f][v];
                    for (d = 0; d < 3; d++) c->normal[3 * F + d] = 0.0;
                    c->normal[3 * F + axis] = plus ? 1.0 : -1.0;
                    c->area[F] = len[(axis + 1) % 3] * len[(axis + 2) % 3];
                    for (d = 0; d < 3; d++) nidx[d] = idx[d];
                    nidx[axis] += plus ? 1 : -1;
                    c->nbr[F] = nidx[axis] < 0 || nidx[axis] >= dims[axis] ? -1
                        : (nidx[2] * ny + nidx[1]) * nx + nidx[0];
                }
            }
}

/* Face areas and cell volumes from the vertices (after moving them): faces are
 * rectangles (v0 v1 v2 v3), cells axis-aligned boxes. */
static void lattice_geometry(lattice *m)
{
    nm_cells *c = &m->c;
    int L, f, d;
    for (f = 0; f < c->nface; f++) {
        const int *v = c->fv + c->fv_off[f];
        double e1 = 0.0, e2 = 0.0;
        for (d = 0; d < 3; d++) {
            double t1 = c->vx[3 * v[1] + d] - c->vx[3 * v[0] + d];
            double t2 = c->vx[3 * v[2] + d] - c->vx[3 * v[1] + d];
            e1 += t1 * t1; e2 += t2 * t2;
        }
        c->area[f] = sqrt(e1 * e2);
    }
    for (L = 0; L < c->ncell; L++) {
        const double *v0 = c->vx + 3 * (8 * L), *v7 = c->vx + 3 * (8 * L + 7);
        c->vol[L] = (v7[0] - v0[0]) * (v7[1] - v0[1]) * (v7[2] - v0[2]);
    }
}

/* Supports: rectangular half-widths fac*h, or a spherical radius fac*h. */
static void lattice_supports(lattice *m, double fac)
{
    int i;
    for (i = 0; i < 3 * m->n; i++) m->a[i] = fac * m->h;
}

/* The cells must close (sum n A = 0) and be oriented outward (checked by the divergence
 * theorem on x: sum_f n_f (x) centroid_f A_f = V I). */
static int lattice_cells_consistent(const lattice *m)
{
    const nm_cells *c = &m->c;
    int L, f, i, d, e;
    for (L = 0; L < c->ncell; L++) {
        double S[9] = {0}, cl[3] = {0};
        for (f = c->face_off[L]; f < c->face_off[L + 1]; f++) {
            double cen[3] = {0, 0, 0};
            for (i = c->fv_off[f]; i < c->fv_off[f + 1]; i++)
                for (d = 0; d < 3; d++) cen[d] += c->vx[3 * c->fv[i] + d] / 4.0;
            for (d = 0; d < 3; d++) {
                cl[d] += c->normal[3 * f + d] * c->area[f];
                for (e = 0; e < 3; e++) S[3 * d + e] += cen[d] * c->normal[3 * f + e] * c->area[f];
            }
        }
        for (d = 0; d < 3; d++) {
            if (fabs(cl[d]) > 1e-12) return 0;
            for (e = 0; e < 3; e++)
                if (fabs(S[3 * d + e] - (d == e ? c->vol[L] : 0.0)) > 1e-12) return 0;
        }
    }
    return 1;
}

/* Linear patch test at every node for u = A x + b, consistency of the values, and the
 * row structure.  Returns the number of failed nodes; *worst gets the largest relative
 * error of the reproduced gradient. */
static int patch_check(const lattice *m, const nm_rk *rk, const nm_smooth *s, double *worst)
{
    static const double A[9] = {0.3, -1.2, 0.7, 2.1, 0.4, -0.5, -0.8, 1.1, 1.6};
    static const double b[3] = {0.25, -3.0, 1.5};
    int L, bad = 0;
    *worst = 0.0;
    for (L = 0; L < m->n; L++) {
        double G[9] = {0}, g0[3] = {0}, gabs = 0.0, psum = 0.0, err = 0.0;
        int e, d, q, has_self = 0, sorted = 1, zero_ok = 1;
        for (e = s->nb.off[L]; e < s->nb.off[L + 1]; e++) {
            int I = s->nb.idx[e];
            const double *gI = s->grad + 3 * e;
            double z[3];
            if (I == L) has_self = 1;
            if (e > s->nb.off[L] && s->nb.idx[e - 1] >= I) sorted = 0;
            for (d = 0; d < 3; d++) z[d] = m->X[3 * L + d] - m->X[3 * I + d];
            if (!nm_in_support(&rk->kern, z, m->a + 3 * I) && s->psi[e] != 0.0) zero_ok = 0;
            psum += s->psi[e];
            for (d = 0; d < 3; d++) {
                double uI = b[d];
                for (q = 0; q < 3; q++) uI += A[3 * d + q] * m->X[3 * I + q];
                for (q = 0; q < 3; q++) G[3 * d + q] += uI * gI[q];
                g0[d] += gI[d];
                gabs += fabs(gI[d]);
            }
        }
        for (d = 0; d < 9; d++) {
            double r = fabs(G[d] - A[d]) / 2.1;     /* relative to max |A_ij| */
            if (r > err) err = r;
        }
        if (err > *worst) *worst = err;
        if (err > 1e-10 || fabs(psum - 1.0) > 1e-12 || !has_self || !sorted || !zero_ok
            || fabs(g0[0]) + fabs(g0[1]) + fabs(g0[2]) > 1e-12 * gabs
            || s->vol[L] != m->c.vol[L]) {
            if (bad < 5)
                fprintf(stderr, "  node %d: grad err %.3g, sum psi - 1 = %.3g, sum grad = (%.3g %.3g %.3g) "
                        "of %.3g, self %d sorted %d zero %d\n", L + 1, err, psum - 1.0,
                        g0[0], g0[1], g0[2], gabs, has_self, sorted, zero_ok);
            bad++;
        }
    }
    return bad;
}

/* Psi_I at x accumulated with weight w*n into B[3n] (independent of scni.c). */
static int add_point(const nm_rk *rk, const lattice *m, const nm_grid *g, const double x[3],
                     double w, const double n[3], double *B)
{
    int nb[512], k, cnt = nm_grid_covering(g, x, nb, 512);
    double psi[512], *work;
    nm_rkdiag diag;
    if (cnt > 512 || cnt < rk->nbasis) return -1;
    work = nm_alloc((size_t)nm_rk_work_size(rk, cnt), sizeof *work, "test");
    if (nm_rk_eval(rk, x, cnt, nb, m->X, m->a, psi, NULL, 0, &diag, work) != NM_OK) {
        nm_free(work);
        return -1;
    }
    for (k = 0; k < cnt; k++) {
        B[3 * nb[k]] += w * psi[k] * n[0];
        B[3 * nb[k] + 1] += w * psi[k] * n[1];
        B[3 * nb[k] + 2] += w * psi[k] * n[2];
    }
    nm_free(work);
    return 0;
}

/* Integration constraint: sum_L b_I(x_L) V_L = int_{dOmega} Psi_I n, the right side by
 * the centroid-triangle midpoint rule on the boundary faces (nbr == -1).  Returns the
 * largest difference relative to the largest |boundary integral|, or -1 on failure. */
static double constraint_error(const lattice *m, const nm_rk *rk, const nm_smooth *s)
{
    const nm_cells *c = &m->c;
    double *lhs = nm_alloc(3 * (size_t)m->n, sizeof *lhs, "test");
    double *rhs = nm_alloc(3 * (size_t)m->n, sizeof *rhs, "test");
    nm_grid *g = nm_grid_build(m->n, m->X, m->a, &rk->kern, 0.0);
    double big = 0.0, err = 0.0;
    int L, e, f, i, d, fail = 0;
    for (L = 0; L < m->n; L++)
        for (e = s->nb.off[L]; e < s->nb.off[L + 1]; e++)
            for (d = 0; d < 3; d++) lhs[3 * s->nb.idx[e] + d] += s->grad[3 * e + d] * s->vol[L];
    for (f = 0; f < c->nface && !fail; f++) {
        int i0 = c->fv_off[f], nv = c->fv_off[f + 1] - i0;
        double cen[3] = {0, 0, 0};
        if (c->nbr[f] != -1) continue;
        for (i = 0; i < nv; i++)
            for (d = 0; d < 3; d++) cen[d] += c->vx[3 * c->fv[i0 + i] + d] / nv;
        for (i = 0; i < nv && !fail; i++) {
            const double *p = c->vx + 3 * c->fv[i0 + i], *q = c->vx + 3 * c->fv[i0 + (i + 1) % nv];
            double u[3], v[3], cr[3], area, mid[3][3];
            int t;
            for (d = 0; d < 3; d++) {
                u[d] = p[d] - cen[d]; v[d] = q[d] - cen[d];
                mid[0][d] = 0.5 * (cen[d] + p[d]);
                mid[1][d] = 0.5 * (p[d] + q[d]);
                mid[2][d] = 0.5 * (q[d] + cen[d]);
            }
            cr[0] = u[1] * v[2] - u[2] * v[1];
            cr[1] = u[2] * v[0] - u[0] * v[2];
            cr[2] = u[0] * v[1] - u[1] * v[0];
            area = 0.5 * sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
            for (t = 0; t < 3; t++)
                if (add_point(rk, m, g, mid[t], area / 3.0, c->normal + 3 * f, rhs) != 0) fail = 1;
        }
    }
    for (i = 0; i < 3 * m->n; i++) if (fabs(rhs[i]) > big) big = fabs(rhs[i]);
    for (i = 0; i < 3 * m->n; i++) {
        double r = fabs(lhs[i] - rhs[i]) / (big > 0.0 ? big : 1.0);
        if (r > err) err = r;
    }
    nm_grid_destroy(g);
    nm_free(lhs); nm_free(rhs);
    return fail || !(big > 0.0) ? -1.0 : err;
}

/* Build SCNI data on the nodes and cells of m and run the patch and constraint checks. */
static void check_patch_on(const lattice *m, const nm_rk *rk, const char *label)
{
    nm_smooth s;
    double worst, cerr;
    int bad, L;
    if (nm_scni_build(rk, m->n, m->X, m->a, &m->c, 1, &s) != NM_OK) {
        CHECK(0, "%s: %s", label, nm_errmsg());
        nm_clear_error();
        return;
    }
    CHECK(s.nb.n == m->n && s.nb.off[0] == 0, "rows %d", s.nb.n);
    bad = patch_check(m, rk, &s, &worst);
    CHECK(bad == 0, "%s: %d of %d nodes fail the patch test (worst gradient error %.3g)",
          label, bad, m->n, worst);
    cerr = constraint_error(m, rk, &s);
    CHECK(cerr >= 0.0 && cerr < 1e-12, "%s: integration constraint error %.3g", label, cerr);
    CHECK(s.rcond != NULL, "rcond requested");
    for (L = 0; s.rcond && L < m->n; L++)
        if (!(s.rcond[L] > 0.0 && s.rcond[L] <= 1.0)) {
            CHECK(0, "%s: node %d rcond %g", label, L + 1, s.rcond[L]);
            break;
        }
    nm_smooth_free(&s);
    CHECK(s.psi == NULL && s.grad == NULL && s.nb.idx == NULL, "freed");
}

/* Patch test on a (jittered) lattice with hand-built box cells. */
static void run_patch(int nx, int ny, int nz, double jitter, int norder, int ispline, double fac)
{
    lattice m;
    nm_rk rk;
    char label[96];
    CHECK(nm_rk_init(&rk, norder, ispline) == 0, "rk init %d %d", norder, ispline);
    lattice_build(&m, nx, ny, nz, 0.1, jitter);
    lattice_supports(&m, fac);
    CHECK(lattice_cells_consistent(&m), "hand-built cells do not close");
    snprintf(label, sizeof label, "box cells, NORDER %d ISPLINE %d jitter %g", norder, ispline, jitter);
    check_patch_on(&m, &rk, label);
    lattice_free(&m);
}

NM_TEST(scni_linear_patch_box_lattice)
{
    run_patch(6, 5, 4, 0.0, 1, 3, 1.6);      /* cubic, rectangular */
    run_patch(6, 5, 4, 0.0, 1, 1, 1.002);    /* linear spline at the preprocessor default */
    run_patch(5, 5, 5, 0.0, 1, 8, 2.0);      /* cubic, spherical */
}

NM_TEST(scni_linear_patch_jittered_lattice)
{
    run_patch(6, 5, 5, 0.3, 1, 1, 1.8);
    run_patch(6, 5, 5, 0.3, 1, 2, 1.8);
    run_patch(6, 5, 5, 0.3, 1, 3, 1.8);
    run_patch(6, 5, 5, 0.3, 1, 5, 2.0);
    run_patch(6, 5, 5, 0.3, 1, 7, 2.2);
    run_patch(6, 5, 5, 0.3, 1, 10, 2.4);
}

NM_TEST(scni_linear_patch_quadratic_basis)
{
    /* a quadratic basis reproduces linear fields too, so the linear patch test holds */
    run_patch(6, 6, 6, 0.2, 2, 3, 2.6);
}

NM_TEST(scni_without_rcond_and_thin_domain)
{
    /* one layer of cells in z: nodes on z = 0 and z = h only */
    lattice m;
    nm_rk rk;
    nm_smooth s;
    double worst;
    nm_rk_init(&rk, 1, 4);
    lattice_build(&m, 7, 3, 2, 0.5, 0.0);
    lattice_supports(&m, 1.4);
    CHECK(nm_scni_build(&rk, m.n, m.X, m.a, &m.c, 0, &s) == NM_OK, "%s", nm_errmsg());
    CHECK(s.rcond == NULL, "no rcond unless asked");
    CHECK(patch_check(&m, &rk, &s, &worst) == 0, "thin domain: worst %.3g", worst);
    nm_smooth_free(&s);
    lattice_free(&m);
}

NM_TEST(scni_error_names_the_node)
{
    lattice m;
    nm_rk rk;
    nm_smooth s;
    int v, K = 21;
    const char *msg;
    nm_rk_init(&rk, 1, 3);
    lattice_build(&m, 4, 4, 4, 0.1, 0.0);
    lattice_supports(&m, 1.5);
    /* move node 22's cell far from every node: its quadrature points are not covered */
    for (v = 0; v < 8; v++) m.c.vx[3 * (8 * K + v)] += 5.0;
    CHECK(nm_scni_build(&rk, m.n, m.X, m.a, &m.c, 0, &s) == NM_ERR, "far cell accepted");
    msg = nm_errmsg();
    CHECK(strstr(msg, "node 22:") != NULL, "message does not name node 22: %s", msg);
    CHECK(strstr(msg, "0 neighbours") != NULL, "message lacks the count: %s", msg);
    CHECK(strstr(msg, "support size a = (0.15, 0.15, 0.15)") != NULL, "message lacks the support: %s", msg);
    CHECK(s.psi == NULL && s.nb.off == NULL && s.vol == NULL, "output left allocated");
    nm_clear_error();
    lattice_free(&m);

    /* all nodes in one plane: enough neighbours, but the moment matrix is singular */
    lattice_build(&m, 4, 4, 1, 0.1, 0.0);
    for (v = 0; v < m.c.nvert; v++) {           /* give the cells thickness h */
        m.c.vx[3 * v + 2] = (v % 8) & 4 ? 0.05 : -0.05;   /* corner bit z */
    }
    lattice_geometry(&m);
    lattice_supports(&m, 1.5);
    CHECK(nm_scni_build(&rk, m.n, m.X, m.a, &m.c, 0, &s) == NM_ERR, "coplanar nodes accepted");
    msg = nm_errmsg();
    CHECK(strstr(msg, "singular") != NULL && strstr(msg, "node 1,") != NULL
          && strstr(msg, "neighbours") != NULL && strstr(msg, "support size") != NULL,
          "message: %s", msg);
    nm_clear_error();
    lattice_free(&m);
}

NM_TEST(scni_linear_patch_voronoi_cells)
{
    /* the project's Voronoi cells of a jittered cloud (boundary nodes stay on the
     * faces of the box, so the hull is the box) */
    lattice m;
    nm_rk rk;
    nm_cells vc;
    int *body, i, ispline;
    double tot = 0.0;
    lattice_build(&m, 6, 6, 6, 0.1, 0.3);
    body = nm_alloc((size_t)m.n, sizeof *body, "test bodies");
    for (i = 0; i < m.n; i++) body[i] = 1;
    memset(&vc, 0, sizeof vc);
    if (nm_voronoi_build(m.n, m.X, body, &vc) != NM_OK) {
        CHECK(0, "Voronoi build: %s", nm_errmsg());
        nm_clear_error();
        nm_free(body);
        lattice_free(&m);
        return;
    }
    for (i = 0; i < vc.ncell; i++) tot += vc.vol[i];
    CHECK(fabs(tot - 0.125) < 1e-12, "Voronoi cells fill %.17g of the box's 0.125", tot);
    /* swap the hand-built cells for the Voronoi ones */
    nm_free(m.c.vol); nm_free(m.c.face_off); nm_free(m.c.normal); nm_free(m.c.area);
    nm_free(m.c.nbr); nm_free(m.c.fv_off); nm_free(m.c.fv); nm_free(m.c.vx);
    m.c = vc;
    for (ispline = 1; ispline <= 10; ispline += 3) {     /* 1, 4, 7, 10 */
        char label[64];
        nm_rk_init(&rk, 1, ispline);
        lattice_supports(&m, ispline > 5 ? 2.4 : 1.8);
        snprintf(label, sizeof label, "Voronoi cells, ISPLINE %d", ispline);
        check_patch_on(&m, &rk, label);
    }
    nm_cells_free(&m.c);
    memset(&m.c, 0, sizeof m.c);
    nm_free(body);
    lattice_free(&m);
}
