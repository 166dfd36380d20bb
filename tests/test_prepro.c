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
    CHECK(t && strcmp(line_of(t, 1, b, sizeof b), "0.10000000000000000E-05") == 0, "xvol 1 '%s'", b);
    CHECK(strcmp(line_of(t, 5, b, sizeof b), "0.20000000000000000E-05") == 0, "xvol 5 '%s'", b);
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
