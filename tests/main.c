/* main.c - test runner: runs every registered test (or those whose name contains
 * argv's filter, or the one named by --only) and ends with the line "N passed, N failed".
 *   nmap_tests [--nmap PATH] [--tmp DIR] [--list] [--only NAME] [FILTER]
 * --list prints the selected names, one a line, and runs nothing (tests/parallel.sh,
 * which `make test` uses, runs each test as its own process from that list).  Each
 * "ok"/"FAIL" line ends with the test's wall time in seconds. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "error.h"
#include "platform.h"

int nm_test_failed_checks = 0;
const char *nm_test_nmap = "./nmap";
const char *nm_test_tmpdir = "build/test-tmp";

#define NM_TEST_ENTRY(name) void nm_test_##name(void);
#include "tests.inc"
#undef NM_TEST_ENTRY

typedef struct { const char *name; void (*fn)(void); } nm_test_entry;
static const nm_test_entry registry[] = {
#define NM_TEST_ENTRY(name) { #name, nm_test_##name },
#include "tests.inc"
#undef NM_TEST_ENTRY
    { NULL, NULL }
};

int nm_test_system(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    int rc;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    fflush(stdout);
    fflush(stderr);
    rc = system(cmd);
    if (rc == -1) return -1;
    /* POSIX shells report exit status in the high byte */
    return rc > 255 ? rc >> 8 : rc;
}

int nm_test_light(void)
{
    const char *e = getenv("NMAP_TEST_LIGHT");
    return e && *e && strcmp(e, "0") != 0;
}

const char *nm_test_path(char *buf, size_t cap, const char *name)
{
    snprintf(buf, cap, "%s/%s", nm_test_tmpdir, name);
    return buf;
}

int nm_test_write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fputs(text, f);
    return fclose(f) == 0 ? 0 : -1;
}

char *nm_test_read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); buf = NULL; }
    if (buf) buf[n] = '\0';
    fclose(f);
    return buf;
}

int main(int argc, char **argv)
{
    const char *filter = NULL, *only = NULL;
    int i, passed = 0, failed = 0, list = 0;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--nmap") == 0 && i + 1 < argc) nm_test_nmap = argv[++i];
        else if (strcmp(argv[i], "--tmp") == 0 && i + 1 < argc) nm_test_tmpdir = argv[++i];
        else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc) only = argv[++i];
        else if (strcmp(argv[i], "--list") == 0) list = 1;
        else filter = argv[i];
    }
    if (!list) nm_test_system("mkdir -p %s", nm_test_tmpdir);
    nm_set_quiet(1);
    for (i = 0; registry[i].name; i++) {
        double t0;
        if (filter && !strstr(registry[i].name, filter)) continue;
        if (only && strcmp(registry[i].name, only) != 0) continue;
        if (list) {
            printf("%s\n", registry[i].name);
            continue;
        }
        nm_test_failed_checks = 0;
        nm_clear_error();
        t0 = nm_wall_seconds();
        registry[i].fn();
        if (nm_test_failed_checks == 0) {
            passed++;
            printf("ok   %s (%.2f s)\n", registry[i].name, nm_wall_seconds() - t0);
        } else {
            failed++;
            printf("FAIL %s (%d failed checks, %.2f s)\n", registry[i].name, nm_test_failed_checks,
                   nm_wall_seconds() - t0);
        }
        fflush(stdout);
    }
    if (list) return 0;
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
