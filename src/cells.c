/* cells.c - the Voronoi cell files boun.dat and data.id (manual ch. 2, Figs 27, 29),
 * and checks on cells (see cells.h).
 *
 * boun.dat: one vertex per line, "x y z" in E format (full double precision here; the
 * manual prints 0.20000E-01).  data.id: for each cell a line "node volume nfaces",
 * then one line per face "node nx ny nz area v1 ... vK" with 1-based vertex numbers
 * into boun.dat and K the same on every line (the largest face's vertex count; shorter
 * faces repeat their last vertex), then trailing lines "total number of faces = N"
 * (the manual writes "edges") and "total vol. = V".  The reader accepts any trailing
 * line starting with "total", drops repeated vertices, and names file:line in every
 * error.
 *
 * Calls: textio.c, mem.c, error.c, libc, libm.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cells.h"
#include "textio.h"
#include "error.h"
#include "mem.h"
#include "platform.h"

/* Unit-normal tolerance for faces read from data.id (the manual prints 6 digits). */
#define NORMAL_TOL 1e-4

int nm_cells_write(const nm_cells *c, const char *boun_path, const char *dataid_path,
                   int *nvert_out, int *nv_per_face)
{
    nm_outfile of;
    FILE *fp;
    int v, L, f, i, K = 0;
    for (f = 0; f < c->nface; f++) {
        int m = c->fv_off[f + 1] - c->fv_off[f];
        if (m > K) K = m;
    }
    /* written as NAME.tmp, checked and renamed (platform.h nm_out_*) */
    if (nm_out_open(&of, boun_path) != NM_OK) return NM_ERR;
    fp = of.fp;
    for (v = 0; v < c->nvert; v++)
        fprintf(fp, "%24.16E %24.16E %24.16E\n", c->vx[3 * v], c->vx[3 * v + 1], c->vx[3 * v + 2]);
    if (nm_out_commit(&of) != NM_OK) return NM_ERR;

    if (nm_out_open(&of, dataid_path) != NM_OK) return NM_ERR;
    fp = of.fp;
    for (L = 0; L < c->ncell; L++) {
        fprintf(fp, "%d %.16E %d\n", L + 1, c->vol[L], c->face_off[L + 1] - c->face_off[L]);
        for (f = c->face_off[L]; f < c->face_off[L + 1]; f++) {
            int s = c->fv_off[f], m = c->fv_off[f + 1] - s;
            fprintf(fp, "%d %23.16E %23.16E %23.16E %.16E", L + 1, c->normal[3 * f],
                    c->normal[3 * f + 1], c->normal[3 * f + 2], c->area[f]);
            for (i = 0; i < K; i++) fprintf(fp, " %d", c->fv[s + (i < m ? i : m - 1)] + 1);
            fputc('\n', fp);
        }
    }
    fprintf(fp, "total number of faces = %d\n", c->nface);
    fprintf(fp, "total vol. = %.16E\n", nm_cells_total_volume(c));
    if (nm_out_commit(&of) != NM_OK) return NM_ERR;
    if (nvert_out) *nvert_out = c->nvert;
    if (nv_per_face) *nv_per_face = K;
    return NM_OK;
}

void nm_cells_free(nm_cells *c)
{
    if (!c) return;
    nm_free(c->vol); nm_free(c->face_off); nm_free(c->normal); nm_free(c->area);
    nm_free(c->nbr); nm_free(c->fv_off); nm_free(c->fv); nm_free(c->vx);
    memset(c, 0, sizeof *c);
}

/* Compensated (Neumaier) sum: a plain sum of 1e5 equal cell volumes drifts by ~1e-12. */
double nm_cells_total_volume(const nm_cells *c)
{
    double s = 0.0, comp = 0.0;
    int L;
    for (L = 0; L < c->ncell; L++) {
        double v = c->vol[L], t = s + v;
        comp += fabs(s) >= fabs(v) ? (s - t) + v : (v - t) + s;
        s = t;
    }
    return s + comp;
}

double nm_cells_max_closure_error(const nm_cells *c, int *worst_cell)
{
    double worst = 0.0;
    int L, f, d;
    if (worst_cell) *worst_cell = -1;
    for (L = 0; L < c->ncell; L++) {
        double s[3] = { 0.0, 0.0, 0.0 }, a = 0.0, e;
        for (f = c->face_off[L]; f < c->face_off[L + 1]; f++) {
            for (d = 0; d < 3; d++) s[d] += c->normal[3 * f + d] * c->area[f];
            a += c->area[f];
        }
        e = a > 0.0 ? sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / a : 1.0;
        if (L == 0 || e > worst) {
            worst = e;
            if (worst_cell) *worst_cell = L;
        }
    }
    return worst;
}

/* ------------------------------------------------------------------ reading ---- */

/* Tokens of the current line without a count limit (face lines can be long). */
typedef struct {
    char *buf;
    size_t cap;
    char **tok;
    int ntok, tcap;
} toks;

static int split_line(toks *k, const char *line)
{
    size_t len = strlen(line);
    char *p;
    if (len + 1 > k->cap) {
        nm_free(k->buf);
        k->cap = len + 1;
        k->buf = nm_alloc(k->cap, 1, "data.id token buffer");
    }
    memcpy(k->buf, line, len + 1);
    k->ntok = 0;
    p = k->buf;
    while (*p) {
        while (*p && (isspace((unsigned char)*p) || *p == ',')) *p++ = '\0';
        if (!*p) break;
        if (k->ntok == k->tcap) {
            k->tcap = k->tcap ? 2 * k->tcap : 32;
            k->tok = nm_realloc(k->tok, (size_t)k->tcap, sizeof *k->tok, "data.id tokens");
        }
        k->tok[k->ntok++] = p;
        while (*p && !isspace((unsigned char)*p) && *p != ',') p++;
    }
    return k->ntok;
}

static void toks_free(toks *k)
{
    nm_free(k->buf);
    nm_free(k->tok);
    memset(k, 0, sizeof *k);
}

static int get_int(const nm_text *t, const toks *k, int i, const char *what, int *v)
{
    if (i >= k->ntok)
        return nm_fail(t->path, t->lineno, "%s: expected an integer, found the end of the line", what);
    if (!nm_parse_int(k->tok[i], v))
        return nm_fail(t->path, t->lineno, "%s: expected an integer, found '%s'", what, k->tok[i]);
    return NM_OK;
}

static int get_double(const nm_text *t, const toks *k, int i, const char *what, double *v)
{
    if (i >= k->ntok)
        return nm_fail(t->path, t->lineno, "%s: expected a number, found the end of the line", what);
    if (!nm_parse_double(k->tok[i], v))
        return nm_fail(t->path, t->lineno, "%s: expected a number, found '%s'%s", what, k->tok[i],
                       nm_number_why(k->tok[i]));
    return NM_OK;
}

/* Next non-blank line (1) or end of file (0). */
static int next_line(nm_text *t)
{
    while (nm_text_getline(t))
        if (!nm_is_blank(t->line)) return 1;
    return 0;
}

static int starts_with_total(const char *s)
{
    static const char w[] = "total";
    int i;
    while (*s && isspace((unsigned char)*s)) s++;
    for (i = 0; w[i]; i++)
        if (tolower((unsigned char)s[i]) != w[i]) return 0;
    return 1;
}

static int read_boun(const char *path, int nvert, nm_cells *c)
{
    nm_text t;
    toks k;
    int cap = nvert > 0 ? nvert : 1024, d;
    memset(&k, 0, sizeof k);
    if (nm_text_open(&t, path) != NM_OK) return NM_ERR;
    /* the count comes from input_coor.dat: never reserve more than the file can hold
     * (a vertex line "0 0 0" is at least 6 bytes) */
    if (t.size >= 0 && cap > t.size / 6 + 1) cap = (int)(t.size / 6 + 1);
    c->vx = nm_alloc(3 * (size_t)cap, sizeof *c->vx, "Voronoi vertices");
    c->nvert = 0;
    while (next_line(&t)) {
        if (split_line(&k, t.line) != 3) {
            nm_fail(path, t.lineno, "vertex %d: expected 3 coordinates x y z, found %d values",
                    c->nvert + 1, k.ntok);
            goto fail;
        }
        if (c->nvert == cap) {
            cap *= 2;
            c->vx = nm_realloc(c->vx, 3 * (size_t)cap, sizeof *c->vx, "Voronoi vertices");
        }
        for (d = 0; d < 3; d++) {
            static const char *what[] = { "vertex x", "vertex y", "vertex z" };
            if (get_double(&t, &k, d, what[d], &c->vx[3 * c->nvert + d]) != NM_OK) goto fail;
        }
        c->nvert++;
    }
    /* The manual's own pair disagrees (Fig. 21 says 18009 vertices, Fig. 27's boun.dat ends
     * at line 4509), so a count that differs is a warning; every vertex number in data.id
     * is still checked against the vertices actually read. */
    if (nvert > 0 && c->nvert != nvert)
        nm_warn(path, t.lineno, "input_coor.dat's last line gives %d Voronoi vertices, the file holds %d; "
                "using the file's", nvert, c->nvert);
    if (c->nvert < 4) {
        nm_fail(path, t.lineno, "expected at least 4 vertices, found %d", c->nvert);
        goto fail;
    }
    toks_free(&k);
    return nm_text_close(&t);   /* NM_ERR after a NUL byte */
fail:
    toks_free(&k);
    nm_text_close(&t);
    return NM_ERR;
}

/* Trailing "total ..." lines: check the face count and, loosely, the total volume. */
static int read_totals(nm_text *t, toks *k, const nm_cells *c)
{
    while (next_line(t)) {
        const char *eq;
        if (!starts_with_total(t->line))
            return nm_fail(t->path, t->lineno, "expected a line 'total ...' or the end of the file after %d cells, found '%s'",
                           c->ncell, t->line);
        eq = strchr(t->line, '=');
        if (!eq) continue;
        split_line(k, eq + 1);
        if (k->ntok < 1) continue;
        if (strstr(t->line, "face") || strstr(t->line, "edge")) {
            int nf;
            if (get_int(t, k, 0, "total number of faces", &nf) != NM_OK) return NM_ERR;
            if (nf != c->nface)
                return nm_fail(t->path, t->lineno, "total number of faces: the file lists %d faces, the line says %d",
                               c->nface, nf);
        } else if (strstr(t->line, "vol")) {
            double v, s = nm_cells_total_volume(c);
            if (get_double(t, k, 0, "total volume", &v) != NM_OK) return NM_ERR;
            if (fabs(v - s) > 1e-4 * fabs(s))
                nm_warn(t->path, t->lineno, "total vol. = %g, but the cell volumes sum to %.10g", v, s);
        }
    }
    return NM_OK;
}

int nm_cells_read(const char *boun_path, const char *dataid_path, int ncell,
                  int nvert, int nv_per_face, nm_cells *c)
{
    nm_text t;
    toks k;
    int L, f, fcap, fvcap, d, i, nf;
    memset(c, 0, sizeof *c);
    memset(&k, 0, sizeof k);
    if (ncell < 1) return nm_fail(dataid_path, 0, "expected at least one cell, found ncell = %d", ncell);
    if (read_boun(boun_path, nvert, c) != NM_OK) { nm_cells_free(c); return NM_ERR; }
    if (nm_text_open(&t, dataid_path) != NM_OK) { nm_cells_free(c); return NM_ERR; }
    c->ncell = ncell;
    c->vol = nm_alloc((size_t)ncell, sizeof *c->vol, "cell volumes");
    c->face_off = nm_alloc((size_t)ncell + 1, sizeof *c->face_off, "cell faces");
    fcap = 8 * ncell;
    fvcap = 4 * fcap;
    c->normal = nm_alloc(3 * (size_t)fcap, sizeof *c->normal, "cell faces");
    c->area = nm_alloc((size_t)fcap, sizeof *c->area, "cell faces");
    c->nbr = nm_alloc((size_t)fcap, sizeof *c->nbr, "cell faces");
    c->fv_off = nm_alloc((size_t)fcap + 1, sizeof *c->fv_off, "cell faces");
    c->fv = nm_alloc((size_t)fvcap, sizeof *c->fv, "cell face vertices");
    for (L = 0; L < ncell; L++) {
        int node;
        if (!next_line(&t)) {
            nm_fail(dataid_path, t.lineno, "cell %d of %d: expected a line 'node volume nfaces', found the end of the file",
                    L + 1, ncell);
            goto fail;
        }
        if (starts_with_total(t.line)) {
            nm_fail(dataid_path, t.lineno, "cell %d of %d: expected a line 'node volume nfaces', found '%s' (the file holds %d cells)",
                    L + 1, ncell, t.line, L);
            goto fail;
        }
        split_line(&k, t.line);
        if (k.ntok != 3) {
            nm_fail(dataid_path, t.lineno, "cell %d: expected a line 'node volume nfaces' (3 values), found %d values",
                    L + 1, k.ntok);
            goto fail;
        }
        if (get_int(&t, &k, 0, "cell node number", &node) != NM_OK) goto fail;
        if (node != L + 1) {
            nm_fail(dataid_path, t.lineno, "expected cell %d, found cell %d (cells must be in node order)", L + 1, node);
            goto fail;
        }
        if (get_double(&t, &k, 1, "cell volume", &c->vol[L]) != NM_OK) goto fail;
        if (!(c->vol[L] > 0.0)) {
            nm_fail(dataid_path, t.lineno, "cell %d: expected a positive volume, found %g", L + 1, c->vol[L]);
            goto fail;
        }
        if (get_int(&t, &k, 2, "number of faces", &nf) != NM_OK) goto fail;
        if (nf < 4) {
            nm_fail(dataid_path, t.lineno, "cell %d: expected at least 4 faces, found %d", L + 1, nf);
            goto fail;
        }
        for (f = 0; f < nf; f++) {
            int fnode, K, s, m;
            double len;
            if (!next_line(&t)) {
                nm_fail(dataid_path, t.lineno, "cell %d: expected face %d of %d, found the end of the file",
                        L + 1, f + 1, nf);
                goto fail;
            }
            split_line(&k, t.line);
            if (k.ntok == 3 || starts_with_total(t.line)) {
                nm_fail(dataid_path, t.lineno, "cell %d: expected face %d of %d ('node nx ny nz area vertices'), found '%s'",
                        L + 1, f + 1, nf, t.line);
                goto fail;
            }
            K = k.ntok - 5;
            if (K < 3 || (nv_per_face > 0 && K != nv_per_face)) {
                if (nv_per_face > 0)
                    nm_fail(dataid_path, t.lineno, "cell %d face %d: expected node, normal, area and %d vertex numbers (%d values), found %d values",
                            L + 1, f + 1, nv_per_face, nv_per_face + 5, k.ntok);
                else
                    nm_fail(dataid_path, t.lineno, "cell %d face %d: expected node, normal, area and at least 3 vertex numbers, found %d values",
                            L + 1, f + 1, k.ntok);
                goto fail;
            }
            if (get_int(&t, &k, 0, "face node number", &fnode) != NM_OK) goto fail;
            if (fnode != L + 1) {
                nm_fail(dataid_path, t.lineno, "cell %d face %d: expected node %d, found %d", L + 1, f + 1, L + 1, fnode);
                goto fail;
            }
            if (c->nface == fcap) {
                fcap *= 2;
                c->normal = nm_realloc(c->normal, 3 * (size_t)fcap, sizeof *c->normal, "cell faces");
                c->area = nm_realloc(c->area, (size_t)fcap, sizeof *c->area, "cell faces");
                c->nbr = nm_realloc(c->nbr, (size_t)fcap, sizeof *c->nbr, "cell faces");
                c->fv_off = nm_realloc(c->fv_off, (size_t)fcap + 1, sizeof *c->fv_off, "cell faces");
            }
            for (d = 0; d < 3; d++) {
                static const char *what[] = { "face normal x", "face normal y", "face normal z" };
                if (get_double(&t, &k, 1 + d, what[d], &c->normal[3 * c->nface + d]) != NM_OK) goto fail;
            }
            len = sqrt(c->normal[3 * c->nface] * c->normal[3 * c->nface]
                       + c->normal[3 * c->nface + 1] * c->normal[3 * c->nface + 1]
                       + c->normal[3 * c->nface + 2] * c->normal[3 * c->nface + 2]);
            if (!(fabs(len - 1.0) <= NORMAL_TOL)) {
                nm_fail(dataid_path, t.lineno, "cell %d face %d: expected a unit normal, found length %.6g",
                        L + 1, f + 1, len);
                goto fail;
            }
            for (d = 0; d < 3; d++) c->normal[3 * c->nface + d] /= len;
            if (get_double(&t, &k, 4, "face area", &c->area[c->nface]) != NM_OK) goto fail;
            if (!(c->area[c->nface] >= 0.0)) {
                nm_fail(dataid_path, t.lineno, "cell %d face %d: expected an area >= 0, found %g",
                        L + 1, f + 1, c->area[c->nface]);
                goto fail;
            }
            s = c->fv_off[c->nface];
            if (s + K > fvcap) {
                while (s + K > fvcap) fvcap *= 2;
                c->fv = nm_realloc(c->fv, (size_t)fvcap, sizeof *c->fv, "cell face vertices");
            }
            m = 0;
            for (i = 0; i < K; i++) {
                int v;
                if (get_int(&t, &k, 5 + i, "vertex number", &v) != NM_OK) goto fail;
                if (v < 1 || v > c->nvert) {
                    nm_fail(dataid_path, t.lineno, "cell %d face %d: vertex number %d out of range 1..%d (vertices in %s)",
                            L + 1, f + 1, v, c->nvert, boun_path);
                    goto fail;
                }
                if (m > 0 && c->fv[s + m - 1] == v - 1) continue;   /* repeated vertex */
                c->fv[s + m++] = v - 1;
            }
            while (m > 1 && c->fv[s + m - 1] == c->fv[s]) m--;
            if (m < 3) {
                nm_fail(dataid_path, t.lineno, "cell %d face %d: expected at least 3 distinct vertices, found %d",
                        L + 1, f + 1, m);
                goto fail;
            }
            c->nbr[c->nface] = -2;
            c->nface++;
            c->fv_off[c->nface] = s + m;
        }
        c->face_off[L + 1] = c->nface;
    }
    if (read_totals(&t, &k, c) != NM_OK) goto fail;
    toks_free(&k);
    if (nm_text_close(&t) == NM_OK) return NM_OK;
    nm_cells_free(c);   /* a NUL byte read as the end */
    return NM_ERR;
fail:
    toks_free(&k);
    nm_text_close(&t);
    nm_cells_free(c);
    return NM_ERR;
}
