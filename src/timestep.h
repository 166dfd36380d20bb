/* timestep.h - the stable time step of the explicit scheme, estimated from the
 * discretization itself: the largest eigenvalue omega_max^2 of M^-1 K (lumped mass,
 * elastic stiffness of the nodal-integration operator, constrained dofs removed) by
 * power iteration, then dt_crit = 2 / omega_max (central difference).  This accounts
 * for the kernel, the support size and SCNI at once, where a formula h/c would need a
 * tuned factor (reference-data.md section 7). */
#ifndef NM_TIMESTEP_H
#define NM_TIMESTEP_H

#include "material.h"
#include "model.h"
#include "smooth.h"

typedef struct {
    double omega_max;   /* largest angular frequency of the discrete system */
    double dt_crit;     /* 2 / omega_max */
    int node;           /* 0-based node where the dominant mode is largest */
    int iterations;     /* power iterations used */
} nm_dtinfo;

int nm_stable_timestep(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                       nm_dtinfo *info);

/* The same, warm-started: mode [3n] holds the dominant mode of an earlier estimate (all
 * zeros the first time) and receives the new one.  From a warm start the iteration stops
 * after 5 iterations once the Rayleigh quotient changes by < 1e-3 relative, and after 20
 * at most; the caller re-estimates often, so a slightly low omega is corrected soon. */
int nm_stable_timestep_warm(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                            double *mode, nm_dtinfo *info);

#endif
