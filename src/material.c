/* material.c - the table of constitutive models and their creation from the control
 * file's material sets.  Models this build does not implement are refused by name. */
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "material.h"
#include "mem.h"

const nm_material_class *nm_material_class_of(int type)
{
    switch (type) {
    case NM_MAT_ELASTIC: return &nm_mat_elastic;
    case NM_MAT_J2:      return &nm_mat_j2;
    default:             return NULL;
    }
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
        mats[i].cls = cls;
        mats[i].set_id = ms->id;
        memcpy(mats[i].param, ms->param, sizeof ms->param);
        if (cls->setup(&mats[i], err, (int)sizeof err) != NM_OK) {
            nm_free(mats);
            return nm_fail(c->path, ms->param_line, "material set %d (%s): %s", ms->id, cls->name, err);
        }
    }
    *mats_out = mats;
    return NM_OK;
}
