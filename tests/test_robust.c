/* test_robust.c - hostile input and hostile output directories (issue 10):
 *  - the bad-input table tests/bad_input, each row through the nmap binary: its message
 *    (file:line) and exit status, and no sanitizer report on the error exit;
 *  - readers: a FIFO, a directory, a NUL byte, an underflowing number, a count larger
 *    than the file can hold, all refused with the file named; the afl++ crash inputs;
 *  - outputs: written under a temporary name and renamed (a simulated and a real write
 *    failure leave no file that looks complete and is not), symbolic links refused, a
 *    rerun into a used directory removes the earlier run's result files and says so.
 * Cases are the manual-style 20-node bar tests/data/manual/bar20 (fast). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "error.h"
#include "mem.h"
#include "output.h"
#include "platform.h"
#include "prepro_mesh.h"
#include "textio.h"

#define BAR20 "tests/data/manual/bar20"

/* A fresh copy of bar20 in the scratch dir, with the overlay's files (or none). */
static const char *bar20_copy(char *dir, size_t cap, const char *name, const char *overlay)
{
    nm_test_path(dir, cap, name);
    nm_test_system("rm -rf '%s' && mkdir -p '%s' && cp " BAR20 "/* '%s'/", dir, dir, dir);
    if (overlay) nm_test_system("cp tests/data/broken/model/%s/* '%s'/", overlay, dir);
    return dir;
}

/* Run nmap with args, output into the scratch file log; returns the exit status and the
 * output in *text (caller frees). */
static int run_nmap(const char *args, const char *log, char **text)
{
    char out[600];
    int rc;
    nm_test_path(out, sizeof out, log);
    rc = nm_test_system("%s %s > '%s' 2>&1", nm_test_nmap, args, out);
    *text = nm_test_read_file(out);
    return rc;
}

static void trim(char *s)
{
    size_t n = strlen(s);
    while (*s == ' ' || *s == '\t') memmove(s, s + 1, n--);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n')) s[--n] = '\0';
}

/* Replace every @KEY@ of in by val into out. */
static void subst(char *out, size_t cap, const char *in, const char *key, const char *val)
{
    size_t k = 0, kl = strlen(key), vl = strlen(val);
    while (*in && k + 1 < cap) {
        if (strncmp(in, key, kl) == 0 && k + vl + 1 < cap) {
            memcpy(out + k, val, vl);
            k += vl;
            in += kl;
        } else {
            out[k++] = *in++;
        }
    }
    out[k] = '\0';
}

NM_TEST(robust_bad_input_table)
{
    FILE *f = fopen("tests/bad_input", "r");
    char line[2048];
    int row = 0;
    CHECK(f != NULL, "tests/bad_input missing");
    if (!f) return;
    while (fgets(line, sizeof line, f)) {
        char *col[4], *p = line, args1[2048], args2[2048], casedir[600], tmp[600], name[64];
        int k, want, rc;
        char *text;
        if (line[0] == '#' || line[0] == '\n') continue;
        for (k = 0; k < 4; k++) {
            col[k] = p;
            p = k < 3 ? strchr(p, '|') : NULL;
            if (k < 3) {
                if (!p) break;
                *p++ = '\0';
            }
        }
        CHECK(k == 4, "tests/bad_input: a row without 4 columns: %s", line);
        if (k != 4) continue;
        for (k = 0; k < 4; k++) trim(col[k]);
        row++;
        want = atoi(col[0]);
        snprintf(name, sizeof name, "bad_input_%d", row);
        if (strcmp(col[1], "-") != 0) bar20_copy(casedir, sizeof casedir, name, col[1]);
        else nm_test_path(casedir, sizeof casedir, name);
        snprintf(name, sizeof name, "bad_input_%d_out", row);
        nm_test_path(tmp, sizeof tmp, name);
        nm_test_system("rm -rf '%s'", tmp);
        subst(args1, sizeof args1, col[2], "@CASE@", casedir);
        subst(args2, sizeof args2, args1, "@TMP@", tmp);
        rc = run_nmap(args2, "bad_input.log", &text);
        CHECK(rc == want, "row %d (%s): exit %d, expected %d: %s", row, col[2], rc, want, text ? text : "");
        CHECK(text && strstr(text, col[3]), "row %d (%s): expected '%s' in: %s", row, col[2], col[3],
              text ? text : "");
        CHECK(text && !strstr(text, "Sanitizer") && !strstr(text, "runtime error"),
              "row %d: sanitizer report: %s", row, text ? text : "");
        free(text);
    }
    fclose(f);
    CHECK(row >= 15, "only %d rows", row);
}

/* ---------------------------------------------------------------- readers */

NM_TEST(robust_reader_refuses_fifo_and_directory)
{
    char fifo[600];
    nm_text t;
    nm_test_path(fifo, sizeof fifo, "model.fifo");
    nm_test_system("rm -f '%s' && mkfifo '%s'", fifo, fifo);
    /* a FIFO without a writer would block an fopen forever: refused at once */
    CHECK(nm_text_open(&t, fifo) == NM_ERR, "FIFO accepted");
    CHECK(strstr(nm_errmsg(), fifo) && strstr(nm_errmsg(), "expected a regular file, found a FIFO"), "%s",
          nm_errmsg());
    nm_clear_error();
    CHECK(nm_text_open(&t, "tests/data") == NM_ERR, "directory accepted");
    CHECK(strstr(nm_errmsg(), "tests/data: expected a regular file, found a directory"), "%s", nm_errmsg());
    nm_clear_error();
    nm_test_system("rm -f '%s'", fifo);
}

NM_TEST(robust_fifo_as_case_file_is_refused_by_nmap)
{
    char dir[600], args[1400], *text;
    int rc;
    bar20_copy(dir, sizeof dir, "fifo_case", NULL);
    nm_test_system("rm -f '%s/Input_dila.dat' && mkfifo '%s/Input_dila.dat'", dir, dir);
    snprintf(args, sizeof args, "--quiet '%s' -o '%s/out'", dir, dir);
    rc = run_nmap(args, "fifo_case.log", &text);
    CHECK(rc == NM_EXIT_INPUT, "exit %d: %s", rc, text ? text : "");
    CHECK(text && strstr(text, "Input_dila.dat: expected a regular file, found a FIFO"), "%s", text ? text : "");
    free(text);
}

NM_TEST(robust_textio_nul_byte_and_underflow)
{
    char p[600];
    nm_text t;
    double v;
    FILE *f;
    nm_test_path(p, sizeof p, "nul.txt");
    f = fopen(p, "wb");
    fwrite("1 2 3\n4 5\0 6\n7\n", 1, 16, f);
    fclose(f);
    CHECK(nm_text_open(&t, p) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_text_getline(&t) == 1 && strcmp(t.line, "1 2 3") == 0, "line 1 '%s'", t.line);
    CHECK(nm_text_getline(&t) == 0, "the NUL line was returned");
    CHECK(nm_text_getline(&t) == 0, "reading went on after the NUL byte");
    CHECK(nm_text_close(&t) == NM_ERR, "close did not report the NUL byte");
    CHECK(strstr(nm_errmsg(), ":2: a NUL byte at column 4"), "%s", nm_errmsg());
    nm_clear_error();
    CHECK(!nm_parse_double("1e-400", &v), "1e-400 accepted as %g", v);
    CHECK(!nm_parse_double("-2.5D-330", &v), "-2.5D-330 accepted as %g", v);
    CHECK(strstr(nm_number_why("1e-400"), "underflows"), "'%s'", nm_number_why("1e-400"));
    CHECK(strstr(nm_number_why("1e400"), "overflows"), "'%s'", nm_number_why("1e400"));
    CHECK(nm_number_why("abc")[0] == '\0', "'%s'", nm_number_why("abc"));
    CHECK(nm_parse_double("2.3e-308", &v) && v == 2.3e-308, "2.3e-308 refused");
    CHECK(nm_parse_double("0.0E+00", &v) && v == 0.0, "zero refused");
    CHECK(nm_parse_double("1e-5", &v) && v == 1e-5, "1e-5 refused");
}

/* The afl++ crash inputs (tests/data/broken/fuzz): each a located error, no leak. */
NM_TEST(robust_fuzz_finds_are_located_errors)
{
    static const struct { const char *file, *msg; } cases[] = {
        { "gmsh_node_block_uaf.msh", "gmsh_node_block_uaf.msh:8: node 1 coordinates: expected 3 values" },
        { "gmsh_skip_section_uaf.msh", "gmsh_skip_section_uaf.msh:5: truncated file: it ends inside $Foo" },
        { "gmsh_no_token.msh", "gmsh_no_token.msh: empty file" },
        { "shape_no_token.shape", "shape_no_token.shape:1: no shape defined" },
        { "gmsh_huge_count.msh", "gmsh_huge_count.msh:5: numNodes = 99999999: the file holds" },
    };
    size_t k;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char p[300];
        nm_mesh m;
        size_t mem0 = nm_mem_current();
        snprintf(p, sizeof p, "tests/data/broken/fuzz/%s", cases[k].file);
        nm_clear_error();
        CHECK(nm_mesh_read(p, &m) == NM_ERR, "%s accepted", p);
        CHECK(strstr(nm_errmsg(), cases[k].msg), "%s: '%s'", p, nm_errmsg());
        CHECK(nm_mem_current() == mem0, "%s: %lu bytes leaked", p, (unsigned long)(nm_mem_current() - mem0));
    }
    nm_clear_error();
}

/* ---------------------------------------------------------------- outputs */

static int count_lines(const char *path)
{
    char *t = nm_test_read_file(path), *p;
    int n = 0;
    if (!t) return -1;
    for (p = t; *p; p++) n += *p == '\n';
    free(t);
    return n;
}

static int exists(const char *dir, const char *name)
{
    char p[1200];
    FILE *f;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    f = fopen(p, "rb");
    if (f) fclose(f);
    return f != NULL;
}

NM_TEST(robust_output_commit_or_absent)
{
    char dir[600], p[1200];
    double x[6] = { 0, 0, 0, 1, 1, 1 }, z[12] = { 0 };
    nm_fields f;
    memset(&f, 0, sizeof f);
    f.n = 2;
    f.step = 7;
    f.x = x;
    f.u = f.v = z;
    f.sig = f.eps = z;
    f.idid = 3;
    nm_test_path(dir, sizeof dir, "commit");
    nm_test_system("rm -rf '%s' && mkdir -p '%s'", dir, dir);
    CHECK(nm_write_disp(dir, &f, 0) == NM_OK, "%s", nm_errmsg());
    snprintf(p, sizeof p, "%s/DISP_007.OUT", dir);
    CHECK(count_lines(p) == 3, "DISP_007.OUT: %d lines", count_lines(p));
    CHECK(!exists(dir, "DISP_007.OUT.tmp"), "temporary left");
    /* a disk that fills: the file is absent (no temporary), the message names it */
    nm_out_set_byte_limit(100);
    CHECK(nm_write_sigep(dir, &f, 0) == NM_ERR, "write beyond the limit accepted");
    nm_out_set_byte_limit(-1);
    CHECK(strstr(nm_errmsg(), "SIGEP_007.OUT: cannot write (No space left on device)") ||
          strstr(nm_errmsg(), "SIGEP_007.OUT: cannot write ("), "%s", nm_errmsg());
    CHECK(nm_error_kind() == NM_KIND_IO, "kind %d", nm_error_kind());
    CHECK(!exists(dir, "SIGEP_007.OUT") && !exists(dir, "SIGEP_007.OUT.tmp"), "a partial SIGEP file is left");
    nm_clear_error();
    /* a rewrite that fails leaves the earlier complete file */
    nm_out_set_byte_limit(10);
    CHECK(nm_write_disp(dir, &f, 0) == NM_ERR, "write beyond the limit accepted");
    nm_out_set_byte_limit(-1);
    CHECK(count_lines(p) == 3, "the earlier DISP_007.OUT was damaged: %d lines", count_lines(p));
    nm_clear_error();
}

NM_TEST(robust_output_symlinks_are_refused)
{
    char dir[600], target[1200], p[1200], *t;
    double x[3] = { 0, 0, 0 }, z[6] = { 0 };
    nm_fields f;
    nm_outfile of;
    memset(&f, 0, sizeof f);
    f.n = 1;
    f.x = x;
    f.u = f.v = z;
    f.sig = f.eps = z;
    nm_test_path(dir, sizeof dir, "symlinks");
    nm_test_system("rm -rf '%s' && mkdir -p '%s'", dir, dir);
    snprintf(target, sizeof target, "%s/target.txt", dir);
    nm_test_write_file(target, "keep me\n");
    /* the final name a link: refused */
    nm_test_system("ln -s target.txt '%s/DISP_000.OUT'", dir);
    CHECK(nm_write_disp(dir, &f, 0) == NM_ERR, "wrote through a symlink");
    CHECK(strstr(nm_errmsg(), "DISP_000.OUT: cannot write: the name is a symbolic link, refused"), "%s", nm_errmsg());
    nm_clear_error();
    /* the temporary name a link: the link is removed, never followed */
    nm_test_system("ln -s target.txt '%s/SIGEP_000.OUT.tmp'", dir);
    CHECK(nm_write_sigep(dir, &f, 0) == NM_OK, "%s", nm_errmsg());
    t = nm_test_read_file(target);
    CHECK(t && strcmp(t, "keep me\n") == 0, "target overwritten: %s", t ? t : "(gone)");
    free(t);
    snprintf(p, sizeof p, "%s/SIGEP_000.OUT", dir);
    CHECK(count_lines(p) == 2, "SIGEP_000.OUT: %d lines", count_lines(p));
    /* a directory in the way */
    nm_test_system("mkdir -p '%s/NodalMass.OUT'", dir);
    snprintf(p, sizeof p, "%s/NodalMass.OUT", dir);
    CHECK(nm_out_open(&of, p) == NM_ERR, "opened a directory for writing");
    CHECK(strstr(nm_errmsg(), "the name exists and is a directory"), "%s", nm_errmsg());
    nm_clear_error();
}

NM_TEST(robust_run_refuses_symlink_in_output_dir)
{
    char dir[600], args[1400], *text, *t;
    int rc;
    bar20_copy(dir, sizeof dir, "symlink_run", NULL);
    nm_test_system("mkdir -p '%s/out' && echo keep > '%s/target' && ln -s ../target '%s/out/history.csv'",
                   dir, dir, dir);
    snprintf(args, sizeof args, "--quiet --max-steps 3 '%s' -o '%s/out'", dir, dir);
    rc = run_nmap(args, "symlink_run.log", &text);
    CHECK(rc == NM_EXIT_IO, "exit %d: %s", rc, text ? text : "");
    CHECK(text && strstr(text, "out/history.csv: refusing to write into this directory: the result file name "
                         "is a symbolic link"), "%s", text ? text : "");
    free(text);
    snprintf(args, sizeof args, "%s/target", dir);
    t = nm_test_read_file(args);
    CHECK(t && strcmp(t, "keep\n") == 0, "target changed: %s", t ? t : "(gone)");
    free(t);
}

NM_TEST(robust_rerun_removes_stale_results)
{
    char dir[600], out[700], args[1400], *text;
    int rc;
    bar20_copy(dir, sizeof dir, "rerun", NULL);
    snprintf(out, sizeof out, "%s/out", dir);
    snprintf(args, sizeof args, "--quiet --no-vtk --max-steps 6 '%s' -o '%s'", dir, out);
    rc = run_nmap(args, "rerun1.log", &text);
    free(text);
    CHECK(rc == 0 && exists(out, "DISP_006.OUT"), "first run: exit %d", rc);
    nm_test_system("echo mine > '%s/notes.txt'", out);
    snprintf(args, sizeof args, "--quiet --no-vtk --max-steps 3 '%s' -o '%s'", dir, out);
    rc = run_nmap(args, "rerun2.log", &text);
    CHECK(rc == 0, "second run: exit %d: %s", rc, text ? text : "");
    CHECK(text && strstr(text, "result files of an earlier run") && strstr(text, "removed"), "no note: %s",
          text ? text : "");
    free(text);
    CHECK(!exists(out, "DISP_006.OUT"), "the first run's DISP_006.OUT is left beside the second's");
    CHECK(exists(out, "DISP_003.OUT") && exists(out, "DISP_000.OUT"), "the second run's files are missing");
    CHECK(exists(out, "notes.txt"), "a file that is not a result was removed");
    CHECK(exists(dir, "boun.dat") && exists(dir, "NMAP_Input.dat"), "case files touched");
    CHECK(nm_output_is_result_name("SIGEP_12345.OUT") && nm_output_is_result_name("nmap_000001.vtu") &&
          nm_output_is_result_name("history.csv.tmp") && !nm_output_is_result_name("DISP_x.OUT") &&
          !nm_output_is_result_name("data.id") && !nm_output_is_result_name("boun.dat"), "name patterns");
}

/* A real write failure (RLIMIT_FSIZE: the file-size limit makes write() fail with EFBIG,
 * as a full disk fails with ENOSPC): exit status 4, the file is named, and every result
 * file left is complete. */
NM_TEST(robust_full_disk_leaves_no_partial_file)
{
    char dir[600], out[700], args[2400], *text, p[900];
    int rc, i;
    bar20_copy(dir, sizeof dir, "fulldisk", NULL);
    snprintf(out, sizeof out, "%s/out", dir);
    /* POSIX ulimit -f counts 512-byte blocks: 7 = 3584 bytes lets NodalMass.OUT,
     * SupportSize.OUT and NMAP_Model.OUT (3.5 kB) through and stops the first DISP file
     * (5 kB) in mid-write */
    snprintf(args, sizeof args, "sh -c 'trap \"\" XFSZ; ulimit -f 7; exec %s --quiet --no-vtk --max-steps 3 \"%s\" "
             "-o \"%s\"' > '%s/fulldisk.log' 2>&1", nm_test_nmap, dir, out, nm_test_tmpdir);
    rc = nm_test_system("%s", args);
    snprintf(p, sizeof p, "%s/fulldisk.log", nm_test_tmpdir);
    text = nm_test_read_file(p);
    CHECK(rc == NM_EXIT_IO, "exit %d: %s", rc, text ? text : "");
    CHECK(text && strstr(text, "DISP_000.OUT: cannot write (File too large); the file was not written"), "%s",
          text ? text : "");
    free(text);
    for (i = 0; i <= 3; i++) {
        char name[64];
        snprintf(name, sizeof name, "DISP_%03d.OUT", i);
        snprintf(p, sizeof p, "%s/%s", out, name);
        if (exists(out, name)) CHECK(count_lines(p) == 21, "%s is incomplete: %d lines", name, count_lines(p));
        snprintf(name, sizeof name, "SIGEP_%03d.OUT", i);
        snprintf(p, sizeof p, "%s/%s", out, name);
        if (exists(out, name)) CHECK(count_lines(p) == 21, "%s is incomplete: %d lines", name, count_lines(p));
    }
    CHECK(!exists(out, "DISP_000.OUT.tmp") && !exists(out, "SIGEP_000.OUT.tmp"), "temporary left");
}

/* Counts are checked before they are expanded: fast and without the memory. */
NM_TEST(robust_huge_counts_fail_fast)
{
    char dir[600], args[1400], *text;
    double t0;
    int rc;
    bar20_copy(dir, sizeof dir, "huge_group", "group_huge_end");
    snprintf(args, sizeof args, "--quiet '%s' -o '%s/out'", dir, dir);
    t0 = nm_wall_seconds();
    rc = run_nmap(args, "huge_group.log", &text);
    CHECK(rc == NM_EXIT_INPUT && nm_wall_seconds() - t0 < 5.0, "exit %d after %.1f s: %s", rc,
          nm_wall_seconds() - t0, text ? text : "");
    free(text);
}

/* Out of memory names what was allocated and the file and line being read; exit 6.
 * NMAP_MEM_LIMIT caps the counted bytes (mem.h), so the path runs without exhausting the
 * machine: a type-1 group of 5e7 nodes needs 200 MB. */
NM_TEST(robust_out_of_memory_names_file_and_line)
{
    char dir[600], args[3000], out[600], *text;
    int rc;
    bar20_copy(dir, sizeof dir, "oom", "group_50M");
    nm_test_path(out, sizeof out, "oom.log");
    snprintf(args, sizeof args, "NMAP_MEM_LIMIT=100000000 %s --quiet '%s' -o '%s/out' > '%s' 2>&1", nm_test_nmap,
             dir, dir, out);
    rc = nm_test_system("%s", args);
    text = nm_test_read_file(out);
    CHECK(rc == NM_EXIT_MEMORY, "exit %d: %s", rc, text ? text : "");
    CHECK(text && strstr(text, "NMAP_Input.dat:24: out of memory allocating group nodes (200000000 bytes"),
          "%s", text ? text : "");
    free(text);
}
