/* test_compare.c - `nmap compare` (src/compare.c): its reader on buffers (ASCII counted
 * tables, NodalMass, history.csv, the binary layout, truncations), and the command on a
 * real run: the same run is identical, a perturbed copy names the node and the step, a
 * truncated file is refused with file and line, two builds (-O0 and the default) of the
 * wave bar compare identical.  The crash regressions found by fuzzing are at the end
 * (tests/fuzz/README). */
#include <stdlib.h>
#include <string.h>
#include "compare.h"
#include "error.h"
#include "harness.h"
#include "platform.h"

static char *run_capture(const char *args, int *rc)
{
    char out[512];
    snprintf(out, sizeof out, "%s/compare_out.txt", nm_test_tmpdir);
    *rc = nm_test_system("%s compare %s > %s 2>&1", nm_test_nmap, args, out);
    return nm_test_read_file(out);
}

NM_TEST(compare_reader_counted_table_and_refusals)
{
    nm_table t;
    const char *ok = "         2\n         1  1.0E+00  2.0D+00\n         2 -3.5E-01  4.0E+00\n";
    CHECK(nm_table_parse("A.OUT", ok, strlen(ok), &t) == NM_OK, "%s", nm_errmsg());
    CHECK(t.nrow == 2 && t.ncol == 2 && t.node[1] == 2 && t.v[2] == -0.35 && t.v[1] == 2.0, "rows %d cols %d", t.nrow, t.ncol);
    nm_table_free(&t);
    nm_clear_error();
    {   /* a row cut short, a missing row, no end of line, a bad number */
        const char *bad[4] = {"2\n1 1.0 2.0\n2 3.0\n", "3\n1 1.0 2.0\n2 3.0 4.0\n", "2\n1 1.0 2.0\n2 3.0 4.",
                              "2\n1 1.0 2.0\n2 3.0 x4.0\n"};
        const char *want[4] = {"A.OUT:3:", "A.OUT:3:", "A.OUT:3:", "A.OUT:3:"};
        int k;
        for (k = 0; k < 4; k++) {
            CHECK(nm_table_parse("A.OUT", bad[k], strlen(bad[k]), &t) == NM_ERR, "case %d accepted", k);
            CHECK(strstr(nm_errmsg(), want[k]) != NULL, "case %d: %s", k, nm_errmsg());
            nm_clear_error();
        }
    }
    {   /* NodalMass (no count, no node column) and history.csv (a header line, commas) */
        const char *mass = " 1.0E+00\n 2.5E+00\n", *hist = "step,time,dt,kinetic\n0,0,1e-8,3.5\n10,1e-7,1e-8,3.4\n";
        CHECK(nm_table_parse("NodalMass.OUT", mass, strlen(mass), &t) == NM_OK && t.nrow == 2 && t.ncol == 1 &&
              t.v[1] == 2.5, "%s", nm_errmsg());
        nm_table_free(&t);
        CHECK(nm_table_parse("history.csv", hist, strlen(hist), &t) == NM_OK && t.nrow == 2 && t.ncol == 4 &&
              t.v[7] == 3.4, "%s", nm_errmsg());
        nm_table_free(&t);
    }
    {   /* binary DISP layout: 1 node, 10 columns; then cut one byte short */
        unsigned char b[20 + 76];
        int i;
        memset(b, 0, sizeof b);
        memcpy(b, "NMAPDISP", 8);
        b[8] = 1; b[12] = 10; b[16] = 1; b[20] = 1;
        for (i = 0; i < 8; i++) b[24 + i] = i == 7 ? 0x3f : (i == 6 ? 0xf0 : 0);   /* x = 1.0 */
        CHECK(nm_table_parse("D.OUT", (const char *)b, sizeof b, &t) == NM_OK && t.nrow == 1 && t.ncol == 9 &&
              t.v[0] == 1.0 && t.node[0] == 1, "%s", nm_errmsg());
        nm_table_free(&t);
        CHECK(nm_table_parse("D.OUT", (const char *)b, sizeof b - 1, &t) == NM_ERR && strstr(nm_errmsg(), "truncated"),
              "%s", nm_errmsg());
        nm_clear_error();
    }
}

/* The manual's wave bar, 300 steps with outputs at 0, 100, 200, 300. */
static int wave_run(const char *nmap, const char *out)
{
    return nm_test_system("%s --quiet --no-vtk --max-steps 300 -o %s %s/cmpbar > %s.log 2>&1", nmap, out,
                          nm_test_tmpdir, out);
}

static int make_bar(void)
{
    nm_test_system("rm -rf %s/cmpbar", nm_test_tmpdir);
    if (nm_test_system("%s prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o %s/cmpbar > /dev/null 2>&1",
                       nm_test_nmap, nm_test_tmpdir) != 0)
        return -1;
    return nm_test_system("sed -i 's/^1000          1 1 1 1 1 0 0$/100 1 1 1 1 1 0 0/' %s/cmpbar/NMAP_Input.dat", nm_test_tmpdir);
}

NM_TEST(compare_same_run_perturbed_copy_and_truncated_file)
{
    char a[512], b[512], args[1200], *t;
    int rc;
    CHECK(make_bar() == 0, "prepro failed");
    snprintf(a, sizeof a, "%s/cmp_a", nm_test_tmpdir);
    snprintf(b, sizeof b, "%s/cmp_b", nm_test_tmpdir);
    CHECK(wave_run(nm_test_nmap, a) == 0, "run failed (see %s.log)", a);
    /* the same run */
    snprintf(args, sizeof args, "%s %s", a, a);
    t = run_capture(args, &rc);
    CHECK(rc == 0 && t && strstr(t, "IDENTICAL"), "rc %d: %s", rc, t ? t : "");
    free(t);
    /* node 17's sigma_xx in SIGEP_200.OUT changed in its 10th significant digit */
    nm_test_system("rm -rf %s && cp -r %s %s", b, a, b);
    CHECK(nm_test_system("awk 'NR == 18 { $2 = sprintf(\"%%.16E\", $2 * (1 + 1e-9)) } { print }' %s/SIGEP_200.OUT > %s/x && "
                         "mv %s/x %s/SIGEP_200.OUT", a, b, b, b) == 0, "perturbing failed");
    snprintf(args, sizeof args, "%s %s", a, b);
    t = run_capture(args, &rc);
    CHECK(rc == 1 && t && strstr(t, "first at output step 200") && strstr(t, "SIGEP_200.OUT, field sxx, node 17"),
          "rc %d: %s", rc, t ? t : "");
    free(t);
    /* within a tolerance that covers the change */
    snprintf(args, sizeof args, "--rtol 1e-8 %s %s", a, b);
    t = run_capture(args, &rc);
    CHECK(rc == 0, "rc %d: %s", rc, t ? t : "");
    free(t);
    /* truncated in the middle of row 40 */
    nm_test_system("head -c 5000 %s/DISP_100.OUT > %s/x && mv %s/x %s/DISP_100.OUT", a, b, b, b);
    snprintf(args, sizeof args, "%s %s", a, b);
    t = run_capture(args, &rc);
    CHECK(rc == 2 && t && strstr(t, "DISP_100.OUT:26:") && strstr(t, "truncated"), "rc %d: %s", rc, t ? t : "");
    free(t);
    /* a row missing at the end */
    nm_test_system("cp %s/DISP_100.OUT %s/ && sed -i '$d' %s/DISP_100.OUT", a, b, b);
    t = run_capture(args, &rc);
    CHECK(rc == 2 && t && strstr(t, "DISP_100.OUT:1004:") && strstr(t, "1003 of the 1004 rows"), "rc %d: %s", rc,
          t ? t : "");
    free(t);
    t = run_capture("build/no-such-dir-a build/no-such-dir-b", &rc);
    CHECK(rc == 2 && t && strstr(t, "no-such-dir-a"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

/* An -O0 build against the build under test: the same bytes' numbers (DETFLAGS keeps
 * the arithmetic identical: no FMA contraction, no fast-math). */
NM_TEST(compare_two_builds_of_the_wave_bar_identical)
{
    char a[512], b[512], args[1200], *t;
    int rc;
    CHECK(make_bar() == 0, "prepro failed");
    CHECK(nm_test_system("make -s BUILD=build-O0 NMAP=build-O0/nmap CFLAGS='-std=c99 -O0' build-O0/nmap > %s/O0.log 2>&1",
                         nm_test_tmpdir) == 0, "the -O0 build failed (see %s/O0.log)", nm_test_tmpdir);
    snprintf(a, sizeof a, "%s/cmp_o", nm_test_tmpdir);
    snprintf(b, sizeof b, "%s/cmp_o0", nm_test_tmpdir);
    CHECK(wave_run(nm_test_nmap, a) == 0 && wave_run("build-O0/nmap", b) == 0, "a run failed");
    snprintf(args, sizeof args, "%s %s", a, b);
    t = run_capture(args, &rc);
    CHECK(rc == 0 && t && strstr(t, "IDENTICAL"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

/* Replays the afl++ corpus of tests/fuzz/corpus (10 min of tests/fuzz/run_compare.sh: 265,731
 * executions, 158 inputs kept, no crash and no hang found) through the reader: each
 * input is accepted or refused with a message naming the file, never a crash (under
 * make sanitize: no memory error). */
typedef struct {
    int n, refused, unnamed;
} replay_state;

static void replay_one(void *ctx, const char *name)
{
    replay_state *st = ctx;
    char path[600];
    nm_table t;
    snprintf(path, sizeof path, "tests/fuzz/corpus/%s", name);
    st->n++;
    if (nm_table_read(path, &t) == NM_OK) nm_table_free(&t);
    else {
        st->refused++;
        if (!strstr(nm_errmsg(), path)) st->unnamed++;
    }
    nm_clear_error();
}

NM_TEST(compare_reader_survives_the_fuzzing_corpus)
{
    replay_state st = {0, 0, 0};
    CHECK(nm_list_dir("tests/fuzz/corpus", replay_one, &st) == NM_OK, "%s", nm_errmsg());
    printf("  fuzzing corpus: %d inputs, %d refused\n", st.n, st.refused);
    CHECK(st.n >= 100, "only %d corpus files", st.n);
    CHECK(st.unnamed == 0, "%d refusals without the file name", st.unnamed);
}
