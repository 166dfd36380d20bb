/* scni.c - stabilized conforming nodal integration (Chen et al. 2001), manual eqs. 29-31.
 *
 * For node L with cell Omega_L (volume V_L) the smoothed gradient of every shape
 * function is the boundary integral of eq. 31,
 *     b_I(x_L) = (1/V_L) sum_f n_f int_f Psi_I dGamma,
 * and Psi_I(x_L) is kept for the nodal values.  Each face polygon is split into
 * triangles from its vertex centroid; each triangle uses the edge-midpoint rule
 * (3 points, weight A/3, exact for quadratics).  The cells' own normal and area are
 * used: the triangle areas computed from the vertices are scaled to sum to area[f], so
 * the constant and linear consistency of the smoothed gradient rests on the same
 * numbers as nm_cells_max_closure_error checks.  A face's spoke midpoint (centroid to
 * vertex) serves its two triangles, and a polygon-edge midpoint serves the two faces of
 * the cell that share the edge (matched by vertex numbers), so each distinct point is
 * evaluated once per cell.  Neighbour faces of two cells are integrated at the same
 * points, which is what makes sum_L b_I(x_L) V_L equal the boundary integral of Psi_I n
 * (the integration constraint).  The nodes covering a point are found with the exact
 * test nm_in_support among the cell's candidates (one grid query per cell for the
 * nodes whose supports meet the box around the cell's points), which gives the same
 * ascending lists as nm_grid_covering at each point, at a fraction of the cost.
 *
 * Calls: neighbor.c (nm_grid_*), rkshape.c (nm_rk_eval), mem.c, error.c.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "scni.h"
#include "error.h"
#include "mem.h"
#include "timers.h"

typedef struct {
    double x[3];     /* quadrature point */
    double wn[3];    /* weight times outward normal (summed over the faces using it) */
    int e0, e1;      /* vertex numbers of a polygon edge, or -1 for a spoke point */
} qpoint;

typedef struct {
    const nm_rk *rk;
    const double *X, *a;
    const nm_grid *g;
    int want_rcond;
    /* one evaluation */
    int cap;             /* capacity of nbq, psiq and work */
    int *nbq;
    double *psiq;
    double *work;
    /* the current cell */
    int *mark;           /* [n] slot of a node in the local lists, -1 when absent */
    int lcap, nloc;
    int *lid;
    double *lpsi, *lgrad;
    int qcap, nq;
    qpoint *q;
    double rmax;         /* largest distance from a node to its support's boundary */
    int ccap, ncand;
    int *cand;           /* [ccap] candidate nodes of the current cell */
    int twcap;
    double *tw;          /* [twcap] triangle weights of one face */
    int ocap;
    int *order;          /* [ocap] sorted row */
} scni_ws;

static void grow_eval(scni_ws *w, int need)
{
    int cap = w->cap;
    while (cap < need) cap *= 2;
    nm_free(w->psiq); nm_free(w->work);
    w->cap = cap;
    w->nbq = nm_realloc(w->nbq, (size_t)cap, sizeof *w->nbq, "SCNI neighbour scratch");
    w->psiq = nm_alloc((size_t)cap, sizeof *w->psiq, "SCNI shape scratch");
    w->work = nm_alloc((size_t)nm_rk_work_size(w->rk, cap), sizeof *w->work, "SCNI RK scratch");
}

/* Candidates of the current cell: every node whose support may meet the box
 * [lo, hi] (a superset, ascending), found once per cell so that each quadrature point
 * tests only these instead of searching the grid again. */
static void cell_candidates(scni_ws *w, const double lo[3], const double hi[3])
{
    double cen[3], half[3], r2 = 0.0, R;
    int k, d, cnt, m = 0, sph = w->rk->kern.spherical, switched;
    for (d = 0; d < 3; d++) {
        cen[d] = 0.5 * (lo[d] + hi[d]);
        half[d] = 0.5 * (hi[d] - lo[d]);
        r2 += half[d] * half[d];
    }
    R = (sqrt(r2) + w->rmax) * (1.0 + 1e-9);
    switched = nm_timer_switch(NM_T_SHAPE, NM_T_NEIGHBOR);
    cnt = nm_grid_within(w->g, cen, R, w->cand, w->ccap);
    if (cnt > w->ccap) {
        while (w->ccap < cnt) w->ccap *= 2;
        nm_free(w->cand);
        w->cand = nm_alloc((size_t)w->ccap, sizeof *w->cand, "SCNI cell candidates");
        cnt = nm_grid_within(w->g, cen, R, w->cand, w->ccap);
    }
    if (switched) nm_timer_switch(NM_T_NEIGHBOR, NM_T_SHAPE);
    for (k = 0; k < cnt; k++) {             /* keep those whose support meets the box */
        const double *xI = w->X + 3 * w->cand[k], *aI = w->a + 3 * w->cand[k];
        int keep = 1;
        if (sph) {
            double dd = 0.0;
            for (d = 0; d < 3; d++) {
                double t = fabs(cen[d] - xI[d]) - half[d];
                if (t > 0.0) dd += t * t;
            }
            keep = sqrt(dd) < aI[0] * (1.0 + 1e-9);
        } else {
            for (d = 0; d < 3; d++)
                if (!(fabs(cen[d] - xI[d]) < (aI[d] + half[d]) * (1.0 + 1e-9))) keep = 0;
        }
        if (keep) w->cand[m++] = w->cand[k];
    }
    w->ncand = m;
}

/* Nodes covering x (the exact test nm_in_support), ascending, into w->nbq. */
static int covering_in_cell(scni_ws *w, const double x[3])
{
    int k, cnt = 0;
    for (k = 0; k < w->ncand; k++) {
        int I = w->cand[k];
        double z[3];
        z[0] = x[0] - w->X[3 * I];
        z[1] = x[1] - w->X[3 * I + 1];
        z[2] = x[2] - w->X[3 * I + 2];
        if (nm_in_support(&w->rk->kern, z, w->a + 3 * I)) {
            if (cnt == w->cap) grow_eval(w, cnt + 1);
            w->nbq[cnt++] = I;
        }
    }
    return cnt;
}

/* Shape functions at x into w->psiq over the w->nbq[0..*nnb-1] covering nodes. */
static int eval_point(scni_ws *w, int L, const double x[3], int *nnb, double *rcmin)
{
    nm_rkdiag diag;
    const double *aL = w->a + 3 * L;
    int cnt = covering_in_cell(w, x);
    *nnb = cnt;
    if (cnt < w->rk->nbasis)
        return nm_fail(NULL, 0, "SCNI: node %d: moment matrix singular at point "
                       "(%.9g, %.9g, %.9g) %s: %d neighbour%s cover the point, "
                       "NORDER=%d needs at least %d; support size a = (%g, %g, %g)",
                       L + 1, x[0], x[1], x[2], x == w->X + 3 * L ? "(the node)" : "of its cell",
                       cnt, cnt == 1 ? "" : "s",
                       w->rk->norder, w->rk->nbasis, aL[0], aL[1], aL[2]);
    diag.rcond = -1.0;
    diag.fail_column = -1;
    if (nm_rk_eval(w->rk, x, cnt, w->nbq, w->X, w->a, w->psiq, NULL,
                   w->want_rcond, &diag, w->work) != NM_OK)
        return nm_fail(NULL, 0, "SCNI: node %d, point (%.9g, %.9g, %.9g) %s: "
                       "%d neighbours, support size a = (%g, %g, %g)",
                       L + 1, x[0], x[1], x[2], x == w->X + 3 * L ? "(the node)" : "of its cell",
                       cnt, aL[0], aL[1], aL[2]);
    if (w->want_rcond && diag.rcond >= 0.0 && diag.rcond < *rcmin) *rcmin = diag.rcond;
    return NM_OK;
}

/* Slot of node id in the current cell's lists (added with zero values if new). */
static int local_slot(scni_ws *w, int id)
{
    int k = w->mark[id];
    if (k >= 0) return k;
    if (w->nloc == w->lcap) {
        w->lcap *= 2;
        w->lid = nm_realloc(w->lid, (size_t)w->lcap, sizeof *w->lid, "SCNI cell nodes");
        w->lpsi = nm_realloc(w->lpsi, (size_t)w->lcap, sizeof *w->lpsi, "SCNI cell values");
        w->lgrad = nm_realloc(w->lgrad, 3 * (size_t)w->lcap, sizeof *w->lgrad, "SCNI cell gradients");
    }
    k = w->nloc++;
    w->lid[k] = id;
    w->lpsi[k] = 0.0;
    w->lgrad[3 * k] = w->lgrad[3 * k + 1] = w->lgrad[3 * k + 2] = 0.0;
    w->mark[id] = k;
    return k;
}

static qpoint *new_point(scni_ws *w)
{
    if (w->nq == w->qcap) {
        w->qcap *= 2;
        w->q = nm_realloc(w->q, (size_t)w->qcap, sizeof *w->q, "SCNI quadrature points");
    }
    return &w->q[w->nq++];
}

/* Add weight*normal to the midpoint of edge (v0, v1), shared with earlier faces. */
static void add_edge_point(scni_ws *w, const nm_cells *c, int v0, int v1,
                           double wt, const double n[3])
{
    int lo = v0 < v1 ? v0 : v1, hi = v0 < v1 ? v1 : v0, k, d;
    qpoint *p;
    for (k = 0; k < w->nq; k++)
        if (w->q[k].e0 == lo && w->q[k].e1 == hi) break;
    if (k < w->nq) {
        p = &w->q[k];
    } else {
        p = new_point(w);
        p->e0 = lo; p->e1 = hi;
        for (d = 0; d < 3; d++) {
            p->x[d] = 0.5 * (c->vx[3 * v0 + d] + c->vx[3 * v1 + d]);
            p->wn[d] = 0.0;
        }
    }
    for (d = 0; d < 3; d++) p->wn[d] += wt * n[d];
}

/* Twice the area of triangle (p, q, r). */
static double twice_area(const double p[3], const double q[3], const double r[3])
{
    double u[3], v[3], cr[3];
    int d;
    for (d = 0; d < 3; d++) { u[d] = q[d] - p[d]; v[d] = r[d] - p[d]; }
    cr[0] = u[1] * v[2] - u[2] * v[1];
    cr[1] = u[2] * v[0] - u[0] * v[2];
    cr[2] = u[0] * v[1] - u[1] * v[0];
    return sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
}

/* Quadrature points of cell L into w->q (the surface integral of eq. 31).  Face f with
 * vertices v_0..v_m-1 and vertex centroid g is split into triangles (g, v_i, v_i+1) of
 * area A_i, scaled so that sum A_i = area[f]; the edge-midpoint rule puts weight A_i/3
 * on the midpoints of g-v_i, v_i-v_i+1 and v_i+1-g, so spoke point i carries
 * (A_i-1 + A_i)/3 and edge point i carries A_i/3. */
static int cell_points(scni_ws *w, const nm_cells *c, int L)
{
    int f, i, d;
    w->nq = 0;
    for (f = c->face_off[L]; f < c->face_off[L + 1]; f++) {
        const int *fv = c->fv + c->fv_off[f];
        const double *n = c->normal + 3 * f;
        int m = c->fv_off[f + 1] - c->fv_off[f];
        double cen[3] = {0.0, 0.0, 0.0}, sum = 0.0, scale;
        if (c->area[f] == 0.0) continue;                /* a degenerate face adds nothing */
        if (m < 3 || !(c->area[f] > 0.0))
            return nm_fail(NULL, 0, "SCNI: node %d: face %d of its cell has %d vertices "
                           "and area %g, expected at least 3 vertices and area >= 0",
                           L + 1, f - c->face_off[L] + 1, m, c->area[f]);
        if (m > w->twcap) {
            while (w->twcap < m) w->twcap *= 2;
            w->tw = nm_realloc(w->tw, (size_t)w->twcap, sizeof *w->tw, "SCNI face scratch");
        }
        for (i = 0; i < m; i++) {
            if (fv[i] < 0 || fv[i] >= c->nvert)
                return nm_fail(NULL, 0, "SCNI: node %d: face %d of its cell refers to vertex %d, "
                               "expected 1..%d", L + 1, f - c->face_off[L] + 1, fv[i] + 1, c->nvert);
            for (d = 0; d < 3; d++) cen[d] += c->vx[3 * fv[i] + d];
        }
        for (d = 0; d < 3; d++) cen[d] /= m;
        for (i = 0; i < m; i++) {
            w->tw[i] = 0.5 * twice_area(cen, c->vx + 3 * fv[i], c->vx + 3 * fv[(i + 1) % m]);
            sum += w->tw[i];
        }
        if (!(sum > 0.0))
            return nm_fail(NULL, 0, "SCNI: node %d: face %d of its cell has area %g but "
                           "its %d vertices span no area", L + 1, f - c->face_off[L] + 1,
                           c->area[f], m);
        scale = c->area[f] / (3.0 * sum);
        for (i = 0; i < m; i++) w->tw[i] *= scale;     /* now A_i / 3 */
        for (i = 0; i < m; i++) {
            const double *vi = c->vx + 3 * fv[i];
            double wt = w->tw[i] + w->tw[(i + m - 1) % m];
            qpoint *p = new_point(w);
            p->e0 = p->e1 = -1;
            for (d = 0; d < 3; d++) {
                p->x[d] = 0.5 * (cen[d] + vi[d]);
                p->wn[d] = wt * n[d];
            }
            add_edge_point(w, c, fv[i], fv[(i + 1) % m], w->tw[i], n);
        }
    }
    return NM_OK;
}

static int cmp_int(const void *pa, const void *pb)
{
    int x = *(const int *)pa, y = *(const int *)pb;
    return (x > y) - (x < y);
}

static void sort_ints(int *v, int n)
{
    int i, j, t;
    if (n > 64) { qsort(v, (size_t)n, sizeof *v, cmp_int); return; }
    for (i = 1; i < n; i++) {
        t = v[i];
        for (j = i; j > 0 && v[j - 1] > t; j--) v[j] = v[j - 1];
        v[j] = t;
    }
}

int nm_scni_build(const nm_rk *rk, int n, const double *X, const double *a,
                  const nm_cells *c, int want_rcond, nm_smooth *s)
{
    scni_ws w;
    nm_grid *g = NULL;
    int L, k, i, rc = NM_OK;
    size_t nnz_cap, nnz = 0;

    if (!s) return nm_fail(NULL, 0, "SCNI: no output");
    memset(s, 0, sizeof *s);
    if (!rk || n < 0 || (n > 0 && (!X || !a)) || !c)
        return nm_fail(NULL, 0, "SCNI: expected shape-function settings, nodes, supports and cells");
    if (c->ncell != n)
        return nm_fail(NULL, 0, "SCNI: expected one cell per node (%d), found %d cells", n, c->ncell);
    {
        int sw = nm_timer_switch(NM_T_SHAPE, NM_T_NEIGHBOR);
        g = nm_grid_build(n, X, a, &rk->kern, 0.0);
        if (sw) nm_timer_switch(NM_T_NEIGHBOR, NM_T_SHAPE);
    }
    if (!g) return nm_fail(NULL, 0, "SCNI: neighbour search for %d nodes", n);

    memset(&w, 0, sizeof w);
    w.rk = rk; w.X = X; w.a = a; w.g = g; w.want_rcond = want_rcond;
    w.cap = 64;
    w.nbq = nm_alloc((size_t)w.cap, sizeof *w.nbq, "SCNI neighbour scratch");
    w.psiq = nm_alloc((size_t)w.cap, sizeof *w.psiq, "SCNI shape scratch");
    w.work = nm_alloc((size_t)nm_rk_work_size(rk, w.cap), sizeof *w.work, "SCNI RK scratch");
    w.mark = nm_alloc(n > 0 ? (size_t)n : 1, sizeof *w.mark, "SCNI node marks");
    for (i = 0; i < n; i++) w.mark[i] = -1;
    w.lcap = 128;
    w.lid = nm_alloc((size_t)w.lcap, sizeof *w.lid, "SCNI cell nodes");
    w.lpsi = nm_alloc((size_t)w.lcap, sizeof *w.lpsi, "SCNI cell values");
    w.lgrad = nm_alloc(3 * (size_t)w.lcap, sizeof *w.lgrad, "SCNI cell gradients");
    w.qcap = 256;
    w.q = nm_alloc((size_t)w.qcap, sizeof *w.q, "SCNI quadrature points");
    w.ccap = 256;
    w.cand = nm_alloc((size_t)w.ccap, sizeof *w.cand, "SCNI cell candidates");
    for (i = 0; i < n; i++) {
        const double *aI = a + 3 * i;
        double r = rk->kern.spherical ? aI[0]
                 : sqrt(aI[0] * aI[0] + aI[1] * aI[1] + aI[2] * aI[2]);
        if (r > w.rmax) w.rmax = r;
    }
    w.twcap = 16;
    w.tw = nm_alloc((size_t)w.twcap, sizeof *w.tw, "SCNI face scratch");
    w.ocap = w.lcap;
    w.order = nm_alloc((size_t)w.ocap, sizeof *w.order, "SCNI row order");

    nnz_cap = 32 * (size_t)(n > 0 ? n : 1);
    s->nb.n = n;
    s->nb.off = nm_alloc((size_t)n + 1, sizeof *s->nb.off, "SCNI rows");
    s->nb.idx = nm_alloc(nnz_cap, sizeof *s->nb.idx, "SCNI row nodes");
    s->psi = nm_alloc(nnz_cap, sizeof *s->psi, "SCNI nodal shape values");
    s->grad = nm_alloc(3 * nnz_cap, sizeof *s->grad, "SCNI smoothed gradients");
    s->vol = nm_alloc(n > 0 ? (size_t)n : 1, sizeof *s->vol, "SCNI cell volumes");
    if (want_rcond) s->rcond = nm_alloc(n > 0 ? (size_t)n : 1, sizeof *s->rcond, "SCNI rcond");

    for (L = 0; L < n && rc == NM_OK; L++) {
        double rcmin = 1e300, inv_v, box_lo[3], box_hi[3];
        int nnb, qk, *order;
        const double vL = c->vol[L];
        if (!(vL > 0.0) || !isfinite(vL)) {
            rc = nm_fail(NULL, 0, "SCNI: node %d: cell volume %g, expected > 0", L + 1, vL);
            break;
        }
        s->vol[L] = vL;
        inv_v = 1.0 / vL;
        w.nloc = 0;

        /* the cell's quadrature points and the box holding them and x_L */
        if ((rc = cell_points(&w, c, L)) != NM_OK) break;
        for (k = 0; k < 3; k++) box_lo[k] = box_hi[k] = X[3 * L + k];
        for (qk = 0; qk < w.nq; qk++)
            for (k = 0; k < 3; k++) {
                if (w.q[qk].x[k] < box_lo[k]) box_lo[k] = w.q[qk].x[k];
                if (w.q[qk].x[k] > box_hi[k]) box_hi[k] = w.q[qk].x[k];
            }
        cell_candidates(&w, box_lo, box_hi);

        /* Psi_I(x_L) */
        if ((rc = eval_point(&w, L, X + 3 * L, &nnb, &rcmin)) != NM_OK) break;
        for (k = 0; k < nnb; k++) w.lpsi[local_slot(&w, w.nbq[k])] = w.psiq[k];

        /* eq. 31: sum over the cell's quadrature points of Psi_I w n */
        for (qk = 0; qk < w.nq; qk++) {
            const qpoint *p = &w.q[qk];
            if ((rc = eval_point(&w, L, p->x, &nnb, &rcmin)) != NM_OK) break;
            for (k = 0; k < nnb; k++) {
                int sl = local_slot(&w, w.nbq[k]);
                double ps = w.psiq[k];
                w.lgrad[3 * sl] += ps * p->wn[0];
                w.lgrad[3 * sl + 1] += ps * p->wn[1];
                w.lgrad[3 * sl + 2] += ps * p->wn[2];
            }
        }
        if (rc != NM_OK) break;

        /* row L, ascending */
        if (nnz + (size_t)w.nloc > nnz_cap) {
            while (nnz + (size_t)w.nloc > nnz_cap) nnz_cap *= 2;
            s->nb.idx = nm_realloc(s->nb.idx, nnz_cap, sizeof *s->nb.idx, "SCNI row nodes");
            s->psi = nm_realloc(s->psi, nnz_cap, sizeof *s->psi, "SCNI nodal shape values");
            s->grad = nm_realloc(s->grad, 3 * nnz_cap, sizeof *s->grad, "SCNI smoothed gradients");
        }
        if (w.ocap < w.lcap) {
            w.ocap = w.lcap;
            w.order = nm_realloc(w.order, (size_t)w.ocap, sizeof *w.order, "SCNI row order");
        }
        order = w.order;
        memcpy(order, w.lid, (size_t)w.nloc * sizeof *order);
        sort_ints(order, w.nloc);
        for (k = 0; k < w.nloc; k++) {
            int sl = w.mark[order[k]];
            size_t e = nnz + (size_t)k;
            s->nb.idx[e] = order[k];
            s->psi[e] = w.lpsi[sl];
            s->grad[3 * e] = w.lgrad[3 * sl] * inv_v;
            s->grad[3 * e + 1] = w.lgrad[3 * sl + 1] * inv_v;
            s->grad[3 * e + 2] = w.lgrad[3 * sl + 2] * inv_v;
        }
        for (k = 0; k < w.nloc; k++) w.mark[w.lid[k]] = -1;
        nnz += (size_t)w.nloc;
        if (nnz > 2147483647u) {
            rc = nm_fail(NULL, 0, "SCNI: more than 2^31-1 smoothed-gradient entries (node %d)", L + 1);
            break;
        }
        s->nb.off[L + 1] = (int)nnz;
        if (s->rcond) s->rcond[L] = rcmin;
    }

    nm_free(w.nbq); nm_free(w.psiq); nm_free(w.work); nm_free(w.mark);
    nm_free(w.lid); nm_free(w.lpsi); nm_free(w.lgrad); nm_free(w.q);
    nm_free(w.tw); nm_free(w.order); nm_free(w.cand);
    nm_grid_destroy(g);
    if (rc != NM_OK) { nm_smooth_free(s); return rc; }
    /* trim to size */
    if (nnz == 0) nnz = 1;
    s->nb.idx = nm_realloc(s->nb.idx, nnz, sizeof *s->nb.idx, "SCNI row nodes");
    s->psi = nm_realloc(s->psi, nnz, sizeof *s->psi, "SCNI nodal shape values");
    s->grad = nm_realloc(s->grad, 3 * nnz, sizeof *s->grad, "SCNI smoothed gradients");
    return NM_OK;
}
