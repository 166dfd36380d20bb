/* hull.c - 3-D convex hull by gift wrapping over maximal facets (see hull.h).
 *
 * Method.  A first supporting plane is found by two pivots from the lexicographically
 * smallest point.  Each facet is then completed as a maximal plane: all points within
 * the tolerance eps of it are collected and their 2-D convex hull (collinear points
 * dropped) gives the facet polygon, whose edges are the ridges.  For
 * each ridge not yet shared by two facets, the plane is rotated about the ridge until
 * it meets the next point (a 2-D angular maximum in the plane normal to the ridge), and
 * the facet there is completed the same way unless it is one already found.  Coplanar
 * points therefore never produce split facets, whatever their number.  The cost is
 * O(n) per facet; to keep it small for large clouds, points strictly inside the hull of
 * the extreme points in 26 directions are discarded first.  The facet polygon is a 2-D
 * gift wrap (see facet_polygon), O(points x vertices) per facet.
 *
 * Tolerance: eps = 1e-10 times the diagonal of the points' bounding box.  Each facet's
 * offset is the largest n.x over all points, so every point is inside every plane.
 *
 * Calls: mem.h, error.h, libm.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "hull.h"
#include "error.h"
#include "mem.h"

#define HULL_EPS_REL 1e-10

typedef struct {
    const double *X;
    const int *idx;
    int n;             /* points considered (after filtering) */
    const int *sub;    /* local -> index into idx space (NULL: identity) */
    double eps;
    int nf, capf;
    double *fn, *fd;
    int *poff, *pv, cappv;
    /* directed edge set of the facet polygons */
    long long *ekey;
    int ecap, ecount;
    /* ridge queue */
    int *rq, rqn, rqcap;
    /* scratch */
    double *s;
    int *S;
    double *st;        /* [2*n] plane coordinates for the 2-D hull */
} hb;

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void sub3(const double *a, const double *b, double *c) { c[0] = a[0] - b[0]; c[1] = a[1] - b[1]; c[2] = a[2] - b[2]; }
static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static double norm3(const double *a) { return sqrt(dot3(a, a)); }

/* Coordinates of local point i. */
static const double *pt(const hb *h, int i)
{
    int k = h->sub ? h->sub[i] : i;
    return h->X + 3 * (h->idx ? h->idx[k] : k);
}

static long long edge_key(const hb *h, int a, int b) { return (long long)a * (long long)h->n + (long long)b; }

static unsigned long mix_key(long long k)
{
    unsigned long long x = (unsigned long long)k;
    x ^= x >> 33; x *= 0xff51afd7ed558ccdULL; x ^= x >> 33;
    return (unsigned long)x;
}

static void edge_insert(hb *h, long long key);
static void edge_grow(hb *h)
{
    long long *old = h->ekey;
    int oldcap = h->ecap, i;
    h->ecap = oldcap ? 2 * oldcap : 256;
    h->ekey = nm_alloc((size_t)h->ecap, sizeof *h->ekey, "hull edge set");
    for (i = 0; i < h->ecap; i++) h->ekey[i] = -1;
    h->ecount = 0;
    for (i = 0; i < oldcap; i++)
        if (old[i] >= 0) edge_insert(h, old[i]);
    nm_free(old);
}

static void edge_insert(hb *h, long long key)
{
    unsigned long m;
    if (2 * (h->ecount + 1) > h->ecap) edge_grow(h);
    m = mix_key(key) & (unsigned long)(h->ecap - 1);
    while (h->ekey[m] >= 0) {
        if (h->ekey[m] == key) return;
        m = (m + 1) & (unsigned long)(h->ecap - 1);
    }
    h->ekey[m] = key;
    h->ecount++;
}

static int edge_has(const hb *h, long long key)
{
    unsigned long m;
    if (h->ecap == 0) return 0;
    m = mix_key(key) & (unsigned long)(h->ecap - 1);
    while (h->ekey[m] >= 0) {
        if (h->ekey[m] == key) return 1;
        m = (m + 1) & (unsigned long)(h->ecap - 1);
    }
    return 0;
}

/* Rotate the supporting plane (normal nrm, containing the line a + t e) about that
 * line, outward (towards e x nrm), until it meets a point.  Points with height
 * u = (p-a).nrm >= skip are ignored (they lie on the current plane).  Returns the point
 * met and its new normal in nout, or -1 when no point is below the plane. */
static int pivot(const hb *h, int a, const double e[3], const double nrm[3], double skip, double nout[3])
{
    double m[3], dv[3], ub = 0.0, wb = 0.0, rb = 0.0;
    const double *xa = pt(h, a);
    int p, best = -1;
    cross3(e, nrm, m);
    for (p = 0; p < h->n; p++) {
        double u, w, r;
        sub3(pt(h, p), xa, dv);
        u = dot3(dv, nrm);
        if (!(u < skip)) continue;
        w = dot3(dv, m);
        r = sqrt(u * u + w * w);
        if (best < 0) { best = p; ub = u; wb = w; rb = r; continue; }
        {
            double cr = wb * u - ub * w;   /* > 0: p lies beyond the plane through best */
            if (cr > h->eps * rb || (fabs(cr) <= h->eps * rb && r > rb)) {
                best = p; ub = u; wb = w; rb = r;
            }
        }
    }
    if (best < 0) return -1;
    {
        int d;
        for (d = 0; d < 3; d++) nout[d] = (wb * nrm[d] - ub * m[d]) / rb;
    }
    return best;
}

/* Heights s[p] = nrm.x_p of all points; returns the largest. */
static double heights(hb *h, const double nrm[3])
{
    double dmax = -HUGE_VAL;
    int p;
    for (p = 0; p < h->n; p++) {
        h->s[p] = dot3(pt(h, p), nrm);
        if (h->s[p] > dmax) dmax = h->s[p];
    }
    return dmax;
}

/* Points within eps of the plane at height dmax into h->S; returns their count. */
static int plane_set(hb *h, double dmax)
{
    int p, k = 0;
    for (p = 0; p < h->n; p++)
        if (h->s[p] >= dmax - h->eps) h->S[k++] = p;
    return k;
}

/* Distance of point p from the line through a and b. */
static double line_dist(const hb *h, int a, int b, int p)
{
    double e[3], dv[3], c[3], le;
    sub3(pt(h, b), pt(h, a), e);
    sub3(pt(h, p), pt(h, a), dv);
    cross3(e, dv, c);
    le = norm3(e);
    return le > 0.0 ? norm3(c) / le : norm3(dv);
}

/* Convex polygon (counter-clockwise about nrm) of the k points h->S, by a 2-D gift
 * wrap in plane coordinates (axis t1): from a vertex, the next is the point with no
 * other point to its right (beyond eps); among collinear points the farthest, so
 * points on an edge are not vertices.  Sorting-based methods are avoided on purpose:
 * the in-plane coordinates of a lattice column differ by round-off, which a sort
 * turns into a wrong order.  Writes local indices to out; returns the count. */
static int facet_polygon(hb *h, int k, int a, const double t1[3], const double nrm[3], int *out)
{
    double t2[3], dv[3], cen[2] = { 0.0, 0.0 }, best = -1.0;
    const double *xa = pt(h, a), *st = h->st;
    int i, m = 0, p0 = 0, cur;
    cross3(nrm, t1, t2);
    for (i = 0; i < k; i++) {
        sub3(pt(h, h->S[i]), xa, dv);
        h->st[2 * i] = dot3(dv, t1);
        h->st[2 * i + 1] = dot3(dv, t2);
        cen[0] += h->st[2 * i];
        cen[1] += h->st[2 * i + 1];
    }
    cen[0] /= (double)k;
    cen[1] /= (double)k;
    for (i = 0; i < k; i++) {   /* the farthest point from the mean is a vertex */
        double dx = st[2 * i] - cen[0], dy = st[2 * i + 1] - cen[1], d2 = dx * dx + dy * dy;
        if (d2 > best) { best = d2; p0 = i; }
    }
    cur = p0;
    do {
        int q = -1, r;
        double qx = 0.0, qy = 0.0, lq = 0.0;
        for (r = 0; r < k; r++) {
            double rx = st[2 * r] - st[2 * cur], ry = st[2 * r + 1] - st[2 * cur + 1];
            double lr = sqrt(rx * rx + ry * ry), cr;
            if (r == cur || lr <= h->eps) continue;
            if (q < 0) { q = r; qx = rx; qy = ry; lq = lr; continue; }
            cr = qx * ry - qy * rx;             /* < 0: r right of cur -> q */
            if (cr < -h->eps * lq || (cr <= h->eps * lq && lr > lq)) {
                q = r; qx = rx; qy = ry; lq = lr;
            }
        }
        if (q < 0) return 0;
        out[m++] = h->S[cur];
        cur = q;
    } while (cur != p0 && m < k);
    return cur == p0 ? m : 0;
}

static void push_ridge(hb *h, int a, int b, int f)
{
    if (h->rqn + 3 > h->rqcap) {
        h->rqcap = h->rqcap ? 2 * h->rqcap : 256;
        h->rq = nm_realloc(h->rq, (size_t)h->rqcap, sizeof *h->rq, "hull ridge queue");
    }
    h->rq[h->rqn++] = a;
    h->rq[h->rqn++] = b;
    h->rq[h->rqn++] = f;
}

/* Complete the facet through a, b, c (normal oriented like nref): maximal plane,
 * polygon, and registration.  Returns the facet number (an existing one when the plane
 * was found before), -1 for a degenerate plane, -2 when too many facets. */
static int make_facet(hb *h, int a, int b, int c, const double nref[3])
{
    double e[3], dv[3], nrm[3], len, dmax;
    int k, i, g, np, *poly;
    for (i = 0; i < 2; i++) {
        int p, far = c;
        double best = -1.0;
        sub3(pt(h, b), pt(h, a), e);
        sub3(pt(h, c), pt(h, a), dv);
        cross3(e, dv, nrm);
        len = norm3(nrm);
        if (!(len > 0.0)) return -1;
        if (dot3(nrm, nref) < 0.0) len = -len;
        nrm[0] /= len; nrm[1] /= len; nrm[2] /= len;
        dmax = heights(h, nrm);
        k = plane_set(h, dmax);
        if (i == 1) break;
        for (p = 0; p < k; p++) {   /* refine with the in-plane point farthest from ab */
            double ld = line_dist(h, a, b, h->S[p]);
            if (ld > best) { best = ld; far = h->S[p]; }
        }
        c = far;
    }
    for (g = 0; g < h->nf; g++) {
        const double *gn = h->fn + 3 * g;
        if (dot3(gn, nrm) > 0.0 && fabs(dot3(gn, pt(h, a)) - h->fd[g]) <= h->eps
            && fabs(dot3(gn, pt(h, b)) - h->fd[g]) <= h->eps
            && fabs(dot3(gn, pt(h, c)) - h->fd[g]) <= h->eps)
            return g;
    }
    if (h->nf >= 2 * h->n + 16) return -2;
    if (h->nf == h->capf) {
        h->capf = h->capf ? 2 * h->capf : 32;
        h->fn = nm_realloc(h->fn, 3 * (size_t)h->capf, sizeof *h->fn, "hull planes");
        h->fd = nm_realloc(h->fd, (size_t)h->capf, sizeof *h->fd, "hull planes");
        h->poff = nm_realloc(h->poff, (size_t)h->capf + 1, sizeof *h->poff, "hull polygons");
    }
    if (h->poff[h->nf] + k > h->cappv) {
        while (h->poff[h->nf] + k > h->cappv) h->cappv = h->cappv ? 2 * h->cappv : 256;
        h->pv = nm_realloc(h->pv, (size_t)h->cappv, sizeof *h->pv, "hull polygons");
    }
    sub3(pt(h, b), pt(h, a), e);
    len = norm3(e);
    e[0] /= len; e[1] /= len; e[2] /= len;
    /* make e exactly perpendicular to the normal */
    {
        double ed = dot3(e, nrm);
        for (i = 0; i < 3; i++) e[i] -= ed * nrm[i];
        len = norm3(e);
        for (i = 0; i < 3; i++) e[i] /= len;
    }
    poly = h->pv + h->poff[h->nf];
    np = facet_polygon(h, k, a, e, nrm, poly);
    if (np < 3) return -1;
    g = h->nf++;
    for (i = 0; i < 3; i++) h->fn[3 * g + i] = nrm[i];
    h->fd[g] = dmax;
    h->poff[g + 1] = h->poff[g] + np;
    for (i = 0; i < np; i++) {
        int p = poly[i], q = poly[(i + 1) % np];
        edge_insert(h, edge_key(h, p, q));
        push_ridge(h, p, q, g);
    }
    return g;
}

/* Degeneracy check: 0 = spans 3-D, 1 coincident, 2 collinear, 3 coplanar. */
static int degenerate(const hb *h)
{
    int p, i1 = 0, i2 = -1, i3 = -1;
    double best = -1.0, dv[3], e[3], nrm[3], c[3], v;
    for (p = 0; p < h->n; p++) {
        sub3(pt(h, p), pt(h, 0), dv);
        v = norm3(dv);
        if (v > best) { best = v; i1 = p; }
    }
    if (!(best > h->eps)) return 1;
    best = -1.0;
    for (p = 0; p < h->n; p++) {
        v = line_dist(h, 0, i1, p);
        if (v > best) { best = v; i2 = p; }
    }
    if (!(best > h->eps)) return 2;
    sub3(pt(h, i1), pt(h, 0), e);
    sub3(pt(h, i2), pt(h, 0), dv);
    cross3(e, dv, nrm);
    v = norm3(nrm);
    nrm[0] /= v; nrm[1] /= v; nrm[2] /= v;
    best = -1.0;
    for (p = 0; p < h->n; p++) {
        sub3(pt(h, p), pt(h, 0), c);
        v = fabs(dot3(c, nrm));
        if (v > best) { best = v; i3 = p; }
    }
    (void)i3;
    if (!(best > h->eps)) return 3;
    return 0;
}

/* Gift wrapping on the points of h.  Returns 0, a degeneracy code 1-3, or 4 when the
 * wrap did not close. */
static int wrap(hb *h)
{
    int p, a = 0, c1, c2, k, i, far = -1;
    double e[3] = { 0.0, 0.0, 1.0 }, n0[3] = { -1.0, 0.0, 0.0 }, n1[3], n2[3], best;
    int dg = degenerate(h);
    if (dg) return dg;
    h->s = nm_alloc((size_t)h->n, sizeof *h->s, "hull scratch");
    h->S = nm_alloc((size_t)h->n, sizeof *h->S, "hull scratch");
    h->st = nm_alloc(2 * (size_t)h->n, sizeof *h->st, "hull scratch");
    h->poff = nm_alloc(1, sizeof *h->poff, "hull polygons");
    h->capf = 0;
    for (p = 1; p < h->n; p++) {   /* lexicographic minimum */
        const double *x = pt(h, p), *y = pt(h, a);
        if (x[0] < y[0] || (x[0] == y[0] && (x[1] < y[1] || (x[1] == y[1] && x[2] < y[2])))) a = p;
    }
    c1 = pivot(h, a, e, n0, 0.0, n1);
    if (c1 < 0) return 3;
    /* P1 contains the line a + t e and c1; is it already a facet? */
    (void)heights(h, n1);
    {
        double dmax = dot3(pt(h, a), n1);
        for (p = 0; p < h->n; p++) if (h->s[p] > dmax) dmax = h->s[p];
        k = plane_set(h, dmax);
    }
    best = h->eps;
    for (i = 0; i < k; i++) {
        double ld = line_dist(h, a, c1, h->S[i]);
        if (ld > best) { best = ld; far = h->S[i]; }
    }
    if (far >= 0) {
        if (make_facet(h, a, c1, far, n1) < 0) return 4;
    } else {
        double e2[3], len;
        sub3(pt(h, c1), pt(h, a), e2);
        len = norm3(e2);
        e2[0] /= len; e2[1] /= len; e2[2] /= len;
        c2 = pivot(h, a, e2, n1, -h->eps, n2);
        if (c2 < 0) return 3;
        if (make_facet(h, a, c1, c2, n2) < 0) return 4;
    }
    while (h->rqn > 0) {
        int f, ra, rb, c, g;
        double ev[3], len, nn[3];
        h->rqn -= 3;
        ra = h->rq[h->rqn]; rb = h->rq[h->rqn + 1]; f = h->rq[h->rqn + 2];
        if (edge_has(h, edge_key(h, rb, ra))) continue;   /* neighbour facet known */
        sub3(pt(h, rb), pt(h, ra), ev);
        len = norm3(ev);
        ev[0] /= len; ev[1] /= len; ev[2] /= len;
        c = pivot(h, ra, ev, h->fn + 3 * f, -h->eps, nn);
        if (c < 0) return 4;
        g = make_facet(h, rb, ra, c, nn);
        if (g < 0) return 4;
    }
    return 0;
}

static void hb_free_scratch(hb *h)
{
    nm_free(h->s); nm_free(h->S); nm_free(h->st);
    nm_free(h->ekey); nm_free(h->rq);
    h->s = NULL; h->S = NULL; h->st = NULL; h->ekey = NULL; h->rq = NULL;
    h->ecap = h->ecount = 0; h->rqn = h->rqcap = 0;
}

static void hb_free_all(hb *h)
{
    hb_free_scratch(h);
    nm_free(h->fn); nm_free(h->fd); nm_free(h->poff); nm_free(h->pv);
    h->fn = h->fd = NULL; h->poff = h->pv = NULL;
}

/* Local indices (into 0..np-1) of points not strictly inside the hull of the extreme
 * points in 26 directions; returns their count, or np (keep all) when that small hull
 * is degenerate. */
static int filter_points(const double *X, int np, const int *idx, double eps, int *keep)
{
    int ext[26], ne = 0, dir, p, i, k = 0;
    hb s;
    for (dir = 0; dir < 27; dir++) {
        double v[3], bestv = -HUGE_VAL;
        int best = 0, t = dir, same;
        v[0] = (double)(t % 3) - 1.0; t /= 3;
        v[1] = (double)(t % 3) - 1.0; t /= 3;
        v[2] = (double)(t % 3) - 1.0;
        if (dir == 13) continue;   /* the zero direction */
        for (p = 0; p < np; p++) {
            const double *x = X + 3 * (idx ? idx[p] : p);
            double q = dot3(x, v);
            if (q > bestv) { bestv = q; best = p; }
        }
        same = 0;
        for (i = 0; i < ne; i++) if (ext[i] == best) same = 1;
        if (!same) ext[ne++] = best;
    }
    memset(&s, 0, sizeof s);
    s.X = X; s.idx = idx; s.sub = ext; s.n = ne; s.eps = eps;
    if (wrap(&s) != 0) {
        hb_free_all(&s);
        for (p = 0; p < np; p++) keep[p] = p;
        return np;
    }
    for (p = 0; p < np; p++) {
        const double *x = X + 3 * (idx ? idx[p] : p);
        int inside = 1;
        for (i = 0; i < s.nf && inside; i++)
            if (dot3(s.fn + 3 * i, x) - s.fd[i] >= -2.0 * eps) inside = 0;
        if (!inside) keep[k++] = p;
    }
    hb_free_all(&s);
    return k;
}

int nm_hull_build(const double *X, int np, const int *idx, const char *label, nm_hull *out)
{
    hb h;
    int i, d, rc, *keep;
    double diag = 0.0;
    memset(out, 0, sizeof *out);
    if (np < 4)
        return nm_fail(NULL, 0, "%s: expected at least 4 nodes spanning a volume, found %d", label, np);
    for (i = 0; i < np; i++) {
        const double *x = X + 3 * (idx ? idx[i] : i);
        for (d = 0; d < 3; d++) {
            if (!isfinite(x[d]))
                return nm_fail(NULL, 0, "%s: node coordinate is not finite", label);
            if (i == 0 || x[d] < out->lo[d]) out->lo[d] = x[d];
            if (i == 0 || x[d] > out->hi[d]) out->hi[d] = x[d];
        }
    }
    for (d = 0; d < 3; d++) diag += (out->hi[d] - out->lo[d]) * (out->hi[d] - out->lo[d]);
    diag = sqrt(diag);
    memset(&h, 0, sizeof h);
    h.X = X; h.idx = idx; h.eps = HULL_EPS_REL * diag;
    out->tol = h.eps;
    keep = nm_alloc((size_t)np, sizeof *keep, "hull point list");
    h.n = np > 64 ? filter_points(X, np, idx, h.eps, keep) : np;
    if (h.n == np) for (i = 0; i < np; i++) keep[i] = i;
    h.sub = keep;
    rc = wrap(&h);
    if (rc != 0) {
        static const char *why[] = { "", "coincide", "are collinear", "are coplanar", "" };
        hb_free_all(&h);
        nm_free(keep);
        if (rc <= 3)
            return nm_fail(NULL, 0, "%s: all %d nodes %s (zero volume); a body's nodes must span 3-D space",
                           label, np, why[rc]);
        return nm_fail(NULL, 0, "%s: the convex hull of the nodes could not be closed (degenerate geometry)", label);
    }
    out->nplane = h.nf;
    out->n = nm_alloc(3 * (size_t)h.nf, sizeof *out->n, "hull planes");
    out->d = nm_alloc((size_t)h.nf, sizeof *out->d, "hull planes");
    out->poly_off = nm_alloc((size_t)h.nf + 1, sizeof *out->poly_off, "hull polygons");
    out->poly = nm_alloc((size_t)h.poff[h.nf] + 1, sizeof *out->poly, "hull polygons");
    memcpy(out->n, h.fn, 3 * (size_t)h.nf * sizeof *out->n);
    memcpy(out->d, h.fd, (size_t)h.nf * sizeof *out->d);
    memcpy(out->poly_off, h.poff, ((size_t)h.nf + 1) * sizeof *out->poly_off);
    for (i = 0; i < h.poff[h.nf]; i++) {
        int k = keep[h.pv[i]];
        out->poly[i] = idx ? idx[k] : k;
    }
    hb_free_all(&h);
    nm_free(keep);
    return NM_OK;
}

double nm_hull_volume(const nm_hull *h, const double *X)
{
    double c[3], vol = 0.0;
    int f, i, d;
    for (d = 0; d < 3; d++) c[d] = 0.5 * (h->lo[d] + h->hi[d]);
    for (f = 0; f < h->nplane; f++) {
        int m = h->poly_off[f + 1] - h->poly_off[f];
        const int *pv = h->poly + h->poly_off[f];
        double p0[3], a[3] = { 0.0, 0.0, 0.0 };
        sub3(X + 3 * pv[0], c, p0);
        for (i = 1; i + 1 < m; i++) {
            double p1[3], p2[3], e1[3], e2[3], cr[3];
            sub3(X + 3 * pv[i], c, p1);
            sub3(X + 3 * pv[i + 1], c, p2);
            sub3(p1, p0, e1);
            sub3(p2, p0, e2);
            cross3(e1, e2, cr);
            for (d = 0; d < 3; d++) a[d] += 0.5 * cr[d];
        }
        vol += dot3(p0, a) / 3.0;
    }
    return vol;
}

double nm_hull_excess(const nm_hull *h, const double x[3])
{
    double worst = -HUGE_VAL;
    int f;
    for (f = 0; f < h->nplane; f++) {
        double v = dot3(h->n + 3 * f, x) - h->d[f];
        if (v > worst) worst = v;
    }
    return worst;
}

void nm_hull_free(nm_hull *h)
{
    nm_free(h->n); nm_free(h->d); nm_free(h->poly_off); nm_free(h->poly);
    memset(h, 0, sizeof *h);
}
