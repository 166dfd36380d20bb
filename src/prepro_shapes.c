/* prepro_shapes.c - built-in shapes for the preprocessor: node lattices described by a
 * small text file (.shape), so that examples and tests need no mesh files.
 *
 * Format (docs/notes/prepro.md has the full description), one item per line, '#'
 * comments, every bad line an error with file:line:
 *   box X0 Y0 Z0 X1 Y1 Z1 NX NY NZ   lattice of NX*NY*NZ nodes (each >= 2), node
 *                                    (ix*NY + iy)*NZ + iz + 1, with HEX8 cells
 *   plate X0 Y0 Z0 LX LY T H         box [X0,X0+LX]x[Y0,Y0+LY]x[Z0,Z0+T], spacing about H
 *   cylinder X0 Y0 Z0 R H NR NZ      axis z from Z0 to Z0+H; per layer a centre node and
 *                                    NR rings (ring k: radius kR/NR, round(2 pi k) nodes)
 *   sphere X0 Y0 Z0 R N              cubic lattice of spacing 2R/N inside the ball
 *   jitter FRACTION SEED             moves the interior nodes of the previous shape by up
 *                                    to FRACTION (< 0.5) of the spacing per direction
 *   fix SEL COMPS | disp SEL C VALUE | force SEL C VALUE
 *                                    SEL: x=V, y=V, z=V (nodes on that plane), node=N, all
 * Shapes are numbered in order.  Box nodes get their volume from the HEX8 cells (shared
 * equally to their 8 nodes); cylinder and sphere nodes get their cell volume directly
 * (cylinder: exact annulus shares; sphere: the ball's volume shared equally).
 * Calls: textio, error, mem, prepro_mesh. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "model.h"
#include "prepro_mesh.h"
#include "textio.h"

#define PI 3.14159265358979323846

typedef struct {
    int kind;        /* 0 fix, 1 disp, 2 force */
    int sel;         /* 0 plane, 1 node, 2 all */
    int axis;        /* plane axis */
    double at;       /* plane coordinate */
    int node;        /* node= */
    int comp[3];     /* components */
    double value;
    int line;
    char text[64];   /* the selector as written */
} bc_line;

typedef struct {
    nm_mesh *m;
    nm_text *t;
    int *interior;          /* [ncap] 1 = may be jittered */
    int icap;
    int shape_first, shape_count, nshape;
    bc_line *bc;
    int nbc, bcap;
} shape_reader;

static void mark_interior(shape_reader *r, int i, int inside)
{
    if (i >= r->icap) {
        int cap = r->icap ? r->icap : 256;
        while (cap <= i) cap *= 2;
        r->interior = nm_realloc(r->interior, (size_t)cap, sizeof *r->interior, "shape interior flags");
        r->icap = cap;
    }
    r->interior[i] = inside;
}

static int add_node(shape_reader *r, double x, double y, double z, const double h[3],
                    double vol, int inside)
{
    int i = nm_mesh_add_node(r->m, x, y, z), k;
    for (k = 0; k < 3; k++) r->m->h[3 * i + k] = h[k];
    if (vol > 0.0) {
        r->m->vol[i] = vol;
        r->m->vol_preset[i] = 1;
    }
    mark_interior(r, i, inside);
    return i;
}

static void add_hex(nm_mesh *m, const int *n8)
{
    if (m->nelem == m->ecap) {
        m->ecap = m->ecap ? 2 * m->ecap : 256;
        m->conn = nm_realloc(m->conn, (size_t)m->ecap * 8, sizeof *m->conn, "shape cells");
    }
    memcpy(m->conn + (size_t)m->nelem * 8, n8, 8 * sizeof *n8);
    m->nelem++;
    m->kind = NM_ELEM_HEX8;
    m->nper = 8;
}

static int need_args(nm_text *t, int n, const char *usage)
{
    if (t->ntok - 1 != n)
        return nm_fail(t->path, t->lineno, "%s: expected %d values (%s), found %d", t->tok[0],
                       n, usage, t->ntok - 1);
    return NM_OK;
}

static int get_doubles(nm_text *t, int first, int n, double *v)
{
    int k;
    for (k = 0; k < n; k++)
        if (nm_tok_double(t, first + k, t->tok[0], &v[k])) return NM_ERR;
    return NM_OK;
}

static int get_count(nm_text *t, int k, int min, int *v)
{
    if (nm_tok_int(t, k, t->tok[0], v)) return NM_ERR;
    if (*v < min || *v > 100000)
        return nm_fail(t->path, t->lineno, "%s: expected a node count from %d to 100000, "
                       "found %d", t->tok[0], min, *v);
    return NM_OK;
}

/* x exactly at both ends, correctly rounded in between when x0 = 0. */
static double lerp(double x0, double x1, int i, int n)
{
    if (i == 0) return x0;
    if (i == n - 1) return x1;
    return (x0 * (double)(n - 1 - i) + x1 * (double)i) / (double)(n - 1);
}

static int make_box(shape_reader *r, const double lo[3], const double hi[3], const int nn[3])
{
    nm_mesh *m = r->m;
    double h[3];
    int ix, iy, iz, k, base = m->n;
    double total = (double)nn[0] * nn[1] * nn[2];   /* in double: 3 ints overflow a long */
    for (k = 0; k < 3; k++) {
        if (!(hi[k] > lo[k]))
            return nm_fail(r->t->path, r->t->lineno, "%s: the %c range is empty (%g to %g)",
                           r->t->tok[0], "xyz"[k], lo[k], hi[k]);
        h[k] = (hi[k] - lo[k]) / (nn[k] - 1);
    }
    if (total + m->n > (double)NM_MAX_NODES)
        return nm_fail(r->t->path, r->t->lineno, "%s: %.0f nodes (%d before it) is too many: at most "
                       "%ld in all", r->t->tok[0], total, m->n, NM_MAX_NODES);
    for (ix = 0; ix < nn[0]; ix++)
        for (iy = 0; iy < nn[1]; iy++)
            for (iz = 0; iz < nn[2]; iz++) {
                int inside = ix > 0 && ix < nn[0] - 1 && iy > 0 && iy < nn[1] - 1 && iz > 0
                             && iz < nn[2] - 1;
                add_node(r, lerp(lo[0], hi[0], ix, nn[0]), lerp(lo[1], hi[1], iy, nn[1]),
                         lerp(lo[2], hi[2], iz, nn[2]), h, 0.0, inside);
            }
#define NODE(a, b, c) (base + ((a) * nn[1] + (b)) * nn[2] + (c))
    for (ix = 0; ix + 1 < nn[0]; ix++)
        for (iy = 0; iy + 1 < nn[1]; iy++)
            for (iz = 0; iz + 1 < nn[2]; iz++) {
                int c8[8];
                c8[0] = NODE(ix, iy, iz);
                c8[1] = NODE(ix + 1, iy, iz);
                c8[2] = NODE(ix + 1, iy + 1, iz);
                c8[3] = NODE(ix, iy + 1, iz);
                c8[4] = NODE(ix, iy, iz + 1);
                c8[5] = NODE(ix + 1, iy, iz + 1);
                c8[6] = NODE(ix + 1, iy + 1, iz + 1);
                c8[7] = NODE(ix, iy + 1, iz + 1);
                add_hex(m, c8);
            }
#undef NODE
    return NM_OK;
}

static int shape_box(shape_reader *r)
{
    nm_text *t = r->t;
    double v[6];
    int nn[3], k;
    if (need_args(t, 9, "X0 Y0 Z0 X1 Y1 Z1 NX NY NZ") || get_doubles(t, 1, 6, v)) return NM_ERR;
    for (k = 0; k < 3; k++)
        if (get_count(t, 7 + k, 2, &nn[k])) return NM_ERR;
    return make_box(r, v, v + 3, nn);
}

static int shape_plate(shape_reader *r)
{
    nm_text *t = r->t;
    double v[7], lo[3], hi[3];
    int nn[3], k;
    if (need_args(t, 7, "X0 Y0 Z0 LX LY T H") || get_doubles(t, 1, 7, v)) return NM_ERR;
    if (!(v[6] > 0.0))
        return nm_fail(t->path, t->lineno, "plate: expected a spacing H > 0, found %g", v[6]);
    for (k = 0; k < 3; k++) {
        double len = v[3 + k], cnt;
        if (!(len > 0.0))
            return nm_fail(t->path, t->lineno, "plate: expected a size > 0 in %c, found %g",
                           "xyz"[k], len);
        cnt = floor(len / v[6] + 0.5) + 1.0;
        if (cnt > 100000.0)
            return nm_fail(t->path, t->lineno, "plate: spacing %g gives too many nodes", v[6]);
        nn[k] = cnt < 2.0 ? 2 : (int)cnt;
        lo[k] = v[k];
        hi[k] = v[k] + len;
    }
    return make_box(r, lo, hi, nn);
}

static int shape_cylinder(shape_reader *r)
{
    nm_text *t = r->t;
    double v[5], dr, dz;
    int nr, nz, iz, k, j;
    if (need_args(t, 7, "X0 Y0 Z0 R H NR NZ") || get_doubles(t, 1, 5, v)) return NM_ERR;
    if (get_count(t, 6, 1, &nr) || get_count(t, 7, 2, &nz)) return NM_ERR;
    if (!(v[3] > 0.0) || !(v[4] > 0.0))
        return nm_fail(t->path, t->lineno, "cylinder: expected R > 0 and H > 0, found %g and %g",
                       v[3], v[4]);
    /* nodes: nz rings of 1 + sum_k round(2 pi k) ~ 1 + pi nr (nr + 1); checked first */
    if ((double)nz * (1.0 + PI * nr * (nr + 1.0)) + r->m->n > (double)NM_MAX_NODES)
        return nm_fail(t->path, t->lineno, "cylinder: NR = %d and NZ = %d give about %.0f nodes (%d "
                       "before it), too many: at most %ld in all", nr, nz,
                       (double)nz * (1.0 + PI * nr * (nr + 1.0)), r->m->n, NM_MAX_NODES);
    dr = v[3] / nr;
    dz = v[4] / (nz - 1);
    for (iz = 0; iz < nz; iz++) {
        double z = lerp(v[2], v[2] + v[4], iz, nz);
        double wz = (iz == 0 || iz == nz - 1) ? 0.5 * dz : dz;
        int zin = iz > 0 && iz < nz - 1;
        double h[3];
        h[0] = h[1] = dr;
        h[2] = dz;
        /* centre: the disc of radius dr/2 */
        add_node(r, v[0], v[1], z, h, PI * 0.25 * dr * dr * wz, zin && nr > 1);
        for (k = 1; k <= nr; k++) {
            int mk = (int)floor(2.0 * PI * k + 0.5);
            double rk = k == nr ? v[3] : v[3] * k / nr;
            double rin = (k - 0.5) * dr, rout = k == nr ? v[3] : (k + 0.5) * dr;
            double area = PI * (rout * rout - rin * rin) / mk;
            double hc = 2.0 * PI * rk / mk;
            h[0] = h[1] = hc > dr ? hc : dr;
            for (j = 0; j < mk; j++) {
                double a = 2.0 * PI * j / mk;
                add_node(r, v[0] + rk * cos(a), v[1] + rk * sin(a), z, h, area * wz,
                         zin && k < nr);
            }
        }
    }
    return NM_OK;
}

static int shape_sphere(shape_reader *r)
{
    nm_text *t = r->t;
    double v[4], h, hh[3], vol;
    int n, i, j, k, first = r->m->n, count;
    if (need_args(t, 5, "X0 Y0 Z0 R N") || get_doubles(t, 1, 4, v)) return NM_ERR;
    if (get_count(t, 5, 2, &n)) return NM_ERR;
    if (n > 1000) return nm_fail(t->path, t->lineno, "sphere: N = %d is too many (at most 1000)", n);
    if (PI / 6.0 * (n + 1.0) * (n + 1.0) * (n + 1.0) + r->m->n > (double)NM_MAX_NODES)
        return nm_fail(t->path, t->lineno, "sphere: N = %d gives about %.0f nodes (%d before it), too "
                       "many: at most %ld in all", n, PI / 6.0 * (n + 1.0) * (n + 1.0) * (n + 1.0),
                       r->m->n, NM_MAX_NODES);
    if (!(v[3] > 0.0)) return nm_fail(t->path, t->lineno, "sphere: expected R > 0, found %g", v[3]);
    h = 2.0 * v[3] / n;
    hh[0] = hh[1] = hh[2] = h;
    for (i = 0; i <= n; i++)
        for (j = 0; j <= n; j++)
            for (k = 0; k <= n; k++) {
                double d[3], rr;
                d[0] = (i - 0.5 * n) * h;
                d[1] = (j - 0.5 * n) * h;
                d[2] = (k - 0.5 * n) * h;
                rr = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (rr <= v[3] * (1.0 + 1e-12))
                    add_node(r, v[0] + d[0], v[1] + d[1], v[2] + d[2], hh, 1.0,
                             rr <= v[3] - h * (1.0 - 1e-9));
            }
    count = r->m->n - first;
    vol = 4.0 / 3.0 * PI * v[3] * v[3] * v[3] / count;
    for (i = first; i < r->m->n; i++) r->m->vol[i] = vol;
    return NM_OK;
}

/* splitmix64: a small deterministic generator (same cloud on every platform). */
static unsigned long long next_random(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static int shape_jitter(shape_reader *r)
{
    nm_text *t = r->t;
    double f;
    long seed;
    unsigned long long s;
    int i, k;
    if (r->nshape == 0)
        return nm_fail(t->path, t->lineno, "jitter: expected a shape line before it");
    if (need_args(t, 2, "FRACTION SEED") || nm_tok_double(t, 1, "jitter FRACTION", &f)) return NM_ERR;
    if (!nm_parse_long(t->tok[2], &seed) || seed < 0)
        return nm_fail(t->path, t->lineno, "jitter: expected a SEED integer >= 0, found '%s'", t->tok[2]);
    if (!(f >= 0.0 && f < 0.5))
        return nm_fail(t->path, t->lineno, "jitter: expected 0 <= FRACTION < 0.5, found %g", f);
    s = (unsigned long long)seed;
    for (i = r->shape_first; i < r->shape_first + r->shape_count; i++)
        for (k = 0; k < 3; k++) {
            /* draw for every node so the cloud does not depend on which are interior */
            double u = (double)(next_random(&s) >> 11) / 9007199254740992.0;   /* [0,1) */
            if (r->interior[i]) r->m->X[3 * i + k] += f * r->m->h[3 * i + k] * (2.0 * u - 1.0);
        }
    return NM_OK;
}

static int parse_comp(nm_text *t, const char *s, int multi, int comp[3])
{
    comp[0] = comp[1] = comp[2] = 0;
    if (!*s) return nm_fail(t->path, t->lineno, "%s: expected components x, y, z", t->tok[0]);
    for (; *s; s++) {
        int k = *s == 'x' ? 0 : *s == 'y' ? 1 : *s == 'z' ? 2 : -1;
        if (k < 0 || comp[k])
            return nm_fail(t->path, t->lineno, "%s: expected %s, found '%s'", t->tok[0],
                           multi ? "components such as x, yz or xyz" : "one component x, y or z",
                           t->tok[2]);
        comp[k] = 1;
        if (!multi && s[1])
            return nm_fail(t->path, t->lineno, "%s: expected one component x, y or z, found '%s'",
                           t->tok[0], t->tok[2]);
    }
    return NM_OK;
}

static int parse_bc(shape_reader *r, int kind)
{
    nm_text *t = r->t;
    bc_line b;
    const char *sel;
    memset(&b, 0, sizeof b);
    b.kind = kind;
    b.line = t->lineno;
    if (kind == 0) {
        if (need_args(t, 2, "SELECTOR COMPONENTS")) return NM_ERR;
    } else if (need_args(t, 3, "SELECTOR COMPONENT VALUE")) {
        return NM_ERR;
    }
    sel = t->tok[1];
    snprintf(b.text, sizeof b.text, "%s", sel);
    if (strcmp(sel, "all") == 0) {
        b.sel = 2;
    } else if (strncmp(sel, "node=", 5) == 0) {
        b.sel = 1;
        if (!nm_parse_int(sel + 5, &b.node) || b.node < 1)
            return nm_fail(t->path, t->lineno, "%s: expected node=N with N >= 1, found '%s'",
                           t->tok[0], sel);
    } else if ((sel[0] == 'x' || sel[0] == 'y' || sel[0] == 'z') && sel[1] == '=') {
        b.sel = 0;
        b.axis = sel[0] - 'x';
        if (!nm_parse_double(sel + 2, &b.at))
            return nm_fail(t->path, t->lineno, "%s: expected a number after '%c=', found '%s'",
                           t->tok[0], sel[0], sel + 2);
    } else {
        return nm_fail(t->path, t->lineno, "%s: expected a selector x=V, y=V, z=V, node=N or "
                       "all, found '%s'", t->tok[0], sel);
    }
    if (parse_comp(t, t->tok[2], kind == 0, b.comp)) return NM_ERR;
    if (kind != 0 && nm_tok_double(t, 3, t->tok[0], &b.value)) return NM_ERR;
    if (r->nbc == r->bcap) {
        r->bcap = r->bcap ? 2 * r->bcap : 16;
        r->bc = nm_realloc(r->bc, (size_t)r->bcap, sizeof *r->bc, "shape boundary lines");
    }
    r->bc[r->nbc++] = b;
    return NM_OK;
}

static int apply_bcs(shape_reader *r, const char *path)
{
    nm_mesh *m = r->m;
    double lo[3], hi[3], size = 0.0, tol;
    int i, k, b;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = m->X[k];
    for (i = 1; i < m->n; i++)
        for (k = 0; k < 3; k++) {
            if (m->X[3 * i + k] < lo[k]) lo[k] = m->X[3 * i + k];
            if (m->X[3 * i + k] > hi[k]) hi[k] = m->X[3 * i + k];
        }
    for (k = 0; k < 3; k++)
        if (hi[k] - lo[k] > size) size = hi[k] - lo[k];
    tol = 1e-6 * size;
    for (b = 0; b < r->nbc; b++) {
        const bc_line *l = &r->bc[b];
        int hits = 0;
        if (l->sel == 1 && l->node > m->n)
            return nm_fail(path, l->line, "node=%d: the shapes have nodes 1..%d", l->node, m->n);
        for (i = 0; i < m->n; i++) {
            int on = l->sel == 2 || (l->sel == 1 && i == l->node - 1)
                     || (l->sel == 0 && fabs(m->X[3 * i + l->axis] - l->at) <= tol);
            if (!on) continue;
            hits++;
            for (k = 0; k < 3; k++) {
                if (!l->comp[k]) continue;
                if (l->kind == 2) nm_mesh_add_force(m, i, k, l->value);
                else if (nm_mesh_set_disp(m, i, k, l->kind == 0 ? 0.0 : l->value, path, l->line))
                    return NM_ERR;
            }
        }
        if (hits == 0)
            return nm_fail(path, l->line, "selector %s matches no node (tolerance %g)", l->text, tol);
    }
    return NM_OK;
}

int nm_shape_read(const char *path, nm_mesh *m)
{
    nm_text t;
    shape_reader r;
    int rc = NM_OK;
    nm_mesh_init(m);
    snprintf(m->source, sizeof m->source, "%s", path);
    if (nm_text_open(&t, path)) return NM_ERR;
    memset(&r, 0, sizeof r);
    r.m = m;
    r.t = &t;
    while (rc == NM_OK && nm_text_next_data(&t, 0)) {
        const char *kw;
        int first = m->n, is_shape = 1;
        char name[80];
        if (nm_text_tokens(&t) == 0) continue;   /* separators only (" , ,"): a blank line */
        kw = t.tok[0];
        if (strcmp(kw, "box") == 0) rc = shape_box(&r);
        else if (strcmp(kw, "plate") == 0) rc = shape_plate(&r);
        else if (strcmp(kw, "cylinder") == 0) rc = shape_cylinder(&r);
        else if (strcmp(kw, "sphere") == 0) rc = shape_sphere(&r);
        else {
            is_shape = 0;
            if (strcmp(kw, "jitter") == 0) rc = shape_jitter(&r);
            else if (strcmp(kw, "fix") == 0) rc = parse_bc(&r, 0);
            else if (strcmp(kw, "disp") == 0) rc = parse_bc(&r, 1);
            else if (strcmp(kw, "force") == 0) rc = parse_bc(&r, 2);
            else rc = nm_fail(path, t.lineno, "unknown keyword '%s': expected box, plate, "
                              "cylinder, sphere, jitter, fix, disp or force", kw);
        }
        if (rc == NM_OK && is_shape) {
            r.nshape++;
            r.shape_first = first;
            r.shape_count = m->n - first;
            snprintf(name, sizeof name, "shape %d (%s, line %d)", r.nshape, kw, t.lineno);
            nm_mesh_add_range(m, name, first, m->n - first);
        }
    }
    if (rc == NM_OK && r.nshape == 0)
        rc = nm_fail(path, t.lineno, "no shape defined: expected a box, plate, cylinder or "
                     "sphere line");
    if (rc == NM_OK) rc = apply_bcs(&r, path);
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    nm_free(r.interior);
    nm_free(r.bc);
    if (rc != NM_OK) nm_mesh_free(m);
    return rc;
}
