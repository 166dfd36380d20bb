/* harness.h - the project's small test harness (no outside library).
 *
 * A test is   NM_TEST(name) { ... CHECK(cond, "fmt", ...); ... }   in tests/test_*.c.
 * The Makefile collects every NM_TEST line into the registry, so adding a test needs no
 * other edit.  A test passes when none of its CHECKs failed.  Tests run from the
 * repository root; nm_test_nmap is the path of the nmap binary under test.
 */
#ifndef NM_HARNESS_H
#define NM_HARNESS_H
#include <math.h>
#include <stdio.h>

extern int nm_test_failed_checks;     /* failures within the running test */
extern const char *nm_test_nmap;      /* path of the nmap executable */
extern const char *nm_test_tmpdir;    /* scratch directory for this run */

#define NM_TEST(name) void nm_test_##name(void)

#define CHECK(cond, ...) do { \
        if (!(cond)) { \
            nm_test_failed_checks++; \
            fprintf(stderr, "  FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); \
        } } while (0)

/* |a - b| <= tol * max(1, |b|) */
#define CHECK_NEAR(a, b, tol) do { double a_ = (a), b_ = (b); \
        double s_ = fabs(b_) > 1.0 ? fabs(b_) : 1.0; \
        CHECK(fabs(a_ - b_) <= (tol) * s_, "%s = %.17g, expected %.17g (tol %g)", #a, a_, b_, (double)(tol)); \
    } while (0)

/* 1 when the environment sets NMAP_TEST_LIGHT to a value other than "0" or empty
 * (`make sanitize` does): the heaviest tests then run their case at a smaller size
 * (fewer particles or steps), against the same tolerances and with every assertion. */
int nm_test_light(void);
/* Run a shell command; returns its exit status (or -1). */
int nm_test_system(const char *fmt, ...);
/* Build a path inside the scratch directory into buf. */
const char *nm_test_path(char *buf, size_t cap, const char *name);
/* Write text to a file (returns 0 on success). */
int nm_test_write_file(const char *path, const char *text);
/* Read a whole file into a malloc'ed string (NULL on failure); caller frees. */
char *nm_test_read_file(const char *path);

#endif
