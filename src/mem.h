/* mem.h - counted allocation.  Every array of the model goes through nm_alloc so that
 * the run summary can report current and peak bytes, and bytes per node, without any
 * operating-system call.  Out of memory is fatal: the message names what was being
 * allocated and the size, and the file and line being read when the allocation was
 * asked for (nm_mem_context), and the program exits with status 6 (NM_EXIT_MEMORY in
 * error.h; never a crash).  The environment variable NMAP_MEM_LIMIT (bytes) caps the
 * counted bytes: an allocation beyond it fails the same way (for shared machines, and
 * for the tests of the out-of-memory path). */
#ifndef NM_MEM_H
#define NM_MEM_H
#include <stddef.h>

void *nm_alloc(size_t count, size_t size, const char *what);   /* zeroed */
void *nm_realloc(void *p, size_t count, size_t size, const char *what);
void nm_free(void *p);
size_t nm_mem_current(void);   /* bytes held now */
size_t nm_mem_peak(void);      /* most bytes held at once */

/* The file being read and where its current line number lives (textio sets this on
 * open and clears it on close), named by the out-of-memory message; NULL clears. */
void nm_mem_context(const char *file, const int *line);

#endif
