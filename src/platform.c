/* platform.c - see platform.h.  The only file besides parallel.c that uses anything
 * outside C99's library: POSIX dirent, mkdir, open/fstat/lstat/rename/unlink and
 * clock_gettime, and Linux's /proc/self/status for the peak memory. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "error.h"
#include "platform.h"

#if defined(__unix__) || defined(__APPLE__)
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#define NM_HAVE_POSIX 1
#endif
#ifndef O_NOFOLLOW
#define O_NOFOLLOW 0
#endif

static int same_ci(const char *a, const char *b)
{
    while (*a && *b) {
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return 0;
        a++, b++;
    }
    return *a == *b;
}

int nm_find_file_ci(const char *dir, const char *name, char *out, size_t cap)
{
#ifdef NM_HAVE_POSIX
    DIR *d = opendir(dir);
    struct dirent *e;
    int found = 0;
    if (!d) return 0;
    while ((e = readdir(d)) != NULL) {
        if (same_ci(e->d_name, name)) {
            /* prefer the exact spelling if several differ only in case */
            if (!found || strcmp(e->d_name, name) == 0)
                snprintf(out, cap, "%s/%s", dir, e->d_name);
            found = 1;
        }
    }
    closedir(d);
    return found;
#else
    FILE *f;
    snprintf(out, cap, "%s/%s", dir, name);
    f = fopen(out, "r");
    if (!f) return 0;
    fclose(f);
    return 1;
#endif
}

int nm_make_dir(const char *path)
{
#ifdef NM_HAVE_POSIX
    char buf[2048];
    size_t i, n = strlen(path);
    struct stat st;
    if (n == 0 || n >= sizeof buf) return nm_fail(path, 0, "cannot create the directory: bad directory name");
    memcpy(buf, path, n + 1);
    for (i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (stat(buf, &st) != 0) {
                if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                    return nm_fail(buf, 0, "cannot create directory (%s)", strerror(errno));
            } else if (!S_ISDIR(st.st_mode)) {
                return nm_fail(buf, 0, "cannot create the directory: exists and is not a directory");
            }
            buf[i] = c;
        }
    }
    return NM_OK;
#else
    (void)path;
    return NM_OK;   /* the output directory must exist already */
#endif
}

double nm_wall_seconds(void)
{
#if defined(NM_HAVE_POSIX) && defined(CLOCK_MONOTONIC)
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) == 0) return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
#endif
    return (double)clock() / CLOCKS_PER_SEC;
}

size_t nm_peak_rss_bytes(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    size_t kb = 0;
    if (!f) return 0;
    while (fgets(line, sizeof line, f)) {
        unsigned long v;
        if (sscanf(line, "VmHWM: %lu kB", &v) == 1) { kb = v; break; }
    }
    fclose(f);
    return kb * 1024;
}

/* ---------------------------------------------------------------- reading */

#ifdef NM_HAVE_POSIX
static const char *file_kind(mode_t m)
{
    if (S_ISDIR(m)) return "a directory";
    if (S_ISFIFO(m)) return "a FIFO (named pipe)";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
#ifdef S_ISSOCK
    if (S_ISSOCK(m)) return "a socket";
#endif
    return "not a regular file";
}
#endif

FILE *nm_open_read_regular(const char *path)
{
#ifdef NM_HAVE_POSIX
    struct stat st;
    FILE *f;
    int fd, fl;
    /* O_NONBLOCK: opening a FIFO must not wait for a writer before it can be refused */
    fd = open(path, O_RDONLY | O_NONBLOCK);
    if (fd < 0) {
        nm_fail(path, 0, "cannot open for reading (%s)", strerror(errno));
        return NULL;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        int e = errno;
        const char *what = fstat(fd, &st) == 0 ? file_kind(st.st_mode) : strerror(e);
        close(fd);
        nm_fail(path, 0, "expected a regular file, found %s", what);
        return NULL;
    }
    fl = fcntl(fd, F_GETFL);
    if (fl != -1) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    f = fdopen(fd, "r");
    if (!f) {
        nm_fail(path, 0, "cannot open for reading (%s)", strerror(errno));
        close(fd);
    }
    return f;
#else
    FILE *f = fopen(path, "r");
    if (!f) nm_fail(path, 0, "cannot open for reading (%s)", strerror(errno));
    return f;
#endif
}

/* ---------------------------------------------------------------- writing */

static long byte_limit = -1;   /* test hook: bytes that may still be committed */

void nm_out_set_byte_limit(long nbytes) { byte_limit = nbytes; }

static int io_fail(const char *path, const char *fmt, const char *reason)
{
    nm_fail(path, 0, fmt, reason);
    nm_error_mark(NM_KIND_IO);
    return NM_ERR;
}

int nm_out_open(nm_outfile *o, const char *path)
{
    int k;
#ifdef NM_HAVE_POSIX
    struct stat st;
    int fd;
#endif
    o->fp = NULL;
    k = snprintf(o->path, sizeof o->path, "%s", path);
    if (k < 0 || (size_t)k >= sizeof o->path) return io_fail(path, "cannot write (%s)", "path too long");
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp", path);
#ifdef NM_HAVE_POSIX
    if (lstat(path, &st) == 0) {
        if (S_ISLNK(st.st_mode))
            return io_fail(path, "cannot write: %s, refused; remove it (output files are never written "
                           "through a link)", "the name is a symbolic link");
        if (!S_ISREG(st.st_mode))
            return io_fail(path, "cannot write: the name exists and is %s", file_kind(st.st_mode));
    }
    /* a temporary left by a killed run (or planted) is removed, never followed */
    if (lstat(o->tmp, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return io_fail(o->tmp, "cannot write: the temporary name is %s", "a directory");
        if (unlink(o->tmp) != 0) return io_fail(o->tmp, "cannot remove an old temporary file (%s)", strerror(errno));
    }
    fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0666);
    if (fd < 0) return io_fail(o->tmp, "cannot write (%s)", strerror(errno));
    o->fp = fdopen(fd, "wb");
    if (!o->fp) {
        close(fd);
        unlink(o->tmp);
        return io_fail(o->tmp, "cannot write (%s)", strerror(errno));
    }
#else
    o->fp = fopen(o->tmp, "wb");
    if (!o->fp) return io_fail(o->tmp, "cannot write (%s)", strerror(errno));
#endif
    return NM_OK;
}

void nm_out_abort(nm_outfile *o)
{
    if (o->fp) {
        fclose(o->fp);
        remove(o->tmp);
    }
    o->fp = NULL;
}

int nm_out_commit(nm_outfile *o)
{
    int bad, e = 0;
    long size;
    if (!o->fp) return io_fail(o->path, "cannot write (%s)", "not open");
    errno = 0;
    if (fflush(o->fp) != 0) e = errno;
    bad = ferror(o->fp);
    size = ftell(o->fp);
    if (fclose(o->fp) != 0 && !e) e = errno ? errno : EIO;
    o->fp = NULL;
    if (!e && !bad && byte_limit >= 0) {   /* simulated full disk (tests) */
        if (size > byte_limit) e = ENOSPC;
        else byte_limit -= size;
    }
    if (e || bad) {
        remove(o->tmp);
        return io_fail(o->path, "cannot write (%s); the file was not written",
                       e ? strerror(e) : "write error");
    }
    if (rename(o->tmp, o->path) != 0) {
        e = errno;
        remove(o->tmp);
        return io_fail(o->path, "cannot write (rename of the temporary file failed: %s)", strerror(e));
    }
    return NM_OK;
}

int nm_remove_file(const char *dir, const char *name)
{
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", dir, name);
#ifdef NM_HAVE_POSIX
    {
        struct stat st;
        if (lstat(p, &st) != 0) return 0;
        if (S_ISLNK(st.st_mode)) {
            io_fail(p, "refusing to write into this directory: %s; remove it (output files are never "
                    "written through a link)", "the result file name is a symbolic link");
            return -1;
        }
        if (!S_ISREG(st.st_mode)) return 0;
        return unlink(p) == 0;
    }
#else
    return remove(p) == 0;
#endif
}

int nm_list_dir(const char *dir, nm_dir_visit visit, void *ctx)
{
#ifdef NM_HAVE_POSIX
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) return nm_fail(dir, 0, "cannot open the directory (%s)", strerror(errno));
    while ((e = readdir(d)) != NULL)
        if (e->d_name[0] != '.') visit(ctx, e->d_name);
    closedir(d);
    return NM_OK;
#else
    (void)visit;
    (void)ctx;
    return nm_fail(dir, 0, "cannot list a directory on this platform");
#endif
}
