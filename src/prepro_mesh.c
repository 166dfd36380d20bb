/* prepro_mesh.c - the preprocessor's in-memory model (see prepro_mesh.h): building it
 * from a reader's raw data (ids checked and renumbered), element and nodal volumes,
 * support sizes, the distinct-node check, and the choice of reader by file extension.
 * Calls: error, mem, textio (none), model.h for the dof codes. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "model.h"
#include "prepro_mesh.h"

void nm_mesh_init(nm_mesh *m)
{
    memset(m, 0, sizeof *m);
}

void nm_mesh_free(nm_mesh *m)
{
    nm_free(m->X); nm_free(m->h); nm_free(m->vol); nm_free(m->vol_preset);
    nm_free(m->dila); nm_free(m->dof); nm_free(m->ubar); nm_free(m->fnode);
    nm_free(m->has_force); nm_free(m->file_id); nm_free(m->conn); nm_free(m->evol);
    nm_free(m->range);
    memset(m, 0, sizeof *m);
}

static void grow_nodes(nm_mesh *m, int need)
{
    int cap = m->ncap ? m->ncap : 64;
    size_t old = (size_t)m->ncap;
    if (need <= m->ncap) return;
    while (cap < need) cap *= 2;
    m->X = nm_realloc(m->X, (size_t)cap * 3, sizeof *m->X, "mesh coordinates");
    m->h = nm_realloc(m->h, (size_t)cap * 3, sizeof *m->h, "mesh lattice spacing");
    m->vol = nm_realloc(m->vol, (size_t)cap, sizeof *m->vol, "mesh nodal volumes");
    m->vol_preset = nm_realloc(m->vol_preset, (size_t)cap, sizeof *m->vol_preset, "mesh volume flags");
    m->dila = nm_realloc(m->dila, (size_t)cap * 3, sizeof *m->dila, "mesh support sizes");
    m->dof = nm_realloc(m->dof, (size_t)cap * 3, sizeof *m->dof, "mesh dof codes");
    m->ubar = nm_realloc(m->ubar, (size_t)cap * 3, sizeof *m->ubar, "mesh prescribed displacements");
    m->fnode = nm_realloc(m->fnode, (size_t)cap * 3, sizeof *m->fnode, "mesh nodal forces");
    m->has_force = nm_realloc(m->has_force, (size_t)cap, sizeof *m->has_force, "mesh force flags");
    m->file_id = nm_realloc(m->file_id, (size_t)cap, sizeof *m->file_id, "mesh file ids");
    /* zero the new part (nm_realloc does not) */
    memset(m->X + 3 * old, 0, ((size_t)cap - old) * 3 * sizeof *m->X);
    memset(m->h + 3 * old, 0, ((size_t)cap - old) * 3 * sizeof *m->h);
    memset(m->vol + old, 0, ((size_t)cap - old) * sizeof *m->vol);
    memset(m->vol_preset + old, 0, ((size_t)cap - old) * sizeof *m->vol_preset);
    memset(m->dila + 3 * old, 0, ((size_t)cap - old) * 3 * sizeof *m->dila);
    memset(m->dof + 3 * old, 0, ((size_t)cap - old) * 3 * sizeof *m->dof);
    memset(m->ubar + 3 * old, 0, ((size_t)cap - old) * 3 * sizeof *m->ubar);
    memset(m->fnode + 3 * old, 0, ((size_t)cap - old) * 3 * sizeof *m->fnode);
    memset(m->has_force + old, 0, ((size_t)cap - old) * sizeof *m->has_force);
    memset(m->file_id + old, 0, ((size_t)cap - old) * sizeof *m->file_id);
    m->ncap = cap;
}

int nm_mesh_add_node(nm_mesh *m, double x, double y, double z)
{
    int i = m->n;
    grow_nodes(m, m->n + 1);
    m->X[3 * i] = x;
    m->X[3 * i + 1] = y;
    m->X[3 * i + 2] = z;
    m->file_id[i] = i + 1;
    m->n++;
    return i;
}

void nm_mesh_add_range(nm_mesh *m, const char *name, int first, int count)
{
    nm_mesh_range *r;
    if (m->nrange == m->rcap) {
        m->rcap = m->rcap ? 2 * m->rcap : 8;
        m->range = nm_realloc(m->range, (size_t)m->rcap, sizeof *m->range, "mesh node ranges");
    }
    r = &m->range[m->nrange++];
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->first = first;
    r->count = count;
}

int nm_mesh_set_disp(nm_mesh *m, int i, int comp, double value, const char *file, int line)
{
    int code = value == 0.0 ? NM_DOF_FIXED : NM_DOF_PRESCRIBED;
    int *d = &m->dof[3 * i + comp];
    if (*d != NM_DOF_FREE && m->ubar[3 * i + comp] != value)
        return nm_fail(file, line, "node %d (file id %ld): displacement %c given twice with "
                       "different values (%g and %g)", i + 1, m->file_id[i], "xyz"[comp],
                       m->ubar[3 * i + comp], value);
    *d = code;
    m->ubar[3 * i + comp] = value;
    return NM_OK;
}

void nm_mesh_add_force(nm_mesh *m, int i, int comp, double value)
{
    m->fnode[3 * i + comp] += value;
    m->has_force[i] = 1;
}

const char *nm_elem_name(int kind)
{
    return kind == NM_ELEM_HEX8 ? "HEX8" : kind == NM_ELEM_TET4 ? "TET4" : "none";
}

/* ---------------------------------------------------------------- volumes */

/* Six times the signed volume of the tetrahedron (a, b, c, d). */
static double tet_det(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
           + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/* Signed volume of a TET4 (positive for the right-handed order). */
static double tet_volume(const double *a, const double *b, const double *c, const double *d)
{
    return tet_det(a, b, c, d) / 6.0;
}

/* Signed volume of a HEX8 (nodes 1-4 bottom counter-clockwise seen from above, 5-8
 * above them): the tetrahedra from node 1 to the 24 triangles of the faces, each face
 * split at its centroid, so that two elements sharing a face use the same triangles
 * (the element volumes tile the mesh exactly).  Exact for parallelepipeds. */
static double hex_volume(const double *x[8])
{
    static const int face[6][4] = {
        {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}
    };
    double v6 = 0.0;
    int f, k, j;
    for (f = 0; f < 6; f++) {
        double fc[3];
        for (k = 0; k < 3; k++)
            fc[k] = ((x[face[f][0]][k] + x[face[f][1]][k]) + (x[face[f][2]][k] + x[face[f][3]][k])) / 4.0;
        for (j = 0; j < 4; j++)
            v6 += tet_det(x[0], x[face[f][j]], x[face[f][(j + 1) % 4]], fc);
    }
    return v6 / 6.0;
}

static void elem_bbox(const nm_mesh *m, int e, double ext[3])
{
    double lo[3], hi[3];
    int j, k;
    const int *cn = m->conn + (size_t)e * m->nper;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = m->X[3 * cn[0] + k];
    for (j = 1; j < m->nper; j++)
        for (k = 0; k < 3; k++) {
            double x = m->X[3 * cn[j] + k];
            if (x < lo[k]) lo[k] = x;
            if (x > hi[k]) hi[k] = x;
        }
    for (k = 0; k < 3; k++) ext[k] = hi[k] - lo[k];
}

int nm_mesh_volumes(nm_mesh *m)
{
    int e, j, i, inverted = 0;
    nm_free(m->evol);
    m->evol = m->nelem ? nm_alloc((size_t)m->nelem, sizeof *m->evol, "element volumes") : NULL;
    for (i = 0; i < m->n; i++)
        if (!m->vol_preset[i]) m->vol[i] = 0.0;
    for (e = 0; e < m->nelem; e++) {
        const int *cn = m->conn + (size_t)e * m->nper;
        const double *x[8];
        double v, ext[3], scale;
        for (j = 0; j < m->nper; j++) x[j] = m->X + 3 * cn[j];
        v = m->kind == NM_ELEM_HEX8 ? hex_volume(x) : tet_volume(x[0], x[1], x[2], x[3]);
        elem_bbox(m, e, ext);
        scale = ext[0] * ext[1] * ext[2];
        if (!(fabs(v) > 1e-12 * scale) || scale == 0.0)
            return nm_fail(m->source, 0, "element %d (%s, nodes %d %d %d %d ...) is degenerate: "
                           "volume %g", e + 1, nm_elem_name(m->kind), cn[0] + 1, cn[1] + 1,
                           cn[2] + 1, cn[3] + 1, v);
        if (v < 0) inverted++;
        m->evol[e] = fabs(v);
        for (j = 0; j < m->nper; j++)
            if (!m->vol_preset[cn[j]]) m->vol[cn[j]] += m->evol[e] / m->nper;
    }
    if (inverted)
        nm_warn(m->source, 0, "%d of %d elements have a negative (left-handed) node order; "
                "their volume is taken as positive", inverted, m->nelem);
    for (i = 0; i < m->n; i++)
        if (!(m->vol[i] > 0.0))
            return nm_fail(m->source, 0, "node %d (file id %ld) has no volume", i + 1, m->file_id[i]);
    return NM_OK;
}

double nm_mesh_total_volume(const nm_mesh *m)
{
    double s = 0.0;
    int i;
    for (i = 0; i < m->n; i++) s += m->vol[i];
    return s;
}

int nm_mesh_support(nm_mesh *m, const nm_control *c)
{
    int i, e, j, k;
    if (c->idila == 0) {
        for (i = 0; i < m->n; i++)
            for (k = 0; k < 3; k++) m->dila[3 * i + k] = c->dcjp[k];
        return NM_OK;
    }
    for (i = 0; i < 3 * m->n; i++) m->dila[i] = 0.0;
    for (e = 0; e < m->nelem; e++) {
        const int *cn = m->conn + (size_t)e * m->nper;
        double ext[3];
        elem_bbox(m, e, ext);
        for (j = 0; j < m->nper; j++)
            for (k = 0; k < 3; k++)
                if (m->h[3 * cn[j] + k] == 0.0 && ext[k] > m->dila[3 * cn[j] + k])
                    m->dila[3 * cn[j] + k] = ext[k];
    }
    for (i = 0; i < m->n; i++)
        for (k = 0; k < 3; k++) {
            double s = m->h[3 * i + k] > 0.0 ? m->h[3 * i + k] : m->dila[3 * i + k];
            if (!(s > 0.0))
                return nm_fail(m->source, 0, "node %d (file id %ld): no element or lattice "
                               "spacing gives a support size in %c (flat element?)",
                               i + 1, m->file_id[i], "xyz"[k]);
            m->dila[3 * i + k] = NM_PREPRO_SIZE_FACTOR * s;
        }
    return NM_OK;
}

typedef struct { double x[3]; int i; } pt_sort;

static int cmp_pt(const void *a, const void *b)
{
    const pt_sort *p = a, *q = b;
    int k;
    for (k = 0; k < 3; k++) {
        if (p->x[k] < q->x[k]) return -1;
        if (p->x[k] > q->x[k]) return 1;
    }
    return (p->i > q->i) - (p->i < q->i);
}

int nm_mesh_check_distinct(const nm_mesh *m)
{
    pt_sort *p;
    int i, rc = NM_OK;
    if (m->n < 2) return NM_OK;
    p = nm_alloc((size_t)m->n, sizeof *p, "coordinate sort");
    for (i = 0; i < m->n; i++) {
        memcpy(p[i].x, m->X + 3 * i, sizeof p[i].x);
        p[i].i = i;
    }
    qsort(p, (size_t)m->n, sizeof *p, cmp_pt);
    for (i = 1; i < m->n; i++)
        if (p[i].x[0] == p[i - 1].x[0] && p[i].x[1] == p[i - 1].x[1] && p[i].x[2] == p[i - 1].x[2]) {
            rc = nm_fail(m->source, 0, "nodes %d and %d (file ids %ld and %ld) have the same "
                         "coordinates (%g, %g, %g): unmerged mesh nodes or overlapping shapes",
                         p[i - 1].i + 1, p[i].i + 1, m->file_id[p[i - 1].i], m->file_id[p[i].i],
                         p[i].x[0], p[i].x[1], p[i].x[2]);
            break;
        }
    nm_free(p);
    return rc;
}

/* ---------------------------------------------------------------- raw mesh */

void nm_rawmesh_init(nm_rawmesh *r, const char *path)
{
    memset(r, 0, sizeof *r);
    r->path = path;
}

void nm_rawmesh_free(nm_rawmesh *r)
{
    nm_free(r->node);
    nm_free(r->elem);
    nm_free(r->bc);
    nm_free(r->keyname);
    memset(r, 0, sizeof *r);
}

void nm_rawmesh_node(nm_rawmesh *r, long id, double x, double y, double z, int line)
{
    nm_rawnode *p;
    if (r->nnode == r->ncap) {
        r->ncap = r->ncap ? 2 * r->ncap : 256;
        r->node = nm_realloc(r->node, (size_t)r->ncap, sizeof *r->node, "raw nodes");
    }
    p = &r->node[r->nnode++];
    p->id = id;
    p->x[0] = x;
    p->x[1] = y;
    p->x[2] = z;
    p->line = line;
}

void nm_rawmesh_elem(nm_rawmesh *r, int kind, long id, const long *nodes, int key, int line)
{
    nm_rawelem *p;
    if (r->nelem == r->ecap) {
        r->ecap = r->ecap ? 2 * r->ecap : 256;
        r->elem = nm_realloc(r->elem, (size_t)r->ecap, sizeof *r->elem, "raw elements");
    }
    p = &r->elem[r->nelem++];
    memset(p, 0, sizeof *p);
    p->kind = kind;
    p->id = id;
    memcpy(p->node, nodes, (size_t)kind * sizeof *nodes);
    p->key = key;
    p->line = line;
}

void nm_rawmesh_bc(nm_rawmesh *r, long node, int comp, int force, double value, int line,
                   const char *what)
{
    nm_rawbc *p;
    if (r->nbc == r->bcap) {
        r->bcap = r->bcap ? 2 * r->bcap : 64;
        r->bc = nm_realloc(r->bc, (size_t)r->bcap, sizeof *r->bc, "raw boundary conditions");
    }
    p = &r->bc[r->nbc++];
    p->node = node;
    p->comp = comp;
    p->force = force;
    p->value = value;
    p->line = line;
    p->what = what;
}

typedef struct { long id; int key; int raw; } id_sort;

static int cmp_id(const void *a, const void *b)
{
    const id_sort *p = a, *q = b;
    if (p->id != q->id) return p->id < q->id ? -1 : 1;
    return (p->raw > q->raw) - (p->raw < q->raw);
}

static int cmp_key_id(const void *a, const void *b)
{
    const id_sort *p = a, *q = b;
    if (p->key != q->key) return p->key < q->key ? -1 : 1;
    return cmp_id(a, b);
}

/* Index into the id-sorted table s[0..n-1], or -1. */
static int find_id(const id_sort *s, int n, long id)
{
    int lo = 0, hi = n - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        if (s[mid].id == id) return mid;
        if (s[mid].id < id) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

int nm_rawmesh_build(nm_rawmesh *r, nm_mesh *m)
{
    id_sort *s = NULL, *order = NULL;
    int *newidx = NULL, *used = NULL;
    int i, e, j, nused = 0, kind = NM_ELEM_NONE, first_kind_elem = -1, rc = NM_OK;
    int dropped = 0;
    long first_dropped = 0;

    nm_mesh_init(m);
    snprintf(m->source, sizeof m->source, "%s", r->path);
    if (r->nnode == 0) return nm_fail(r->path, 0, "the mesh defines no nodes");
    if (r->nelem == 0)
        return nm_fail(r->path, 0, "the mesh has no HEX8 or TET4 elements (volumes and "
                       "support sizes come from the elements)");

    /* node ids: sort, reject duplicates */
    s = nm_alloc((size_t)r->nnode, sizeof *s, "node id table");
    for (i = 0; i < r->nnode; i++) {
        s[i].id = r->node[i].id;
        s[i].raw = i;
        s[i].key = INT_MAX;
    }
    qsort(s, (size_t)r->nnode, sizeof *s, cmp_id);
    for (i = 1; i < r->nnode; i++)
        if (s[i].id == s[i - 1].id) {
            rc = nm_fail(r->path, r->node[s[i].raw].line, "node %ld is defined twice (first "
                         "at line %d)", s[i].id, r->node[s[i - 1].raw].line);
            goto done;
        }

    /* elements: one type, defined nodes; ordering key per node */
    for (e = 0; e < r->nelem; e++) {
        const nm_rawelem *el = &r->elem[e];
        if (kind == NM_ELEM_NONE) {
            kind = el->kind;
            first_kind_elem = e;
        } else if (el->kind != kind) {
            const nm_rawelem *f = &r->elem[first_kind_elem];
            rc = nm_fail(r->path, el->line, "element %ld is %s but element %ld (line %d) is %s: "
                         "the two element types cannot be jointly used in a single model "
                         "(manual, chapter 2)", el->id, nm_elem_name(el->kind), f->id, f->line,
                         nm_elem_name(f->kind));
            goto done;
        }
        for (j = 0; j < el->kind; j++) {
            int k = find_id(s, r->nnode, el->node[j]);
            int key = el->key > 0 ? el->key : INT_MAX;
            if (k < 0) {
                rc = nm_fail(r->path, el->line, "element %ld references node %ld, which is not "
                             "defined", el->id, el->node[j]);
                goto done;
            }
            if (key < s[k].key) s[k].key = key;
        }
    }
    /* used flags */
    newidx = nm_alloc((size_t)r->nnode, sizeof *newidx, "node renumbering");
    for (i = 0; i < r->nnode; i++) newidx[i] = -1;
    used = nm_alloc((size_t)r->nnode, sizeof *used, "node use flags");
    for (e = 0; e < r->nelem; e++)
        for (j = 0; j < r->elem[e].kind; j++) used[find_id(s, r->nnode, r->elem[e].node[j])] = 1;
    order = nm_alloc((size_t)r->nnode, sizeof *order, "node order");
    for (i = 0; i < r->nnode; i++) {
        if (used[i]) {
            order[nused] = s[i];
            order[nused].raw = i;        /* position in s */
            if (!r->renumber_by_key) order[nused].key = 0;
            nused++;
        } else {
            if (!dropped) first_dropped = s[i].id;
            dropped++;
        }
    }
    if (r->renumber_by_key) qsort(order, (size_t)nused, sizeof *order, cmp_key_id);
    if (dropped)
        nm_warn(r->path, 0, "%d node%s that no element uses (first: node %ld) %s dropped",
                dropped, dropped == 1 ? "" : "s", first_dropped, dropped == 1 ? "is" : "are");

    /* the model: nodes in the new order */
    for (i = 0; i < nused; i++) {
        const nm_rawnode *p = &r->node[s[order[i].raw].raw];
        int k = nm_mesh_add_node(m, p->x[0], p->x[1], p->x[2]);
        m->file_id[k] = p->id;
        newidx[order[i].raw] = k;
    }
    m->kind = kind;
    m->nper = kind;
    m->nelem = r->nelem;
    m->conn = nm_alloc((size_t)r->nelem * (size_t)kind, sizeof *m->conn, "element connectivity");
    for (e = 0; e < r->nelem; e++)
        for (j = 0; j < kind; j++)
            m->conn[(size_t)e * kind + j] = newidx[find_id(s, r->nnode, r->elem[e].node[j])];

    /* named ranges by key */
    if (r->renumber_by_key) {
        i = 0;
        while (i < nused) {
            int key = order[i].key, j0 = i;
            char name[80];
            while (i < nused && order[i].key == key) i++;
            if (key != INT_MAX && key >= 1 && key <= r->nkey)
                snprintf(name, sizeof name, "%s", r->keyname[key - 1]);
            else
                snprintf(name, sizeof name, "(elements in no physical volume)");
            nm_mesh_add_range(m, name, j0, i - j0);
        }
    }

    /* boundary conditions */
    for (i = 0; i < r->nbc; i++) {
        const nm_rawbc *b = &r->bc[i];
        int k = find_id(s, r->nnode, b->node);
        if (k < 0) {
            rc = nm_fail(r->path, b->line, "%s: node %ld is not defined", b->what, b->node);
            goto done;
        }
        if (newidx[k] < 0) {
            nm_warn(r->path, b->line, "%s: node %ld belongs to no element; its boundary "
                    "condition is ignored", b->what, b->node);
            continue;
        }
        if (b->force) nm_mesh_add_force(m, newidx[k], b->comp, b->value);
        else if (nm_mesh_set_disp(m, newidx[k], b->comp, b->value, r->path, b->line) != NM_OK) {
            rc = NM_ERR;
            goto done;
        }
    }
done:
    nm_free(s);
    nm_free(order);
    nm_free(newidx);
    nm_free(used);
    if (rc != NM_OK) nm_mesh_free(m);
    return rc;
}

/* ---------------------------------------------------------------- dispatch */

static int ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix), i;
    if (k > n) return 0;
    for (i = 0; i < k; i++) {
        char a = s[n - k + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
        if (a != b) return 0;
    }
    return 1;
}

int nm_mesh_read(const char *path, nm_mesh *m)
{
    if (ends_with_ci(path, ".msh")) return nm_gmsh_read(path, m);
    if (ends_with_ci(path, ".neu") || ends_with_ci(path, ".pat") || ends_with_ci(path, ".out"))
        return nm_patran_read(path, m);
    if (ends_with_ci(path, ".shape")) return nm_shape_read(path, m);
    return nm_fail(path, 0, "unknown mesh file kind: expected the extension .msh (Gmsh), "
                   ".neu/.pat/.out (Patran neutral) or .shape (built-in shapes)");
}
