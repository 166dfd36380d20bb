/* platform.h - the few operating-system services C99 lacks, isolated here: finding a file
 * by case-insensitive name, creating a directory, a monotonic wall clock, and the
 * process's peak resident memory.  POSIX is used where present; each function has a
 * plain-C99 fallback so the code still builds elsewhere. */
#ifndef NM_PLATFORM_H
#define NM_PLATFORM_H
#include <stddef.h>
#include <stdio.h>

/* Find name in dir ignoring case; writes "dir/ActualName" into out and returns 1, or 0
 * when there is no such file. */
int nm_find_file_ci(const char *dir, const char *name, char *out, size_t cap);

/* Call visit(ctx, name) for every entry of dir not starting with '.', in the order the
 * system returns them (no fixed order); NM_ERR naming dir when it cannot be read.  The
 * one directory lister: compare.c, output_dir.c and the tests use it. */
typedef void (*nm_dir_visit)(void *ctx, const char *name);
int nm_list_dir(const char *dir, nm_dir_visit visit, void *ctx);

/* Create a directory (and its parents); NM_OK or NM_ERR naming the path. */
int nm_make_dir(const char *path);

/* Open path for reading, refusing anything but a regular file: a directory, a FIFO (which
 * would block forever), a device or a socket is an error naming the path and what it is.
 * NULL on failure, with the message recorded (nm_fail). */
FILE *nm_open_read_regular(const char *path);

/* Output files (docs/decisions.md "Output files").  nm_out_open opens a temporary
 * file "PATH.tmp" beside PATH, created anew (O_EXCL) and never through a symbolic link
 * (O_NOFOLLOW); PATH itself must not be a symbolic link or anything but a regular file.
 * nm_out_commit flushes, checks the stream's error flag and fclose, and renames the
 * temporary onto PATH; on any failure it removes the temporary, so PATH is either the
 * complete new file, or absent, or the earlier complete file.  nm_out_abort closes and
 * removes the temporary.  Errors name PATH and the reason (e.g. "No space left on
 * device"), and mark the error as an I/O failure (nm_error_kind). */
typedef struct {
    FILE *fp;
    char path[1200];
    char tmp[1210];
} nm_outfile;

int nm_out_open(nm_outfile *o, const char *path);
int nm_out_commit(nm_outfile *o);
void nm_out_abort(nm_outfile *o);

/* Remove dir/name when it is a regular file: 1 when removed, 0 when absent or not a
 * regular file (left alone), -1 when it is a symbolic link: refused, never followed
 * nor removed, with the error recorded (an I/O error naming the path). */
int nm_remove_file(const char *dir, const char *name);

/* Test hook: after nbytes more bytes have been committed, nm_out_commit fails as a full
 * disk would (ENOSPC).  A negative value turns the limit off (the default). */
void nm_out_set_byte_limit(long nbytes);

/* Seconds from an arbitrary origin, monotonic, sub-millisecond where available. */
double nm_wall_seconds(void);

/* Peak resident set size of the process in bytes, or 0 when unknown. */
size_t nm_peak_rss_bytes(void);

#endif
