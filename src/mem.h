/* mem.h - counted allocation.  Every array of the model goes through nm_alloc so that
 * the run summary can report current and peak bytes, and bytes per node, without any
 * operating-system call.  Out of memory is fatal: the message names what was being
 * allocated and the size, and the program exits with status 2 (never a crash). */
#ifndef NM_MEM_H
#define NM_MEM_H
#include <stddef.h>

void *nm_alloc(size_t count, size_t size, const char *what);   /* zeroed */
void *nm_realloc(void *p, size_t count, size_t size, const char *what);
void nm_free(void *p);
size_t nm_mem_current(void);   /* bytes held now */
size_t nm_mem_peak(void);      /* most bytes held at once */

#endif
