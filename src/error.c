/* error.c - see error.h.  Keeps one error message and the last warning in static
 * buffers: NMAP-C is single-threaded (the MPI build has one process per rank). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "error.h"

#define NM_MSG_MAX 2048

static char err_buf[NM_MSG_MAX];
static char warn_buf[NM_MSG_MAX];
static int warn_count = 0;
static int quiet = 0;
static int err_kind = NM_KIND_NONE;
static int io_failures = 0;   /* survives nm_clear_error: a caller may re-record a message */

static void format_located(char *dst, size_t cap, const char *file, int line,
                           const char *fmt, va_list ap)
{
    size_t used = 0;
    if (file && line > 0)
        used = (size_t)snprintf(dst, cap, "%s:%d: ", file, line);
    else if (file)
        used = (size_t)snprintf(dst, cap, "%s: ", file);
    if (used >= cap) used = cap - 1;
    vsnprintf(dst + used, cap - used, fmt, ap);
}

int nm_fail(const char *file, int line, const char *fmt, ...)
{
    char msg[NM_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    format_located(msg, sizeof msg, file, line, fmt, ap);
    va_end(ap);
    if (err_buf[0] == '\0') {
        memcpy(err_buf, msg, sizeof msg);
    } else {
        /* append "\n  (msg)" as context, truncated to fit */
        size_t len = strlen(err_buf), mlen = strlen(msg);
        if (len + 8 < sizeof err_buf) {
            if (mlen > sizeof err_buf - len - 8) mlen = sizeof err_buf - len - 8;
            memcpy(err_buf + len, "\n  (", 4);
            memcpy(err_buf + len + 4, msg, mlen);
            err_buf[len + 4 + mlen] = ')';
            err_buf[len + 5 + mlen] = '\0';
        }
    }
    return NM_ERR;
}

const char *nm_errmsg(void) { return err_buf; }
void nm_clear_error(void) { err_buf[0] = '\0'; err_kind = NM_KIND_NONE; }

void nm_error_mark(int kind)
{
    if (err_buf[0] != '\0' && err_kind == NM_KIND_NONE) err_kind = kind;
    if (kind == NM_KIND_IO) io_failures++;
}

int nm_error_kind(void) { return err_kind; }

int nm_exit_status(int default_kind)
{
    int k = err_kind != NM_KIND_NONE ? err_kind : default_kind;
    if (io_failures > 0) return NM_EXIT_IO;   /* an output failed, whatever was said after */
    return k == NM_KIND_IO ? NM_EXIT_IO : k == NM_KIND_RUN ? NM_EXIT_RUN : NM_EXIT_INPUT;
}

int nm_error_is_io(void)
{
    return err_kind == NM_KIND_IO || io_failures > 0 || strstr(err_buf, "cannot write") != NULL
        || strstr(err_buf, "cannot create") != NULL;
}

void nm_warn(const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    format_located(warn_buf, sizeof warn_buf, file, line, fmt, ap);
    va_end(ap);
    warn_count++;
    if (!quiet) fprintf(stderr, "warning: %s\n", warn_buf);
}

int nm_warn_count(void) { return warn_count; }
const char *nm_last_warning(void) { return warn_buf; }
void nm_set_quiet(int q) { quiet = q; }
