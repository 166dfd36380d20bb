/* textio.h - line-oriented reading of NMAP's ASCII files with file/line tracking.
 *
 * Every reader in NMAP-C (control file, model files, Voronoi files, Patran, Gmsh) goes
 * through this so that each error can name the file and the line.  Numbers are read the
 * way Fortran list-directed input writes them: 1.0E+00, 5.8E-004, 1.0D+00, 1.d0, 7.
 */
#ifndef NM_TEXTIO_H
#define NM_TEXTIO_H
#include <stdio.h>

#define NM_MAX_TOKENS 64

/* The largest node count (and node number) any reader accepts: counts are checked
 * against it, and against the file's size, before anything is allocated.  A model of
 * 5e7 nodes needs far more memory than its arrays (RK functions, neighbours). */
#define NM_MAX_NODES 50000000L

typedef struct {
    FILE *fp;
    const char *path;   /* as given to nm_text_open; used in messages */
    int lineno;         /* number of the line last returned (1-based) */
    char *line;         /* the line last returned, without the newline */
    size_t cap;
    int ntok;                        /* tokens of the last nm_text_tokens call */
    char *tok[NM_MAX_TOKENS];
    char *tokbuf;
    size_t tokcap;
    int bad;            /* 1 after a line with a NUL byte (the error is recorded) */
    long size;          /* bytes in the file, -1 when unknown */
} nm_text;

/* Open path for reading; on failure records "PATH: cannot open (reason)".  Anything but
 * a regular file (a directory, a FIFO, a device) is refused, naming the path. */
int nm_text_open(nm_text *t, const char *path);
/* Close; returns NM_ERR when a line held a NUL byte (the message is recorded), so a
 * reader that reached "end of file" there still fails: `rc |= nm_text_close(&t)`. */
int nm_text_close(nm_text *t);

/* Read the next physical line.  Returns 1 when a line was read, 0 at end of file.
 * A NUL byte in a line (a binary file, a damaged file) records the error
 * "PATH:LINE: a NUL byte at column C ..." and reads as the end of the file.
 * A line longer than memory allows is fatal through nm_alloc. */
int nm_text_getline(nm_text *t);

/* Read the next line that is not blank and does not start (after blanks) with '#'
 * (and, if bang_comments, does not start with '!').  Returns 1 or 0 at EOF. */
int nm_text_next_data(nm_text *t, int bang_comments);

/* Split the current line on blanks, tabs and commas into t->tok[0..t->ntok-1]. */
int nm_text_tokens(nm_text *t);

/* Check a count read from the file before allocating for it: count items need at least
 * min_bytes each (a node line "1 0 0 0" is 8), so count * min_bytes may not exceed the
 * file's size, and count may not exceed limit (0: none).  Records
 * "PATH:LINE: WHAT = N: ... " and returns NM_ERR when it does. */
int nm_text_check_count(const nm_text *t, long count, long min_bytes, long limit, const char *what);

/* Parse whole tokens: the full token must be a number.  Return 1 on success.  A value
 * that overflows, or underflows below the smallest normal double (1e-400), is refused. */
int nm_parse_double(const char *s, double *v);
int nm_parse_int(const char *s, int *v);
int nm_parse_long(const char *s, long *v);
/* Why a numeric-looking token was refused, for messages: " (it underflows: ...)",
 * " (it overflows: ...)", or "" when neither. */
const char *nm_number_why(const char *s);

/* Helpers that parse token k of the current line and record a located error
 * ("PATH:LINE: WHAT: expected a number, found 'abc'") on failure. */
int nm_tok_double(nm_text *t, int k, const char *what, double *v);
int nm_tok_int(nm_text *t, int k, const char *what, int *v);

/* 1 when the line is blank (only white space). */
int nm_is_blank(const char *s);

#endif
