/* test_prepro.c - the preprocessor: number format, built-in shapes (the manual's wave
 * bar), Patran neutral and Gmsh readers against committed expected output, volumes,
 * and one clear error per kind of bad input. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "error.h"
#include "model.h"
#include "model_write.h"
#include "prepro.h"
#include "prepro_mesh.h"

#define DATA "tests/data/prepro/"

/* Run "nmap prepro MESH CONTROL -o DIR" in-process, stdout silenced. */
static int prepro(const char *mesh, const char *control, const char *dir)
{
    char *argv[6];
    int rc;
    FILE *keep;
    argv[0] = (char *)"prepro";
    argv[1] = (char *)mesh;
    argv[2] = (char *)control;
    argv[3] = (char *)"-o";
    argv[4] = (char *)dir;
    argv[5] = NULL;
    fflush(stdout);
    keep = stdout;
    stdout = fopen("/dev/null", "w");
    if (!stdout) stdout = keep;
    rc = nm_prepro_main(5, argv);
    if (stdout != keep) {
        fclose(stdout);
        stdout = keep;
    }
    return rc;
}

/* Line k (1-based) of a text into buf ("" when absent). */
static const char *line_of(const char *text, int k, char *buf, size_t cap)
{
    const char *p = text;
    size_t n;
    buf[0] = '\0';
    if (!p) return buf;
    while (--k > 0) {
        p = strchr(p, '\n');
        if (!p) return buf;
        p++;
    }
    n = strcspn(p, "\n");
    if (n >= cap) n = cap - 1;
    memcpy(buf, p, n);
    buf[n] = '\0';
    return buf;
}

static char *case_file(const char *dir, const char *name)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return nm_test_read_file(p);
}

NM_TEST(prepro_fmt_e)
{
    char b[40];
    double third = 1.0 / 3.0;
    CHECK(strcmp(nm_fmt_e(b, sizeof b, 0.501 * 0.02), "0.10020000000000000E-01") == 0, "%s", b);
    CHECK(strcmp(nm_fmt_e(b, sizeof b, 1000.0), "0.10000000000000000E+04") == 0, "%s", b);
    CHECK(strcmp(nm_fmt_e(b, sizeof b, -0.5), "-0.50000000000000000E+00") == 0, "%s", b);
    CHECK(strcmp(nm_fmt_e(b, sizeof b, 0.0), "0.00000000000000000E+00") == 0, "%s", b);
    CHECK(strcmp(nm_fmt_e(b, sizeof b, 5.0), "0.50000000000000000E+01") == 0, "%s", b);
    CHECK(strcmp(nm_fmt_e(b, sizeof b, 1e-300), "0.10000000000000000E-299") == 0, "%s", b);
    nm_fmt_e(b, sizeof b, third);
    CHECK(strtod(b, NULL) == third, "1/3 does not read back: %s", b);
    {
        volatile double big = 1e308;
        CHECK(nm_fmt_e(b, sizeof b, big * 10.0) == NULL, "inf formatted");
    }
}

NM_TEST(prepro_wavebar_shape_model)
{
    nm_mesh m;
    nm_control c;
    int i, ok = 1;
    memset(&c, 0, sizeof c);
    c.idila = 1;
    CHECK(nm_shape_read(DATA "wavebar.shape", &m) == NM_OK, "%s", nm_errmsg());
    if (m.n == 0) return;
    CHECK(m.n == 1004, "n = %d", m.n);
    CHECK(m.nelem == 250, "nelem = %d", m.nelem);
    CHECK(nm_mesh_volumes(&m) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_mesh_support(&m, &c) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_mesh_check_distinct(&m) == NM_OK, "%s", nm_errmsg());
    CHECK(fabs(nm_mesh_total_volume(&m) - 2.0e-3) <= 1e-12 * 2.0e-3, "volume %.17g",
          nm_mesh_total_volume(&m));
    CHECK_NEAR(m.vol[0], 1.0e-6, 1e-15);
    CHECK_NEAR(m.vol[4], 2.0e-6, 1e-15);
    CHECK_NEAR(m.vol[1003], 1.0e-6, 1e-15);
    for (i = 1000; i < 1004; i++) {
        CHECK(m.X[3 * i] == 5.0, "node %d x = %.17g", i + 1, m.X[3 * i]);
        CHECK(m.dof[3 * i] == NM_DOF_FIXED && m.dof[3 * i + 1] == NM_DOF_FIXED
              && m.dof[3 * i + 2] == NM_DOF_FIXED, "node %d not fixed", i + 1);
    }
    for (i = 0; i < 1000; i++)
        if (m.X[3 * i] == 5.0 || m.dof[3 * i] != NM_DOF_FREE) ok = 0;
    CHECK(ok, "a node below 1001 is at x = 5 or constrained");
    ok = 1;
    for (i = 0; i < 3 * m.n; i++)
        if (fabs(m.dila[i] - 0.01002) > 1e-15) ok = 0;
    CHECK(ok, "a support size differs from 0.01002");
    /* node = (ix*NY + iy)*NZ + iz + 1 */
    CHECK(m.X[3 * 1] == 0.0 && m.X[3 * 1 + 1] == 0.0 && m.X[3 * 1 + 2] == 0.02, "node 2 at z = 0.02");
    CHECK(m.X[3 * 4] == 0.02, "node 5 at x = 0.02: %.17g", m.X[3 * 4]);
    nm_mesh_free(&m);
}

NM_TEST(prepro_wavebar_case_files)
{
    char dir[512], b[256];
    char *t;
    nm_test_path(dir, sizeof dir, "prepro_wavebar_snni");
    CHECK(prepro(DATA "wavebar.shape", DATA "wavebar_snni_input.dat", dir) == 0, "%s", nm_errmsg());
    t = case_file(dir, "input_coor.dat");
    CHECK(t && strcmp(line_of(t, 1, b, sizeof b), "1004") == 0, "coor line 1 '%s'", b);
    CHECK(strcmp(line_of(t, 1002, b, sizeof b),
                 "1001 0.50000000000000000E+01 0.00000000000000000E+00 0.00000000000000000E+00") == 0,
          "coor node 1001 '%s'", b);
    CHECK(strcmp(line_of(t, 1005, b, sizeof b),
                 "1004 0.50000000000000000E+01 0.20000000000000000E-01 0.20000000000000000E-01") == 0,
          "coor node 1004 '%s'", b);
    CHECK(strcmp(line_of(t, 1006, b, sizeof b), "0 0") == 0, "coor last line '%s'", b);
    free(t);
    t = case_file(dir, "input_dila.dat");
    CHECK(t && strcmp(line_of(t, 1004, b, sizeof b),
                      "1004 0.10020000000000000E-01 0.10020000000000000E-01 0.10020000000000000E-01") == 0,
          "dila node 1004 '%s'", b);
    free(t);
    t = case_file(dir, "input_bound.dat");
    CHECK(t && strcmp(line_of(t, 1, b, sizeof b), "0") == 0, "bound line 1 '%s'", b);
    CHECK(strcmp(line_of(t, 1001, b, sizeof b), "1000 1000 1000 1000") == 0, "bound 1000 '%s'", b);
    CHECK(strcmp(line_of(t, 1002, b, sizeof b), "1001 0 0 0") == 0, "bound 1001 '%s'", b);
    CHECK(strcmp(line_of(t, 1005, b, sizeof b), "1004 0 0 0") == 0, "bound 1004 '%s'", b);
    free(t);
    t = case_file(dir, "input_initial.dat");
    CHECK(t && strcmp(line_of(t, 1, b, sizeof b), "0 1000") == 0, "initial line 1 '%s'", b);
    CHECK(strcmp(line_of(t, 2, b, sizeof b), "") == 0, "initial line 2 '%s'", b);
    CHECK(strcmp(line_of(t, 3, b, sizeof b),
                 "1 0.10000000000000000E+04 0.00000000000000000E+00 0.00000000000000000E+00") == 0,
          "initial node 1 '%s'", b);
    CHECK(strcmp(line_of(t, 1002, b, sizeof b),
                 "1000 0.10000000000000000E+04 0.00000000000000000E+00 0.00000000000000000E+00") == 0,
          "initial node 1000 '%s'", b);
    CHECK(strcmp(line_of(t, 1003, b, sizeof b), "") == 0, "initial has more than 1000 rows");
    free(t);
    t = case_file(dir, "input_id.dat");
    CHECK(t && strcmp(line_of(t, 1004, b, sizeof b), "1004 1 1") == 0, "id 1004 '%s'", b);
    free(t);
    t = case_file(dir, "input_nforce.dat");
    CHECK(t && strcmp(t, "0\n") == 0, "nforce '%s'", t ? t : "(missing)");
    free(t);
    t = case_file(dir, "XVOL.dat");
    /* the cell volumes 1e-6 (end nodes) and 2e-6, up to rounding in 0.02^3 */
    CHECK(t && fabs(strtod(line_of(t, 1, b, sizeof b), NULL) - 1e-6) <= 1e-15 * 1e-6 * 100, "xvol 1 '%s'", b);
    CHECK(fabs(strtod(line_of(t, 5, b, sizeof b), NULL) - 2e-6) <= 1e-15 * 2e-6 * 100, "xvol 5 '%s'", b);
    CHECK(strncmp(line_of(t, 5, b, sizeof b), "0.2000000000000", 15) == 0, "xvol 5 format '%s'", b);
    free(t);
    t = case_file(dir, "input_fem.dat");
    CHECK(t && strcmp(line_of(t, 1, b, sizeof b), "250 8") == 0, "fem line 1 '%s'", b);
    CHECK(strcmp(line_of(t, 2, b, sizeof b), "1 1 5 7 3 2 6 8 4") == 0, "fem element 1 '%s'", b);
    free(t);
    t = case_file(dir, "NMAP_Input.dat");
    {
        char *src = nm_test_read_file(DATA "wavebar_snni_input.dat");
        CHECK(t && src && strcmp(t, src) == 0, "control file not copied verbatim");
        free(src);
    }
    free(t);
}

/* ---------------------------------------------------------------- SCNI and the solver's reader */

#include "cells.h"

NM_TEST(prepro_wavebar_scni_cells)
{
    char dir[512], boun[600], dataid[600], b[256];
    char *t;
    nm_cells cells;
    int nvert = 0, nvface = 0;
    nm_test_path(dir, sizeof dir, "prepro_wavebar_scni");
    CHECK(prepro(DATA "wavebar.shape", DATA "wavebar_input.dat", dir) == 0, "%s", nm_errmsg());
    t = case_file(dir, "input_coor.dat");
    CHECK(t != NULL, "no input_coor.dat");
    if (!t) return;
    CHECK(sscanf(line_of(t, 1006, b, sizeof b), "%d %d", &nvert, &nvface) == 2 && nvert > 0 &&
          nvface >= 3, "last line '%s'", b);
    free(t);
    t = case_file(dir, "XVOL.dat");
    CHECK(t == NULL, "XVOL.dat written for SCNI");
    free(t);
    snprintf(boun, sizeof boun, "%s/boun.dat", dir);
    snprintf(dataid, sizeof dataid, "%s/data.id", dir);
    memset(&cells, 0, sizeof cells);
    CHECK(nm_cells_read(boun, dataid, 1004, nvert, nvface, &cells) == NM_OK, "%s", nm_errmsg());
    CHECK(fabs(nm_cells_total_volume(&cells) - 2.0e-3) <= 1e-12 * 2.0e-3, "cell volume %.17g",
          nm_cells_total_volume(&cells));
    CHECK(cells.ncell == 1004, "ncell %d", cells.ncell);
    nm_cells_free(&cells);
}

/* The solver's reader accepts what prepro writes (SCNI wave bar, SNNI blocks). */
NM_TEST(prepro_output_reads_back)
{
    static const char *cases[] = {"prepro_wavebar_scni", "prepro_wavebar_snni", "prepro_block_hex.neu",
                                  "prepro_block_tet41.msh"};
    static const char *mesh[] = {"wavebar.shape", "wavebar.shape", "block_hex.neu", "block_tet41.msh"};
    static const char *ctl[] = {"wavebar_input.dat", "wavebar_snni_input.dat", "block_hex_input.dat",
                                "block_tet_input.dat"};
    int k;
    for (k = 0; k < 4; k++) {
        char dir[512], mp[256], cp[256];
        nm_casefiles f;
        nm_control c;
        nm_model m;
        nm_test_path(dir, sizeof dir, cases[k]);
        snprintf(mp, sizeof mp, DATA "%s", mesh[k]);
        snprintf(cp, sizeof cp, DATA "%s", ctl[k]);
        nm_clear_error();
        CHECK(prepro(mp, cp, dir) == 0, "%s: %s", mesh[k], nm_errmsg());
        memset(&m, 0, sizeof m);
        memset(&c, 0, sizeof c);
        CHECK(nm_case_locate(dir, &f) == NM_OK && nm_control_read(f.control, &c) == NM_OK &&
              nm_model_read(&f, &c, &m) == NM_OK, "%s: %s", mesh[k], nm_errmsg());
        CHECK(m.n == (k < 2 ? 1004 : 12), "%s: n = %d", mesh[k], m.n);
        CHECK(m.has_xvol == (k != 0), "%s: has_xvol %d", mesh[k], m.has_xvol);
        nm_model_free(&m);
        nm_control_free(&c);
    }
}

/* ---------------------------------------------------------------- meshes, byte for byte */

static void compare_case(const char *dir, const char *expected_dir, const char *control)
{
    static const char *files[] = {"input_coor.dat", "input_dila.dat", "input_id.dat",
                                  "input_initial.dat", "input_bound.dat", "input_nforce.dat",
                                  "input_fem.dat", "XVOL.dat"};
    size_t k;
    char *got, *want;
    for (k = 0; k < sizeof files / sizeof files[0]; k++) {
        char p[600];
        snprintf(p, sizeof p, "%s/%s", expected_dir, files[k]);
        want = nm_test_read_file(p);
        got = case_file(dir, files[k]);
        CHECK(want && got && strcmp(want, got) == 0, "%s/%s differs from %s", dir, files[k], p);
        free(want);
        free(got);
    }
    want = nm_test_read_file(control);
    got = case_file(dir, "NMAP_Input.dat");
    CHECK(want && got && strcmp(want, got) == 0, "%s/NMAP_Input.dat is not the control file", dir);
    free(want);
    free(got);
}

static void mesh_case(const char *mesh, const char *kind)
{
    char dir[512], mp[256], cp[256], ep[256];
    nm_test_path(dir, sizeof dir, mesh);
    snprintf(mp, sizeof mp, DATA "%s", mesh);
    snprintf(cp, sizeof cp, DATA "block_%s_input.dat", kind);
    snprintf(ep, sizeof ep, DATA "expected/block_%s", kind);
    nm_clear_error();
    CHECK(prepro(mp, cp, dir) == 0, "%s: %s", mesh, nm_errmsg());
    compare_case(dir, ep, cp);
}

NM_TEST(prepro_patran_hex8_expected) { mesh_case("block_hex.neu", "hex"); }
NM_TEST(prepro_patran_tet4_expected) { mesh_case("block_tet.neu", "tet"); }
NM_TEST(prepro_gmsh22_hex8_expected) { mesh_case("block_hex22.msh", "hex"); }
NM_TEST(prepro_gmsh22_tet4_expected) { mesh_case("block_tet22.msh", "tet"); }
NM_TEST(prepro_gmsh41_hex8_expected) { mesh_case("block_hex41.msh", "hex"); }
NM_TEST(prepro_gmsh41_tet4_expected) { mesh_case("block_tet41.msh", "tet"); }

/* Nodal volumes sum to the mesh volume (the block's 2, the wave bar's 2e-3). */
NM_TEST(prepro_volumes_sum_to_mesh_volume)
{
    static const char *mesh[] = {"block_hex.neu", "block_tet.neu", "block_hex22.msh",
                                 "block_tet41.msh", "wavebar.shape"};
    int k;
    for (k = 0; k < 5; k++) {
        char mp[256];
        nm_mesh m;
        double want = k < 4 ? 2.0 : 2.0e-3, v;
        snprintf(mp, sizeof mp, DATA "%s", mesh[k]);
        CHECK(nm_mesh_read(mp, &m) == NM_OK && nm_mesh_volumes(&m) == NM_OK, "%s: %s", mesh[k],
              nm_errmsg());
        v = nm_mesh_total_volume(&m);
        CHECK(fabs(v - want) <= 1e-12 * want, "%s: volume %.17g, expected %g", mesh[k], v, want);
        nm_mesh_free(&m);
    }
}

/* ---------------------------------------------------------------- errors */

/* Write the lines of src for which keep(lineno, line) is true, then extra. */
static const char *variant(const char *src, const char *name, int first_dropped, int last_dropped,
                           const char *insert_before_99, int cut_after)
{
    static char out[600];
    char *text = nm_test_read_file(src);
    FILE *f;
    const char *p;
    int ln = 0;
    nm_test_path(out, sizeof out, name);
    f = fopen(out, "w");
    if (!text || !f) {
        free(text);
        if (f) fclose(f);
        return out;
    }
    for (p = text; *p;) {
        size_t n = strcspn(p, "\n");
        ln++;
        if (cut_after > 0 && ln > cut_after) break;
        if (insert_before_99 && strncmp(p, "99 ", 3) == 0) fputs(insert_before_99, f);
        if (ln < first_dropped || ln > last_dropped) {
            fwrite(p, 1, n, f);
            fputc('\n', f);
        }
        p += n;
        if (*p) p++;
    }
    fclose(f);
    free(text);
    return out;
}

static void expect_error(const char *mesh, const char *what, const char *s1, const char *s2)
{
    nm_mesh m;
    int rc;
    nm_clear_error();
    rc = nm_mesh_read(mesh, &m);
    if (rc == NM_OK) {
        rc = nm_mesh_volumes(&m);
        if (rc != NM_OK) nm_mesh_free(&m);
    }
    CHECK(rc != NM_OK, "%s: accepted", what);
    if (rc == NM_OK) {
        nm_mesh_free(&m);
        return;
    }
    CHECK(strstr(nm_errmsg(), s1) != NULL, "%s: message '%s' lacks '%s'", what, nm_errmsg(), s1);
    if (s2) CHECK(strstr(nm_errmsg(), s2) != NULL, "%s: message '%s' lacks '%s'", what, nm_errmsg(), s2);
}

#define TET_PACKET \
    " 2       3       5       2       0       0       0       0       0\n" \
    "       4       0       1       0 0.000000000E+00 0.000000000E+00 0.000000000E+00\n" \
    "     101     102     104     107\n"
#define UNDEF_PACKET \
    " 2       3       8       2       0       0       0       0       0\n" \
    "       8       0       1       0 0.000000000E+00 0.000000000E+00 0.000000000E+00\n" \
    "     101     102     105     104     107     108     111     999\n"

NM_TEST(prepro_patran_errors)
{
    /* block_hex.neu: lines 1-4 title and summary, 5-40 the 12 node packets, 41-43 a
     * material packet, 44-49 the two elements, then loads, the last line is packet 99. */
    expect_error(variant(DATA "block_hex.neu", "mixed.neu", 0, -1, TET_PACKET, 0), "mixed elements",
                 "cannot be jointly used in a single model", "mixed.neu:");
    expect_error(variant(DATA "block_hex.neu", "nonodes.neu", 5, 40, NULL, 0), "no node packets",
                 "no node packets (type 01)", NULL);
    expect_error(variant(DATA "block_hex.neu", "undef.neu", 0, -1, UNDEF_PACKET, 0), "undefined node",
                 "references node 999, which is not defined", "undef.neu:");
    expect_error(variant(DATA "block_hex.neu", "trunc.neu", 0, -1, NULL, 45), "truncated in a packet",
                 "truncated file: it ends inside packet 02", "trunc.neu:45:");
    expect_error(variant(DATA "block_hex.neu", "trunc99.neu", 0, -1, NULL, 49), "no end packet",
                 "without the end packet 99", NULL);
}

NM_TEST(prepro_patran_malformed_cards)
{
    char p[512];
    const char *hdr = "25       0       0       1       0       0       0       0       0\ntitle\n";
    nm_test_path(p, sizeof p, "bad_coord.neu");
    nm_test_write_file(p, "25       0       0       1       0       0       0       0       0\ntitle\n"
                          " 1       1       0       2       0       0       0       0       0\n"
                          " 0.000000000E+00 0.0000x0000E+00 0.000000000E+00\n"
                          "1G       6       0       0  000000\n");
    expect_error(p, "bad coordinate", "bad_coord.neu:4: node Y", "columns 17-32");
    nm_test_path(p, sizeof p, "bad_header.neu");
    nm_test_write_file(p, hdr);
    {
        FILE *f = fopen(p, "a");
        if (f) {
            fputs(" 1       1       0       Z       0       0       0       0       0\n", f);
            fclose(f);
        }
    }
    expect_error(p, "bad header", "bad_header.neu:3:", "KC");
    nm_test_path(p, sizeof p, "bad_flags.neu");
    nm_test_write_file(p, "25       0       0       1       0       0       0       0       0\ntitle\n"
                          " 8       1       1       2       0       0       0       0       0\n"
                          "       0002000\n"
                          " 0.000000000E+00\n");
    expect_error(p, "bad flags", "bad_flags.neu:4:", "ICOMP");
    /* fields that touch (no blank between E16.9 numbers) are read by columns */
    nm_test_path(p, sizeof p, "touching.neu");
    nm_test_write_file(p, "25       0       0       1       0       0       0       0       0\ntitle\n"
                          " 1       1       0       2       0       0       0       0       0\n"
                          "-1.000000000E+001.0000000000E+00-2.000000000E+00\n"
                          "1G       6       0       0  000000\n"
                          "99       0       0       1       0       0       0       0       0\n");
    expect_error(p, "nodes without elements", "no HEX8 or TET4 element packets", NULL);
}

NM_TEST(prepro_gmsh_errors)
{
    char p[512];
    /* block_hex22.msh: line 24 is $Elements; mixed: a tet among the hexes */
    expect_error(variant(DATA "block_hex22.msh", "trunc22.msh", 0, -1, NULL, 27), "truncated gmsh",
                 "truncated file: it ends inside $Elements", NULL);
    expect_error(variant(DATA "block_tet41.msh", "trunc41.msh", 0, -1, NULL, 30), "truncated gmsh 4.1",
                 "truncated file: it ends inside $Nodes", NULL);
    nm_test_path(p, sizeof p, "mixed.msh");
    nm_test_write_file(p, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n9\n1 0 0 0\n2 1 0 0\n3 1 1 0\n"
                          "4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n9 0 0 2\n$EndNodes\n"
                          "$Elements\n2\n1 5 2 1 1 1 2 3 4 5 6 7 8\n2 4 2 1 1 5 6 8 9\n$EndElements\n");
    expect_error(p, "mixed gmsh", "mixed.msh:19: element 2 is TET4 but element 1 (line 18) is HEX8",
                 "cannot be jointly used");
    nm_test_path(p, sizeof p, "undef.msh");
    nm_test_write_file(p, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n"
                          "4 0 1 0\n$EndNodes\n$Elements\n1\n1 4 2 1 1 1 2 3 7\n$EndElements\n");
    expect_error(p, "undefined gmsh node", "undef.msh:13: element 1 references node 7", NULL);
    nm_test_path(p, sizeof p, "nonodes.msh");
    nm_test_write_file(p, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Elements\n0\n$EndElements\n");
    expect_error(p, "no $Nodes", "no $Nodes section", NULL);
    nm_test_path(p, sizeof p, "novol.msh");
    nm_test_write_file(p, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n0 0 0 0\n$EndNodes\n"
                          "$Elements\n0 0 0 0\n$EndElements\n");
    expect_error(p, "no volume elements", "no volume elements", "Physical Volume");
    nm_test_path(p, sizeof p, "badname.msh");
    nm_test_write_file(p, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 1 \"disp_q=1\"\n"
                          "$EndPhysicalNames\n");
    expect_error(p, "bad bc name", "badname.msh:6: physical group \"disp_q=1\"", NULL);
    nm_test_path(p, sizeof p, "v40.msh");
    nm_test_write_file(p, "$MeshFormat\n4 0 8\n$EndMeshFormat\n");
    expect_error(p, "version 4.0", "v40.msh:2: MSH version 4 is not supported", NULL);
    nm_test_path(p, sizeof p, "tet10.msh");
    nm_test_write_file(p, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n"
                          "$Elements\n1\n1 11 2 1 1 1 1 1 1 1 1 1 1 1 1\n$EndElements\n");
    expect_error(p, "tet10", "tet10.msh:10: element 1: element type 11 is not supported", NULL);
}

/* ---------------------------------------------------------------- shapes */

static int shape_model(const char *name, const char *text, nm_mesh *m)
{
    char p[512];
    nm_control c;
    memset(&c, 0, sizeof c);
    c.idila = 1;
    nm_test_path(p, sizeof p, name);
    nm_test_write_file(p, text);
    nm_clear_error();
    if (nm_shape_read(p, m)) return NM_ERR;
    if (nm_mesh_volumes(m) || nm_mesh_support(m, &c) || nm_mesh_check_distinct(m)) {
        nm_mesh_free(m);
        return NM_ERR;
    }
    return NM_OK;
}

NM_TEST(prepro_shapes_cylinder_sphere_plate)
{
    nm_mesh m;
    const double pi = 3.14159265358979323846;
    int i, ok;
    CHECK(shape_model("cyl.shape", "cylinder 0 0 0 0.391 2.346 4 25\n", &m) == NM_OK, "%s", nm_errmsg());
    if (m.n) {
        /* per layer 1 + sum round(2 pi k), k = 1..4: 1 + 6 + 13 + 19 + 25 */
        CHECK(m.n == 25 * 64, "cylinder nodes %d", m.n);
        CHECK(fabs(nm_mesh_total_volume(&m) - pi * 0.391 * 0.391 * 2.346) <= 1e-12 * 1.2,
              "cylinder volume %.17g", nm_mesh_total_volume(&m));
        ok = 1;
        for (i = 0; i < m.n; i++)
            if (hypot(m.X[3 * i], m.X[3 * i + 1]) > 0.391 * (1 + 1e-12)) ok = 0;
        CHECK(ok, "a cylinder node outside R");
        CHECK_NEAR(m.dila[2], 0.501 * 2.346 / 24, 1e-15);
        nm_mesh_free(&m);
    }
    CHECK(shape_model("sph.shape", "sphere 1 2 3 0.5 8\n", &m) == NM_OK, "%s", nm_errmsg());
    if (m.n) {
        CHECK(fabs(nm_mesh_total_volume(&m) - 4.0 / 3.0 * pi * 0.125) <= 1e-12, "sphere volume %.17g",
              nm_mesh_total_volume(&m));
        CHECK_NEAR(m.dila[0], 0.501 * 0.125, 1e-15);
        nm_mesh_free(&m);
    }
    CHECK(shape_model("plate.shape", "plate 0 0 0 0.3 0.2 0.01 0.05\nfix x=0 xyz\nfix x=0.3 xyz\n"
                      "force node=20 z -7.5\n", &m) == NM_OK, "%s", nm_errmsg());
    if (m.n) {
        CHECK(m.n == 7 * 5 * 2, "plate nodes %d", m.n);
        CHECK(fabs(nm_mesh_total_volume(&m) - 0.3 * 0.2 * 0.01) <= 1e-12 * 6e-4, "plate volume");
        CHECK(m.has_force[19] && m.fnode[3 * 19 + 2] == -7.5, "force on node 20");
        CHECK(m.dof[0] == NM_DOF_FIXED && m.dof[3 * (m.n - 1)] == NM_DOF_FIXED, "plate ends fixed");
        nm_mesh_free(&m);
    }
    /* two shapes: the second numbered after the first */
    CHECK(shape_model("two.shape", "box 0 0 0 1 1 1 2 2 2\nbox 2 0 0 3 1 1 3 3 3\ndisp x=3 x 0.25\n",
                      &m) == NM_OK, "%s", nm_errmsg());
    if (m.n) {
        CHECK(m.n == 8 + 27 && m.nrange == 2 && m.range[1].first == 8, "two boxes: n %d", m.n);
        CHECK(m.X[3 * 8] == 2.0 && m.dof[3 * 34] == NM_DOF_PRESCRIBED && m.ubar[3 * 34] == 0.25,
              "second box");
        CHECK(fabs(nm_mesh_total_volume(&m) - 2.0) <= 2e-12, "two boxes volume");
        nm_mesh_free(&m);
    }
}

NM_TEST(prepro_shapes_jitter)
{
    nm_mesh a, b;
    int i, moved = 0, boundary_moved = 0;
    CHECK(shape_model("lat.shape", "box 0 0 0 1 1 1 6 6 6\n", &a) == NM_OK, "%s", nm_errmsg());
    CHECK(shape_model("jit.shape", "box 0 0 0 1 1 1 6 6 6\njitter 0.3 7\n", &b) == NM_OK, "%s", nm_errmsg());
    if (!a.n || !b.n) return;
    for (i = 0; i < a.n; i++) {
        int k, on = 0, d = 0;
        for (k = 0; k < 3; k++) {
            on |= a.X[3 * i + k] == 0.0 || a.X[3 * i + k] == 1.0;
            d |= a.X[3 * i + k] != b.X[3 * i + k];
            if (fabs(a.X[3 * i + k] - b.X[3 * i + k]) > 0.3 * 0.2 + 1e-15) boundary_moved = 1;
        }
        if (on && d) boundary_moved = 1;
        moved += d;
    }
    CHECK(moved == 64, "moved %d interior nodes, expected 64", moved);
    CHECK(!boundary_moved, "a boundary node moved or a node moved too far");
    CHECK(fabs(nm_mesh_total_volume(&b) - 1.0) <= 1e-12, "jittered volume %.17g", nm_mesh_total_volume(&b));
    nm_mesh_free(&a);
    nm_mesh_free(&b);
}

NM_TEST(prepro_shape_errors)
{
    nm_mesh m;
    CHECK(shape_model("e1.shape", "# comment\nbox 0 0 0 1 1 1 2 2\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e1.shape:2: box: expected 9 values") != NULL, "%s", nm_errmsg());
    CHECK(shape_model("e2.shape", "box 0 0 0 1 1 1 2 2 2\ncone 1 2 3\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e2.shape:2: unknown keyword 'cone'") != NULL, "%s", nm_errmsg());
    CHECK(shape_model("e3.shape", "box 0 0 0 1 1 1 2 2 2\nfix x=5 xyz\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e3.shape:2: selector x=5 matches no node") != NULL, "%s", nm_errmsg());
    CHECK(shape_model("e4.shape", "box 0 0 0 1 1 1 2 2 2\nfix x=0 xq\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e4.shape:2: fix: expected components") != NULL, "%s", nm_errmsg());
    CHECK(shape_model("e5.shape", "box 0 0 0 1 1 1 2 2 2\nbox 1 0 0 2 1 1 2 2 2\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "same coordinates") != NULL, "%s", nm_errmsg());
    CHECK(shape_model("e6.shape", "box 0 0 0 1 1 1 2 2 2\nfix x=0 x\ndisp x=0 x 0.5\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e6.shape:3: node 1") != NULL, "%s", nm_errmsg());
    CHECK(shape_model("e7.shape", "jitter 0.1 1\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e7.shape:1: jitter: expected a shape line before it") != NULL, "%s",
          nm_errmsg());
    CHECK(shape_model("e8.shape", "box 0 0 0 1 1 1 2 2 2\njitter 0.6 1\n", &m) != NM_OK &&
          strstr(nm_errmsg(), "e8.shape:2: jitter: expected 0 <= FRACTION < 0.5") != NULL, "%s",
          nm_errmsg());
}

NM_TEST(prepro_cli_errors)
{
    char dir[512];
    char *argv[3];
    nm_test_path(dir, sizeof dir, "prepro_cli");
    argv[0] = (char *)"prepro";
    argv[1] = (char *)"--bogus";
    argv[2] = NULL;
    CHECK(nm_prepro_main(2, argv) == 1, "unknown option accepted");
    {
        FILE *keep = stdout;
        fflush(stdout);
        stdout = fopen("/dev/null", "w");
        if (!stdout) stdout = keep;
        argv[1] = (char *)"--help";
        CHECK(nm_prepro_main(2, argv) == 0, "--help fails");
        if (stdout != keep) {
            fclose(stdout);
            stdout = keep;
        }
    }
    CHECK(prepro(DATA "block_hex.neu", DATA "block_tet_input.dat", dir) == 1, "CMESH mismatch accepted");
    CHECK(strstr(nm_errmsg(), "CMESH") != NULL && strstr(nm_errmsg(), "'H'") != NULL, "%s", nm_errmsg());
    CHECK(prepro(DATA "block_hex.txt", DATA "block_hex_input.dat", dir) == 1, "unknown extension");
    CHECK(strstr(nm_errmsg(), "unknown mesh file kind") != NULL, "%s", nm_errmsg());
    /* groups naming nodes beyond the model */
    CHECK(prepro(DATA "block_hex.neu", DATA "wavebar_snni_input.dat", dir) == 1, "group range accepted");
    CHECK(strstr(nm_errmsg(), "names node 13, but the model has nodes 1..12") != NULL, "%s", nm_errmsg());
}
