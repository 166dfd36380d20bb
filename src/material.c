/* material.c - the registry of constitutive models, their creation from the control
 * file's material sets, and the defaults of the hooks.  Adding a model: its file under
 * src/materials/ and one line in the table below.
 * Calls: the classes of src/materials/, error.h, mem.h, libc, libm. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "material.h"
#include "mem.h"

static const nm_material_class *const registry[] = {
    &nm_mat_elastic,            /* type 1, Table 1 */
    &nm_mat_drucker_prager,     /* type 2, Table 2 */
    &nm_mat_j2,                 /* type 3, Table 3 */
    &nm_mat_afc_macro,          /* type 4, Table 4 */
    &nm_mat_afc_multi           /* type 5, Table 4 */
};

const nm_material_class *nm_material_class_of(int type)
{
    size_t k;
    for (k = 0; k < sizeof registry / sizeof registry[0]; k++)
        if (registry[k]->type == type) return registry[k];
    return NULL;
}

/* The control reader's view of the tables (control.h). */
int nm_material_param_count(int type)
{
    const nm_material_class *cls = nm_material_class_of(type);
    return cls ? cls->nparam : 0;
}

const char *nm_material_type_name(int type)
{
    const nm_material_class *cls = nm_material_class_of(type);
    return cls ? cls->name : "unknown";
}

const char *nm_material_param_name(int type, int k)
{
    const nm_material_class *cls = nm_material_class_of(type);
    return cls && k >= 0 && k < cls->nparam ? cls->param[k].name : "?";
}

void nm_material_si_params(const nm_material *m, double *out)
{
    const nm_material_class *cls = m->cls;
    double conv = 1.0;
    int j;
    for (j = 0; j < cls->nparam; j++)
        if (cls->param[j].unit == NM_PU_CONVERT) conv = m->param[j];
    for (j = 0; j < cls->nparam; j++) {
        double v = m->param[j];
        if (cls->param[j].unit == NM_PU_STRESS) v *= conv;
        else if (cls->param[j].unit == NM_PU_INV_STRESS) v /= conv;
        out[j] = v;
    }
}

int nm_option_choice(const char *choices, const char *value)
{
    size_t n = strlen(value);
    int k = 0;
    const char *p = choices;
    if (!choices || n == 0) return -1;
    for (;;) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (len == n && strncmp(p, value, n) == 0) return k;
        if (!bar) return -1;
        p = bar + 1;
        k++;
    }
}

int nm_material_set_option(nm_material *m, const char *name, const char *value,
                           char *err, int errlen)
{
    if (!m->cls->set_option || m->cls->nopt == 0) {
        snprintf(err, (size_t)errlen, "%s has no options (found '%s')", m->cls->name, name);
        return NM_ERR;
    }
    return m->cls->set_option(m, name, value, err, errlen);
}

static int has_option(const nm_material_class *cls, const char *name)
{
    int j;
    for (j = 0; j < cls->nopt; j++)
        if (strcmp(cls->opt[j].name, name) == 0) return 1;
    return 0;
}

int nm_materials_apply_option(nm_material *mats, int nmat, const char *spec, int *changed_out)
{
    char name[64], err[512] = "";
    const char *p = spec, *eq = strchr(spec, '=');
    long set = -1;
    int i, changed = 0;
    size_t len;
    *changed_out = 0;
    if (*p >= '0' && *p <= '9') {               /* SET: */
        char *end;
        set = strtol(p, &end, 10);
        if (*end != ':' || set > 1000000)
            return nm_fail(NULL, 0, "--material-option '%s': expected [SET:]NAME=VALUE", spec);
        p = end + 1;
    }
    if (!eq || eq < p || eq == p || eq[1] == '\0')
        return nm_fail(NULL, 0, "--material-option '%s': expected [SET:]NAME=VALUE", spec);
    len = (size_t)(eq - p);
    if (len >= sizeof name) return nm_fail(NULL, 0, "--material-option '%s': the name is too long", spec);
    memcpy(name, p, len);
    name[len] = '\0';
    for (i = 0; i < nmat; i++) {
        nm_material *m = &mats[i];
        if (set >= 0 && m->set_id != set) continue;
        if (!has_option(m->cls, name)) {
            if (set >= 0)
                return nm_fail(NULL, 0, "--material-option '%s': material set %ld (%s) has no option %s "
                                        "(nmap material --list)", spec, set, m->cls->name, name);
            continue;
        }
        if (nm_material_set_option(m, name, eq + 1, err, (int)sizeof err) != NM_OK)
            return nm_fail(NULL, 0, "--material-option '%s': material set %d (%s): %s", spec, m->set_id,
                           m->cls->name, err);
        changed++;
    }
    if (changed == 0) {
        if (set >= 0) return nm_fail(NULL, 0, "--material-option '%s': the case has no material set %ld", spec, set);
        return nm_fail(NULL, 0, "--material-option '%s': no material of the case has an option %s "
                                "(nmap material --list)", spec, name);
    }
    *changed_out = changed;
    return NM_OK;
}

int nm_material_init(nm_material *m, const nm_material_class *cls, int set_id,
                     const double *param, int nparam, char *err, int errlen)
{
    memset(m, 0, sizeof *m);
    if (nparam != cls->nparam) {
        snprintf(err, (size_t)errlen, "%s (type %d) takes %d parameters, found %d", cls->name,
                 cls->type, cls->nparam, nparam);
        return NM_ERR;
    }
    m->cls = cls;
    m->set_id = set_id;
    memcpy(m->param, param, (size_t)nparam * sizeof *param);
    return cls->setup(m, err, errlen);
}

int nm_materials_setup(const nm_control *c, nm_material **mats_out)
{
    nm_material *mats;
    int i;
    *mats_out = NULL;
    mats = nm_alloc((size_t)(c->nmat > 0 ? c->nmat : 1), sizeof *mats, "materials");
    for (i = 0; i < c->nmat; i++) {
        const nm_matset *ms = &c->mat[i];
        const nm_material_class *cls = nm_material_class_of(ms->type);
        char err[512] = "";
        if (!cls) {
            nm_free(mats);
            return nm_fail(c->path, ms->line,
                           "material set %d: type %d (%s) is not implemented in this version of NMAP-C",
                           ms->id, ms->type, nm_material_type_name(ms->type));
        }
        if (ms->nparam != cls->nparam) {
            nm_free(mats);
            return nm_fail(c->path, ms->param_line,
                           "material set %d (%s, type %d): expected %d parameters (manual Tables 1-4), found %d",
                           ms->id, cls->name, ms->type, cls->nparam, ms->nparam);
        }
        if (nm_material_init(&mats[i], cls, ms->id, ms->param, ms->nparam, err, (int)sizeof err) != NM_OK) {
            nm_free(mats);
            return nm_fail(c->path, ms->param_line, "material set %d (%s): %s", ms->id, cls->name, err);
        }
    }
    *mats_out = mats;
    return NM_OK;
}

double nm_material_wave_speed(const nm_material *m, const double *hist)
{
    return m->cls->wave_speed ? m->cls->wave_speed(m, hist) : m->c_dil;
}

void nm_material_tangent(const nm_material *m, const double *hist, double *K_t, double *G_t)
{
    if (m->cls->tangent) {
        m->cls->tangent(m, hist, K_t, G_t);
    } else {
        *K_t = m->K;
        *G_t = m->G;
    }
}
