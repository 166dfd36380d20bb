/* smooth.c - release of the smoothed shape-function data (smooth.h) shared by SCNI
 * (scni.c) and SNNI.  Calls neighbor.c (nm_csr_free) and mem.c. */
#include "smooth.h"
#include "mem.h"

void nm_smooth_free(nm_smooth *s)
{
    if (!s) return;
    nm_csr_free(&s->nb);
    nm_free(s->psi);
    nm_free(s->grad);
    nm_free(s->vol);
    nm_free(s->rcond);
    nm_free(s->hess);
    nm_free(s->stab_w);
    s->psi = s->grad = s->vol = s->rcond = s->hess = s->stab_w = NULL;
}
