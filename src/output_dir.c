/* output_dir.c - the output directory of a run: created if needed, and cleared of the
 * result files an earlier run left there (docs/decisions.md "A second run into the same
 * output directory").
 *
 * Decision: a run removes, before it writes anything, every file of the directory whose
 * name is one NMAP-C writes as a result (the list below, and the same names with the
 * ".tmp" suffix of an interrupted write), and says how many it removed.  Any other file
 * is left alone: the case's own input files (NMAP_Input.dat, input_*.dat, boun.dat,
 * data.id, XVOL.dat) never match, so `-o CASE_DIR` is safe.  Without this a run with
 * fewer output steps than the earlier one would leave the earlier run's later DISP and
 * SIGEP files beside its own, indistinguishable from them.  A result name that is a
 * symbolic link is refused (the run stops before writing, naming it), never followed.
 * Calls: platform (nm_make_dir, nm_list_dir, nm_remove_file), error.  Never prints
 * except the one note on the log stream it is given. */
#include <ctype.h>
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "output.h"
#include "platform.h"

/* "PREFIX" digits+ "SUFFIX" */
static int numbered(const char *name, const char *prefix, const char *suffix)
{
    size_t p = strlen(prefix), s = strlen(suffix), n = strlen(name), k;
    if (n <= p + s || strncmp(name, prefix, p) != 0 || strcmp(name + n - s, suffix) != 0) return 0;
    for (k = p; k < n - s; k++)
        if (!isdigit((unsigned char)name[k])) return 0;
    return 1;
}

int nm_output_is_result_name(const char *name)
{
    static const char *const fixed[] = { "NodalMass.OUT", "SupportSize.OUT", "NMAP_Model.OUT",
                                         "history.csv", "nmap.pvd", "wavebar_history.csv", NULL };
    char base[512];
    size_t n = strlen(name);
    int k;
    if (n >= sizeof base) return 0;
    memcpy(base, name, n + 1);
    if (n > 4 && strcmp(base + n - 4, ".tmp") == 0) base[n - 4] = '\0';   /* interrupted write */
    for (k = 0; fixed[k]; k++)
        if (strcmp(base, fixed[k]) == 0) return 1;
    return numbered(base, "DISP_", ".OUT") || numbered(base, "SIGEP_", ".OUT") ||
           numbered(base, "nmap_", ".vtu");
}

typedef struct {
    const char *dir;
    int removed, refused;
    char first[256];
} sweep;

static void remove_if_result(void *arg, const char *name)
{
    sweep *s = arg;
    int k;
    if (s->refused || !nm_output_is_result_name(name)) return;
    k = nm_remove_file(s->dir, name);
    if (k < 0) s->refused = 1;   /* a symbolic link: the message is recorded */
    if (k > 0) {
        if (s->removed == 0) snprintf(s->first, sizeof s->first, "%s", name);
        s->removed++;
    }
}

int nm_output_prepare_dir(const char *dir, FILE *log)
{
    sweep s;
    if (nm_make_dir(dir) != NM_OK) {
        nm_error_mark(NM_KIND_IO);
        return NM_ERR;
    }
    memset(&s, 0, sizeof s);
    s.dir = dir;
    if (nm_list_dir(dir, remove_if_result, &s) != NM_OK) {   /* made, but unreadable */
        nm_error_mark(NM_KIND_IO);
        return NM_ERR;
    }
    if (s.refused) return NM_ERR;
    if (s.removed > 0 && log)
        fprintf(log, "output: %s held %d result file%s of an earlier run (e.g. %s); removed, so that no "
                     "stale DISP or SIGEP file is left beside this run's\n",
                dir, s.removed, s.removed > 1 ? "s" : "", s.first);
    return NM_OK;
}
