/* voronoi.c - Voronoi cells of the nodes by half-space clipping, for SCNI (manual
 * eqs. 29-31, Fig. 13); see voronoi.h.
 *
 * Cell of node L (body B): start from B's bounding box; clip with the bisecting planes
 * of B's other nodes J in order of distance (found with nm_grid_within, radius grown as
 * needed), and with the planes of B's convex hull (hull.c) that the cell reaches.  The
 * cell is exact once every node closer than twice the distance from x_L to the cell's
 * farthest vertex (the security radius) has been used: a farther node's bisector
 * cannot reach the cell.  Each bisector is clipped at most once per cell and the work
 * per cell is bounded by the local node density, so the build is O(N).
 *
 * Polytope: vertices (coordinates relative to x_L, for precision) and faces as
 * vertex polygons, counter-clockwise seen from outside, each with its plane and label
 * (the node J, or -1 for the hull or the box).  A clip classifies each vertex as out
 * (more than tol beyond the plane) or in (the rest: a vertex within tol of the plane
 * stays where it is), puts one new vertex on each edge from in to out (shared by the
 * edge's two faces), drops faces with no vertex in, and closes the cut with the cycles
 * of the faces' exit -> entry edges.  With two classes every edge of the result is
 * shared by exactly two faces, whatever the round-off, so each cell is a closed
 * surface.  A plane with no vertex out changes nothing, so a bisector through a vertex
 * or an edge (lattices: 8 cells meet at a corner) never makes a sliver face.
 *
 * Output: vertices of all cells are merged into one list through a spatial hash, so a
 * vertex shared by several cells is written once to boun.dat (two vertices of one cell
 * are never merged, so no face loses a vertex).  Each face's area vector comes from
 * the cell's own vertices (Newell's formula), its unit normal and area from it, and
 * the cell volume by the divergence theorem, V = 1/3 sum_f c_f.n_f A_f with c_f the
 * face's vertex mean relative to x_L.  So every cell is closed, sum_f n_f A_f = 0 to
 * round-off, and the cells tile the hull to round-off; the merged coordinates in
 * boun.dat differ from a cell's own by at most the merge tolerance.  (Computing the
 * areas from the merged coordinates instead made the total volume drift by up to
 * 2e-10 for lattices jittered by 1e-8 of the spacing: a merged vertex moves a face off
 * its neighbour's where the two cells computed slightly different vertices.)
 *
 * Tolerances (all relative, none absolute):
 *   hull coplanarity: 1e-10 x the body's bounding-box diagonal (hull.c);
 *   clip in/out:      1e-9 x the distance from x_L to its nearest node of the body
 *                     (a node cloud that is a lattice up to noise below this gets the
 *                     lattice's cells);
 *   vertex merging:   1e-8 x the same distance (the smaller of the two cells').
 * Two nodes of one body closer than the hull tolerance are an error (no bisector).
 *
 * Non-convex bodies: a body's cells fill the convex hull of its nodes, not the body.
 * Near a re-entrant boundary (an L-shape, a notch, a hole) the cells of the nodes next
 * to the gap extend over it, so the total volume exceeds the body's.  nm_cells_total_
 * volume (and the build report) shows the total so that the user can compare it with
 * the body's volume; split a non-convex part into convex bodies to avoid it.
 * Cells never cross bodies: only nodes of the same body clip each other.
 *
 * Calls: hull.c, neighbor.c (nm_grid_build, nm_grid_within), mem.c, error.c, libm.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "voronoi.h"
#include "hull.h"
#include "neighbor.h"
#include "error.h"
#include "mem.h"

#define CLIP_TOL_REL  1e-9
#define MERGE_TOL_REL 1e-8

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* ---------------------------------------------------------------- polytope ---- */

typedef struct {
    int nv, capv;
    double *y;         /* [3*capv] vertices relative to x_L */
    int nf, capf;
    double *pn;        /* [3*capf] plane normal (unit) */
    double *po;        /* [capf] plane offset: inside pn.y <= po */
    int *lab;          /* [capf] J, or -1 */
    int *off;          /* [capf+1] */
    int *vl, capvl;    /* face vertex lists */
} poly;

static void poly_reserve(poly *P, int nv, int nf, int nvl)
{
    if (nv > P->capv) {
        P->capv = nv + nv / 2 + 16;
        P->y = nm_realloc(P->y, 3 * (size_t)P->capv, sizeof *P->y, "Voronoi cell vertices");
    }
    if (nf > P->capf) {
        P->capf = nf + nf / 2 + 8;
        P->pn = nm_realloc(P->pn, 3 * (size_t)P->capf, sizeof *P->pn, "Voronoi cell faces");
        P->po = nm_realloc(P->po, (size_t)P->capf, sizeof *P->po, "Voronoi cell faces");
        P->lab = nm_realloc(P->lab, (size_t)P->capf, sizeof *P->lab, "Voronoi cell faces");
        P->off = nm_realloc(P->off, (size_t)P->capf + 1, sizeof *P->off, "Voronoi cell faces");
    }
    if (nvl > P->capvl) {
        P->capvl = nvl + nvl / 2 + 32;
        P->vl = nm_realloc(P->vl, (size_t)P->capvl, sizeof *P->vl, "Voronoi cell faces");
    }
}

static void poly_free(poly *P)
{
    nm_free(P->y); nm_free(P->pn); nm_free(P->po); nm_free(P->lab); nm_free(P->off); nm_free(P->vl);
    memset(P, 0, sizeof *P);
}

/* The box [lo, hi] (relative coordinates) with all faces labelled -1. */
static void poly_box(poly *P, const double lo[3], const double hi[3])
{
    static const int fv[6][4] = { { 0, 4, 6, 2 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 },
                                  { 2, 6, 7, 3 }, { 0, 2, 3, 1 }, { 4, 5, 7, 6 } };
    int v, f, k;
    poly_reserve(P, 8, 6, 24);
    for (v = 0; v < 8; v++) {
        P->y[3 * v] = (v & 1) ? hi[0] : lo[0];
        P->y[3 * v + 1] = (v & 2) ? hi[1] : lo[1];
        P->y[3 * v + 2] = (v & 4) ? hi[2] : lo[2];
    }
    P->nv = 8;
    P->nf = 6;
    P->off[0] = 0;
    for (f = 0; f < 6; f++) {
        int d = f / 2;
        for (k = 0; k < 3; k++) P->pn[3 * f + k] = 0.0;
        P->pn[3 * f + d] = (f & 1) ? 1.0 : -1.0;
        P->po[f] = (f & 1) ? hi[d] : -lo[d];
        P->lab[f] = -1;
        for (k = 0; k < 4; k++) P->vl[4 * f + k] = fv[f][k];
        P->off[f + 1] = 4 * (f + 1);
    }
}

/* Largest distance of a vertex from x_L (the origin of the cell's frame). */
static double poly_radius(const poly *P)
{
    double r2 = 0.0;
    int v;
    for (v = 0; v < P->nv; v++) {
        double q = dot3(P->y + 3 * v, P->y + 3 * v);
        if (q > r2) r2 = q;
    }
    return sqrt(r2);
}

typedef struct {
    int cap;
    double *s;
    int *cls, *map, *ref;
    int *xa, *xb, *xid, nx;      /* crossing edges and their new vertex */
    int *cf, *ct, nce;           /* cap edges */
    int *next;
} clipws;

static void clipws_reserve(clipws *w, int n)
{
    if (n <= w->cap) return;
    w->cap = n + n / 2 + 32;
    w->s = nm_realloc(w->s, (size_t)w->cap, sizeof *w->s, "clip scratch");
    w->cls = nm_realloc(w->cls, (size_t)w->cap, sizeof *w->cls, "clip scratch");
    w->map = nm_realloc(w->map, (size_t)w->cap, sizeof *w->map, "clip scratch");
    w->ref = nm_realloc(w->ref, (size_t)w->cap, sizeof *w->ref, "clip scratch");
    w->xa = nm_realloc(w->xa, (size_t)w->cap, sizeof *w->xa, "clip scratch");
    w->xb = nm_realloc(w->xb, (size_t)w->cap, sizeof *w->xb, "clip scratch");
    w->xid = nm_realloc(w->xid, (size_t)w->cap, sizeof *w->xid, "clip scratch");
    w->cf = nm_realloc(w->cf, (size_t)w->cap, sizeof *w->cf, "clip scratch");
    w->ct = nm_realloc(w->ct, (size_t)w->cap, sizeof *w->ct, "clip scratch");
    w->next = nm_realloc(w->next, (size_t)w->cap, sizeof *w->next, "clip scratch");
}

static void clipws_free(clipws *w)
{
    nm_free(w->s); nm_free(w->cls); nm_free(w->map); nm_free(w->ref); nm_free(w->xa);
    nm_free(w->xb); nm_free(w->xid); nm_free(w->cf); nm_free(w->ct); nm_free(w->next);
    memset(w, 0, sizeof *w);
}

/* New vertex on the edge a-b of P (one end in, the other out), shared by both faces
 * of the edge.  It is interpolated from the inside end, with the parameter clamped to
 * the edge (an inside vertex may lie up to tol beyond the plane). */
static int crossing(const poly *P, poly *Q, clipws *w, int a, int b)
{
    int i, lo = a < b ? a : b, hi = a < b ? b : a, k, id;
    double t;
    for (i = 0; i < w->nx; i++)
        if (w->xa[i] == lo && w->xb[i] == hi) return w->xid[i];
    if (w->cls[lo] > 0) { k = lo; lo = hi; hi = k; }   /* lo: the inside end */
    t = w->s[lo] / (w->s[lo] - w->s[hi]);
    if (!(t > 0.0)) t = 0.0;
    if (t > 1.0) t = 1.0;
    id = Q->nv++;
    for (k = 0; k < 3; k++)
        Q->y[3 * id + k] = P->y[3 * lo + k] + t * (P->y[3 * hi + k] - P->y[3 * lo + k]);
    w->xa[w->nx] = a < b ? a : b;
    w->xb[w->nx] = a < b ? b : a;
    w->xid[w->nx] = id;
    w->nx++;
    w->ref[id] = 1;   /* on the cutting plane */
    return id;
}

/* Clip P by {y : u.y <= off}; result in Q.  Returns 0 when nothing is cut (Q
 * untouched), 1 when Q holds the clipped cell, -1 when nothing is left inside.
 *
 * Vertices are either out (u.y - off > tol) or in (the rest, so a vertex within tol of
 * the plane stays where it is).  With two classes the topology is always consistent:
 * each new vertex lies on one cut edge, is the exit of one face and the entry of the
 * other, so the cut edges (exit -> entry of each face, reversed) form closed cycles and
 * every edge of the result is shared by exactly two faces.  Each cycle becomes a face
 * (normally there is one; round-off near a degenerate vertex may split it, and a cycle
 * of two new vertices has no area and is left out). */
static int clip(const poly *P, poly *Q, clipws *w, const double u[3], double off, int lab, double tol)
{
    int v, f, i, nin = 0, nout = 0, nvl = P->off[P->nf], start, k;
    clipws_reserve(w, P->nv + nvl + 8);
    for (v = 0; v < P->nv; v++) {
        double s = dot3(u, P->y + 3 * v) - off;
        w->s[v] = s;
        w->cls[v] = s > tol ? 1 : -1;
        if (w->cls[v] > 0) nout++;
        else nin++;
    }
    if (nout == 0) return 0;
    if (nin == 0) return -1;
    poly_reserve(Q, P->nv + nvl, P->nf + nvl / 2 + 1, 2 * nvl + P->nf + P->nv + 8);
    Q->nv = 0;
    for (v = 0; v < P->nv; v++) {
        if (w->cls[v] < 0) {
            w->map[v] = Q->nv;
            w->ref[Q->nv] = 0;
            memcpy(Q->y + 3 * Q->nv, P->y + 3 * v, 3 * sizeof *Q->y);
            Q->nv++;
        } else {
            w->map[v] = -1;
        }
    }
    w->nx = 0;
    w->nce = 0;
    Q->nf = 0;
    Q->off[0] = 0;
    for (f = 0; f < P->nf; f++) {
        int n = P->off[f + 1] - P->off[f], hasin = 0;
        const int *fv = P->vl + P->off[f];
        start = Q->off[Q->nf];
        k = start;
        for (i = 0; i < n; i++) {
            int a = fv[i], b = fv[(i + 1) % n];
            if (w->cls[a] < 0) {
                Q->vl[k++] = w->map[a];
                hasin = 1;
            }
            if (w->cls[a] != w->cls[b]) Q->vl[k++] = crossing(P, Q, w, a, b);
        }
        if (!hasin) continue;   /* entirely outside */
        memcpy(Q->pn + 3 * Q->nf, P->pn + 3 * f, 3 * sizeof *Q->pn);
        Q->po[Q->nf] = P->po[f];
        Q->lab[Q->nf] = P->lab[f];
        Q->off[++Q->nf] = k;
        /* exit -> entry pairs of this face bound the cap, traversed reversed */
        for (i = start; i < k; i++) {
            int p = Q->vl[i], q = Q->vl[i + 1 < k ? i + 1 : start];
            if (w->ref[p] && w->ref[q]) {
                w->cf[w->nce] = q;
                w->ct[w->nce] = p;
                w->nce++;
            }
        }
    }
    /* cap faces: the cycles of the cut edges */
    for (v = 0; v < Q->nv; v++) w->next[v] = -1;
    for (i = 0; i < w->nce; i++) {
        if (w->next[w->cf[i]] >= 0) return -2;   /* not a manifold: cannot happen */
        w->next[w->cf[i]] = w->ct[i];
    }
    for (i = 0; i < w->nce; i++) {
        int cur = w->cf[i], len = 0;
        if (w->next[cur] < 0) continue;   /* already used */
        start = Q->off[Q->nf];
        k = start;
        while (cur >= 0 && w->next[cur] >= 0) {
            int nx = w->next[cur];
            Q->vl[k++] = cur;
            w->next[cur] = -1;
            cur = nx;
            len++;
        }
        if (len < 3) continue;
        memcpy(Q->pn + 3 * Q->nf, u, 3 * sizeof *Q->pn);
        Q->po[Q->nf] = off;
        Q->lab[Q->nf] = lab;
        Q->off[++Q->nf] = k;
    }
    /* drop vertices no face uses */
    for (v = 0; v < Q->nv; v++) w->map[v] = -1;
    for (i = 0; i < Q->off[Q->nf]; i++) w->map[Q->vl[i]] = 0;
    k = 0;
    for (v = 0; v < Q->nv; v++)
        if (w->map[v] == 0) {
            w->map[v] = k;
            if (k != v) memcpy(Q->y + 3 * k, Q->y + 3 * v, 3 * sizeof *Q->y);
            k++;
        }
    Q->nv = k;
    for (i = 0; i < Q->off[Q->nf]; i++) Q->vl[i] = w->map[Q->vl[i]];
    return Q->nf >= 4 ? 1 : -1;
}

/* ---------------------------------------------------------- vertex merging ---- */

typedef struct {
    double g;              /* bucket edge */
    double lo[3];
    long long *key;        /* [3*cap] bucket coordinates; slot empty when head < 0 */
    int *head;             /* [cap] newest vertex of the bucket, -1 empty */
    int cap, used;
    int *next;             /* [vcap] next (older) vertex of the same bucket */
    double *mt;            /* [vcap] merge tolerance of each vertex */
    int *owner;            /* [vcap] last cell that took the vertex */
    int vcap;
} vhash;

static unsigned long mix3(const long long *b)
{
    unsigned long long x = (unsigned long long)b[0] * 0x9e3779b97f4a7c15ULL;
    x ^= (unsigned long long)b[1] * 0xc2b2ae3d27d4eb4fULL;
    x ^= (unsigned long long)b[2] * 0x165667b19e3779f9ULL;
    x ^= x >> 29; x *= 0xbf58476d1ce4e5b9ULL; x ^= x >> 32;
    return (unsigned long)x;
}

/* Slot of bucket b: the one holding it, or the empty slot where it would go. */
static int vh_slot(const vhash *h, const long long *b)
{
    unsigned long m = mix3(b) & (unsigned long)(h->cap - 1);
    while (h->head[m] >= 0 && (h->key[3 * m] != b[0] || h->key[3 * m + 1] != b[1] || h->key[3 * m + 2] != b[2]))
        m = (m + 1) & (unsigned long)(h->cap - 1);
    return (int)m;
}

static void vh_rehash(vhash *h)
{
    long long *ok = h->key;
    int *oh = h->head, ocap = h->cap, i;
    h->cap = ocap ? 2 * ocap : 1024;
    h->key = nm_alloc(3 * (size_t)h->cap, sizeof *h->key, "vertex hash");
    h->head = nm_alloc((size_t)h->cap, sizeof *h->head, "vertex hash");
    for (i = 0; i < h->cap; i++) h->head[i] = -1;
    for (i = 0; i < ocap; i++)
        if (oh[i] >= 0) {
            int s = vh_slot(h, ok + 3 * i);
            memcpy(h->key + 3 * s, ok + 3 * i, 3 * sizeof *ok);
            h->head[s] = oh[i];
        }
    nm_free(ok);
    nm_free(oh);
}

/* Global number of the vertex at p (merging within tolerance mt); appends to *vx.
 * A vertex already taken by this cell is never taken again, so no face of the cell
 * loses a vertex. */
static int vh_find_or_add(vhash *h, double **vx, int *nvert, int *vxcap, const double p[3], double mt, int cell)
{
    long long b[3], lo[3], hi[3], t3[3];
    int d, v;
    for (d = 0; d < 3; d++) {
        double t = (p[d] - h->lo[d]) / h->g, fl = floor(t);
        b[d] = (long long)fl;
        lo[d] = (t - fl) * h->g < mt ? b[d] - 1 : b[d];
        hi[d] = (fl + 1.0 - t) * h->g < mt ? b[d] + 1 : b[d];
    }
    for (t3[0] = lo[0]; t3[0] <= hi[0]; t3[0]++)
        for (t3[1] = lo[1]; t3[1] <= hi[1]; t3[1]++)
            for (t3[2] = lo[2]; t3[2] <= hi[2]; t3[2]++) {
                int s;
                if (h->cap == 0) continue;
                s = vh_slot(h, t3);
                if (h->head[s] < 0) continue;
                for (v = h->head[s]; v >= 0; v = h->next[v]) {
                    const double *x = *vx + 3 * v;
                    double dx = x[0] - p[0], dy = x[1] - p[1], dz = x[2] - p[2];
                    double tl = mt < h->mt[v] ? mt : h->mt[v];
                    if (h->owner[v] != cell && dx * dx + dy * dy + dz * dz <= tl * tl) {
                        h->owner[v] = cell;
                        return v;
                    }
                }
            }
    /* new vertex */
    if (*nvert == *vxcap) {
        *vxcap = *vxcap ? 2 * *vxcap : 1024;
        *vx = nm_realloc(*vx, 3 * (size_t)*vxcap, sizeof **vx, "Voronoi vertices");
    }
    if (*nvert >= h->vcap) {
        h->vcap = h->vcap ? 2 * h->vcap : 1024;
        h->next = nm_realloc(h->next, (size_t)h->vcap, sizeof *h->next, "vertex hash");
        h->mt = nm_realloc(h->mt, (size_t)h->vcap, sizeof *h->mt, "vertex hash");
        h->owner = nm_realloc(h->owner, (size_t)h->vcap, sizeof *h->owner, "vertex hash");
    }
    v = (*nvert)++;
    memcpy(*vx + 3 * v, p, 3 * sizeof *p);
    h->mt[v] = mt;
    h->owner[v] = cell;
    if (2 * (h->used + 1) > h->cap) vh_rehash(h);
    {
        int s = vh_slot(h, b);
        if (h->head[s] < 0) { memcpy(h->key + 3 * s, b, 3 * sizeof *b); h->used++; }
        h->next[v] = h->head[s];
        h->head[s] = v;
    }
    return v;
}

static void vh_free(vhash *h)
{
    nm_free(h->key); nm_free(h->head); nm_free(h->next); nm_free(h->mt); nm_free(h->owner);
    memset(h, 0, sizeof *h);
}

/* ------------------------------------------------------------------ driver ---- */

typedef struct {
    int n;              /* nodes of the body */
    int *node;          /* [n] global node numbers, ascending */
    double *X;          /* [3n] their coordinates */
    nm_hull hull;
    nm_grid *grid;
    double lo[3], hi[3], diag, h;   /* bounding box, its diagonal, mean spacing */
} vbody;

typedef struct { double d2; int j; } cand;

/* insertion sort of idx[0..n-1] by key[idx], ties by index (the lists are short) */
static void sort_by_key(int *idx, int n, const double *key)
{
    int i, j, t;
    for (i = 1; i < n; i++) {
        t = idx[i];
        for (j = i; j > 0 && (key[idx[j - 1]] > key[t] || (key[idx[j - 1]] == key[t] && idx[j - 1] > t)); j--)
            idx[j] = idx[j - 1];
        idx[j] = t;
    }
}

static int cmp_cand(const void *pa, const void *pb)
{
    const cand *a = pa, *b = pb;
    if (a->d2 != b->d2) return a->d2 < b->d2 ? -1 : 1;
    return (a->j > b->j) - (a->j < b->j);
}

typedef struct {
    poly P[2];
    clipws cw;
    int *buf, bufcap;
    cand *cd;
    int cdcap;
    double *hd;           /* [nplane] plane distances */
    int *hord, hcap;
    int *gid;             /* global vertex numbers of the final cell */
    int gcap;
} cellws;

/* Clip the current polytope *cur with a plane; swaps on change. */
static int apply_plane(cellws *w, int *cur, const double u[3], double off, int lab, double tol)
{
    int rc = clip(&w->P[*cur], &w->P[1 - *cur], &w->cw, u, off, lab, tol);
    if (rc == 1) *cur = 1 - *cur;
    return rc;
}

/* Build the cell of node li (body-local) of body b into w->P[*cur]; returns NM_OK or
 * NM_ERR; *dnn receives the distance to the nearest node. */
static int build_cell(const vbody *B, int bid, int li, cellws *w, int *cur, double *dnn)
{
    const double *xl = B->X + 3 * li;
    double lo[3], hi[3], r, rprev = -1.0, tol = 0.0, R;
    int d, first = 1, done = 0, iter;
    for (d = 0; d < 3; d++) { lo[d] = B->lo[d] - xl[d]; hi[d] = B->hi[d] - xl[d]; }
    *cur = 0;
    poly_box(&w->P[0], lo, hi);
    R = poly_radius(&w->P[0]);
    r = 2.0 * B->h;
    *dnn = 0.0;
    for (iter = 0; !done; iter++) {
        int cnt, i, nc = 0;
        if (r > B->diag) r = B->diag * (1.0 + 1e-12) + 1e-300;   /* covers the whole body */
        for (;;) {
            cnt = nm_grid_within(B->grid, xl, r, w->buf, w->bufcap);
            if (cnt <= w->bufcap) break;
            w->bufcap = cnt + cnt / 2;
            w->buf = nm_realloc(w->buf, (size_t)w->bufcap, sizeof *w->buf, "Voronoi neighbour list");
        }
        if (cnt > w->cdcap) {
            w->cdcap = cnt + cnt / 2;
            w->cd = nm_realloc(w->cd, (size_t)w->cdcap, sizeof *w->cd, "Voronoi neighbour list");
        }
        for (i = 0; i < cnt; i++) {
            int j = w->buf[i];
            double z[3], d2;
            if (j == li) continue;
            for (d = 0; d < 3; d++) z[d] = B->X[3 * j + d] - xl[d];
            d2 = dot3(z, z);
            if (rprev >= 0.0 && d2 <= rprev * rprev) continue;   /* used in an earlier round */
            w->cd[nc].d2 = d2;
            w->cd[nc].j = j;
            nc++;
        }
        qsort(w->cd, (size_t)nc, sizeof *w->cd, cmp_cand);
        if (first && nc > 0) {
            first = 0;
            *dnn = sqrt(w->cd[0].d2);
            if (!(*dnn > B->hull.tol))
                return nm_fail(NULL, 0, "body %d: nodes %d and %d coincide (distance %g); Voronoi cells need distinct nodes",
                               bid + 1, B->node[li] + 1, B->node[w->cd[0].j] + 1, *dnn);
            tol = CLIP_TOL_REL * *dnn;
        }
        for (i = 0; i < nc; i++) {
            double dj = sqrt(w->cd[i].d2), u[3];
            int j = w->cd[i].j, rc;
            if (dj > 2.0 * R + tol) { done = 1; break; }
            for (d = 0; d < 3; d++) u[d] = (B->X[3 * j + d] - xl[d]) / dj;
            rc = apply_plane(w, cur, u, 0.5 * dj, B->node[j], tol);
            if (rc < 0)
                return nm_fail(NULL, 0, "body %d: the Voronoi cell of node %d %s when clipped by node %d",
                               bid + 1, B->node[li] + 1, rc == -1 ? "vanished" : "became non-manifold (internal error)",
                               B->node[j] + 1);
            if (rc > 0) R = poly_radius(&w->P[*cur]);
        }
        if (!first) {
            /* hull planes the cell reaches, nearest first */
            int g, m = 0, np = B->hull.nplane;
            if (np > w->hcap) {
                w->hcap = np;
                w->hd = nm_realloc(w->hd, (size_t)np, sizeof *w->hd, "Voronoi hull scratch");
                w->hord = nm_realloc(w->hord, (size_t)np, sizeof *w->hord, "Voronoi hull scratch");
            }
            for (g = 0; g < np; g++) {
                double dist = B->hull.d[g] - dot3(B->hull.n + 3 * g, xl);
                w->hd[g] = dist;
                if (dist < R + tol) w->hord[m++] = g;
            }
            sort_by_key(w->hord, m, w->hd);
            for (i = 0; i < m; i++) {
                int rc;
                g = w->hord[i];
                if (!(w->hd[g] < R + tol)) continue;
                rc = apply_plane(w, cur, B->hull.n + 3 * g, w->hd[g], -1, tol);
                if (rc < 0)
                    return nm_fail(NULL, 0, "body %d: the Voronoi cell of node %d %s when clipped by the hull",
                                   bid + 1, B->node[li] + 1, rc == -1 ? "vanished" : "became non-manifold (internal error)");
                if (rc > 0) R = poly_radius(&w->P[*cur]);
            }
        }
        if (done || (!first && 2.0 * R + tol <= r) || r >= B->diag) break;
        rprev = r;
        r = 2.0 * R + 2.0 * tol;
        if (r < 1.5 * rprev) r = 1.5 * rprev;
    }
    if (first)
        return nm_fail(NULL, 0, "body %d: node %d has no other node in its body", bid + 1, B->node[li] + 1);
    return NM_OK;
}

typedef struct {
    nm_cells *c;
    int fcap, fvcap, vxcap;
} outbuf;

static void out_reserve(outbuf *o, int nface, int nfv)
{
    nm_cells *c = o->c;
    if (nface > o->fcap) {
        o->fcap = nface + nface / 2 + 64;
        c->normal = nm_realloc(c->normal, 3 * (size_t)o->fcap, sizeof *c->normal, "cell faces");
        c->area = nm_realloc(c->area, (size_t)o->fcap, sizeof *c->area, "cell faces");
        c->nbr = nm_realloc(c->nbr, (size_t)o->fcap, sizeof *c->nbr, "cell faces");
        c->fv_off = nm_realloc(c->fv_off, (size_t)o->fcap + 1, sizeof *c->fv_off, "cell faces");
    }
    if (nfv > o->fvcap) {
        o->fvcap = nfv + nfv / 2 + 256;
        c->fv = nm_realloc(c->fv, (size_t)o->fvcap, sizeof *c->fv, "cell face vertices");
    }
}

/* Append the finished cell of global node L to the output.  Areas, normals and the
 * volume come from the cell's own vertices (so the cell is closed to round-off and the
 * cells tile exactly); the vertex numbers come from the merged list. */
static void emit_cell(outbuf *o, vhash *vh, cellws *w, const poly *P, int L, const double *xl, double dnn)
{
    nm_cells *c = o->c;
    double vol = 0.0, mt = MERGE_TOL_REL * dnn;
    int f, i, v;
    if (P->nv > w->gcap) {
        w->gcap = P->nv + P->nv / 2 + 16;
        w->gid = nm_realloc(w->gid, (size_t)w->gcap, sizeof *w->gid, "Voronoi cell scratch");
    }
    for (v = 0; v < P->nv; v++) {
        double p[3];
        int d;
        for (d = 0; d < 3; d++) p[d] = xl[d] + P->y[3 * v + d];
        w->gid[v] = vh_find_or_add(vh, &c->vx, &c->nvert, &o->vxcap, p, mt, L);
    }
    out_reserve(o, c->nface + P->nf, c->fv_off[c->nface] + P->off[P->nf]);
    for (f = 0; f < P->nf; f++) {
        int n = P->off[f + 1] - P->off[f], s = c->fv_off[c->nface], d;
        const int *fv = P->vl + P->off[f];
        double N[3] = { 0.0, 0.0, 0.0 }, cen[3] = { 0.0, 0.0, 0.0 }, A;
        for (i = 0; i < n; i++) {
            const double *a = P->y + 3 * fv[i], *b = P->y + 3 * fv[(i + 1) % n];
            double cr[3];
            cross3(a, b, cr);
            for (d = 0; d < 3; d++) { N[d] += 0.5 * cr[d]; cen[d] += a[d]; }
        }
        A = sqrt(dot3(N, N));
        if (!(A > 0.0)) continue;   /* no area: contributes nothing to any sum */
        for (d = 0; d < 3; d++) cen[d] /= (double)n;
        vol += dot3(cen, N) / 3.0;
        for (d = 0; d < 3; d++) c->normal[3 * c->nface + d] = N[d] / A;
        c->area[c->nface] = A;
        c->nbr[c->nface] = P->lab[f];
        for (i = 0; i < n; i++) c->fv[s + i] = w->gid[fv[i]];
        c->nface++;
        c->fv_off[c->nface] = s + n;
    }
    c->vol[L] = vol;
    c->face_off[L + 1] = c->nface;
}

int nm_voronoi_build(int n, const double *X, const int *body, nm_cells *c)
{
    vbody *B = NULL;
    int nb = 0, i, b, d, rc = NM_OK, *local = NULL;
    cellws w;
    vhash vh;
    outbuf o;
    double maxdiag = 0.0, glo[3], ghi[3];

    memset(c, 0, sizeof *c);
    memset(&w, 0, sizeof w);
    memset(&vh, 0, sizeof vh);
    if (n < 1 || !X) return nm_fail(NULL, 0, "Voronoi cells: expected nodes, found n = %d", n);
    for (i = 0; i < n; i++) {
        int bi = body ? body[i] : 0;
        if (bi < 0) return nm_fail(NULL, 0, "Voronoi cells: node %d has body %d, expected >= 0", i + 1, bi);
        if (bi + 1 > nb) nb = bi + 1;
        for (d = 0; d < 3; d++) {
            if (!isfinite(X[3 * i + d]))
                return nm_fail(NULL, 0, "Voronoi cells: node %d: coordinate %d is not finite", i + 1, d + 1);
            if (i == 0 || X[3 * i + d] < glo[d]) glo[d] = X[3 * i + d];
            if (i == 0 || X[3 * i + d] > ghi[d]) ghi[d] = X[3 * i + d];
        }
    }
    B = nm_alloc((size_t)nb, sizeof *B, "Voronoi bodies");
    local = nm_alloc((size_t)n, sizeof *local, "Voronoi bodies");
    for (i = 0; i < n; i++) B[body ? body[i] : 0].n++;
    for (b = 0; b < nb; b++) {
        B[b].node = nm_alloc(B[b].n > 0 ? (size_t)B[b].n : 1, sizeof *B[b].node, "Voronoi bodies");
        B[b].X = nm_alloc(B[b].n > 0 ? 3 * (size_t)B[b].n : 1, sizeof *B[b].X, "Voronoi bodies");
        B[b].n = 0;
    }
    for (i = 0; i < n; i++) {
        vbody *bb = &B[body ? body[i] : 0];
        local[i] = bb->n;
        bb->node[bb->n] = i;
        memcpy(bb->X + 3 * bb->n, X + 3 * i, 3 * sizeof *X);
        bb->n++;
    }
    for (b = 0; b < nb && rc == NM_OK; b++) {
        vbody *bb = &B[b];
        char label[64];
        double vol = 1.0;
        if (bb->n == 0) continue;
        snprintf(label, sizeof label, "body %d", b + 1);
        rc = nm_hull_build(bb->X, bb->n, NULL, label, &bb->hull);
        if (rc != NM_OK) break;
        bb->diag = 0.0;
        for (d = 0; d < 3; d++) {
            bb->lo[d] = bb->hull.lo[d];
            bb->hi[d] = bb->hull.hi[d];
            bb->diag += (bb->hi[d] - bb->lo[d]) * (bb->hi[d] - bb->lo[d]);
        }
        bb->diag = sqrt(bb->diag);
        if (bb->diag > maxdiag) maxdiag = bb->diag;
        vol = nm_hull_volume(&bb->hull, bb->X);
        bb->h = cbrt(vol / (double)bb->n);
        if (!(bb->h > 0.0)) bb->h = bb->diag / cbrt((double)bb->n);
        bb->grid = nm_grid_build(bb->n, bb->X, NULL, NULL, bb->h);
        if (!bb->grid) rc = NM_ERR;
    }
    if (rc == NM_OK) {
        c->ncell = n;
        c->vol = nm_alloc((size_t)n, sizeof *c->vol, "cell volumes");
        c->face_off = nm_alloc((size_t)n + 1, sizeof *c->face_off, "cell faces");
        o.c = c;
        o.fcap = o.fvcap = o.vxcap = 0;
        out_reserve(&o, 4 * n, 16 * n);
        c->fv_off[0] = 0;
        vh.g = 2.0 * MERGE_TOL_REL * maxdiag;
        {   /* bucket numbers must stay well inside long long */
            double ext = 0.0;
            for (d = 0; d < 3; d++) if (ghi[d] - glo[d] > ext) ext = ghi[d] - glo[d];
            if (ext / vh.g > 1e15) vh.g = ext / 1e15;
        }
        for (d = 0; d < 3; d++) vh.lo[d] = glo[d];
        for (i = 0; i < n && rc == NM_OK; i++) {
            vbody *bb = &B[body ? body[i] : 0];
            int cur;
            double dnn;
            rc = build_cell(bb, body ? body[i] : 0, local[i], &w, &cur, &dnn);
            if (rc == NM_OK) emit_cell(&o, &vh, &w, &w.P[cur], i, X + 3 * i, dnn);
        }
        if (rc == NM_OK) {   /* trim the growth headroom */
            size_t nf = (size_t)c->nface, nfv = (size_t)c->fv_off[c->nface];
            c->normal = nm_realloc(c->normal, 3 * nf, sizeof *c->normal, "cell faces");
            c->area = nm_realloc(c->area, nf, sizeof *c->area, "cell faces");
            c->nbr = nm_realloc(c->nbr, nf, sizeof *c->nbr, "cell faces");
            c->fv_off = nm_realloc(c->fv_off, nf + 1, sizeof *c->fv_off, "cell faces");
            c->fv = nm_realloc(c->fv, nfv, sizeof *c->fv, "cell face vertices");
            c->vx = nm_realloc(c->vx, 3 * (size_t)c->nvert, sizeof *c->vx, "Voronoi vertices");
        }
    }
    for (b = 0; b < nb; b++) {
        nm_free(B[b].node);
        nm_free(B[b].X);
        nm_hull_free(&B[b].hull);
        nm_grid_destroy(B[b].grid);
    }
    nm_free(B);
    nm_free(local);
    poly_free(&w.P[0]);
    poly_free(&w.P[1]);
    clipws_free(&w.cw);
    nm_free(w.buf); nm_free(w.cd); nm_free(w.hd); nm_free(w.hord); nm_free(w.gid);
    vh_free(&vh);
    if (rc != NM_OK) nm_cells_free(c);
    return rc;
}
