/* platform.c - see platform.h.  The only file besides parallel.c that uses anything
 * outside C99's library: POSIX dirent, mkdir and clock_gettime, and Linux's
 * /proc/self/status for the peak memory. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "error.h"
#include "platform.h"

#if defined(__unix__) || defined(__APPLE__)
#include <dirent.h>
#include <sys/stat.h>
#include <sys/types.h>
#define NM_HAVE_POSIX 1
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
