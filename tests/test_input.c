/* test_input.c - the control file reader (input_control.c) and the model file reader
 * (input_model.c): every input figure of the manual (Figures 2, 20-29, 32-38, 42) read as
 * complete logical files, the warnings for the values the figures omit, a corpus of
 * broken files each with its own located error, and case-insensitive file location.
 * Committed data: tests/data/manual (figures; bar20 = a 20-node case in the style of
 * Figures 20-29), tests/data/broken (control files; model/<case>/ = files that replace
 * those of bar20).  The large cases (wave bar, Taylor bar) are generated here. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "control.h"
#include "error.h"
#include "kernel.h"
#include "mem.h"
#include "model.h"

#define MANUAL "tests/data/manual/"
#define BROKEN "tests/data/broken/"

/* ---------------------------------------------------------------- helpers */

/* 1-based number of the first line starting (after blanks) with prefix, or 0. */
static int line_of(const char *path, const char *prefix)
{
    char *text = nm_test_read_file(path), *p;
    int line = 1, found = 0;
    if (!text) return 0;
    for (p = text; *p; line++) {
        char *q = p;
        while (*q == ' ' || *q == '\t') q++;
        if (strncmp(q, prefix, strlen(prefix)) == 0) { found = line; break; }
        p = strchr(p, '\n');
        if (!p) break;
        p++;
    }
    free(text);
    return found;
}

/* Copy src to dst with line lineno (1-based) replaced by repl (may hold several lines). */
static int write_replaced(const char *src, const char *dst, int lineno, const char *repl)
{
    char *text = nm_test_read_file(src), *p;
    FILE *f;
    int line = 1;
    if (!text) return -1;
    f = fopen(dst, "w");
    if (!f) { free(text); return -1; }
    for (p = text; *p; line++) {
        char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (line == lineno) fprintf(f, "%s\n", repl);
        else fprintf(f, "%.*s\n", (int)n, p);
        if (!e) break;
        p = e + 1;
    }
    free(text);
    return fclose(f) == 0 ? 0 : -1;
}

/* Replace in place the first line starting with prefix. */
static int replace_line(const char *path, const char *prefix, const char *repl)
{
    char tmp[1400];
    int line = line_of(path, prefix);
    if (line == 0 || strlen(path) + 5 > sizeof tmp) return -1;
    memcpy(tmp, path, strlen(path));
    memcpy(tmp + strlen(path), ".tmp", 5);
    if (write_replaced(path, tmp, line, repl)) return -1;
    return rename(tmp, path);
}

static int contains(const char *s, const char *key) { return strstr(s, key) != NULL; }

/* The recorded error names file:line and holds every key (NULL-terminated list). */
static void check_error(const char *file, int line, ...)
{
    const char *msg = nm_errmsg(), *key;
    char loc[1300];
    va_list ap;
    if (line > 0) snprintf(loc, sizeof loc, "%s:%d:", file, line);
    else snprintf(loc, sizeof loc, "%s", file);
    CHECK(contains(msg, loc), "expected '%s' in the message: %s", loc, msg);
    va_start(ap, line);
    while ((key = va_arg(ap, const char *)) != NULL)
        CHECK(contains(msg, key), "expected '%s' in the message: %s", key, msg);
    va_end(ap);
}

static void check_warning(const char *file, int line, ...)
{
    const char *msg = nm_last_warning(), *key;
    char loc[1300];
    va_list ap;
    snprintf(loc, sizeof loc, "%s:%d:", file, line);
    CHECK(contains(msg, loc), "expected '%s' in the warning: %s", loc, msg);
    va_start(ap, line);
    while ((key = va_arg(ap, const char *)) != NULL)
        CHECK(contains(msg, key), "expected '%s' in the warning: %s", key, msg);
    va_end(ap);
}

/* A scratch case directory holding bar20, with the files of an overlay directory. */
static const char *bar20_case(char *dir, size_t cap, const char *name, const char *overlay)
{
    nm_test_path(dir, cap, name);
    nm_test_system("rm -rf '%s' && mkdir -p '%s' && cp " MANUAL "bar20/* '%s'/", dir, dir, dir);
    if (overlay) nm_test_system("cp " BROKEN "model/%s/* '%s'/", overlay, dir);
    return dir;
}

/* Locate, read the control file and the model; returns the status of the first failure. */
static int read_case(const char *dir, nm_casefiles *f, nm_control *c, nm_model *m)
{
    memset(c, 0, sizeof *c);
    memset(m, 0, sizeof *m);
    nm_clear_error();
    if (nm_case_locate(dir, f)) return NM_ERR;
    if (nm_control_read(f->control, c)) return NM_ERR;
    if (nm_model_read(f, c, m)) { nm_control_free(c); return NM_ERR; }
    return NM_OK;
}

static void free_case(nm_control *c, nm_model *m)
{
    nm_model_free(m);
    nm_control_free(c);
}

/* ---------------------------------------------------------------- control files */

NM_TEST(input_fig02_control)
{
    const char *p = MANUAL "fig02_NMAP_Input.dat";
    nm_control c;
    int w0 = nm_warn_count();
    size_t mem0 = nm_mem_current();
    int rc = nm_control_read(p, &c);
    CHECK(rc == NM_OK, "%s", nm_errmsg());
    if (rc) return;
    CHECK(c.norder == 1 && c.ispline == 4 && c.idila == 1 && c.cmesh == 'H', "rkpm %d %d %d %c",
          c.norder, c.ispline, c.idila, c.cmesh);
    CHECK_NEAR(c.dcjp[2], 0.05, 1e-15);
    CHECK(c.lsemi == 0 && c.lfemrk == 0 && c.lnew == 1 && c.lbinary == 0 && c.icontact == 0, "logical");
    CHECK(c.iboxsw == 200, "iboxsw %d", c.iboxsw);
    CHECK(c.ioutfreq == 100 && c.idisp == 1 && c.imass == 1 && c.iforce == 0 && c.iinterout == 0, "output");
    CHECK(c.ngroup == 2 && c.group[0].nnode == 4000 && c.group[1].nnode == 4, "groups");
    CHECK(c.group[0].node[3999] == 4000 && c.group[1].node[0] == 4001 && c.group[1].node[3] == 4004, "nodes");
    CHECK(c.nbody == 2 && c.body[1].group == 2 && c.body[1].fric == 0.0, "bodies");
    CHECK_NEAR(c.body[0].scale, 0.75, 1e-15);
    CHECK(c.nmat == 2 && c.mat[1].type == NM_MAT_ELASTIC && c.mat[1].nparam == 4 && c.mat[1].group == 2, "mat");
    CHECK_NEAR(c.mat[1].param[0], 29.0e6, 1e-15);
    CHECK_NEAR(c.mat[1].param[1], 0.3, 1e-15);
    CHECK(c.mat[1].param[3] == 0.0, "type 1 takes 4 values: DAMP = %g", c.mat[1].param[3]);
    CHECK_NEAR(c.tims[1], 5.0e-5, 1e-15);
    CHECK_NEAR(c.tims[2], 1.0e-9, 1e-15);
    CHECK_NEAR(c.gamma, 0.5, 1e-15);
    CHECK(c.gdir[2] == 1.0 && c.fcurve[1] == 0.0, "gdir");
    CHECK(c.nidis == 0, "the DISPI line after NUM_IDIS = 0 is ignored: nidis %d", c.nidis);
    CHECK(c.nvel == 1 && c.vel[0].group == 1 && c.vel[0].value[0] == 1000.0, "vel");
    /* ICONTACT, IFORCE, IINTEROUT, FRIC_COEFF x 2, 5 extra values, 1 ignored line */
    CHECK(nm_warn_count() - w0 == 7, "warnings %d", nm_warn_count() - w0);
    check_warning(p, line_of(p, "1 2 0.1 0 0"), "Initial Displacement", "ignored", NULL);
    nm_control_free(&c);
    CHECK(nm_mem_current() == mem0, "leak %lu", (unsigned long)(nm_mem_current() - mem0));
}

NM_TEST(input_fig02_each_warning)
{
    const char *p = MANUAL "fig02_NMAP_Input.dat";
    char q[1200];
    nm_control c;
    int w0, extra = line_of(p, "2 29.0000E+6"), disp = line_of(p, "1 2 0.1 0 0");
    int lg = line_of(p, "0 0 0 0 1 0"), out = line_of(p, "100 "), b2 = line_of(p, "2              2 0.75");
    nm_test_path(q, sizeof q, "fig02_variant.dat");
    /* the extra values of the type-1 set 2 (9 values for 4) */
    write_replaced(p, q, disp, "# (DISPI example removed)");
    w0 = nm_warn_count();
    CHECK(nm_control_read(q, &c) == NM_OK, "%s", nm_errmsg());
    nm_control_free(&c);
    CHECK(nm_warn_count() - w0 == 6, "warnings %d", nm_warn_count() - w0);
    check_warning(q, extra, "Material Set", "5 extra values", NULL);
    /* FRIC_COEFF of body 2 (the last warning once the material line is cut) */
    write_replaced(q, q, 0, "");
    {
        char q2[1200];
        nm_test_path(q2, sizeof q2, "fig02_variant2.dat");
        write_replaced(q, q2, extra, "2 29.0000E+6 0.30000E+00 0.000000E+00 0.00000E+00");
        w0 = nm_warn_count();
        CHECK(nm_control_read(q2, &c) == NM_OK, "%s", nm_errmsg());
        nm_control_free(&c);
        CHECK(nm_warn_count() - w0 == 5, "warnings %d", nm_warn_count() - w0);
        check_warning(q2, b2, "Body Set", "FRIC_COEFF", "using 0", NULL);
        /* IINTEROUT and IFORCE: complete the bodies */
        replace_line(q2, "1              1 0.75", "1 1 0.75 0.1");
        replace_line(q2, "2              2 0.75", "2 2 0.75 0.2");
        w0 = nm_warn_count();
        CHECK(nm_control_read(q2, &c) == NM_OK, "%s", nm_errmsg());
        CHECK(c.nbody == 2 && c.body[1].fric == 0.2, "fric %g", c.nbody == 2 ? c.body[1].fric : -1.0);
        nm_control_free(&c);
        CHECK(nm_warn_count() - w0 == 3, "warnings %d", nm_warn_count() - w0);
        check_warning(q2, out, "Output Control", "IINTEROUT", "no restart files", NULL);
        /* ICONTACT: complete the output line */
        replace_line(q2, "100 ", "100 1 1 1 1 1 0 5000");
        w0 = nm_warn_count();
        CHECK(nm_control_read(q2, &c) == NM_OK, "%s", nm_errmsg());
        CHECK(c.iinterout == 5000, "iinterout %d", c.iinterout);
        nm_control_free(&c);
        CHECK(nm_warn_count() - w0 == 1, "warnings %d", nm_warn_count() - w0);
        check_warning(q2, lg, "Logical Parameters", "ICONTACT", "no contact", NULL);
        /* complete: no warning at all, and ICONTACT is read */
        replace_line(q2, "0 0 0 0 1 0", "0 0 0 0 1 0 2");
        w0 = nm_warn_count();
        CHECK(nm_control_read(q2, &c) == NM_OK, "%s", nm_errmsg());
        CHECK(c.icontact == 2, "icontact %d", c.icontact);
        nm_control_free(&c);
        CHECK(nm_warn_count() == w0, "warnings %d: %s", nm_warn_count() - w0, nm_last_warning());
    }
}

NM_TEST(input_fig20_control)
{
    const char *p = MANUAL "fig20_NMAP_Input.dat";
    nm_control c;
    int w0 = nm_warn_count();
    CHECK(nm_control_read(p, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ngroup != 2) return;
    CHECK(c.ioutfreq == 250 && c.isigep == 0 && c.iecho == 1, "output %d %d", c.ioutfreq, c.isigep);
    CHECK(c.group[0].nnode == 1000 && c.group[1].id == 2 && c.group[1].nnode == 1004, "groups");
    CHECK(c.nbody == 1 && c.body[0].group == 2, "body");
    CHECK_NEAR(c.body[0].scale, 1.01, 1e-15);
    CHECK(c.nmat == 1 && c.mat[0].type == 1 && c.mat[0].param[1] == 0.0, "mat");
    CHECK_NEAR(c.mat[0].param[2], 0.73395e-3, 1e-15);
    CHECK_NEAR(c.tims[1], 5.0e-4, 1e-15);
    CHECK_NEAR(c.tims[2], 2.0e-9, 1e-15);
    CHECK(c.gdir[0] == 0 && c.gdir[1] == 0 && c.gdir[2] == 0, "gdir");
    CHECK(c.nidis == 0 && c.nvel == 1 && c.vel[0].value[0] == 1000.0 && c.vel[0].group == 1, "ic");
    CHECK(nm_warn_count() - w0 == 4, "ICONTACT, IFORCE, IINTEROUT, FRIC_COEFF: %d", nm_warn_count() - w0);
    check_warning(p, line_of(p, "1              2 1.01"), "FRIC_COEFF", NULL);
    nm_control_free(&c);
}

NM_TEST(input_fig32_control)
{
    const char *p = MANUAL "fig32_NMAP_Input.dat";
    nm_control c;
    CHECK(nm_control_read(p, &c) == NM_OK, "%s", nm_errmsg());
    if (c.nmat != 2) return;
    CHECK(c.cmesh == 'T' && c.lsemi == 1 && c.iboxsw == 50, "cmesh %c lsemi %d", c.cmesh, c.lsemi);
    CHECK_NEAR(c.dcjp[0], 0.0123, 1e-15);
    CHECK(c.group[1].nnode == 29788 - 24494 + 1 && c.group[1].node[0] == 24494, "group 2");
    CHECK_NEAR(c.body[1].scale, 1.6501, 1e-15);
    CHECK(c.mat[0].type == NM_MAT_J2 && c.mat[0].nparam == 9, "J2 %d", c.mat[0].nparam);
    CHECK_NEAR(c.mat[0].param[0], 78.2e9, 1e-15);
    CHECK_NEAR(c.mat[0].param[2], -124.0, 1e-15);
    CHECK_NEAR(c.mat[0].param[4], 0.29e9, 1e-15);
    CHECK_NEAR(c.mat[0].param[7], 2700.0, 1e-15);
    CHECK(c.mat[1].type == NM_MAT_ELASTIC && c.mat[1].param[2] == 2700.0, "wall");
    CHECK_NEAR(c.tims[1], 4.5e-5, 1e-15);
    CHECK(c.vel[0].value[2] == -373.0 && c.vel[0].value[0] == 0.0, "vel");
    CHECK(strcmp(nm_material_type_name(c.mat[0].type), "J2 plasticity") == 0, "name");
    nm_control_free(&c);
}

NM_TEST(input_fig42_control)
{
    const char *p = MANUAL "fig42_NMAP_Input.dat";
    nm_control c;
    CHECK(nm_control_read(p, &c) == NM_OK, "%s", nm_errmsg());
    if (c.nmat != 2) return;
    CHECK(c.norder == 0 && c.ioutfreq == 500 && c.lsemi == 1, "rkpm/output");
    CHECK(c.group[0].nnode == 1517 && c.group[1].nnode == 150355 - 1518 + 1, "groups");
    CHECK_NEAR(c.body[0].scale, 1.05, 1e-15);
    CHECK_NEAR(c.body[1].scale, 1.01, 1e-15);
    CHECK(c.mat[1].type == NM_MAT_AFC_MULTI && c.mat[1].nparam == 27, "AFC %d", c.mat[1].nparam);
    CHECK_NEAR(c.mat[1].param[0], 0.2677e7, 1e-15);     /* G */
    CHECK_NEAR(c.mat[1].param[9], 0.25e5, 1e-15);       /* C6: start of the second line */
    CHECK_NEAR(c.mat[1].param[12], -0.4236e7, 1e-15);   /* D */
    CHECK_NEAR(c.mat[1].param[18], 0.625, 1e-15);       /* TXETXCR: third line */
    CHECK(c.mat[1].param[24] == 1.0 && c.mat[1].param[25] == 1.0, "IDAM IFAIL");
    CHECK_NEAR(c.mat[1].param[26], 0.68927e4, 1e-15);   /* CONVERT */
    CHECK_NEAR(c.mat[0].param[7], 0.780573e4, 1e-15);
    CHECK_NEAR(c.tims[2], 2.0e-8, 1e-15);
    CHECK_NEAR(c.vel[0].value[0], 114.91, 1e-15);
    nm_control_free(&c);
}

NM_TEST(input_material_tables)
{
    CHECK(nm_material_param_count(1) == 4 && nm_material_param_count(2) == 9 &&
          nm_material_param_count(3) == 9 && nm_material_param_count(4) == 27 &&
          nm_material_param_count(5) == 27 && nm_material_param_count(7) == 0, "Tables 1-4");
    CHECK(strcmp(nm_material_type_name(7), "unknown") == 0, "unknown");
    CHECK(strcmp(nm_material_type_name(5), "AFC multiscale") == 0, "afc");
}

NM_TEST(input_group_type2_and_cards)
{
    /* a type-2 group over several lines, card names in other case and spacing, a DISPI set */
    const char *p = MANUAL "fig20_NMAP_Input.dat";
    char q[1200];
    nm_control c;
    const nm_group *g;
    int l;
    nm_test_path(q, sizeof q, "type2.dat");
    write_replaced(p, q, line_of(p, "2 1 1 1004 1"), "2 1 1 1004 1\n3 2 7\n  5 9, 11\n\n 12 13\n# c\n14 15 99");
    replace_line(q, "2\n", "3");                         /* NUM_GROUP */
    replace_line(q, "* Body Set", "*BODY    set");
    replace_line(q, "* End", "*   END   ");
    l = line_of(q, "# Num of Initial Displacement");
    replace_line(q, "0\n# Set ID      Node Group    DISPI", "1");
    CHECK(line_of(q, "1\n# Set ID      Node Group    DISPI") == l + 1, "variant NUM_IDIS");
    replace_line(q, "# Set ID      Node Group    DISPI", "1 3 0.5 0 -1.0E-1");
    CHECK(nm_control_read(q, &c) == NM_OK, "%s", nm_errmsg());
    if (c.ngroup != 3) return;
    g = nm_control_group(&c, 3);
    CHECK(g && g->type == 2 && g->nnode == 7, "group 3");
    if (g) CHECK(g->node[0] == 5 && g->node[2] == 11 && g->node[3] == 12 && g->node[6] == 15, "nodes");
    CHECK(nm_control_group(&c, 4) == NULL, "no group 4");
    CHECK(c.nidis == 1 && c.idis[0].group == 3 && c.idis[0].value[2] == -0.1, "dispi");
    nm_control_free(&c);
    /* the extra node on the list's last line is reported (make it the last warning) */
    replace_line(q, "1              2 1.01", "1 2 1.01 0");
    replace_line(q, "0 0 0 0 1 0", "0 0 0 0 1 0 0");
    replace_line(q, "250 ", "250 1 0 1 1 1 0 0");
    CHECK(nm_control_read(q, &c) == NM_OK, "%s", nm_errmsg());
    nm_control_free(&c);
    check_warning(q, line_of(q, "14 15 99"), "Node Group Definition", "1 extra value", "'99'", NULL);
}

/* ---------------------------------------------------------------- broken control files */

static void broken_control(const char *name, int line, const char *k1, const char *k2, const char *k3)
{
    char path[256];
    nm_control c;
    size_t mem0 = nm_mem_current();
    snprintf(path, sizeof path, BROKEN "%s", name);
    nm_clear_error();
    CHECK(nm_control_read(path, &c) == NM_ERR, "%s was accepted", name);
    check_error(path, line, k1, k2, k3, NULL);
    CHECK(nm_mem_current() == mem0, "%s: leak %lu", name, (unsigned long)(nm_mem_current() - mem0));
    CHECK(c.ngroup == 0 && c.group == NULL, "%s: control not cleared", name);
}

NM_TEST(input_broken_control)
{
    broken_control("missing_card.dat", 8, "card Logical Parameters", "'* Logical Parameters'",
                   "found '* Output Control'");
    broken_control("card_order.dat", 26, "expected the card line '* Body Set'", "found '* Material Set'", "order");
    broken_control("group_count.dat", 26, "card Node Group Definition", "NUM_GROUP = 3",
                   "found the card '* Body Set'");
    broken_control("body_count.dat", 32, "card Body Set", "NUM_BODY = 2", "found the card '* Material Set'");
    broken_control("mat_count.dat", 38, "card Material Set", "NUM_MAT = 2", "parameter list");
    broken_control("param_short.dat", 42, "material set 1", "expected 4 values", "starts the list of set 2");
    broken_control("param_short_last.dat", 40, "parameter 4 of 4 (DAMP)", "only 3 of the 4",
                   "found the card '* Time Integration'");
    broken_control("letters.dat", 4, "card RKPM Parameter", "ISPLINE", "found 'four'");
    broken_control("truncated_control.dat", 37, "card Material Set", "parameters of material set 1",
                   "found the end of the file");
    broken_control("gamma.dat", 44, "card Time Integration", "GAMMA", "found 0.4");
    broken_control("ispline11.dat", 4, "ISPLINE", "from 1 to 10", "found 11");
    broken_control("mattype7.dat", 36, "card Material Set", "Set Type", "found 7");
    broken_control("wrapped_comment.dat", 4, "NORDER", "found 'TYPE(H'", "wrapped comment");
    broken_control("body_group.dat", 30, "card Body Set", "Node Group", "found 3");
    broken_control("tims.dat", 42, "card Time Integration", "TIMS(2)", "end time");
}

NM_TEST(input_broken_control_inline)
{
    /* further range checks, each on a variant of Figure 20 written here */
    static const struct { const char *prefix, *repl, *k1, *k2; } v[] = {
        { "1                      4 1", "3 4 1 H", "NORDER", "found 3" },
        { "1                      4 1", "1 4 1 Q", "CMESH", "found 'Q'" },
        { "1                      4 1", "1 4 0 H", "DCJP(1)", "found -1" },
        { "0 0 0 0 1 0", "0 0 2 0 1 0", "LGRAV", "found 2" },
        { "0 0 0 0 1 0", "0 0 0 0 1 0 4", "ICONTACT", "found 4" },
        { "200", "0", "IBOXSW", "found 0" },
        { "250 ", "0 1 0 1 1 1", "IOUTFREQ", "found 0" },
        { "250 ", "250 1 0 1 1 1 0 -1", "IINTEROUT", "found -1" },
        { "1              2 1.01", "1 2 0", "SCALING FACTOR", "found 0" },
        { "1              2 1.01", "1 2 1.01 -0.1", "FRIC_COEFF", "found -0.1" },
        { "1              1 2", "1 1 9", "Node Group", "found 9" },
        { "0.000000E+00 5.000E-04", "0 5.0E-4 0", "TIMS(3)", "found 0" },
        { "1             1            1000", "1 1 1000 0", "VELI(3)", "end of the line" },
        { "2 1 1 1004 1", "1 1 1 1004 1", "Group ID", "already used" },
        { "2 1 1 1004 1", "2 1 10 5 1", "Node_End", "found 5" },
        { "2 1 1 1004 1", "2 3 1 1004 1", "Type", "found 3" },
    };
    const char *p = MANUAL "fig20_NMAP_Input.dat";
    char q[1200];
    size_t k;
    nm_test_path(q, sizeof q, "inline.dat");
    for (k = 0; k < sizeof v / sizeof v[0]; k++) {
        nm_control c;
        int line = line_of(p, v[k].prefix);
        write_replaced(p, q, line, v[k].repl);
        if (k == 2) replace_line(q, "0.500000E-01", "-1 0.05 0.05");
        if (k == 2) line = line_of(q, "-1 0.05");
        nm_clear_error();
        CHECK(nm_control_read(q, &c) == NM_ERR, "variant %d accepted", (int)k);
        check_error(q, line, v[k].k1, v[k].k2, NULL);
    }
    /* a missing control file */
    nm_clear_error();
    {
        nm_control c;
        CHECK(nm_control_read(BROKEN "no_such_file.dat", &c) == NM_ERR, "missing file");
        check_error(BROKEN "no_such_file.dat", 0, "cannot open", NULL);
    }
}

/* ---------------------------------------------------------------- model files */

NM_TEST(input_bar20_case)
{
    char dir[1200];
    nm_casefiles f;
    nm_control c;
    nm_model m;
    int i, w0;
    bar20_case(dir, sizeof dir, "bar20", NULL);
    w0 = nm_warn_count();
    CHECK(read_case(dir, &f, &c, &m) == NM_OK, "%s", nm_errmsg());
    if (m.n != 20) return;
    CHECK(contains(f.coor, "Input_coor.dat") && contains(f.dila, "Input_dila.dat") &&
          contains(f.boun, "boun.dat") && contains(f.dataid, "data.id") && f.xvol[0] == '\0', "located");
    CHECK(nm_warn_count() - w0 == 4, "only the control file's omitted values: %d", nm_warn_count() - w0);
    CHECK_NEAR(m.X[3 * 19], 0.08, 1e-15);
    CHECK_NEAR(m.X[3 * 1 + 1], 0.02, 1e-15);
    CHECK_NEAR(m.dila[3 * 7 + 2], 0.01002, 1e-15);
    CHECK_NEAR(m.a[3 * 7 + 2], 2.5 * 1.01 * 0.01002, 1e-14);
    CHECK(m.voronoi_nvert == 81 && m.voronoi_nvface == 4, "voronoi %d %d", m.voronoi_nvert, m.voronoi_nvface);
    for (i = 0; i < 20; i++) {
        CHECK(m.mat[i] == 0 && m.body[i] == 0, "node %d sets", i + 1);
        CHECK(m.v0[3 * i] == (i < 16 ? 1000.0 : 0.0) && m.u0[3 * i] == 0.0, "node %d v0 %g", i + 1, m.v0[3 * i]);
        CHECK(m.dof[3 * i + 1] == (i < 16 ? NM_DOF_FREE : NM_DOF_FIXED), "node %d dof", i + 1);
    }
    CHECK(m.nprescribed == 0 && m.nforced == 0 && !m.has_xvol && m.vol[0] == 0.0, "bc");
    free_case(&c, &m);
}

/* A fresh case directory NAME under the test scratch holding the manual's control file
 * FIG as NMAP_Input.dat; returns the coordinate file COORD opened for writing. */
static FILE *start_manual_case(const char *name, const char *fig, const char *coord, char *dir, size_t cap)
{
    char path[1300];
    nm_test_path(dir, cap, name);
    nm_test_system("rm -rf '%s' && mkdir -p '%s' && cp %s '%s/NMAP_Input.dat'", dir, dir, fig, dir);
    snprintf(path, sizeof path, "%s/%s", dir, coord);
    return fopen(path, "w");
}

/* The elastic bar of Figures 17-29, complete: 251 x 2 x 2 nodes at spacing 0.02
 * (the geometry deduced from data.id, ../shared/docs/README.md), Figure 20's control file. */
NM_TEST(input_wavebar_case)
{
    char dir[1200], path[1300];
    FILE *fp;
    nm_casefiles f;
    nm_control c;
    nm_model m;
    int i;
    fp = start_manual_case("wavebar", MANUAL "fig20_NMAP_Input.dat", "Input_coor.dat", dir, sizeof dir);
    fprintf(fp, "1004\n");
    for (i = 0; i < 1004; i++)
        fprintf(fp, "%d %.5E %.5E %.5E\n", i + 1, 0.02 * (i / 4), 0.02 * (i % 2), 0.02 * ((i / 2) % 2));
    fprintf(fp, "18009 4\n");
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_dila.dat", dir);
    fp = fopen(path, "w");
    for (i = 0; i < 1004; i++)
        fprintf(fp, "%d 0.10020000E-01 0.10020000E-01 0.10020000E-01\n", i + 1);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_initial.dat", dir);
    fp = fopen(path, "w");
    fprintf(fp, "0 1000\n\n");
    for (i = 0; i < 1000; i++) fprintf(fp, "%d 0.10000000E+04 0.00000000E+00 0.00000000E+00\n", i + 1);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_id.dat", dir);
    fp = fopen(path, "w");
    for (i = 0; i < 1004; i++) fprintf(fp, "%d 1 1\n", i + 1);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_bound.dat", dir);
    fp = fopen(path, "w");
    fprintf(fp, "0\n");
    for (i = 0; i < 1004; i++)
        if (i < 1000) fprintf(fp, "%d %d %d %d\n", i + 1, i + 1, i + 1, i + 1);
        else fprintf(fp, "%d 0 0 0\n", i + 1);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_nforce.dat", dir);
    nm_test_write_file(path, "0\n");
    snprintf(path, sizeof path, "%s/boun.dat", dir);
    nm_test_write_file(path, "0.00000E+00 0.00000E+00 0.00000E+00\n0.20000E-01 0.00000E+00 0.00000E+00\n");
    snprintf(path, sizeof path, "%s/data.id", dir);
    nm_test_write_file(path, "1 0.100000E-05 6\n");
    CHECK(read_case(dir, &f, &c, &m) == NM_OK, "%s", nm_errmsg());
    if (m.n != 1004) return;
    CHECK(m.v0[3 * 999] == 1000.0 && m.v0[3 * 1000] == 0.0, "v0");
    CHECK(m.dof[3 * 1003] == NM_DOF_FIXED && m.dof[3 * 999 + 2] == NM_DOF_FREE, "dof");
    CHECK(m.voronoi_nvert == 18009, "nvert %d", m.voronoi_nvert);
    CHECK(f.boun[0] && f.dataid[0], "SCNI files located");
    CHECK_NEAR(m.X[3 * 1003], 5.0, 1e-15);
    free_case(&c, &m);
}

/* The Taylor bar of Figures 32-38: Figure 32's control file and model files in the
 * style of Figures 33-38, including the name Input_coord.dat and XVOL.dat (LSEMI = 1). */
NM_TEST(input_taylor_case)
{
    enum { N = 29788, NBAR = 24493 };
    char dir[1200], path[1300];
    FILE *fp;
    nm_casefiles f;
    nm_control c;
    nm_model m;
    int i;
    fp = start_manual_case("taylor", MANUAL "fig32_NMAP_Input.dat", "Input_coord.dat", dir, sizeof dir);
    fprintf(fp, "%d\n", N);
    for (i = 0; i < N; i++) {
        if (i < NBAR)
            fprintf(fp, "%d %.8E %.8E %.8E\n", i + 1, 3.6e-4 * (i % 20) - 3.5e-3, 3.6e-4 * ((i / 20) % 20) - 3.5e-3,
                    3.6e-4 * (i / 400) + 1e-5);
        else
            fprintf(fp, "%d %.8E %.8E %.8E\n", i + 1, 4e-4 * ((i - NBAR) % 73) - 1.4e-2,
                    4e-4 * ((i - NBAR) / 73) - 1.4e-2, -1.6000001e-3);
    }
    fprintf(fp, "0 0\n");
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_dila.dat", dir);
    fp = fopen(path, "w");
    for (i = 0; i < N; i++)
        fprintf(fp, "%d %.8E %.8E %.8E\n", i + 1, 2.2e-4 + 1e-9 * (i % 7), 1.9e-4, 2.4e-4);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_initial.dat", dir);
    fp = fopen(path, "w");
    fprintf(fp, "0 %d\n\n", NBAR);
    for (i = 0; i < NBAR; i++) fprintf(fp, "%d 0.00000000E+00 0.00000000E+00 -0.37300000E+03\n", i + 1);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_id.dat", dir);
    fp = fopen(path, "w");
    for (i = 0; i < N; i++) fprintf(fp, "%d %d %d\n", i + 1, i < NBAR ? 1 : 2, i < NBAR ? 1 : 2);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_bound.dat", dir);
    fp = fopen(path, "w");
    fprintf(fp, "0\n");
    for (i = 0; i < N; i++)
        if (i < NBAR) fprintf(fp, "%d %d %d %d\n", i + 1, i + 1, i + 1, i + 1);
        else fprintf(fp, "%d 0 0 0\n", i + 1);
    fclose(fp);
    snprintf(path, sizeof path, "%s/Input_nforce.dat", dir);
    nm_test_write_file(path, "0\n");
    snprintf(path, sizeof path, "%s/XVOL.dat", dir);
    fp = fopen(path, "w");
    for (i = 0; i < N; i++) fprintf(fp, "%.8E\n", 4.6656e-11);
    fclose(fp);
    CHECK(read_case(dir, &f, &c, &m) == NM_OK, "%s", nm_errmsg());
    if (m.n != N) return;
    CHECK(contains(f.coor, "Input_coord.dat"), "alias: %s", f.coor);
    CHECK(m.mat[0] == 0 && m.mat[N - 1] == 1 && m.body[NBAR] == 1 && m.body[NBAR - 1] == 0, "sets");
    CHECK(m.v0[3 * (NBAR - 1) + 2] == -373.0 && m.v0[3 * NBAR + 2] == 0.0, "v0");
    CHECK(m.has_xvol && m.vol[N - 1] == 4.6656e-11, "xvol");
    CHECK_NEAR(m.a[3 * 5], 2.5 * 1.6501 * (2.2e-4 + 5e-9), 1e-12);
    CHECK_NEAR(m.a[3 * 5 + 2], 2.5 * 1.6501 * 2.4e-4, 1e-12);
    CHECK(m.dof[3 * (N - 1)] == NM_DOF_FIXED, "wall fixed");
    free_case(&c, &m);
}

NM_TEST(input_support_spherical_and_dcjp)
{
    char dir[1200], path[1300];
    nm_casefiles f;
    nm_control c;
    nm_model m;
    /* ISPLINE 9 (quartic, spherical), IDILA 0: the radius from DCJP; input_dila.dat absent */
    bar20_case(dir, sizeof dir, "bar20_sph", NULL);
    snprintf(path, sizeof path, "%s/NMAP_Input.dat", dir);
    replace_line(path, "1                      4 1", "1 9 0 H");
    replace_line(path, "0.500000E-01", "0.01 0.03 0.02");
    snprintf(path, sizeof path, "%s/Input_dila.dat", dir);
    remove(path);
    CHECK(read_case(dir, &f, &c, &m) == NM_OK, "%s", nm_errmsg());
    if (m.n != 20) return;
    CHECK(f.dila[0] == '\0', "no dila");
    CHECK(m.dila[3 * 4 + 1] == 0.03, "dila = DCJP: %g", m.dila[3 * 4 + 1]);
    CHECK_NEAR(m.a[3 * 4 + 0], 2.5 * 1.01 * 0.03, 1e-14);
    CHECK_NEAR(m.a[3 * 4 + 2], 2.5 * 1.01 * 0.03, 1e-14);
    /* the same with a rectangular kernel of degree 3 */
    c.ispline = 3;
    nm_model_support(&m, &c);
    CHECK_NEAR(m.a[3 * 4 + 0], 2.0 * 1.01 * 0.01, 1e-14);
    CHECK_NEAR(m.a[3 * 4 + 2], 2.0 * 1.01 * 0.02, 1e-14);
    free_case(&c, &m);
    /* IDILA = 1 without input_dila.dat is an error naming the file and the directory */
    snprintf(path, sizeof path, "%s/NMAP_Input.dat", dir);
    replace_line(path, "1 9 0 H", "1 9 1 H");
    CHECK(read_case(dir, &f, &c, &m) == NM_ERR, "IDILA 1 without input_dila.dat accepted");
    check_error(dir, 0, "input_dila.dat", "IDILA = 1", NULL);
}

NM_TEST(input_bound_prescribed_and_forces)
{
    char dir[1200], path[1300];
    nm_casefiles f;
    nm_control c;
    nm_model m;
    int w0;
    bar20_case(dir, sizeof dir, "bar20_bc", NULL);
    snprintf(path, sizeof path, "%s/Input_bound.dat", dir);
    replace_line(path, "0\n1 1 1 1", "2");
    replace_line(path, "19 0 0 0", "19 -19 19 0");
    replace_line(path, "20 0 0 0", "20 -20 -20 0\n20 0.1 0 0\n19 -0.05 0 7");
    snprintf(path, sizeof path, "%s/Input_nforce.dat", dir);
    nm_test_write_file(path, "1\n5 0 0 -5.0\n");
    w0 = nm_warn_count();
    CHECK(read_case(dir, &f, &c, &m) == NM_OK, "%s", nm_errmsg());
    if (m.n != 20) return;
    CHECK(m.dof[3 * 19] == NM_DOF_PRESCRIBED && m.ubar[3 * 19] == 0.1, "node 20 x");
    CHECK(m.dof[3 * 19 + 1] == NM_DOF_FREE && m.dof[3 * 19 + 2] == NM_DOF_FIXED, "node 20 y z");
    CHECK(m.dof[3 * 18] == NM_DOF_PRESCRIBED && m.ubar[3 * 18] == -0.05 && m.dof[3 * 18 + 1] == NM_DOF_FREE,
          "node 19");
    CHECK(m.ubar[3 * 18 + 2] == 0.0, "value of a fixed dof ignored");
    CHECK(m.nprescribed == 2 && m.nforced == 1 && m.fnode[3 * 4 + 2] == -5.0, "counts");
    /* 4 from the control file, the zero prescribed value, the value of a fixed dof */
    CHECK(nm_warn_count() - w0 == 6, "warnings %d", nm_warn_count() - w0);
    snprintf(path, sizeof path, "%s/Input_bound.dat", dir);
    check_warning(path, 23, "node 19", "ignored", NULL);
    free_case(&c, &m);
    /* P disagreeing with the codes */
    replace_line(path, "2\n1 1 1 1", "3");
    CHECK(read_case(dir, &f, &c, &m) == NM_ERR, "P = 3 accepted");
    check_error(path, 1, "P", "3 nodes", "2 nodes have a negative code", NULL);
}

NM_TEST(input_initial_displacements)
{
    char dir[1200], path[1300];
    FILE *fp;
    nm_casefiles f;
    nm_control c;
    nm_model m;
    int i;
    bar20_case(dir, sizeof dir, "bar20_idis", NULL);
    snprintf(path, sizeof path, "%s/NMAP_Input.dat", dir);
    replace_line(path, "0\n# Set ID      Node Group    DISPI", "1");
    replace_line(path, "# Set ID      Node Group    DISPI", "1 1 0.001 0 -2.5E-3");
    snprintf(path, sizeof path, "%s/Input_initial.dat", dir);
    fp = fopen(path, "w");
    fprintf(fp, "16 16\n");
    for (i = 15; i >= 0; i--) fprintf(fp, "%d 0.10000E-02 0.0 -0.25000E-02\n", i + 1);
    fprintf(fp, "\n");
    for (i = 0; i < 16; i++) fprintf(fp, "%d 1000 0 0\n", i + 1);
    fclose(fp);
    CHECK(read_case(dir, &f, &c, &m) == NM_OK, "%s", nm_errmsg());
    if (m.n != 20) return;
    CHECK(m.u0[3 * 15] == 0.001 && m.u0[3 * 15 + 2] == -0.0025 && m.u0[3 * 16] == 0.0, "u0");
    CHECK(m.v0[0] == 1000.0, "v0");
    free_case(&c, &m);
    /* a node of the DISPI set missing from input_initial.dat */
    fp = fopen(path, "w");
    fprintf(fp, "15 16\n");
    for (i = 0; i < 15; i++) fprintf(fp, "%d 0.10000E-02 0.0 -0.25000E-02\n", i + 1);
    for (i = 0; i < 16; i++) fprintf(fp, "%d 1000 0 0\n", i + 1);
    fclose(fp);
    CHECK(read_case(dir, &f, &c, &m) == NM_ERR, "missing node accepted");
    snprintf(path, sizeof path, "%s/NMAP_Input.dat", dir);
    check_error(path, line_of(path, "1 1 0.001"), "node 16", "DISPI set 1", "Input_initial.dat", "regenerate", NULL);
}

/* ---------------------------------------------------------------- broken model files */

static void broken_model(const char *overlay, const char *remove_name, const char *file, int line,
                         const char *k1, const char *k2, const char *k3)
{
    char dir[1200], path[1400];
    nm_casefiles f;
    nm_control c;
    nm_model m;
    size_t mem0 = nm_mem_current();
    bar20_case(dir, sizeof dir, overlay ? overlay : remove_name, overlay);
    if (remove_name) {
        snprintf(path, sizeof path, "%s/%s", dir, remove_name);
        remove(path);
    }
    if (file) snprintf(path, sizeof path, "%s/%s", dir, file);
    else snprintf(path, sizeof path, "%s", dir);
    CHECK(read_case(dir, &f, &c, &m) == NM_ERR, "%s accepted", overlay ? overlay : remove_name);
    check_error(path, line, k1, k2, k3, NULL);
    CHECK(nm_mem_current() == mem0, "%s: leak %lu", overlay ? overlay : remove_name,
          (unsigned long)(nm_mem_current() - mem0));
}

NM_TEST(input_broken_model)
{
    broken_model("coor_truncated", NULL, "Input_coor.dat", 13, "node 13 of 20", "found the end of the file", NULL);
    broken_model("id_wrong_node", NULL, "Input_id.dat", 7, "expected 7", "found 8", "in sequence");
    broken_model("group_range", NULL, "NMAP_Input.dat", 24, "group 2", "node 21 out of range", "N = 20");
    broken_model("bound_badcode", NULL, "Input_bound.dat", 6, "node 5, code y", "-5 (prescribed)", "found 7");
    broken_model("id_inconsistent", NULL, "Input_id.dat", 18, "node 18: material set 1 here",
                 "NMAP_Input.dat:38", "material set 2");
    broken_model("initial_mismatch", NULL, "Input_initial.dat", 5, "node 3", "999", "NMAP_Input.dat:");
    broken_model("initial_extra", NULL, "Input_initial.dat", 20, "node 17", "no VELI set", "regenerate");
    broken_model(NULL, "Input_nforce.dat", NULL, 0, "missing required file input_nforce.dat", "case directory",
                 "ignoring case");
}

NM_TEST(input_locate_case_insensitive)
{
    static const char *const names[] = { "nmap_input.DAT", "INPUT_COOR.DAT", "Input_Id.dat", "input_INITIAL.dat",
                                          "Input_Bound.Dat", "INPUT_NFORCE.DAT", "xvol.dat", "BOUN.DAT", "Data.Id" };
    char dir[1200], path[1300];
    nm_casefiles f;
    size_t k;
    nm_test_path(dir, sizeof dir, "locate");
    nm_test_system("rm -rf '%s' && mkdir -p '%s'", dir, dir);
    for (k = 0; k < sizeof names / sizeof names[0]; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        nm_test_write_file(path, "0\n");
    }
    nm_clear_error();
    CHECK(nm_case_locate(dir, &f) == NM_OK, "%s", nm_errmsg());
    CHECK(contains(f.control, "nmap_input.DAT") && contains(f.coor, "INPUT_COOR.DAT") &&
          contains(f.bound, "Input_Bound.Dat") && contains(f.xvol, "xvol.dat") &&
          contains(f.dataid, "Data.Id") && f.dila[0] == '\0', "names: %s %s", f.control, f.coor);
    CHECK(strcmp(f.dir, dir) == 0, "dir");
    /* two required files missing: both named, with the directory */
    snprintf(path, sizeof path, "%s/%s", dir, names[2]);
    remove(path);
    snprintf(path, sizeof path, "%s/%s", dir, names[5]);
    remove(path);
    nm_clear_error();
    CHECK(nm_case_locate(dir, &f) == NM_ERR, "missing files accepted");
    check_error(dir, 0, "input_id.dat, input_nforce.dat", "missing required files", NULL);
    /* a directory that does not exist */
    nm_clear_error();
    CHECK(nm_case_locate("tests/data/no_such_case", &f) == NM_ERR, "no directory");
    check_error("tests/data/no_such_case", 0, "NMAP_Input.dat", NULL);
}
