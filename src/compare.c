/* compare.c - `nmap compare RUN_A RUN_B [--rtol R] [--atol A]` (compare.h): two output
 * directories in the manual's formats compared file by file, field by field.
 *
 * Files compared: every DISP_xxx.OUT, SIGEP_xxx.OUT (ASCII or the binary layout of
 * docs/notes/output.md) and NodalMass.OUT of RUN_A, which must also be in RUN_B; then
 * history.csv's energies (kinetic, internal, external, and KE + W_int) on the steps both
 * have.  A pair of values a (RUN_A), b (RUN_B) differs when |a - b| > atol + rtol max(|a|,
 * |b|) (defaults 0: only identical numbers pass).  Per file and field the report gives
 * the largest absolute and relative difference and the first node past the tolerance;
 * at the end, the first output step past the tolerance.
 *
 * The reader is this file's own (not textio.c): it parses a whole buffer, so that it can
 * be fuzzed (tests/fuzz_compare.c), and every refusal names the file and the line.
 * May call: platform (directory listing), mem, error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "compare.h"
#include "error.h"
#include "mem.h"
#include "platform.h"

#define NM_CMP_MAXCOL 64

/* ------------------------------------------------------------------ the reader */

static int is_sep(char c) { return c == ' ' || c == '\t' || c == ',' || c == '\r'; }

/* Split [p, end) into tokens; returns the count (up to max) or -1 when there are more. */
static int split(const char *p, const char *end, const char **tok, int *len, int max)
{
    int n = 0;
    while (p < end) {
        while (p < end && is_sep(*p)) p++;
        if (p >= end) break;
        if (n == max) return -1;
        tok[n] = p;
        while (p < end && !is_sep(*p)) p++;
        len[n] = (int)(p - tok[n]);
        n++;
    }
    return n;
}

/* A whole token as a number (strtod's syntax, Fortran D exponents too). */
static int parse_num(const char *s, int len, double *v)
{
    char b[64], *e;
    int i;
    if (len <= 0 || len >= (int)sizeof b) return 0;
    for (i = 0; i < len; i++) b[i] = (s[i] == 'd' || s[i] == 'D') ? 'E' : s[i];
    b[len] = '\0';
    *v = strtod(b, &e);
    return e == b + len;
}

static int parse_int_tok(const char *s, int len, long *v)
{
    int i;
    long x = 0;
    if (len <= 0 || len > 10) return 0;
    for (i = 0; i < len; i++) {
        if (s[i] < '0' || s[i] > '9') return 0;
        x = 10 * x + (s[i] - '0');
    }
    *v = x;
    return 1;
}

static int grow(nm_table *t, int *cap)
{
    if (t->nrow < *cap) return NM_OK;
    *cap = *cap ? 2 * *cap : 256;
    t->node = nm_realloc(t->node, (size_t)*cap, sizeof(int), "compare table");
    t->v = nm_realloc(t->v, (size_t)*cap * (size_t)(t->ncol > 0 ? t->ncol : 1), sizeof(double), "compare table");
    return NM_OK;
}

static unsigned read_u32le(const unsigned char *p)
{
    return (unsigned)p[0] | (unsigned)p[1] << 8 | (unsigned)p[2] << 16 | (unsigned)p[3] << 24;
}

static double read_f64le(const unsigned char *p)
{
    unsigned char b[8];
    double d;
    int i, one = 1;
    for (i = 0; i < 8; i++) b[i] = *(const unsigned char *)&one ? p[i] : p[7 - i];
    memcpy(&d, b, 8);
    return d;
}

/* The binary DISP / SIGEP layout of docs/notes/output.md. */
static int parse_binary(const char *name, const unsigned char *b, size_t len, nm_table *t)
{
    unsigned ver, cols, n, k;
    size_t rec, need;
    int c;
    if (len < 20) return nm_fail(name, 0, "binary header truncated: %lu of 20 bytes", (unsigned long)len);
    ver = read_u32le(b + 8);
    cols = read_u32le(b + 12);
    n = read_u32le(b + 16);
    if (ver != 1) return nm_fail(name, 0, "binary format version %u, expected 1", ver);
    if (cols < 2 || cols > NM_CMP_MAXCOL) return nm_fail(name, 0, "binary column count %u, expected 2..%d", cols, NM_CMP_MAXCOL);
    rec = 4 + 8 * (size_t)(cols - 1);
    if (n > (len - 20) / rec)
        return nm_fail(name, 0, "binary file truncated: %u records announced, %lu bytes hold %lu", n,
                       (unsigned long)(len - 20), (unsigned long)((len - 20) / rec));
    need = 20 + rec * n;
    if (need != len) return nm_fail(name, 0, "binary file has %lu bytes after its %u records", (unsigned long)(len - need), n);
    t->ncol = (int)cols - 1;
    t->nrow = (int)n;
    t->node = nm_alloc(n ? n : 1, sizeof(int), "compare table");
    t->v = nm_alloc((size_t)(n ? n : 1) * (size_t)t->ncol, sizeof(double), "compare table");
    for (k = 0; k < n; k++) {
        const unsigned char *r = b + 20 + rec * k;
        t->node[k] = (int)read_u32le(r);
        for (c = 0; c < t->ncol; c++) t->v[(size_t)k * (size_t)t->ncol + (size_t)c] = read_f64le(r + 4 + 8 * c);
    }
    return NM_OK;
}

int nm_table_parse(const char *name, const char *buf, size_t len, nm_table *t)
{
    const char *p = buf, *end = buf + len, *tok[NM_CMP_MAXCOL + 2];
    int tl[NM_CMP_MAXCOL + 2], line = 0, cap = 0, counted = 0, nodecol = 0;
    long declared = -1;
    memset(t, 0, sizeof *t);
    t->step = -1;
    t->ncol = -1;
    if (len >= 8 && (memcmp(buf, "NMAPDISP", 8) == 0 || memcmp(buf, "NMAPSIGE", 8) == 0)) {
        int rc = parse_binary(name, (const unsigned char *)buf, len, t);
        if (rc != NM_OK) nm_table_free(t);
        return rc;
    }
    if (len == 0) return nm_fail(name, 0, "empty file");
    if (buf[len - 1] != '\n') {
        const char *q;
        int lines = 1;
        for (q = buf; q < end; q++) if (*q == '\n') lines++;
        return nm_fail(name, lines, "the last line has no end of line: the file is truncated");
    }
    while (p < end) {
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        int n, k, numeric = 1;
        double v;
        line++;
        if (!eol) eol = end;
        n = split(p, eol, tok, tl, NM_CMP_MAXCOL + 1);
        if (n < 0) { nm_table_free(t); return nm_fail(name, line, "more than %d values on the line", NM_CMP_MAXCOL); }
        p = eol + 1;
        if (n == 0) {
            if (line == 1) { nm_table_free(t); return nm_fail(name, line, "blank first line"); }
            continue;   /* blank lines between rows are tolerated */
        }
        for (k = 0; k < n; k++)
            if (!parse_num(tok[k], tl[k], &v)) numeric = 0;
        if (line == 1) {
            long c;
            if (n == 1 && parse_int_tok(tok[0], tl[0], &c)) {   /* DISP / SIGEP: node count */
                counted = nodecol = 1;
                declared = c;
                continue;
            }
            if (!numeric) continue;   /* a header line (history.csv) */
        }
        if (!numeric) {
            for (k = 0; k < n && parse_num(tok[k], tl[k], &v); k++) {}
            nm_table_free(t);
            return nm_fail(name, line, "value %d: expected a number, found '%.*s'", k + 1, tl[k] > 40 ? 40 : tl[k], tok[k]);
        }
        if (nodecol && n < 2) { nm_table_free(t); return nm_fail(name, line, "expected a node number and values, found %d field", n); }
        if (t->ncol < 0) t->ncol = n - nodecol;
        else if (n - nodecol != t->ncol) {
            nm_table_free(t);
            return nm_fail(name, line, "expected %d values after the node number, found %d (truncated row?)", t->ncol,
                           n - nodecol);
        }
        if (counted && t->nrow >= declared) {
            nm_table_free(t);
            return nm_fail(name, line, "more rows than the %ld the first line announces", declared);
        }
        grow(t, &cap);
        if (nodecol) {
            long id;
            if (!parse_int_tok(tok[0], tl[0], &id) || id < 1 || id > 2147483647L) {
                nm_table_free(t);
                return nm_fail(name, line, "expected a node number (a positive integer), found '%.*s'",
                               tl[0] > 40 ? 40 : tl[0], tok[0]);
            }
            t->node[t->nrow] = (int)id;
        } else
            t->node[t->nrow] = t->nrow + 1;
        for (k = nodecol; k < n; k++) parse_num(tok[k], tl[k], &t->v[(size_t)t->nrow * (size_t)t->ncol + (size_t)(k - nodecol)]);
        t->nrow++;
    }
    if (counted && t->nrow != declared) {
        int rows = t->nrow;
        nm_table_free(t);
        return nm_fail(name, line, "the file ends after %d of the %ld rows its first line announces (truncated)", rows,
                       declared);
    }
    if (t->ncol < 0) t->ncol = 0;
    return NM_OK;
}

int nm_table_read(const char *path, nm_table *t)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long len;
    int rc;
    memset(t, 0, sizeof *t);
    if (!f) return nm_fail(path, 0, "cannot open");
    if (fseek(f, 0, SEEK_END) != 0 || (len = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return nm_fail(path, 0, "cannot read");
    }
    buf = nm_alloc((size_t)len + 1, 1, "compare file");
    if (len > 0 && fread(buf, 1, (size_t)len, f) != (size_t)len) {
        fclose(f);
        nm_free(buf);
        return nm_fail(path, 0, "cannot read");
    }
    fclose(f);
    rc = nm_table_parse(path, buf, (size_t)len, t);
    nm_free(buf);
    return rc;
}

void nm_table_free(nm_table *t)
{
    nm_free(t->node);
    nm_free(t->v);
    t->node = NULL;
    t->v = NULL;
    t->nrow = 0;
}

/* ------------------------------------------------------------------ the comparison */

typedef struct {
    char **names;
    int n, cap;
} name_list;

static void collect(void *ctx, const char *name)
{
    name_list *l = ctx;
    size_t len = strlen(name);
    int ok = strcmp(name, "NodalMass.OUT") == 0 || strcmp(name, "history.csv") == 0;
    if ((strncmp(name, "DISP_", 5) == 0 || strncmp(name, "SIGEP_", 6) == 0) && len > 4 &&
        strcmp(name + len - 4, ".OUT") == 0)
        ok = 1;
    if (!ok) return;
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 64;
        l->names = nm_realloc(l->names, (size_t)l->cap, sizeof(char *), "compare names");
    }
    l->names[l->n] = nm_alloc(len + 1, 1, "compare names");
    memcpy(l->names[l->n], name, len + 1);
    l->n++;
}

static int file_step(const char *name)
{
    const char *u = strchr(name, '_');
    return u ? atoi(u + 1) : -1;
}

/* Order: by output step, DISP before SIGEP; NodalMass first; history last. */
static int rank(const char *name)
{
    if (strcmp(name, "NodalMass.OUT") == 0) return -2;
    if (strcmp(name, "history.csv") == 0) return 2000000000;
    return file_step(name);
}

static int cmp_names(const void *a, const void *b)
{
    const char *x = *(const char *const *)a, *y = *(const char *const *)b;
    int rx = rank(x), ry = rank(y);
    if (rx != ry) return rx < ry ? -1 : 1;
    return strcmp(x, y);
}

static const char *field_name(const char *file, int c, int ncol)
{
    static const char *disp[] = {"x", "y", "z", "damage_shear", "IDID", "vx", "vy", "vz", "damage_tension"};
    static const char *sigep[] = {"sxx", "syy", "szz", "sxy", "syz", "sxz", "exx", "eyy", "ezz", "exy", "eyz", "exz", "von_mises"};
    static char buf[32];
    if (strncmp(file, "DISP_", 5) == 0 && ncol == 9) return disp[c];
    if (strncmp(file, "SIGEP_", 6) == 0 && ncol == 13) return sigep[c];
    if (strcmp(file, "NodalMass.OUT") == 0 && ncol == 1) return "mass";
    snprintf(buf, sizeof buf, "column %d", c + 1);
    return buf;
}

typedef struct {
    int first_step;            /* first output step past the tolerance, -1 */
    char first_what[256];
    int mismatches;
} cmp_state;

static int differs(double a, double b, const nm_compare_options *o, double *abs_d, double *rel_d)
{
    double m = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (a == b) { *abs_d = *rel_d = 0.0; return 0; }
    if (a != a || b != b) { *abs_d = *rel_d = HUGE_VAL; return 1; }   /* NaN on one side */
    *abs_d = fabs(a - b);
    *rel_d = m > 0.0 ? *abs_d / m : 0.0;
    if (!(*abs_d == *abs_d)) *abs_d = HUGE_VAL;   /* inf - inf */
    return *abs_d > o->atol + o->rtol * m;
}

static void compare_tables(FILE *f, const char *name, const nm_table *a, const nm_table *b,
                           const nm_compare_options *o, cmp_state *st)
{
    int c, r, step = rank(name);
    if (a->nrow != b->nrow || a->ncol != b->ncol) {
        fprintf(f, "%-18s shape differs: %d rows x %d values against %d x %d\n", name, a->nrow, a->ncol, b->nrow, b->ncol);
        st->mismatches++;
        if (st->first_step < 0) {
            st->first_step = step;
            snprintf(st->first_what, sizeof st->first_what, "%s: shape differs", name);
        }
        return;
    }
    for (c = 0; c < a->ncol; c++) {
        double amax = 0.0, rmax = 0.0;
        int first = -1, count = 0;
        for (r = 0; r < a->nrow; r++) {
            double ad, rd, va = a->v[(size_t)r * (size_t)a->ncol + (size_t)c], vb = b->v[(size_t)r * (size_t)b->ncol + (size_t)c];
            int d = differs(va, vb, o, &ad, &rd);
            if (ad > amax) amax = ad;
            if (rd > rmax) rmax = rd;
            if (d) {
                count++;
                if (first < 0) first = r;
            }
        }
        fprintf(f, "%-18s %-15s max |a-b| %10.3e  max rel %10.3e", name, field_name(name, c, a->ncol), amax, rmax);
        if (first >= 0) {
            double va = a->v[(size_t)first * (size_t)a->ncol + (size_t)c], vb = b->v[(size_t)first * (size_t)b->ncol + (size_t)c];
            fprintf(f, "  PAST TOLERANCE at %d node(s), first node %d (%.17g vs %.17g)\n", count, a->node[first], va, vb);
            st->mismatches++;
            if (st->first_step < 0 || step < st->first_step) {
                st->first_step = step;
                snprintf(st->first_what, sizeof st->first_what, "%s, field %s, node %d: %.17g vs %.17g", name,
                         field_name(name, c, a->ncol), a->node[first], va, vb);
            }
        } else
            fprintf(f, "\n");
    }
    for (r = 0; r < a->nrow; r++)
        if (a->node[r] != b->node[r]) {
            fprintf(f, "%-18s node numbers differ at row %d: %d against %d\n", name, r + 1, a->node[r], b->node[r]);
            st->mismatches++;
            break;
        }
}

/* history.csv: step, time, dt, kinetic, internal, external, ... on common steps. */
static void compare_history(FILE *f, const nm_table *a, const nm_table *b, const nm_compare_options *o, cmp_state *st)
{
    const char *names[4] = {"kinetic", "internal", "external", "KE + W_int"};
    double amax[4] = {0, 0, 0, 0}, rmax[4] = {0, 0, 0, 0};
    int first[4] = {-1, -1, -1, -1}, common = 0, i = 0, j = 0, k;
    if (a->ncol < 6 || b->ncol < 6) {
        fprintf(f, "history.csv        fewer than 6 columns: energies not compared\n");
        return;
    }
    while (i < a->nrow && j < b->nrow) {
        const double *ra = a->v + (size_t)i * (size_t)a->ncol, *rb = b->v + (size_t)j * (size_t)b->ncol;
        if (ra[0] < rb[0]) { i++; continue; }
        if (rb[0] < ra[0]) { j++; continue; }
        common++;
        for (k = 0; k < 4; k++) {
            double va = k < 3 ? ra[3 + k] : ra[3] + ra[4], vb = k < 3 ? rb[3 + k] : rb[3] + rb[4], ad, rd;
            if (differs(va, vb, o, &ad, &rd) && first[k] < 0) first[k] = (int)ra[0];
            if (ad > amax[k]) amax[k] = ad;
            if (rd > rmax[k]) rmax[k] = rd;
        }
        i++;
        j++;
    }
    fprintf(f, "history.csv        %d common steps\n", common);
    for (k = 0; k < 4; k++) {
        fprintf(f, "history.csv        %-15s max |a-b| %10.3e  max rel %10.3e", names[k], amax[k], rmax[k]);
        if (first[k] >= 0) {
            fprintf(f, "  PAST TOLERANCE, first at step %d\n", first[k]);
            st->mismatches++;
            if (st->first_step < 0 || first[k] < st->first_step) {
                st->first_step = first[k];
                snprintf(st->first_what, sizeof st->first_what, "history.csv, %s", names[k]);
            }
        } else
            fprintf(f, "\n");
    }
}

static void free_names(name_list *l)
{
    int i;
    for (i = 0; i < l->n; i++) nm_free(l->names[i]);
    nm_free(l->names);
    memset(l, 0, sizeof *l);
}

static int has_name(const name_list *l, const char *name)
{
    int i;
    for (i = 0; i < l->n; i++)
        if (strcmp(l->names[i], name) == 0) return 1;
    return 0;
}

int nm_compare_dirs(FILE *f, const char *dir_a, const char *dir_b, const nm_compare_options *o)
{
    name_list la, lb;
    cmp_state st;
    int i, rc = NM_EXIT_OK, nfiles = 0;
    memset(&la, 0, sizeof la);
    memset(&lb, 0, sizeof lb);
    memset(&st, 0, sizeof st);
    st.first_step = -1;
    if (nm_list_dir(dir_a, collect, &la) != NM_OK || nm_list_dir(dir_b, collect, &lb) != NM_OK) {
        fprintf(stderr, "error: compare: %s\n", nm_errmsg());
        free_names(&la);
        free_names(&lb);
        return NM_EXIT_INPUT;
    }
    qsort(la.names, (size_t)la.n, sizeof(char *), cmp_names);
    fprintf(f, "compare %s %s (a pair differs when |a-b| > %g + %g max(|a|,|b|))\n", dir_a, dir_b, o->atol, o->rtol);
    for (i = 0; i < la.n; i++) {
        const char *name = la.names[i];
        char pa[2048], pb[2048];
        nm_table ta, tb;
        int is_hist = strcmp(name, "history.csv") == 0;
        if (!has_name(&lb, name)) {
            if (is_hist) continue;   /* energies only where both have a history */
            fprintf(f, "%-18s only in %s\n", name, dir_a);
            st.mismatches++;
            if (st.first_step < 0) {
                st.first_step = rank(name);
                snprintf(st.first_what, sizeof st.first_what, "%s missing in %s", name, dir_b);
            }
            continue;
        }
        snprintf(pa, sizeof pa, "%s/%s", dir_a, name);
        snprintf(pb, sizeof pb, "%s/%s", dir_b, name);
        if (nm_table_read(pa, &ta) != NM_OK) { rc = NM_EXIT_INPUT; break; }
        if (nm_table_read(pb, &tb) != NM_OK) { nm_table_free(&ta); rc = NM_EXIT_INPUT; break; }
        if (is_hist) compare_history(f, &ta, &tb, o, &st);
        else compare_tables(f, name, &ta, &tb, o, &st);
        nfiles++;
        nm_table_free(&ta);
        nm_table_free(&tb);
    }
    for (i = 0; rc == NM_EXIT_OK && i < lb.n; i++)
        if (!has_name(&la, lb.names[i]) && strcmp(lb.names[i], "history.csv") != 0) {
            fprintf(f, "%-18s only in %s\n", lb.names[i], dir_b);
            st.mismatches++;
        }
    free_names(&la);
    free_names(&lb);
    if (rc != NM_EXIT_OK) {
        fprintf(stderr, "error: compare: %s\n", nm_errmsg());
        return rc;
    }
    if (nfiles == 0) {
        fprintf(stderr, "error: compare: %s: no DISP_*.OUT, SIGEP_*.OUT or NodalMass.OUT to compare\n", dir_a);
        return NM_EXIT_INPUT;
    }
    if (st.mismatches) {
        fprintf(f, "DIFFERENT: %d field(s) past the tolerance; first at output step %d: %s\n", st.mismatches,
                st.first_step, st.first_what);
        return NM_EXIT_MISMATCH;
    }
    fprintf(f, "IDENTICAL within the tolerance: %d files\n", nfiles);
    return NM_EXIT_OK;
}

static void usage(FILE *f)
{
    fprintf(f,
        "usage: nmap compare RUN_A RUN_B [--rtol R] [--atol A]\n"
        "\n"
        "Compares two output directories in the NMAP formats (DISP_xxx.OUT, SIGEP_xxx.OUT in\n"
        "ASCII or binary, NodalMass.OUT) field by field and output step, and the energies of\n"
        "history.csv where both have one.  A pair a, b differs when |a-b| > A + R max(|a|,|b|);\n"
        "the defaults R = A = 0 accept identical numbers only.\n"
        "\n"
        "exit status: 0 within the tolerance, 1 not, 2 unreadable input (the message names\n"
        "the file and line)\n");
}

static int parse_tol(const char *opt, const char *s, double *v)
{
    char *e;
    *v = strtod(s, &e);
    if (*e || !(*v >= 0.0) || *v > 1e300) {
        fprintf(stderr, "error: compare: %s: expected a number >= 0, found '%s'\n", opt, s);
        return 0;
    }
    return 1;
}

int nm_compare_main(int argc, char **argv)
{
    nm_compare_options o = {0.0, 0.0};
    const char *dir[2] = {NULL, NULL};
    int i, nd = 0;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) { usage(stdout); return NM_EXIT_OK; }
        else if (strcmp(argv[i], "--rtol") == 0 && i + 1 < argc) { if (!parse_tol("--rtol", argv[++i], &o.rtol)) return NM_EXIT_INPUT; }
        else if (strcmp(argv[i], "--atol") == 0 && i + 1 < argc) { if (!parse_tol("--atol", argv[++i], &o.atol)) return NM_EXIT_INPUT; }
        else if (argv[i][0] == '-') {
            fprintf(stderr, "error: compare: unknown option '%s' (see nmap compare --help)\n", argv[i]);
            return NM_EXIT_INPUT;
        } else if (nd < 2) dir[nd++] = argv[i];
        else {
            fprintf(stderr, "error: compare: more than two directories ('%s')\n", argv[i]);
            return NM_EXIT_INPUT;
        }
    }
    if (nd != 2) { usage(stderr); return NM_EXIT_INPUT; }
    return nm_compare_dirs(stdout, dir[0], dir[1], &o);
}
