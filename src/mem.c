/* mem.c - see mem.h.  Each block carries a header holding its size, so nm_free can
 * keep the byte count exact.  The header is 16 bytes to keep doubles aligned. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"

typedef union { size_t size; double align[2]; } nm_block_header;

static size_t mem_current = 0, mem_peak = 0;
static int limit_read = 0;
static size_t mem_limit = 0;   /* NMAP_MEM_LIMIT: 0 = none */

/* Counted bytes beyond NMAP_MEM_LIMIT (environment, bytes) fail as out of memory. */
static int over_limit(size_t more)
{
    if (!limit_read) {
        const char *s = getenv("NMAP_MEM_LIMIT");
        char *end;
        double v;
        limit_read = 1;
        if (s && *s) {
            v = strtod(s, &end);
            if (*end == '\0' && v >= 1.0 && v < 1e18) mem_limit = (size_t)v;
        }
    }
    return mem_limit > 0 && (more > mem_limit || mem_current > mem_limit - more);
}
static const char *ctx_file = NULL;
static const int *ctx_line = NULL;

void nm_mem_context(const char *file, const int *line)
{
    ctx_file = file;
    ctx_line = file ? line : NULL;
}

static void out_of_memory(size_t bytes, const char *what)
{
    if (ctx_file && ctx_line && *ctx_line > 0)
        fprintf(stderr, "error: %s:%d: out of memory allocating %s (%lu bytes; %lu already held) "
                "while reading this line\n", ctx_file, *ctx_line, what ? what : "an array",
                (unsigned long)bytes, (unsigned long)mem_current);
    else if (ctx_file)
        fprintf(stderr, "error: %s: out of memory allocating %s (%lu bytes; %lu already held) "
                "while reading this file\n", ctx_file, what ? what : "an array",
                (unsigned long)bytes, (unsigned long)mem_current);
    else
        fprintf(stderr, "error: out of memory allocating %s (%lu bytes; %lu already held)\n",
                what ? what : "an array", (unsigned long)bytes, (unsigned long)mem_current);
    exit(NM_EXIT_MEMORY);
}

void *nm_alloc(size_t count, size_t size, const char *what)
{
    size_t bytes;
    nm_block_header *h;
    if (size != 0 && count > ((size_t)-1 - sizeof *h) / size) out_of_memory((size_t)-1, what);
    bytes = count * size;
    if (over_limit(bytes)) out_of_memory(bytes, what);
    h = calloc(1, sizeof *h + (bytes ? bytes : 1));
    if (!h) out_of_memory(bytes, what);
    h->size = bytes;
    mem_current += bytes;
    if (mem_current > mem_peak) mem_peak = mem_current;
    return h + 1;
}

void *nm_realloc(void *p, size_t count, size_t size, const char *what)
{
    nm_block_header *h, *nh;
    size_t old, bytes;
    if (!p) return nm_alloc(count, size, what);
    if (size != 0 && count > ((size_t)-1 - sizeof *h) / size) out_of_memory((size_t)-1, what);
    bytes = count * size;
    h = (nm_block_header *)p - 1;
    old = h->size;
    if (bytes > old && over_limit(bytes - old)) out_of_memory(bytes, what);
    nh = realloc(h, sizeof *nh + (bytes ? bytes : 1));
    if (!nh) out_of_memory(bytes, what);
    if (bytes > old) memset((char *)(nh + 1) + old, 0, bytes - old);
    nh->size = bytes;
    mem_current = mem_current - old + bytes;
    if (mem_current > mem_peak) mem_peak = mem_current;
    return nh + 1;
}

void nm_free(void *p)
{
    nm_block_header *h;
    if (!p) return;
    h = (nm_block_header *)p - 1;
    mem_current -= h->size;
    free(h);
}

size_t nm_mem_current(void) { return mem_current; }
size_t nm_mem_peak(void) { return mem_peak; }
