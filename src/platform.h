/* platform.h - the few operating-system services C99 lacks, isolated here: finding a file
 * by case-insensitive name, creating a directory, a monotonic wall clock, and the
 * process's peak resident memory.  POSIX is used where present; each function has a
 * plain-C99 fallback so the code still builds elsewhere. */
#ifndef NM_PLATFORM_H
#define NM_PLATFORM_H
#include <stddef.h>

/* Find name in dir ignoring case; writes "dir/ActualName" into out and returns 1, or 0
 * when there is no such file. */
int nm_find_file_ci(const char *dir, const char *name, char *out, size_t cap);

/* Call visit(ctx, name) for every entry of dir not starting with '.', in the order the
 * system returns them; NM_ERR naming dir when it cannot be read. */
typedef void (*nm_dir_visit)(void *ctx, const char *name);
int nm_list_dir(const char *dir, nm_dir_visit visit, void *ctx);

/* Create a directory (and its parents); NM_OK or NM_ERR naming the path. */
int nm_make_dir(const char *path);

/* Seconds from an arbitrary origin, monotonic, sub-millisecond where available. */
double nm_wall_seconds(void);

/* Peak resident set size of the process in bytes, or 0 when unknown. */
size_t nm_peak_rss_bytes(void);

#endif
