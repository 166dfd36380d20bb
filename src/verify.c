/* verify.c - the `nmap verify` command line (verify.h): runs the cases of the table
 * (verify_table.c) that the level selects, prints for each its measured error, the
 * tolerance, the wall time and PASSED or FAILED, writes DIR/results.csv (the input of
 * `nmap plot`) and returns NM_EXIT_MISMATCH when any case failed.
 * May call: verify_cases, platform, error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "platform.h"
#include "verify.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: nmap verify [--quick|--full] [-o DIR] [--only SUBSTRING] [--tighten F] [--table] [--list]\n"
        "\n"
        "Runs the reference cases (wave bar against d'Alembert, SCNI and SNNI patch tests, J2\n"
        "block against the closed form, Taylor bar against the experiment in both schemes,\n"
        "contact; --full adds the finer resolutions and the stiff and extreme catalogue) and\n"
        "prints for each: measured error, tolerance, wall time, PASSED or FAILED.  Run from\n"
        "the repository root (it reads examples/).\n"
        "\n"
        "  --quick         the CI set, about a minute (default)\n"
        "  --full          every case: the numbers of VALIDATION.md (about an hour)\n"
        "  -o DIR          working directory (default build/verify); DIR/results.csv\n"
        "  --only S[,S2..] only the cases whose name contains S (or S2, ...)\n"
        "  --table         print the tolerance table (Markdown, as in VALIDATION.md) and exit\n"
        "  --list          print the case names of the level and exit\n"
        "  --tighten F     multiply every tolerance by F in [0, 1] (a check of the checks)\n"
        "\n"
        "exit status: 0 every case PASSED, 1 a case FAILED, 2 bad option, 4 cannot write DIR\n");
}

void nm_verify_print_table(FILE *f)
{
    int i;
    fprintf(f, "| case | set | measured | tolerance |\n|---|---|---|---|\n");
    for (i = 0; i < nm_verify_ncases; i++) {
        const nm_verify_case *c = &nm_verify_cases[i];
        const char *m;
        fprintf(f, "| `%s` | %s | ", c->name, c->full_only ? "full" : "quick, full");
        for (m = c->measure; *m; m++) {   /* a '|' of the text escaped for the table */
            if (*m == '|') fputc('\\', f);
            fputc(*m, f);
        }
        fprintf(f, " | %s %.10g |\n", c->outcome == NM_VO_STOPS ? "stops before step" : "<=", c->tol);
    }
}

/* 1 when name contains one of the comma-separated substrings of list. */
static int selected(const char *list, const char *name)
{
    char b[256];
    const char *p = list;
    while (*p) {
        size_t n = strcspn(p, ",");
        if (n > 0 && n < sizeof b) {
            memcpy(b, p, n);
            b[n] = '\0';
            if (strstr(name, b)) return 1;
        }
        p += n;
        if (*p == ',') p++;
    }
    return 0;
}

/* Two table rows measure the same run when kind and parameters agree. */
static int same_run(const nm_verify_case *a, const nm_verify_case *b)
{
    return a->kind == b->kind && a->scheme == b->scheme && memcmp(a->p, b->p, sizeof a->p) == 0;
}

const nm_verify_case *nm_verify_find(const char *name)
{
    int i;
    for (i = 0; i < nm_verify_ncases; i++)
        if (strcmp(nm_verify_cases[i].name, name) == 0) return &nm_verify_cases[i];
    return NULL;
}

int nm_verify_judge(const nm_verify_case *c, const nm_verify_result *r, double *err)
{
    *err = r->value[c->which];
    if (r->status != NM_OK) return 0;
    if (c->outcome == NM_VO_STOPS) return r->stopped && *err < c->tol;
    return !r->stopped && *err <= c->tol;
}

int nm_verify_main(int argc, char **argv, const char *argv0)
{
    nm_verify_ctx ctx;
    nm_verify_result r;
    const char *only = NULL;
    char csv[1200];
    FILE *out;
    int i, full = 0, list = 0, nrun = 0, nfail = 0, last = -1;
    double t0 = nm_wall_seconds(), tighten = 1.0;
    memset(&ctx, 0, sizeof ctx);
    snprintf(ctx.dir, sizeof ctx.dir, "build/verify");
    snprintf(ctx.nmap, sizeof ctx.nmap, "%s", argv0 ? argv0 : "./nmap");
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) { usage(stdout); return NM_EXIT_OK; }
        else if (strcmp(a, "--quick") == 0) full = 0;
        else if (strcmp(a, "--full") == 0) full = 1;
        else if (strcmp(a, "-o") == 0 && i + 1 < argc) snprintf(ctx.dir, sizeof ctx.dir, "%s", argv[++i]);
        else if (strcmp(a, "--only") == 0 && i + 1 < argc) only = argv[++i];
        else if (strcmp(a, "--tighten") == 0 && i + 1 < argc) {
            char *e;
            tighten = strtod(argv[++i], &e);
            if (*e || !(tighten >= 0.0 && tighten <= 1.0)) {
                fprintf(stderr, "error: verify: --tighten: expected a factor in [0, 1], found '%s'\n", argv[i]);
                return NM_EXIT_INPUT;
            }
        }
        else if (strcmp(a, "--table") == 0) { nm_verify_print_table(stdout); return NM_EXIT_OK; }
        else if (strcmp(a, "--list") == 0) list = 1;
        else {
            fprintf(stderr, "error: verify: unknown option '%s' (see nmap verify --help)\n", a);
            return NM_EXIT_INPUT;
        }
    }
    if (list) {
        for (i = 0; i < nm_verify_ncases; i++)
            if ((full || !nm_verify_cases[i].full_only) && (!only || selected(only, nm_verify_cases[i].name)))
                printf("%s\n", nm_verify_cases[i].name);
        return NM_EXIT_OK;
    }
    if (nm_make_dir(ctx.dir) != NM_OK) {
        fprintf(stderr, "error: verify: %s\n", nm_errmsg());
        return NM_EXIT_IO;
    }
    snprintf(csv, sizeof csv, "%s/results.csv", ctx.dir);
    out = fopen(csv, "w");
    if (!out) {
        fprintf(stderr, "error: verify: %s: cannot write\n", csv);
        return NM_EXIT_IO;
    }
    fprintf(out, "case,plot,series,measured,tolerance,wall_s,status,detail\n");
    printf("nmap verify --%s (cases in %s)\n", full ? "full" : "quick", ctx.dir);
    printf("%-30s %12s %12s %9s  %s\n", "case", "measured", "tolerance", "wall [s]", "result");
    memset(&r, 0, sizeof r);
    for (i = 0; i < nm_verify_ncases; i++) {
        nm_verify_case cc = nm_verify_cases[i];
        const nm_verify_case *c = &cc;
        double err;
        int ok;
        cc.tol *= tighten;
        if (c->full_only && !full) continue;
        if (only && !selected(only, c->name)) continue;
        if (last < 0 || !same_run(&nm_verify_cases[last], &nm_verify_cases[i])) {
            nm_verify_run_case(&ctx, c, &r);
            last = i;
        }
        ok = nm_verify_judge(c, &r, &err);
        nrun++;
        if (!ok) nfail++;
        printf("%-30s %12.4e %s%11.4g %9.2f  %s\n", c->name, err, c->outcome == NM_VO_STOPS ? "<" : " ", c->tol,
               r.wall, ok ? "PASSED" : "FAILED");
        printf("    %s\n", r.detail);
        fflush(stdout);
        {
            char *p, d[sizeof r.detail], sr[128];
            snprintf(d, sizeof d, "%s", r.detail);
            snprintf(sr, sizeof sr, "%s", c->series ? c->series : "");
            for (p = d; *p; p++)   /* the CSV has no quoting: no comma inside a field */
                if (*p == ',' || *p == '"') *p = ';';
            for (p = sr; *p; p++)
                if (*p == ',' || *p == '"') *p = ';';
            fprintf(out, "%s,%s,%s,%.6e,%.6e,%.3f,%s,%s\n", c->name, c->plot ? c->plot : "", sr, err, c->tol, r.wall,
                    ok ? "PASSED" : "FAILED", d);
            fflush(out);
        }
    }
    if (fclose(out) != 0) {
        fprintf(stderr, "error: verify: %s: cannot write (write error)\n", csv);
        return NM_EXIT_IO;
    }
    printf("%d cases, %d PASSED, %d FAILED, %.1f s (results in %s)\n", nrun, nrun - nfail, nfail,
           nm_wall_seconds() - t0, csv);
    return nfail ? NM_EXIT_MISMATCH : NM_EXIT_OK;
}
