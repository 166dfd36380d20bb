/* input_model.c - locates a case's files and reads the model files of manual ch. 2:
 * input_coor.dat, input_dila.dat, input_id.dat, input_initial.dat, input_bound.dat,
 * input_nforce.dat and XVOL.dat (boun.dat and data.id are only located here; the
 * Voronoi reader reads them).  Every file is checked against the control data: the
 * nodes are numbered 1..N in sequence, the set ids exist, the material and body of
 * each node and its initial conditions agree with the control file's groups.  Each
 * error names the file(s), the line, what was expected and what was found.
 * The support half-widths a = (k+1)/2 * scale * size follow kernel.h.
 *
 * Calls: textio, platform (nm_find_file_ci), kernel (support factor), error, mem.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "control.h"
#include "error.h"
#include "kernel.h"
#include "mem.h"
#include "model.h"
#include "platform.h"
#include "textio.h"

/* ---------------------------------------------------------------- locating files */

int nm_case_locate(const char *dir, nm_casefiles *f)
{
    struct { const char *name, *alias; char *out; size_t cap; int required; } files[10];
    char missing[512];
    size_t used = 0;
    int k, nmiss = 0;
    memset(f, 0, sizeof *f);
    if (strlen(dir) >= sizeof f->dir)
        return nm_fail(dir, 0, "case directory name longer than %d characters", (int)sizeof f->dir - 1);
    memcpy(f->dir, dir, strlen(dir) + 1);
#define NM_FILE(i, n, a, field, req) \
    files[i].name = n, files[i].alias = a, files[i].out = f->field, \
    files[i].cap = sizeof f->field, files[i].required = req
    NM_FILE(0, "NMAP_Input.dat", NULL, control, 1);
    NM_FILE(1, "input_coor.dat", "input_coord.dat", coor, 1);   /* Figure 33 writes coord */
    NM_FILE(2, "input_dila.dat", NULL, dila, 0);                /* needed when IDILA = 1 */
    NM_FILE(3, "input_id.dat", NULL, id, 1);
    NM_FILE(4, "input_initial.dat", NULL, initial, 1);
    NM_FILE(5, "input_bound.dat", NULL, bound, 1);
    NM_FILE(6, "input_nforce.dat", NULL, nforce, 1);
    NM_FILE(7, "XVOL.dat", NULL, xvol, 0);                      /* needed when LSEMI = 1 */
    NM_FILE(8, "boun.dat", NULL, boun, 0);
    NM_FILE(9, "data.id", NULL, dataid, 0);
#undef NM_FILE
    missing[0] = '\0';
    for (k = 0; k < 10; k++) {
        int found = nm_find_file_ci(dir, files[k].name, files[k].out, files[k].cap);
        if (!found && files[k].alias)
            found = nm_find_file_ci(dir, files[k].alias, files[k].out, files[k].cap);
        if (!found) files[k].out[0] = '\0';
        if (!found && files[k].required) {
            if (used + strlen(files[k].name) + 3 < sizeof missing)
                used += (size_t)sprintf(missing + used, "%s%s", nmiss ? ", " : "", files[k].name);
            nmiss++;
        }
    }
    if (nmiss > 0)
        return nm_fail(dir, 0, "missing required file%s %s in the case directory %s (names are matched "
                       "ignoring case)", nmiss > 1 ? "s" : "", missing, dir);
    return NM_OK;
}

/* ---------------------------------------------------------------- line helpers */

/* Next data line of a model file, split into tokens; at the end of the file an error
 * saying what was expected. */
static int need_line(nm_text *t, const char *expect)
{
    if (!nm_text_next_data(t, 0))
        return nm_fail(t->path, t->lineno, "expected %s, found the end of the file", expect);
    nm_text_tokens(t);
    return NM_OK;
}

/* Warn once per file about values beyond the expected columns. */
static void check_columns(nm_text *t, int ncol, int *warned)
{
    if (t->ntok > ncol && !*warned) {
        nm_warn(t->path, t->lineno, "%d column%s expected, %d found: the extra values are ignored "
                "(warned once per file)", ncol, ncol > 1 ? "s" : "", t->ntok);
        *warned = 1;
    }
}

/* Line "id v1 .. vncol" of node i (0-based), numbered in sequence. */
static int node_line(nm_text *t, int i, int n, int ncol, const char *cols, const char *label, double *v,
                     int *warned)
{
    char expect[160], what[64];
    int id, d;
    snprintf(expect, sizeof expect, "the line of node %d of %d '%s'", i + 1, n, cols);
    if (need_line(t, expect)) return NM_ERR;
    if (nm_tok_int(t, 0, "node number", &id)) return NM_ERR;
    if (id != i + 1)
        return nm_fail(t->path, t->lineno, "node number: expected %d (nodes are numbered 1..%d in sequence), "
                       "found %d", i + 1, n, id);
    for (d = 0; d < ncol; d++) {
        snprintf(what, sizeof what, "node %d, %s %c", id, label, "xyz"[d]);
        if (nm_tok_double(t, d + 1, what, &v[d])) return NM_ERR;
    }
    check_columns(t, ncol + 1, warned);
    return NM_OK;
}

/* No data may follow the expected content. */
static int expect_eof(nm_text *t, const char *after)
{
    if (nm_text_next_data(t, 0))
        return nm_fail(t->path, t->lineno, "expected the end of the file after %s, found '%s'", after, t->line);
    return NM_OK;
}

/* A node number given with its own line ("id ..." rows of initial, bound, nforce). */
static int node_ref(nm_text *t, int n, const char *what, int *id)
{
    if (nm_tok_int(t, 0, what, id)) return NM_ERR;
    if (*id < 1 || *id > n)
        return nm_fail(t->path, t->lineno, "%s: expected a node number from 1 to %d (input_coor.dat), found %d",
                       what, n, *id);
    return NM_OK;
}

static int count_line(nm_text *t, const char *what, int *v)
{
    char expect[96];
    snprintf(expect, sizeof expect, "the line '%s'", what);
    if (need_line(t, expect) || nm_tok_int(t, 0, what, v)) return NM_ERR;
    if (*v < 0) return nm_fail(t->path, t->lineno, "%s: expected a count >= 0, found %d", what, *v);
    return NM_OK;
}

static void alloc_model(nm_model *m, int n)
{
    size_t n3 = 3 * (size_t)n;
    m->n = n;
    m->X = nm_alloc(n3, sizeof *m->X, "node coordinates");
    m->dila = nm_alloc(n3, sizeof *m->dila, "support sizes");
    m->a = nm_alloc(n3, sizeof *m->a, "support half-widths");
    m->mat = nm_alloc((size_t)n, sizeof *m->mat, "node material sets");
    m->body = nm_alloc((size_t)n, sizeof *m->body, "node body sets");
    m->vol = nm_alloc((size_t)n, sizeof *m->vol, "nodal volumes");
    m->mass = nm_alloc((size_t)n, sizeof *m->mass, "nodal masses");
    m->dof = nm_alloc(n3, sizeof *m->dof, "dof codes");
    m->ubar = nm_alloc(n3, sizeof *m->ubar, "prescribed displacements");
    m->fnode = nm_alloc(n3, sizeof *m->fnode, "nodal forces");
    m->u0 = nm_alloc(n3, sizeof *m->u0, "initial displacements");
    m->v0 = nm_alloc(n3, sizeof *m->v0, "initial velocities");
}

/* ---------------------------------------------------------------- input_coor.dat */

static int read_coor(const char *path, nm_model *m)
{
    nm_text t;
    int n, i, warned = 0, rc = NM_ERR;
    if (nm_text_open(&t, path)) return NM_ERR;
    if (need_line(&t, "the number of nodes N") || nm_tok_int(&t, 0, "number of nodes N", &n)) goto done;
    if (n < 1) { nm_fail(path, t.lineno, "number of nodes N: expected an integer >= 1, found %d", n); goto done; }
    if (nm_text_check_count(&t, n, 8, NM_MAX_NODES, "number of nodes N")) goto done;
    check_columns(&t, 1, &warned);
    alloc_model(m, n);
    for (i = 0; i < n; i++)
        if (node_line(&t, i, n, 3, "id x y z", "coordinate", &m->X[3 * i], &warned)) goto done;
    if (!nm_text_next_data(&t, 0)) {
        nm_warn(path, t.lineno, "the last line 'nvert nvperface' (Voronoi cell data) is missing: using 0 0");
    } else {
        nm_text_tokens(&t);
        if (t.ntok != 2) {
            nm_fail(path, t.lineno, "expected the last line 'nvert nvperface' after the %d nodes of the first "
                    "line, found %d values (is N = %d right?)", n, t.ntok, n);
            goto done;
        }
        if (nm_tok_int(&t, 0, "nvert (number of Voronoi vertices)", &m->voronoi_nvert) ||
            nm_tok_int(&t, 1, "nvperface (vertices per face)", &m->voronoi_nvface))
            goto done;
        if (m->voronoi_nvert < 0 || m->voronoi_nvface < 0) {
            nm_fail(path, t.lineno, "nvert nvperface: expected counts >= 0, found %d %d", m->voronoi_nvert,
                    m->voronoi_nvface);
            goto done;
        }
        if (expect_eof(&t, "the last line 'nvert nvperface'")) goto done;
    }
    rc = NM_OK;
done:
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    return rc;
}

/* ---------------------------------------------------------------- input_dila.dat */

static int read_dila(const char *path, nm_model *m)
{
    nm_text t;
    int i, d, warned = 0, rc = NM_ERR;
    if (nm_text_open(&t, path)) return NM_ERR;
    for (i = 0; i < m->n; i++) {
        double *s = &m->dila[3 * i];
        if (node_line(&t, i, m->n, 3, "id sx sy sz", "support size", s, &warned)) goto done;
        for (d = 0; d < 3; d++)
            if (!(s[d] > 0.0)) {
                nm_fail(path, t.lineno, "node %d: support size %c: expected a size > 0, found %g", i + 1,
                        "xyz"[d], s[d]);
                goto done;
            }
    }
    if (expect_eof(&t, "the lines of the N nodes of input_coor.dat")) goto done;
    rc = NM_OK;
done:
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    return rc;
}

/* ---------------------------------------------------------------- input_id.dat */

/* Node-wise set index implied by the control file's groups (-1: in no group).  A node
 * in the groups of two sets is an error of the control file. */
static int sets_of_nodes(const nm_control *c, int n, int nset, const int *groups, const int *lines,
                         const int *ids, size_t stride, const char *card, const char *what, int *set)
{
    int k, j, i;
    for (i = 0; i < n; i++) set[i] = -1;
    for (k = 0; k < nset; k++) {
        int gid = *(const int *)((const char *)groups + k * stride);
        int line = *(const int *)((const char *)lines + k * stride);
        int id = *(const int *)((const char *)ids + k * stride);
        const nm_group *g = nm_control_group(c, gid);
        if (!g) return nm_fail(c->path, line, "card %s: group %d is not defined", card, gid);
        for (j = 0; j < g->nnode; j++) {
            int node = g->node[j] - 1;
            int prev = set[node];
            if (prev >= 0 && prev != k) {
                int pid = *(const int *)((const char *)ids + (size_t)prev * stride);
                int pline = *(const int *)((const char *)lines + (size_t)prev * stride);
                return nm_fail(c->path, line, "card %s: node %d is in the group of %s %d (line %d) and in "
                               "group %d of %s %d: a node may belong to one %s only",
                               card, node + 1, what, pid, pline, gid, what, id, what);
            }
            set[node] = k;
        }
    }
    return NM_OK;
}

static int check_groups_in_range(const nm_control *c, int n, const char *coor)
{
    int k, j;
    for (k = 0; k < c->ngroup; k++) {
        const nm_group *g = &c->group[k];
        for (j = 0; j < g->nnode; j++)
            if (g->node[j] > n)
                return nm_fail(c->path, g->line, "card Node Group Definition: group %d: node %d out of range: "
                               "expected node numbers from 1 to N = %d (the nodes of %s)",
                               g->id, g->node[j], n, coor);
    }
    return NM_OK;
}

static int set_index(const nm_control *c, int body, int id)
{
    int k;
    if (body) {
        for (k = 0; k < c->nbody; k++) if (c->body[k].id == id) return k;
    } else {
        for (k = 0; k < c->nmat; k++) if (c->mat[k].id == id) return k;
    }
    return -1;
}

static void id_list(const nm_control *c, int body, char *out, size_t cap)
{
    size_t used = 0;
    int k, n = body ? c->nbody : c->nmat;
    out[0] = '\0';
    for (k = 0; k < n && used + 16 < cap; k++)
        used += (size_t)sprintf(out + used, "%s%d", k ? " " : "", body ? c->body[k].id : c->mat[k].id);
}

static int read_id(const nm_casefiles *f, const nm_control *c, nm_model *m)
{
    nm_text t;
    int *emat, *ebody;
    int i, warned = 0, rc = NM_ERR;
    if (!c->mat || !c->body || c->nmat < 1 || c->nbody < 1)
        return nm_fail(c->path, 0, "the control data define no material set or no body set");
    emat = nm_alloc((size_t)m->n, sizeof *emat, "material of nodes");
    ebody = nm_alloc((size_t)m->n, sizeof *ebody, "body of nodes");
    if (check_groups_in_range(c, m->n, f->coor) ||
        sets_of_nodes(c, m->n, c->nmat, &c->mat[0].group, &c->mat[0].line, &c->mat[0].id, sizeof c->mat[0],
                      "Material Set", "material set", emat) ||
        sets_of_nodes(c, m->n, c->nbody, &c->body[0].group, &c->body[0].line, &c->body[0].id,
                      sizeof c->body[0], "Body Set", "body set", ebody)) {
        nm_free(emat);
        nm_free(ebody);
        return NM_ERR;
    }
    if (nm_text_open(&t, f->id)) { nm_free(emat); nm_free(ebody); return NM_ERR; }
    for (i = 0; i < m->n; i++) {
        char expect[96], ids[256];
        int id, ms, bs, mk, bk;
        snprintf(expect, sizeof expect, "the line of node %d of %d 'id material_set body_set'", i + 1, m->n);
        if (need_line(&t, expect) || nm_tok_int(&t, 0, "node number", &id)) goto done;
        if (id != i + 1) {
            nm_fail(f->id, t.lineno, "node number: expected %d (nodes are numbered 1..%d in sequence), found %d",
                    i + 1, m->n, id);
            goto done;
        }
        if (nm_tok_int(&t, 1, "material set id", &ms) || nm_tok_int(&t, 2, "body set id", &bs)) goto done;
        check_columns(&t, 3, &warned);
        mk = set_index(c, 0, ms);
        bk = set_index(c, 1, bs);
        if (mk < 0) {
            id_list(c, 0, ids, sizeof ids);
            nm_fail(f->id, t.lineno, "node %d: material set id: expected a set of %s (%s), found %d",
                    id, c->path, ids, ms);
            goto done;
        }
        if (bk < 0) {
            id_list(c, 1, ids, sizeof ids);
            nm_fail(f->id, t.lineno, "node %d: body set id: expected a set of %s (%s), found %d",
                    id, c->path, ids, bs);
            goto done;
        }
        if (emat[i] < 0) {
            nm_fail(f->id, t.lineno, "node %d: material set %d here, but no MAT_ID group of %s contains node %d: "
                    "every node needs a material set (regenerate the model files?)", id, ms, c->path, id);
            goto done;
        }
        if (ebody[i] < 0) {
            nm_fail(f->id, t.lineno, "node %d: body set %d here, but no BODY_ID group of %s contains node %d: "
                    "every node needs a body set (regenerate the model files?)", id, bs, c->path, id);
            goto done;
        }
        if (emat[i] != mk) {
            const nm_matset *e = &c->mat[emat[i]];
            nm_fail(f->id, t.lineno, "node %d: material set %d here, but %s:%d assigns node %d to material "
                    "set %d (MAT_ID, group %d); regenerate the model files from the control file",
                    id, ms, c->path, e->line, id, e->id, e->group);
            goto done;
        }
        if (ebody[i] != bk) {
            const nm_bodyset *e = &c->body[ebody[i]];
            nm_fail(f->id, t.lineno, "node %d: body set %d here, but %s:%d assigns node %d to body set %d "
                    "(BODY_ID, group %d); regenerate the model files from the control file",
                    id, bs, c->path, e->line, id, e->id, e->group);
            goto done;
        }
        m->mat[i] = mk;
        m->body[i] = bk;
    }
    if (expect_eof(&t, "the lines of the N nodes of input_coor.dat")) goto done;
    rc = NM_OK;
done:
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;
    nm_free(emat);
    nm_free(ebody);
    return rc;
}

/* ---------------------------------------------------------------- input_initial.dat */

static int same_value(double a, double b)
{
    /* the preprocessor writes about 5-8 significant digits */
    return fabs(a - b) <= 1e-5 * fmax(fabs(a), fabs(b));
}

/* Values implied by the control file's DISPI or VELI sets: set[i] = index or -1. */
static int ic_of_nodes(const nm_control *c, int n, int nset, const nm_icset *s, const char *card,
                       const char *var, int *set)
{
    int k, j, i;
    for (i = 0; i < n; i++) set[i] = -1;
    for (k = 0; k < nset; k++) {
        const nm_group *g = nm_control_group(c, s[k].group);
        if (!g) return nm_fail(c->path, s[k].line, "card %s: group %d is not defined", card, s[k].group);
        for (j = 0; j < g->nnode; j++) {
            int node = g->node[j] - 1, prev = set[node];
            if (prev >= 0 && (!same_value(s[prev].value[0], s[k].value[0]) ||
                              !same_value(s[prev].value[1], s[k].value[1]) ||
                              !same_value(s[prev].value[2], s[k].value[2])))
                return nm_fail(c->path, s[k].line, "card %s: node %d is in %s set %d (line %d) and %s set %d "
                               "with different values", card, node + 1, var, s[prev].id, s[prev].line, var,
                               s[k].id);
            set[node] = k;
        }
    }
    return NM_OK;
}

/* One section of input_initial.dat: count rows "id v1 v2 v3" checked against the sets. */
static int read_ic_rows(nm_text *t, const nm_casefiles *f, const nm_control *c, int n, int count,
                        int nset, const nm_icset *s, const char *card, const char *var, const char *kind,
                        double *out, int *warned)
{
    int *set = nm_alloc((size_t)n, sizeof *set, "initial condition sets of nodes");
    int *seen = nm_alloc((size_t)n, sizeof *seen, "initial condition rows");
    int j, i, d, rc = NM_ERR;
    if (ic_of_nodes(c, n, nset, s, card, var, set)) goto done;
    for (j = 0; j < count; j++) {
        char expect[96], what[64];
        double v[3];
        int id;
        snprintf(expect, sizeof expect, "%s row %d of %d 'id %s'", kind, j + 1, count,
                 var[0] == 'D' ? "ux uy uz" : "vx vy vz");
        if (need_line(t, expect) || node_ref(t, n, "node number", &id)) goto done;
        for (d = 0; d < 3; d++) {
            snprintf(what, sizeof what, "node %d, %s %c", id, kind, "xyz"[d]);
            if (nm_tok_double(t, d + 1, what, &v[d])) goto done;
        }
        check_columns(t, 4, warned);
        i = id - 1;
        if (seen[i]) {
            nm_fail(t->path, t->lineno, "node %d: %s given twice (first at line %d)", id, kind, seen[i]);
            goto done;
        }
        seen[i] = t->lineno;
        if (set[i] < 0) {
            nm_fail(t->path, t->lineno, "node %d: %s given here, but no %s set of %s contains node %d; "
                    "regenerate the model files from the control file", id, kind, var, c->path, id);
            goto done;
        }
        for (d = 0; d < 3; d++)
            if (!same_value(v[d], s[set[i]].value[d])) {
                const nm_icset *e = &s[set[i]];
                nm_fail(t->path, t->lineno, "node %d: %s (%g, %g, %g) here, but %s:%d (%s set %d, group %d) "
                        "gives (%g, %g, %g); regenerate the model files from the control file",
                        id, kind, v[0], v[1], v[2], c->path, e->line, var, e->id, e->group,
                        e->value[0], e->value[1], e->value[2]);
                goto done;
            }
        for (d = 0; d < 3; d++) out[3 * i + d] = v[d];
    }
    for (i = 0; i < n; i++)
        if (set[i] >= 0 && !seen[i]) {
            const nm_icset *e = &s[set[i]];
            nm_fail(c->path, e->line, "card %s: node %d is in %s set %d (group %d), but %s gives no %s for it; "
                    "regenerate the model files from the control file", card, i + 1, var, e->id, e->group,
                    f->initial, kind);
            goto done;
        }
    rc = NM_OK;
done:
    nm_free(set);
    nm_free(seen);
    return rc;
}

static int read_initial(const nm_casefiles *f, const nm_control *c, nm_model *m)
{
    nm_text t;
    int nidis, nvel, warned = 0, rc = NM_ERR;
    if (nm_text_open(&t, f->initial)) return NM_ERR;
    if (need_line(&t, "the line 'nidis nvel'") ||
        nm_tok_int(&t, 0, "nidis (nodes with an initial displacement)", &nidis) ||
        nm_tok_int(&t, 1, "nvel (nodes with an initial velocity)", &nvel))
        goto done;
    if (nidis < 0 || nvel < 0 || nidis > m->n || nvel > m->n) {
        nm_fail(f->initial, t.lineno, "nidis nvel: expected counts from 0 to N = %d, found %d %d", m->n, nidis,
                nvel);
        goto done;
    }
    check_columns(&t, 2, &warned);
    if (read_ic_rows(&t, f, c, m->n, nidis, c->nidis, c->idis, "Initial Displacement", "DISPI",
                     "initial displacement", m->u0, &warned) ||
        read_ic_rows(&t, f, c, m->n, nvel, c->nvel, c->vel, "Initial Velocity", "VELI",
                     "initial velocity", m->v0, &warned) ||
        expect_eof(&t, "the nidis + nvel rows"))
        goto done;
    rc = NM_OK;
done:
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    return rc;
}

/* ---------------------------------------------------------------- input_bound.dat */

static int read_bound(const char *path, nm_model *m)
{
    nm_text t;
    int *listed;
    int p, pline, i, j, d, nneg = 0, warned = 0, rc = NM_ERR;
    int nzero = 0, zero_node = 0, zero_dof = 0, zero_line = 0;
    int nunused = 0, unused_node = 0, unused_line = 0;
    if (nm_text_open(&t, path)) return NM_ERR;
    listed = nm_alloc((size_t)m->n, sizeof *listed, "prescribed rows");
    if (count_line(&t, "P (number of nodes with prescribed non-zero displacements)", &p)) goto done;
    pline = t.lineno;
    check_columns(&t, 1, &warned);
    for (i = 0; i < m->n; i++) {
        char expect[128], what[64];
        int id, code, neg = 0;
        snprintf(expect, sizeof expect, "the line of node %d of %d 'id code_x code_y code_z'", i + 1, m->n);
        if (need_line(&t, expect) || nm_tok_int(&t, 0, "node number", &id)) goto done;
        if (id != i + 1) {
            nm_fail(path, t.lineno, "node number: expected %d (nodes are numbered 1..%d in sequence), found %d",
                    i + 1, m->n, id);
            goto done;
        }
        for (d = 0; d < 3; d++) {
            snprintf(what, sizeof what, "node %d, code %c", id, "xyz"[d]);
            if (nm_tok_int(&t, d + 1, what, &code)) goto done;
            if (code == id) m->dof[3 * i + d] = NM_DOF_FREE;
            else if (code == 0) m->dof[3 * i + d] = NM_DOF_FIXED;
            else if (code == -id) { m->dof[3 * i + d] = NM_DOF_PRESCRIBED; neg = 1; }
            else {
                nm_fail(path, t.lineno, "%s: expected %d (free), 0 (fixed) or %d (prescribed), found %d",
                        what, id, -id, code);
                goto done;
            }
        }
        check_columns(&t, 4, &warned);
        nneg += neg;
    }
    if (nneg != p) {
        nm_fail(path, pline, "P: the first line gives %d nodes with prescribed displacements, but %d nodes have "
                "a negative code", p, nneg);
        goto done;
    }
    for (j = 0; j < p; j++) {
        char expect[128], what[64];
        double v[3];
        int id;
        snprintf(expect, sizeof expect, "prescribed displacement row %d of P = %d 'id dx dy dz'", j + 1, p);
        if (need_line(&t, expect) || node_ref(&t, m->n, "node number", &id)) goto done;
        i = id - 1;
        for (d = 0; d < 3; d++) {
            snprintf(what, sizeof what, "node %d, displacement %c", id, "xyz"[d]);
            if (nm_tok_double(&t, d + 1, what, &v[d])) goto done;
        }
        check_columns(&t, 4, &warned);
        if (listed[i]) {
            nm_fail(path, t.lineno, "node %d: prescribed displacements given twice (first at line %d)", id,
                    listed[i]);
            goto done;
        }
        listed[i] = t.lineno;
        if (m->dof[3 * i] != NM_DOF_PRESCRIBED && m->dof[3 * i + 1] != NM_DOF_PRESCRIBED &&
            m->dof[3 * i + 2] != NM_DOF_PRESCRIBED) {
            nm_fail(path, t.lineno, "node %d: prescribed displacements given, but its code line has no "
                    "negative code (expected one of the nodes coded -id)", id);
            goto done;
        }
        for (d = 0; d < 3; d++) {
            if (m->dof[3 * i + d] == NM_DOF_PRESCRIBED) {
                if (v[d] == 0.0) {   /* manual ch. 2: zero entries are free dofs */
                    m->dof[3 * i + d] = NM_DOF_FREE;
                    if (nzero++ == 0) zero_node = id, zero_dof = d, zero_line = t.lineno;
                } else {
                    m->ubar[3 * i + d] = v[d];
                }
            } else if (v[d] != 0.0) {
                if (nunused++ == 0) unused_node = id, unused_line = t.lineno;
            }
        }
    }
    if (nzero > 0)
        nm_warn(path, zero_line, "%d prescribed dof%s with displacement 0 treated as free, as the manual says "
                "(first: node %d, %c)", nzero, nzero > 1 ? "s" : "", zero_node, "xyz"[zero_dof]);
    if (nunused > 0)
        nm_warn(path, unused_line, "%d non-zero displacement%s given for dofs not coded as prescribed: ignored "
                "(first: node %d)", nunused, nunused > 1 ? "s" : "", unused_node);
    if (expect_eof(&t, "the P prescribed displacement rows")) goto done;
    m->nprescribed = 0;
    for (i = 0; i < m->n; i++)
        if (m->dof[3 * i] == NM_DOF_PRESCRIBED || m->dof[3 * i + 1] == NM_DOF_PRESCRIBED ||
            m->dof[3 * i + 2] == NM_DOF_PRESCRIBED)
            m->nprescribed++;
    rc = NM_OK;
done:
    nm_free(listed);
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    return rc;
}

/* ---------------------------------------------------------------- input_nforce.dat */

static int read_nforce(const char *path, nm_model *m)
{
    nm_text t;
    int *listed;
    int count, j, d, warned = 0, rc = NM_ERR;
    if (nm_text_open(&t, path)) return NM_ERR;
    listed = nm_alloc((size_t)m->n, sizeof *listed, "force rows");
    if (count_line(&t, "number of nodes with a prescribed force", &count)) goto done;
    check_columns(&t, 1, &warned);
    for (j = 0; j < count; j++) {
        char expect[96], what[64];
        int id;
        snprintf(expect, sizeof expect, "force row %d of %d 'id fx fy fz'", j + 1, count);
        if (need_line(&t, expect) || node_ref(&t, m->n, "node number", &id)) goto done;
        if (listed[id - 1]) {
            nm_fail(path, t.lineno, "node %d: force given twice (first at line %d)", id, listed[id - 1]);
            goto done;
        }
        listed[id - 1] = t.lineno;
        for (d = 0; d < 3; d++) {
            snprintf(what, sizeof what, "node %d, force %c", id, "xyz"[d]);
            if (nm_tok_double(&t, d + 1, what, &m->fnode[3 * (id - 1) + d])) goto done;
        }
        check_columns(&t, 4, &warned);
    }
    if (expect_eof(&t, "the force rows")) goto done;
    m->nforced = count;
    rc = NM_OK;
done:
    nm_free(listed);
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    return rc;
}

/* ---------------------------------------------------------------- XVOL.dat */

static int read_xvol(const char *path, nm_model *m)
{
    nm_text t;
    int i, warned = 0, rc = NM_ERR;
    if (nm_text_open(&t, path)) return NM_ERR;
    for (i = 0; i < m->n; i++) {
        char expect[96], what[64];
        snprintf(expect, sizeof expect, "the volume of node %d of %d", i + 1, m->n);
        snprintf(what, sizeof what, "volume of node %d", i + 1);
        if (need_line(&t, expect) || nm_tok_double(&t, 0, what, &m->vol[i])) goto done;
        if (!(m->vol[i] > 0.0)) {
            nm_fail(path, t.lineno, "%s: expected a volume > 0, found %g", what, m->vol[i]);
            goto done;
        }
        check_columns(&t, 1, &warned);
    }
    if (expect_eof(&t, "the volumes of the N nodes of input_coor.dat")) goto done;
    m->has_xvol = 1;
    rc = NM_OK;
done:
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    return rc;
}

/* ---------------------------------------------------------------- the model */

void nm_model_support(nm_model *m, const nm_control *c)
{
    nm_kernel k;
    double fac;
    int i, d;
    if (!m->a) m->a = nm_alloc(3 * (size_t)m->n, sizeof *m->a, "support half-widths");
    if (nm_kernel_from_ispline(c->ispline, &k) != 0) { k.degree = 3; k.spherical = 0; }  /* checked on read */
    fac = nm_support_factor(k.degree);
    for (i = 0; i < m->n; i++) {
        const double *s = &m->dila[3 * i];
        double scale = 1.0;
        if (m->body && m->body[i] >= 0 && m->body[i] < c->nbody) scale = c->body[m->body[i]].scale;
        if (k.spherical) {
            double smax = s[0];
            if (s[1] > smax) smax = s[1];
            if (s[2] > smax) smax = s[2];
            for (d = 0; d < 3; d++) m->a[3 * i + d] = fac * scale * smax;
        } else {
            for (d = 0; d < 3; d++) m->a[3 * i + d] = fac * scale * s[d];
        }
    }
}

/* ---------------------------------------------------------------- distinct nodes */

typedef struct { double x[3]; int body, i; } coor_key;

static int cmp_coor_key(const void *a, const void *b)
{
    const coor_key *p = a, *q = b;
    int k;
    if (p->body != q->body) return p->body < q->body ? -1 : 1;
    for (k = 0; k < 3; k++)
        if (p->x[k] != q->x[k]) return p->x[k] < q->x[k] ? -1 : 1;
    return (p->i > q->i) - (p->i < q->i);
}

/* Two nodes of one body at the same point have no Voronoi cell between them and make
 * the RK functions of that point ambiguous, whatever gives the cells (the builder,
 * boun.dat and data.id, or XVOL.dat): refused here for every path.  Nodes of two
 * bodies may touch (contact). */
static int check_distinct_nodes(const char *path, const nm_control *c, const nm_model *m)
{
    coor_key *k;
    int i, rc = NM_OK;
    if (m->n < 2) return NM_OK;
    k = nm_alloc((size_t)m->n, sizeof *k, "coordinate sort");
    for (i = 0; i < m->n; i++) {
        memcpy(k[i].x, m->X + 3 * i, sizeof k[i].x);
        k[i].body = m->body[i];
        k[i].i = i;
    }
    qsort(k, (size_t)m->n, sizeof *k, cmp_coor_key);
    for (i = 1; i < m->n; i++)
        if (k[i].body == k[i - 1].body && k[i].x[0] == k[i - 1].x[0] && k[i].x[1] == k[i - 1].x[1] &&
            k[i].x[2] == k[i - 1].x[2]) {
            rc = nm_fail(path, 0, "nodes %d and %d of body %d have the same coordinates (%g, %g, %g): "
                         "expected distinct nodes within a body (unmerged mesh nodes?)", k[i - 1].i + 1,
                         k[i].i + 1, c->body[k[i].body].id, k[i].x[0], k[i].x[1], k[i].x[2]);
            break;
        }
    nm_free(k);
    return rc;
}

int nm_model_read(const nm_casefiles *f, const nm_control *c, nm_model *m)
{
    int i;
    memset(m, 0, sizeof *m);
    if (read_coor(f->coor, m)) goto fail;
    if (c->idila == 1) {
        if (!f->dila[0]) {
            nm_fail(f->dir, 0, "missing input_dila.dat in the case directory %s: it is required when IDILA = 1 "
                    "(%s)", f->dir, c->path);
            goto fail;
        }
        if (read_dila(f->dila, m)) goto fail;
    } else {
        for (i = 0; i < m->n; i++) memcpy(&m->dila[3 * i], c->dcjp, sizeof c->dcjp);
    }
    /* read_id checks the group node numbers against N first; read_initial relies on it */
    if (read_id(f, c, m) || check_distinct_nodes(f->coor, c, m) || read_initial(f, c, m) ||
        read_bound(f->bound, m) || read_nforce(f->nforce, m))
        goto fail;
    if (f->xvol[0]) {
        if (read_xvol(f->xvol, m)) goto fail;
    } else if (c->lsemi == 1) {
        nm_fail(f->dir, 0, "missing XVOL.dat in the case directory %s: the nodal volumes are required when "
                "LSEMI = 1 (%s)", f->dir, c->path);
        goto fail;
    }
    nm_model_support(m, c);
    return NM_OK;
fail:
    nm_model_free(m);
    return NM_ERR;
}

void nm_model_free(nm_model *m)
{
    nm_free(m->X);
    nm_free(m->dila);
    nm_free(m->a);
    nm_free(m->mat);
    nm_free(m->body);
    nm_free(m->vol);
    nm_free(m->mass);
    nm_free(m->dof);
    nm_free(m->ubar);
    nm_free(m->fnode);
    nm_free(m->u0);
    nm_free(m->v0);
    memset(m, 0, sizeof *m);
}
