/* model_write.c - NMAP's model files from the preprocessor's model (see model_write.h):
 * formats of the manual's chapter 2 and Figs 21-26; the control file's node groups give
 * material, body and initial conditions.  Calls: error, mem, cells/voronoi (SCNI). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cells.h"
#include "error.h"
#include "platform.h"
#include "mem.h"
#include "model.h"
#include "model_write.h"
#include "voronoi.h"

char *nm_fmt_e(char *buf, size_t cap, double v)
{
    char tmp[48], digits[24];
    int p, e, nd = 0;
    const char *s;
    if (!(v == v) || v > 1.7976931348623157e308 || v < -1.7976931348623157e308) return NULL;
    if (v == 0.0) {
        snprintf(buf, cap, "0.00000000000000000E+00");
        return buf;
    }
    for (p = 15; p <= 17; p++) {
        snprintf(tmp, sizeof tmp, "%.*e", p - 1, v);
        if (strtod(tmp, NULL) == v) break;
    }
    /* tmp = [-]d.ddd...e[+-]XX */
    s = tmp;
    if (*s == '-') s++;
    while (*s && *s != 'e') {
        if (*s >= '0' && *s <= '9' && nd < 17) digits[nd++] = *s;
        s++;
    }
    while (nd < 17) digits[nd++] = '0';
    digits[nd] = '\0';
    e = atoi(s + 1) + 1;   /* d.ddd x 10^k = 0.dddd x 10^(k+1) */
    snprintf(buf, cap, "%s0.%sE%c%02d", v < 0 ? "-" : "", digits, e < 0 ? '-' : '+', e < 0 ? -e : e);
    return buf;
}

/* ---------------------------------------------------------------- assignment */

static const nm_group *find_group(const nm_control *c, int id)
{
    int g;
    for (g = 0; g < c->ngroup; g++)
        if (c->group[g].id == id) return &c->group[g];
    return NULL;
}

/* The nodes of group gid for the set described by what/set_id/line, checked in range. */
static int group_nodes(const nm_control *c, int n, int gid, const char *what, int set_id,
                       int line, const nm_group **out)
{
    const nm_group *g = find_group(c, gid);
    int k;
    if (!g)
        return nm_fail(c->path, line, "%s %d names node group %d, which is not defined "
                       "(Node Group Definition)", what, set_id, gid);
    for (k = 0; k < g->nnode; k++)
        if (g->node[k] < 1 || g->node[k] > n)
            return nm_fail(c->path, g->line, "node group %d (used by %s %d) names node %d, but "
                           "the model has nodes 1..%d", gid, what, set_id, g->node[k], n);
    *out = g;
    return NM_OK;
}

void nm_assign_free(nm_assign *a)
{
    nm_free(a->mat); nm_free(a->body); nm_free(a->bodyidx);
    nm_free(a->has_idis); nm_free(a->idis); nm_free(a->has_vel); nm_free(a->vel);
    memset(a, 0, sizeof *a);
}

/* Initial displacement (vel = 0) or velocity sets. */
static int assign_ic(int n, const nm_control *c, int nset, const nm_icset *set, const char *what,
                     int *has, double *val, int *count)
{
    int s, k, d;
    int *from = nm_alloc((size_t)n, sizeof *from, "initial condition sets");
    int rc = NM_OK;
    for (s = 0; s < nset && rc == NM_OK; s++) {
        const nm_group *g;
        rc = group_nodes(c, n, set[s].group, what, set[s].id, set[s].line, &g);
        for (k = 0; rc == NM_OK && k < g->nnode; k++) {
            int i = g->node[k] - 1;
            if (has[i] && (set[from[i]].value[0] != set[s].value[0]
                           || set[from[i]].value[1] != set[s].value[1]
                           || set[from[i]].value[2] != set[s].value[2])) {
                rc = nm_fail(c->path, set[s].line, "node %d is in %s %d and %s %d with "
                             "different values", i + 1, what, set[from[i]].id, what, set[s].id);
                break;
            }
            if (!has[i]) (*count)++;
            has[i] = 1;
            from[i] = s;
            for (d = 0; d < 3; d++) val[3 * i + d] = set[s].value[d];
        }
    }
    nm_free(from);
    return rc;
}

int nm_assign_from_control(int n, const nm_control *c, nm_assign *a)
{
    int s, k, i;
    memset(a, 0, sizeof *a);
    a->n = n;
    a->mat = nm_alloc((size_t)n, sizeof *a->mat, "node material ids");
    a->body = nm_alloc((size_t)n, sizeof *a->body, "node body ids");
    a->bodyidx = nm_alloc((size_t)n, sizeof *a->bodyidx, "node body indices");
    a->has_idis = nm_alloc((size_t)n, sizeof *a->has_idis, "initial displacement flags");
    a->idis = nm_alloc((size_t)n * 3, sizeof *a->idis, "initial displacements");
    a->has_vel = nm_alloc((size_t)n, sizeof *a->has_vel, "initial velocity flags");
    a->vel = nm_alloc((size_t)n * 3, sizeof *a->vel, "initial velocities");
    for (i = 0; i < n; i++) a->bodyidx[i] = -1;
    /* material sets: mat[] temporarily holds index+1 */
    for (s = 0; s < c->nmat; s++) {
        const nm_group *g;
        if (group_nodes(c, n, c->mat[s].group, "material set", c->mat[s].id, c->mat[s].line, &g))
            return NM_ERR;
        for (k = 0; k < g->nnode; k++) {
            int j = g->node[k] - 1;
            if (a->mat[j] && a->mat[j] != s + 1)
                return nm_fail(c->path, c->mat[s].line, "node %d is in material sets %d and %d: "
                               "each node needs exactly one", j + 1, c->mat[a->mat[j] - 1].id,
                               c->mat[s].id);
            a->mat[j] = s + 1;
        }
    }
    for (s = 0; s < c->nbody; s++) {
        const nm_group *g;
        if (group_nodes(c, n, c->body[s].group, "body set", c->body[s].id, c->body[s].line, &g))
            return NM_ERR;
        for (k = 0; k < g->nnode; k++) {
            int j = g->node[k] - 1;
            if (a->bodyidx[j] >= 0 && a->bodyidx[j] != s)
                return nm_fail(c->path, c->body[s].line, "node %d is in body sets %d and %d: "
                               "each node needs exactly one", j + 1, c->body[a->bodyidx[j]].id,
                               c->body[s].id);
            a->bodyidx[j] = s;
        }
    }
    for (i = 0; i < n; i++) {
        if (!a->mat[i])
            return nm_fail(c->path, 0, "node %d of the model is in no material set (MAT_ID "
                           "groups cover fewer nodes than the model's %d)", i + 1, n);
        if (a->bodyidx[i] < 0)
            return nm_fail(c->path, 0, "node %d of the model is in no body set (BODY_ID "
                           "groups cover fewer nodes than the model's %d)", i + 1, n);
        a->mat[i] = c->mat[a->mat[i] - 1].id;
        a->body[i] = c->body[a->bodyidx[i]].id;
    }
    if (assign_ic(n, c, c->nidis, c->idis, "initial displacement set", a->has_idis, a->idis,
                  &a->nidis))
        return NM_ERR;
    if (assign_ic(n, c, c->nvel, c->vel, "initial velocity set", a->has_vel, a->vel, &a->nvel))
        return NM_ERR;
    return NM_OK;
}

/* ---------------------------------------------------------------- writers */

/* Each model file is written as PATH.tmp, every write and the close checked, and
 * renamed when complete (platform.h nm_out_*): a file is whole or absent, and never
 * written through a symbolic link. */
typedef struct {
    FILE *f;
    const char *path;
    int bad;       /* a non-finite number was met */
    nm_outfile of;
} out_file;

static int out_open(out_file *o, const char *path)
{
    o->path = path;
    o->bad = 0;
    o->f = NULL;
    if (nm_out_open(&o->of, path) != NM_OK) return NM_ERR;
    o->f = o->of.fp;
    return NM_OK;
}

static void put_e(out_file *o, double v)
{
    char buf[40];
    if (!nm_fmt_e(buf, sizeof buf, v)) {
        o->bad = 1;
        snprintf(buf, sizeof buf, "NaN");
    }
    fputc(' ', o->f);
    fputs(buf, o->f);
}

static void put_row3(out_file *o, int node, const double *v)
{
    fprintf(o->f, "%d", node);
    put_e(o, v[0]);
    put_e(o, v[1]);
    put_e(o, v[2]);
    fputc('\n', o->f);
}

static int out_close(out_file *o)
{
    o->f = NULL;
    if (o->bad) {
        nm_out_abort(&o->of);
        return nm_fail(o->path, 0, "a value to write is not a finite number; the file was not written");
    }
    return nm_out_commit(&o->of);
}

int nm_write_coor(const char *path, const nm_mesh *m, int nvert, int nvface)
{
    out_file o;
    int i;
    if (out_open(&o, path)) return NM_ERR;
    fprintf(o.f, "%d\n", m->n);
    for (i = 0; i < m->n; i++) put_row3(&o, i + 1, m->X + 3 * i);
    fprintf(o.f, "%d %d\n", nvert, nvface);
    return out_close(&o);
}

int nm_write_dila(const char *path, const nm_mesh *m)
{
    out_file o;
    int i;
    if (out_open(&o, path)) return NM_ERR;
    for (i = 0; i < m->n; i++) put_row3(&o, i + 1, m->dila + 3 * i);
    return out_close(&o);
}

int nm_write_id(const char *path, const nm_assign *a)
{
    out_file o;
    int i;
    if (out_open(&o, path)) return NM_ERR;
    for (i = 0; i < a->n; i++) fprintf(o.f, "%d %d %d\n", i + 1, a->mat[i], a->body[i]);
    return out_close(&o);
}

/* "NIDIS NVEL", the displacement rows, a blank line, the velocity rows (Figs 23, 35). */
int nm_write_initial(const char *path, const nm_assign *a)
{
    out_file o;
    int i;
    if (out_open(&o, path)) return NM_ERR;
    fprintf(o.f, "%d %d\n", a->nidis, a->nvel);
    for (i = 0; i < a->n; i++)
        if (a->has_idis[i]) put_row3(&o, i + 1, a->idis + 3 * i);
    fputc('\n', o.f);
    for (i = 0; i < a->n; i++)
        if (a->has_vel[i]) put_row3(&o, i + 1, a->vel + 3 * i);
    return out_close(&o);
}

static int node_prescribed(const nm_mesh *m, int i)
{
    return m->dof[3 * i] == NM_DOF_PRESCRIBED || m->dof[3 * i + 1] == NM_DOF_PRESCRIBED
        || m->dof[3 * i + 2] == NM_DOF_PRESCRIBED;
}

/* Count line, "node c c c" with c = node (free), 0 (fixed), -node (prescribed), then
 * "node ux uy uz" for the nodes with a prescribed non-zero displacement (Fig 25). */
int nm_write_bound(const char *path, const nm_mesh *m)
{
    out_file o;
    int i, d, np = 0;
    for (i = 0; i < m->n; i++) np += node_prescribed(m, i);
    if (out_open(&o, path)) return NM_ERR;
    fprintf(o.f, "%d\n", np);
    for (i = 0; i < m->n; i++) {
        fprintf(o.f, "%d", i + 1);
        for (d = 0; d < 3; d++) {
            int code = m->dof[3 * i + d];
            fprintf(o.f, " %d", code == NM_DOF_FIXED ? 0 : code == NM_DOF_PRESCRIBED ? -(i + 1) : i + 1);
        }
        fputc('\n', o.f);
    }
    for (i = 0; i < m->n; i++)
        if (node_prescribed(m, i)) {
            double u[3];
            for (d = 0; d < 3; d++)
                u[d] = m->dof[3 * i + d] == NM_DOF_PRESCRIBED ? m->ubar[3 * i + d] : 0.0;
            put_row3(&o, i + 1, u);
        }
    return out_close(&o);
}

int nm_write_nforce(const char *path, const nm_mesh *m)
{
    out_file o;
    int i, nf = 0;
    for (i = 0; i < m->n; i++) nf += m->has_force[i] != 0;
    if (out_open(&o, path)) return NM_ERR;
    fprintf(o.f, "%d\n", nf);
    for (i = 0; i < m->n; i++)
        if (m->has_force[i]) put_row3(&o, i + 1, m->fnode + 3 * i);
    return out_close(&o);
}

int nm_write_xvol(const char *path, const nm_mesh *m)
{
    out_file o;
    char buf[40];
    int i;
    if (out_open(&o, path)) return NM_ERR;
    for (i = 0; i < m->n; i++) {
        if (!nm_fmt_e(buf, sizeof buf, m->vol[i])) o.bad = 1;
        else fprintf(o.f, "%s\n", buf);
    }
    return out_close(&o);
}

int nm_write_fem(const char *path, const nm_mesh *m)
{
    out_file o;
    int e, j;
    if (out_open(&o, path)) return NM_ERR;
    fprintf(o.f, "%d %d\n", m->nelem, m->nelem ? m->nper : 0);
    for (e = 0; e < m->nelem; e++) {
        fprintf(o.f, "%d", e + 1);
        for (j = 0; j < m->nper; j++) fprintf(o.f, " %d", m->conn[(size_t)e * m->nper + j] + 1);
        fputc('\n', o.f);
    }
    return out_close(&o);
}

static const char *join(char *buf, size_t cap, const char *dir, const char *name)
{
    snprintf(buf, cap, "%s/%s", dir, name);
    return buf;
}

int nm_write_case(const nm_mesh *m, const nm_control *c, const char *dir, nm_case_summary *s)
{
    nm_assign a;
    char p[1200], q[1200];
    int i, d, rc = NM_ERR;

    memset(s, 0, sizeof *s);
    s->nnode = m->n;
    s->nelem = m->nelem;
    s->volume = nm_mesh_total_volume(m);
    for (i = 0; i < m->n; i++) {
        int pres = 0;
        for (d = 0; d < 3; d++) {
            s->nfixed += m->dof[3 * i + d] == NM_DOF_FIXED;
            pres |= m->dof[3 * i + d] == NM_DOF_PRESCRIBED;
        }
        s->nprescribed += pres;
        s->nforced += m->has_force[i] != 0;
    }
    if (nm_assign_from_control(m->n, c, &a)) goto done;
    s->nidis = a.nidis;
    s->nvel = a.nvel;

    if (c->lsemi == 0) {
        nm_cells cells;
        memset(&cells, 0, sizeof cells);
        if (nm_voronoi_build(m->n, m->X, a.bodyidx, &cells) != NM_OK) {
            nm_fail(m->source, 0, "building the Voronoi cells for SCNI (LSEMI = 0) failed");
            nm_cells_free(&cells);
            goto done;
        }
        s->cell_volume = nm_cells_total_volume(&cells);
        if (nm_cells_write(&cells, join(p, sizeof p, dir, "boun.dat"),
                           join(q, sizeof q, dir, "data.id"), &s->nvert, &s->nvface) != NM_OK) {
            nm_cells_free(&cells);
            goto done;
        }
        nm_cells_free(&cells);
        s->scni = 1;
        remove(join(p, sizeof p, dir, "XVOL.dat"));
    } else {
        if (nm_write_xvol(join(p, sizeof p, dir, "XVOL.dat"), m)) goto done;
        s->xvol = 1;
        remove(join(p, sizeof p, dir, "boun.dat"));
        remove(join(p, sizeof p, dir, "data.id"));
    }
    if (nm_write_coor(join(p, sizeof p, dir, "input_coor.dat"), m, s->nvert, s->nvface)) goto done;
    if (nm_write_dila(join(p, sizeof p, dir, "input_dila.dat"), m)) goto done;
    if (nm_write_id(join(p, sizeof p, dir, "input_id.dat"), &a)) goto done;
    if (nm_write_initial(join(p, sizeof p, dir, "input_initial.dat"), &a)) goto done;
    if (nm_write_bound(join(p, sizeof p, dir, "input_bound.dat"), m)) goto done;
    if (nm_write_nforce(join(p, sizeof p, dir, "input_nforce.dat"), m)) goto done;
    if (nm_write_fem(join(p, sizeof p, dir, "input_fem.dat"), m)) goto done;
    rc = NM_OK;
done:
    nm_assign_free(&a);
    return rc;
}
