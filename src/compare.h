/* compare.h - `nmap compare RUN_A RUN_B`: two output directories in the manual's formats
 * (DISP_xxx.OUT, SIGEP_xxx.OUT, NodalMass.OUT; docs/notes/output.md) compared field by
 * field and output step, with history.csv's energies where both have one. */
#ifndef NM_COMPARE_H
#define NM_COMPARE_H

#include <stdio.h>

/* One output table: nrow rows of ncol numbers (the node number column removed), the
 * step and time of its header line when it has one. */
typedef struct {
    int nrow, ncol;
    int step;            /* output step of the header, -1 when the file has none */
    double time;
    int *node;           /* [nrow] node numbers (1-based, as in the file) */
    double *v;           /* [nrow * ncol] */
} nm_table;

/* Read an output file of the manual's formats: an optional header line (anything not
 * starting with a number), then rows "node v1 v2 ..." with the same count of values.
 * NM_ERR with FILE:LINE naming what is wrong (truncated row, bad number, ...). */
int nm_table_read(const char *path, nm_table *t);
/* The same from a buffer of len bytes (name used in messages); the fuzzing entry. */
int nm_table_parse(const char *name, const char *buf, size_t len, nm_table *t);
void nm_table_free(nm_table *t);

typedef struct {
    double rtol, atol;   /* a value pair differs when |a - b| > atol + rtol * |b| */
} nm_compare_options;

/* Compare two directories; prints the report to f.  Returns NM_EXIT_OK (within the
 * tolerance), NM_EXIT_MISMATCH or NM_EXIT_INPUT (unreadable input, message printed). */
int nm_compare_dirs(FILE *f, const char *dir_a, const char *dir_b, const nm_compare_options *o);

int nm_compare_main(int argc, char **argv);

#endif
