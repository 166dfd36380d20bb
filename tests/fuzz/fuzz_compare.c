/* fuzz_compare.c - afl++ harness for nmap compare's reader (src/compare.c,
 * nm_table_parse): reads one input from stdin (or the file argv[1]) and parses it.
 * Build and run: sh tests/fuzz/run_compare.sh [SECONDS]  (tests/fuzz/README). */
#include <stdio.h>
#include <stdlib.h>
#include "compare.h"
#include "error.h"

int main(int argc, char **argv)
{
    static char buf[1 << 20];
    FILE *f = argc > 1 ? fopen(argv[1], "rb") : stdin;
    size_t n;
    nm_table t;
    if (!f) return 2;
    n = fread(buf, 1, sizeof buf, f);
    if (f != stdin) fclose(f);
    if (nm_table_parse("fuzz.OUT", buf, n, &t) == NM_OK) nm_table_free(&t);
    nm_clear_error();
    return 0;
}
