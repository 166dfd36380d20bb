/* material.h - the constitutive-model interface: a small table of function pointers,
 * one file per model (mat_elastic.c, mat_j2.c, later mat_drucker_prager.c, mat_afc.c).
 *
 * A model sees one integration point at a time.  The kinematics (force.c) hands it the
 * Hughes-Winget rotated stress sigma_n and the strain increment deps (sym of the
 * incremental displacement gradient at mid-step, tensor shear components, Voigt order
 * xx yy zz xy yz xz) and it returns sigma_{n+1} and its updated history variables.
 * Stress is positive in tension.
 */
#ifndef NM_MATERIAL_H
#define NM_MATERIAL_H

#include "control.h"

typedef struct nm_material nm_material;

/* Per-step context a model may need. */
typedef struct {
    double dt;        /* time step */
    double J;         /* volume ratio V/V0 at the end of the step */
    double h;         /* characteristic length of the point (nodal spacing) */
    /* Hughes-Winget incremental rotation of this step, 3x3 row-major (the Q with which
     * the caller formed sigma_rot = Q sigma_n Q^T), or NULL for the identity.  Models
     * with tensorial history (the J2 back stress) rotate it with this Q themselves. */
    const double *Q;
} nm_matctx;

typedef struct {
    const char *name;          /* "linear elastic", ... */
    int type;                  /* NM_MAT_* */
    int nparam;                /* Tables 1-4 */
    int nhist;                 /* history doubles per point (0 for elastic) */
    int hist_eps_p;            /* index of effective plastic strain in the history, or -1 */
    int hist_damage_shear;     /* index of the shear damage, or -1 */
    int hist_damage_tension;   /* index of the tension damage, or -1 */
    /* Check the parameters and fill the derived constants; on error write a message
     * naming the parameter and its value into err and return NM_ERR. */
    int (*setup)(nm_material *m, char *err, int errlen);
    /* Initialize one point's history (may be NULL when nhist = 0). */
    void (*init_history)(const nm_material *m, double *hist);
    /* Stress update; returns NM_OK, or NM_ERR when the point cannot be updated (the
     * caller names the node and step). */
    int (*update)(const nm_material *m, const nm_matctx *ctx, const double deps[6],
                  double sig[6], double *hist);
    /* Current dilatational wave speed at a point (for the time step); hist may be NULL. */
    double (*wave_speed)(const nm_material *m, const double *hist);
} nm_material_class;

struct nm_material {
    const nm_material_class *cls;
    int set_id;                         /* material Set ID of the control file */
    double param[NM_MAX_MAT_PARAMS];    /* as read, Tables 1-4 order */
    /* common derived constants, filled by setup */
    double E, nu, rho, damp;
    double G, K, lambda;                /* shear, bulk, Lame */
    double c_dil;                       /* elastic dilatational wave speed */
    double extra[16];                   /* model-specific constants */
};

/* The class of a material type, or NULL when this build does not implement it. */
const nm_material_class *nm_material_class_of(int type);

/* Create the materials of the control file; unimplemented types are refused with a
 * message naming the set and the type. */
int nm_materials_setup(const nm_control *c, nm_material **mats_out);

/* E, NU, RHO, DAMP checks and the derived G, K, lambda, c_dil (mat_elastic.c); used by
 * every model whose parameter list starts with E and NU.  Writes the reason into err. */
int nm_elastic_constants(nm_material *m, double E, double nu, double rho, double damp,
                         char *err, int errlen);

extern const nm_material_class nm_mat_elastic;
extern const nm_material_class nm_mat_j2;

#endif
