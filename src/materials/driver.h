/* driver.h - the material-point driver: one point of any model driven along a strain
 * or mixed strain/stress path (`nmap material`, and the single-point tests).
 *
 * A path is a sequence of targets e_1, e_2, ... of its control strain e, reached in
 * `steps` equal increments each (several targets = a cyclic path).  Stress positive in
 * tension; compression paths have negative targets.  The control strain and the
 * components held by stress:
 *   hydro            e = tr(eps) (eps = e/3 I), all strains prescribed
 *   uniaxial-strain  e = eps_xx, the other strains 0
 *   unconfined       e = eps_xx, sigma_yy = sigma_zz = 0 (unconfined compression, e < 0)
 *   tension          same as unconfined (uniaxial stress, e > 0)
 *   triaxial-c       stage 1: sigma_xx = sigma_yy = sigma_zz ramped to -confine; stage 2:
 *                    e = eps_xx (e < 0), sigma_yy = sigma_zz = -confine (triaxial compression)
 *   triaxial-e       stage 1 as above; stage 2: e = eps_xx (e > 0, axial unloading below the
 *                    confinement: triaxial extension), sigma_yy = sigma_zz = -confine
 *   shear            e = eps_xy (tensor component; engineering gamma = 2e), others 0
 *   strain           every strain prescribed: the targets are taken six at a time, each
 *                    six the strain tensor eps_xx eps_yy eps_zz eps_xy eps_yz eps_xz
 *                    (tensor shears) reached linearly; e = eps_xx (non-proportional and
 *                    closed cycles in strain space)
 * Shear strains not named are held at 0.  Stress-held components are solved per step by
 * Newton's method with a finite-difference Jacobian on copies of the state.
 * A rigid rotation may be superposed (angle rot_angle about rot_axis, growing linearly
 * over the path): the model then sees rotated increments and a rotated stress, and the
 * rows report the stress rotated back (equal to the unrotated run for an objective model).
 * Increments are logarithmic: J = exp(tr eps), mu = 1/J - 1.
 */
#ifndef NM_MATERIALS_DRIVER_H
#define NM_MATERIALS_DRIVER_H

#include "material.h"

enum { NM_MP_HYDRO, NM_MP_UNIAXIAL_STRAIN, NM_MP_UNCONFINED, NM_MP_TENSION, NM_MP_TRIAXIAL_C,
       NM_MP_TRIAXIAL_E, NM_MP_SHEAR, NM_MP_STRAIN, NM_MP_NPATH };

#define NM_MP_MAXTARGET 64

typedef struct {
    int type;                      /* NM_MP_* */
    int ntarget;
    double target[NM_MP_MAXTARGET];
    int steps;                     /* increments per segment */
    double confine;                /* triaxial confining pressure (> 0 compression) */
    int confine_steps;             /* increments of stage 1 (0: steps) */
    double rate;                   /* |de/dt| (sets ctx.dt), 1/s */
    double h;                      /* ctx.h: cell size (MIDM) */
    double rot_angle;              /* superposed rigid rotation at the end of the path, rad */
    double rot_axis[3];
} nm_mp_path;

typedef struct {
    int step, stage;               /* stage 0: confinement, 1: the path */
    double e;                      /* control strain */
    double eps[6], sig[6];         /* total strain, stress (back-rotated) */
    double p, q;                   /* pressure -tr(sig)/3, von Mises */
    double ev, mu;                 /* tr(eps), rho/rho0 - 1 */
    double dmg_s, dmg_t, eps_p;    /* from the model's history (0 when absent) */
    double work;                   /* sum sig : d eps per unit volume (trapezoid) */
} nm_mp_row;

typedef int (*nm_mp_row_fn)(const nm_mp_row *row, void *user);

/* Name -> NM_MP_* or -1. */
int nm_mp_path_of(const char *name);
const char *nm_mp_path_name(int type);

/* Drive m (after setup and options) along path, calling row() after the initial state
 * and every increment (a non-zero return stops the run).  NM_ERR with a message in err
 * when the model fails or a stress control does not converge. */
int nm_mp_run(const nm_material *m, const nm_mp_path *path, nm_mp_row_fn row, void *user,
              char *err, int errlen);

/* `nmap material ...`: argv[0] is "material".  Returns the exit status. */
int nm_material_driver_main(int argc, char **argv);

#endif
