/* support.h - helpers shared by the end-to-end tests (tests/support.c). */
#ifndef NM_TEST_SUPPORT_H
#define NM_TEST_SUPPORT_H
#include <stddef.h>
#include "case.h"

/* Write SHAPE to tmp/NAME.shape and run `nmap prepro` on it with the control file into
 * tmp/NAME (dir receives that path); returns nmap's exit status. */
int nm_test_make_case(const char *name, const char *shape, const char *control_path, char *dir, size_t cap);
/* Load and discretize a case directory in-process (NM_OK or NM_ERR). */
int nm_test_load_case(const char *dir, nm_case *cs);

#endif
