/* test_cli.c - the nmap command line: help, version, bad options, missing files,
 * refused options, --check output and exit statuses. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"

static char *run_capture(const char *args, int *rc)
{
    char out[512], cmd[2048];
    snprintf(out, sizeof out, "%s/cli_out.txt", nm_test_tmpdir);
    snprintf(cmd, sizeof cmd, "%s %s > %s 2>&1", nm_test_nmap, args, out);
    *rc = nm_test_system("%s", cmd);
    return nm_test_read_file(out);
}

NM_TEST(cli_help_and_version)
{
    int rc;
    char *t = run_capture("--help", &rc);
    CHECK(rc == 0 && t && strstr(t, "usage: nmap") && strstr(t, "--check"), "rc %d: %s", rc, t ? t : "");
    free(t);
    t = run_capture("--version", &rc);
    CHECK(rc == 0 && t && strstr(t, "NMAP-C"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

NM_TEST(cli_rejects_bad_options)
{
    int rc;
    char *t = run_capture("--frobnicate examples/wave_bar", &rc);
    CHECK(rc == 2 && t && strstr(t, "unknown option '--frobnicate'"), "rc %d: %s", rc, t ? t : "");
    free(t);
    t = run_capture("--max-steps abc examples/wave_bar", &rc);
    CHECK(rc == 2 && t && strstr(t, "--max-steps") && strstr(t, "abc"), "rc %d: %s", rc, t ? t : "");
    free(t);
    t = run_capture("", &rc);
    CHECK(rc == 2 && t && strstr(t, "usage"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

NM_TEST(cli_missing_case_names_the_file)
{
    int rc;
    char *t = run_capture("build/no-such-case-dir", &rc);
    CHECK(rc == 2 && t && strstr(t, "error:") && strstr(t, "no-such-case-dir"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

/* An option this version does not implement is refused by name, never ignored. */
NM_TEST(cli_refuses_unimplemented_options)
{
    int rc;
    char cmd[1024], *t;
    const char *dir = "build/test-tmp/refuse";
    nm_test_system("rm -rf %s && mkdir -p %s", dir, dir);
    nm_test_system("%s prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o %s > /dev/null 2>&1",
                   nm_test_nmap, dir);
    /* FEM-RKPM coupling (LFEMRK = 1) */
    nm_test_system("sed -i 's/^0 0 0 0 1 0 0$/0 1 0 0 1 0 0/' %s/NMAP_Input.dat", dir);
    snprintf(cmd, sizeof cmd, "--check %s", dir);
    t = run_capture(cmd, &rc);
    CHECK(rc == 2 && t && strstr(t, "LFEMRK = 1") && strstr(t, "not implemented"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

/* --check builds the discretization and prints the statistics without stepping. */
NM_TEST(cli_check_prints_statistics)
{
    int rc;
    char *t;
    const char *dir = "build/test-tmp/checkcase";
    nm_test_system("rm -rf %s", dir);
    nm_test_system("%s prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o %s > /dev/null 2>&1",
                   nm_test_nmap, dir);
    t = run_capture("--check build/test-tmp/checkcase", &rc);
    CHECK(rc == 0 && t, "rc %d", rc);
    if (t) {
        CHECK(strstr(t, "nodes 1004, bodies 1, material sets 1") != NULL, "%s", t);
        CHECK(strstr(t, "neighbours per integration point") != NULL, "%s", t);
        CHECK(strstr(t, "condition number") != NULL, "%s", t);
        CHECK(strstr(t, "stable time step") != NULL, "%s", t);
        CHECK(strstr(t, "25000 steps") != NULL, "%s", t);
        CHECK(strstr(t, "memory") != NULL, "%s", t);
        CHECK(strstr(t, "not used") && strstr(t, "contact"), "%s", t);
    }
    free(t);
    /* nothing was stepped: no output directory */
    CHECK(nm_test_system("test ! -d %s/out", dir) == 0, "--check wrote outputs");
}

/* An output that cannot be written: exit status 4 (I/O failure), naming the path. */
NM_TEST(cli_exit_status_4_on_io_failure)
{
    int rc;
    char *t;
    const char *dir = "build/test-tmp/iocase";
    nm_test_system("rm -rf %s", dir);
    nm_test_system("%s prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o %s > /dev/null 2>&1",
                   nm_test_nmap, dir);
    t = run_capture("--quiet --max-steps 2 -o /dev/null/out build/test-tmp/iocase", &rc);
    CHECK(rc == 4 && t && strstr(t, "/dev/null"), "rc %d: %s", rc, t ? t : "");
    free(t);
}

/* --contact-normal on a case without kernel contact (the one-body Lagrangian wave bar) is
 * not silently ignored: a warning says it has no effect; an unknown word is refused. */
NM_TEST(cli_contact_normal_without_contact_warns)
{
    int rc;
    char *t, dir[512], args[1200];
    snprintf(dir, sizeof dir, "%s/cnormal_case", nm_test_tmpdir);
    nm_test_system("rm -rf %s", dir);
    nm_test_system("%s prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o %s > /dev/null 2>&1",
                   nm_test_nmap, dir);
    snprintf(args, sizeof args, "--quiet --no-vtk --max-steps 2 --contact-normal=density -o %s/out %s", dir, dir);
    t = run_capture(args, &rc);
    CHECK(rc == 0 && t && strstr(t, "--contact-normal has no effect"), "rc %d: %s", rc, t ? t : "");
    free(t);
    t = run_capture("--contact-normal=sideways examples/wave_bar", &rc);
    CHECK(rc == 2 && t && strstr(t, "--contact-normal=levelset|orientation|density"), "rc %d: %s", rc, t ? t : "");
    free(t);
}
