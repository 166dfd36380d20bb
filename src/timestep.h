/* timestep.h - the stable time step of the explicit scheme, estimated from the
 * discretization itself: the largest eigenvalue omega_max^2 of M^-1 K (lumped mass,
 * elastic stiffness of the nodal-integration operator, constrained dofs removed) by
 * the Lanczos process with a residual bound (timestep.c), then dt_crit = 2 / omega_max
 * (central difference).  This accounts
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
    int node;           /* 0-based node where the dominant mode is largest (-1: not computed) */
    int iterations;     /* Lanczos steps (each applies K twice: two passes) */
} nm_dtinfo;

/* hist, hist_off: the points' material histories (the solver's), or NULL for the
 * initial state; a model with a tangent hook (material.h) gives its current stiffness
 * from them, the others their elastic constants. */
int nm_stable_timestep(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                       const double *hist, const int *hist_off, nm_dtinfo *info);

/* The same to a looser tolerance, for frequent re-estimates: the Lanczos process stops
 * once the residual bound is below 1e-3 of the Ritz value (the estimate is still the
 * upper end, Ritz value plus bound), in one pass; info->node is -1. */
int nm_stable_timestep_quick(const nm_smooth *sm, const nm_model *m, const nm_material *mats,
                             const double *hist, const int *hist_off, nm_dtinfo *info);

#endif
