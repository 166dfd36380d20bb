/* error.h - error and warning reporting for NMAP-C.
 *
 * Library code never prints an error and never exits: it records one message with
 * nm_fail() and returns NM_ERR up the call chain.  main() (nmap.c) prints nm_errmsg()
 * and exits non-zero; the tests read the same text.  Messages have the form
 *     FILE:LINE: what was expected, what was found
 * (FILE and LINE are omitted when not known), following the Lua convention.
 * Warnings are printed to stderr at once (unless quiet) and counted.
 */
#ifndef NM_ERROR_H
#define NM_ERROR_H

#define NM_OK  0
#define NM_ERR 1

/* Exit statuses of the nmap program (README "Exit status"): one per kind of failure. */
#define NM_EXIT_OK        0   /* success; compare/verify: within tolerance */
#define NM_EXIT_MISMATCH  1   /* verify: a case FAILED; compare: a difference past tolerance */
#define NM_EXIT_INPUT     2   /* bad input: unreadable, invalid or refused case/option/file */
#define NM_EXIT_RUN       3   /* physical or numerical failure during the run (blow-up, ...) */
#define NM_EXIT_IO        4   /* I/O failure: an output could not be written */
#define NM_EXIT_MEMORY    6   /* out of memory (the message names what and where; mem.c) */

/* Record an error; returns NM_ERR so callers can write `return nm_fail(...)`.
 * file may be NULL and line 0 when they do not apply.  A second nm_fail before
 * nm_clear_error keeps the first message and appends the new one as context. */
int nm_fail(const char *file, int line, const char *fmt, ...);
const char *nm_errmsg(void);      /* "" when no error is recorded */
/* 1 when the recorded error is an output failure: marked NM_KIND_IO (below), or saying
 * "cannot write" or "cannot create" as every writer does. */
int nm_error_is_io(void);
void nm_clear_error(void);

/* What kind of failure the recorded error is, for the exit status.  The first mark
 * after an nm_fail sticks (until nm_clear_error); unmarked errors take the caller's
 * default (nm_exit_status). */
enum { NM_KIND_NONE = 0, NM_KIND_INPUT, NM_KIND_RUN, NM_KIND_IO };
void nm_error_mark(int kind);
int nm_error_kind(void);

/* The exit status for the recorded error: NM_EXIT_IO when an I/O failure was marked
 * since the start (even if a caller re-recorded the message), else the status of the
 * error's kind, or of default_kind when the error is not marked. */
int nm_exit_status(int default_kind);

/* Print "warning: FILE:LINE: ..." to stderr (unless quiet) and count it. */
void nm_warn(const char *file, int line, const char *fmt, ...);
int nm_warn_count(void);
const char *nm_last_warning(void); /* text of the last warning, for tests */
void nm_set_quiet(int quiet);      /* 1: count warnings but do not print them */

#endif
