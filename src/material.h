/* material.h - the constitutive-model interface: a table of function pointers and data,
 * one file per model under src/materials/ (elastic.c, drucker_prager.c, j2.c, afc.c),
 * registered by one line in material.c.
 *
 * A model sees one integration point at a time.  The kinematics (force.c,
 * force_semilag.c) hands it the Hughes-Winget rotated stress sigma_n and the strain
 * increment deps (sym of the incremental displacement gradient at mid-step, tensor shear
 * components, Voigt order xx yy zz xy yz xz) and it returns sigma_{n+1} and its updated
 * history variables.  Stress is positive in tension.
 *
 * Each class owns its parameter table (the manual's Tables 1-4: names, descriptions,
 * unit kinds) and its named options (the choices the manual leaves open, with their
 * defaults); the control-file reader and the NMAP_Model.OUT echo read these tables.
 * Each model keeps its derived constants in its own typed struct (materials/consts.h),
 * a member of the union nm_material.k.
 */
#ifndef NM_MATERIAL_H
#define NM_MATERIAL_H

#include "control.h"
#include "materials/consts.h"

typedef struct nm_material nm_material;

/* Per-step context a model may need. */
typedef struct {
    double dt;        /* time step */
    double J;         /* volume ratio V/V0 at the end of the step (<= 0: unknown) */
    double h;         /* characteristic length of the point (nodal spacing, cell size) */
    /* Hughes-Winget incremental rotation of this step, 3x3 row-major (the Q with which
     * the caller formed sigma_rot = Q sigma_n Q^T), or NULL for the identity.  Models
     * with tensorial history (the J2 back stress, effective stresses) rotate it with
     * this Q themselves. */
    const double *Q;
} nm_matctx;

/* Unit kind of a parameter: how the AFC's CONVERT acts on it (stresses multiplied,
 * inverse pressures divided, the rest untouched). */
enum { NM_PU_DIMLESS = 0, NM_PU_STRESS, NM_PU_INV_STRESS, NM_PU_DENSITY, NM_PU_RATE,
       NM_PU_FLAG, NM_PU_CONVERT };

typedef struct {
    const char *name;   /* the manual's name: "E", "TXETXCR", ... */
    const char *desc;   /* the manual's description */
    int unit;           /* NM_PU_* */
} nm_param_info;

/* A named option of a model: a choice the manual does not settle.  choices is
 * "a|b|c" for a keyword option, NULL for a number. */
typedef struct {
    const char *name;
    const char *choices;
    const char *deflt;
    const char *doc;
} nm_option_info;

typedef struct {
    const char *name;          /* "linear elastic", ... */
    int type;                  /* NM_MAT_* */
    const char *title;         /* for NMAP_Model.OUT: "linear elastic (Table 1)" */
    int nparam;                /* Tables 1-4 */
    const nm_param_info *param;
    int nhist;                 /* history doubles per point (0 for elastic) */
    int hist_eps_p;            /* index of effective plastic strain in the history, or -1 */
    int hist_damage_shear;     /* index of the shear damage (DISP column 5), or -1 */
    int hist_damage_tension;   /* index of the tension damage (DISP column 10), or -1 */
    int nopt;
    const nm_option_info *opt;
    /* Check the parameters (m->param, as read) and fill the derived constants with the
     * options at their defaults; on error write a message naming the parameter and its
     * value into err and return NM_ERR. */
    int (*setup)(nm_material *m, char *err, int errlen);
    /* Set one option after setup (NULL when nopt = 0); NM_ERR with a message for an
     * unknown name or value. */
    int (*set_option)(nm_material *m, const char *name, const char *value, char *err, int errlen);
    /* Initialize one point's history (may be NULL when nhist = 0). */
    void (*init_history)(const nm_material *m, double *hist);
    /* Stress update; returns NM_OK, or NM_ERR when the point cannot be updated (the
     * caller names the node and step). */
    int (*update)(const nm_material *m, const nm_matctx *ctx, const double deps[6],
                  double sig[6], double *hist);
    /* Current dilatational wave speed at a point, sqrt((K_t + 4/3 G_t)/rho), from the
     * current tangent (a compacting EOS stiffens); hist may be NULL (initial state). */
    double (*wave_speed)(const nm_material *m, const double *hist);
    /* Current isotropic tangent bound (K_t, G_t) at a point: the stiffest the point can
     * answer a small increment with in its present state; hist may be NULL.  NULL hook:
     * the elastic K, G. */
    void (*tangent)(const nm_material *m, const double *hist, double *K_t, double *G_t);
} nm_material_class;

struct nm_material {
    const nm_material_class *cls;
    int set_id;                         /* material Set ID of the control file */
    double param[NM_MAX_MAT_PARAMS];    /* as read, Tables 1-4 order */
    /* common derived constants, filled by setup (for the AFC: the initial elastic
     * moduli, K = C6/C7) */
    double E, nu, rho, damp;
    double G, K, lambda;                /* shear, bulk, Lame */
    double c_dil;                       /* elastic dilatational wave speed */
    union {                             /* model-specific typed constants */
        nm_j2_const j2;
        nm_dp_const dp;
        nm_afc_const afc;
    } k;
};

/* The class of a material type, or NULL when this build does not implement it. */
const nm_material_class *nm_material_class_of(int type);

/* Create the materials of the control file; unimplemented types and parameter lists of
 * the wrong length are refused with a message naming the set, the type and the count. */
int nm_materials_setup(const nm_control *c, nm_material **mats_out);

/* One material from a class and a parameter list (the driver, the tests):
 * nparam must equal cls->nparam.  Message into err. */
int nm_material_init(nm_material *m, const nm_material_class *cls, int set_id,
                     const double *param, int nparam, char *err, int errlen);

/* Set a named option ("name=value" pieces); message into err. */
int nm_material_set_option(nm_material *m, const char *name, const char *value,
                           char *err, int errlen);

/* Apply one run's option "[SET:]NAME=VALUE" (command line --material-option) to the
 * materials of a case: to material set SET only, or to every material whose model has an
 * option NAME; *changed receives how many (>= 1).  NM_ERR with a message (nm_errmsg)
 * naming the option: a malformed spec, no such set, no material with that option, or a
 * value the model refuses. */
int nm_materials_apply_option(nm_material *mats, int nmat, const char *spec, int *changed);

/* The hooks with their defaults: wave speed (c_dil) and tangent (K, G) of point hist
 * (NULL: the initial state).  For the stable step and the stabilization:
 *     lambda_t = K_t - 2/3 G_t,  c_t = sqrt((K_t + 4/3 G_t) / rho). */
double nm_material_wave_speed(const nm_material *m, const double *hist);
void nm_material_tangent(const nm_material *m, const double *hist, double *K_t, double *G_t);

/* The parameter values in SI: stresses times CONVERT, inverse pressures divided by it
 * (classes without a CONVERT parameter: a copy). */
void nm_material_si_params(const nm_material *m, double *out);

/* Index of a keyword among "a|b|c" choices, or -1. */
int nm_option_choice(const char *choices, const char *value);

/* E, NU, RHO, DAMP checks and the derived G, K, lambda, c_dil (elastic.c); used by
 * every model whose parameter list starts with E and NU.  Writes the reason into err. */
int nm_elastic_constants(nm_material *m, double E, double nu, double rho, double damp,
                         char *err, int errlen);

extern const nm_material_class nm_mat_elastic;
extern const nm_material_class nm_mat_drucker_prager;
extern const nm_material_class nm_mat_j2;
extern const nm_material_class nm_mat_afc_macro;
extern const nm_material_class nm_mat_afc_multi;

#endif
