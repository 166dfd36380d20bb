/* textio.c - see textio.h. */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "platform.h"
#include "textio.h"

int nm_text_open(nm_text *t, const char *path)
{
    memset(t, 0, sizeof *t);
    t->path = path;
    t->fp = nm_open_read_regular(path);
    if (!t->fp) return NM_ERR;
    t->size = -1;
    if (fseek(t->fp, 0L, SEEK_END) == 0) {
        t->size = ftell(t->fp);
        if (fseek(t->fp, 0L, SEEK_SET) != 0) t->size = -1;
    }
    t->cap = 256;
    nm_mem_context(path, &t->lineno);
    t->line = nm_alloc(t->cap, 1, "text line buffer");
    return NM_OK;
}

int nm_text_close(nm_text *t)
{
    if (t->fp) {
        fclose(t->fp);
        nm_mem_context(NULL, NULL);
    }
    nm_free(t->line);
    nm_free(t->tokbuf);
    t->fp = NULL;
    t->line = NULL;
    t->tokbuf = NULL;
    return t->bad ? NM_ERR : NM_OK;
}

int nm_text_getline(nm_text *t)
{
    size_t len = 0;
    int c;
    if (!t->fp || t->bad) return 0;
    c = fgetc(t->fp);
    if (c == EOF) return 0;
    while (c != EOF && c != '\n') {
        if (c == '\0') {
            t->bad = 1;
            nm_fail(t->path, t->lineno + 1, "a NUL byte at column %lu: expected text (is this a "
                    "binary or damaged file?)", (unsigned long)len + 1);
            return 0;
        }
        if (len + 1 >= t->cap) {
            t->line = nm_realloc(t->line, t->cap * 2, 1, "text line buffer");
            t->cap *= 2;
        }
        t->line[len++] = (char)c;
        c = fgetc(t->fp);
    }
    if (len > 0 && t->line[len - 1] == '\r') len--;   /* DOS line ends */
    t->line[len] = '\0';
    t->lineno++;
    return 1;
}

int nm_text_check_count(const nm_text *t, long count, long min_bytes, long limit, const char *what)
{
    if (limit > 0 && count > limit)
        return nm_fail(t->path, t->lineno, "%s = %ld: expected at most %ld (the largest model NMAP-C "
                       "reads)", what, count, limit);
    if (t->size >= 0 && min_bytes > 0 && count > t->size / min_bytes)
        return nm_fail(t->path, t->lineno, "%s = %ld: the file holds %ld bytes, too few for that many "
                       "(at least %ld bytes each)", what, count, t->size, min_bytes);
    return NM_OK;
}

int nm_is_blank(const char *s)
{
    while (*s) {
        if (!isspace((unsigned char)*s)) return 0;
        s++;
    }
    return 1;
}

int nm_text_next_data(nm_text *t, int bang_comments)
{
    while (nm_text_getline(t)) {
        const char *s = t->line;
        while (*s && isspace((unsigned char)*s)) s++;
        if (*s == '\0' || *s == '#') continue;
        if (bang_comments && *s == '!') continue;
        return 1;
    }
    return 0;
}

int nm_text_tokens(nm_text *t)
{
    size_t len = strlen(t->line);
    char *p;
    if (len + 1 > t->tokcap) {
        nm_free(t->tokbuf);
        t->tokcap = len + 1;
        t->tokbuf = nm_alloc(t->tokcap, 1, "token buffer");
    }
    memcpy(t->tokbuf, t->line, len + 1);
    t->ntok = 0;
    p = t->tokbuf;
    while (*p) {
        while (*p && (isspace((unsigned char)*p) || *p == ',')) *p++ = '\0';
        if (!*p) break;
        if (t->ntok < NM_MAX_TOKENS) t->tok[t->ntok++] = p;
        while (*p && !isspace((unsigned char)*p) && *p != ',') p++;
    }
    /* A line without a token keeps tok[0] valid (""), so a reader that forgets to test
     * ntok reads an empty string, never a stale or NULL pointer. */
    if (t->ntok == 0) t->tok[0] = t->tokbuf + len;
    return t->ntok;
}

int nm_parse_double(const char *s, double *v)
{
    char buf[128];
    char *end;
    size_t i, n = strlen(s);
    double x;
    if (n == 0 || n >= sizeof buf) return 0;
    for (i = 0; i < n; i++)   /* Fortran D exponent -> E */
        buf[i] = (s[i] == 'D' || s[i] == 'd') ? 'E' : s[i];
    buf[n] = '\0';
    errno = 0;
    x = strtod(buf, &end);
    if (end == buf || *end != '\0') return 0;
    if (errno == ERANGE && (x > 1.0 || x < -1.0)) return 0;   /* overflow */
    if (errno == ERANGE && x > -DBL_MIN && x < DBL_MIN) return 0;  /* 1e-400: underflow */
    if (x != x) return 0;                                     /* "nan" is not input */
    if (x > 1.0e308 || x < -1.0e308) return 0;                /* "inf" neither */
    *v = x;
    return 1;
}

const char *nm_number_why(const char *s)
{
    char buf[128];
    size_t i, n = strlen(s);
    double x;
    if (n == 0 || n >= sizeof buf) return "";
    for (i = 0; i < n; i++) buf[i] = (s[i] == 'D' || s[i] == 'd') ? 'E' : s[i];
    buf[n] = '\0';
    errno = 0;
    x = strtod(buf, NULL);
    if (errno != ERANGE) return "";
    if (x > 1.0 || x < -1.0) return " (it overflows: larger in magnitude than 1.8e308)";
    return " (it underflows: smaller in magnitude than 2.2e-308, the smallest normal double)";
}

int nm_parse_long(const char *s, long *v)
{
    char *end;
    long x;
    if (!*s) return 0;
    errno = 0;
    x = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE) return 0;
    *v = x;
    return 1;
}

int nm_parse_int(const char *s, int *v)
{
    long x;
    if (!nm_parse_long(s, &x) || x > INT_MAX || x < INT_MIN) return 0;
    *v = (int)x;
    return 1;
}

int nm_tok_double(nm_text *t, int k, const char *what, double *v)
{
    if (k >= t->ntok)
        return nm_fail(t->path, t->lineno, "%s: expected a number, found the end of the line", what);
    if (!nm_parse_double(t->tok[k], v))
        return nm_fail(t->path, t->lineno, "%s: expected a number, found '%s'%s", what, t->tok[k],
                       nm_number_why(t->tok[k]));
    return NM_OK;
}

int nm_tok_int(nm_text *t, int k, const char *what, int *v)
{
    if (k >= t->ntok)
        return nm_fail(t->path, t->lineno, "%s: expected an integer, found the end of the line", what);
    if (!nm_parse_int(t->tok[k], v))
        return nm_fail(t->path, t->lineno, "%s: expected an integer, found '%s'", what, t->tok[k]);
    return NM_OK;
}
