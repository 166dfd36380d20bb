/* solver.h - the explicit dynamic solver's state and its steps.
 *
 * Unknowns are the RK nodal coefficients d_I (displacement), v_I, a_I (manual eq. 1:
 * u^h(x) = sum_I Psi_I(x) d_I).  Integration points are the nodes (nodal integration,
 * SCNI): point L carries the deformation gradient F_L, the Cauchy stress, the strain
 * and the material history.  Only what the scene needs is allocated: no history for an
 * elastic scene, no nodal force array when there are no forces, etc.
 */
#ifndef NM_SOLVER_H
#define NM_SOLVER_H

#include "control.h"
#include "material.h"
#include "model.h"
#include "smooth.h"

/* How essential boundary conditions act on the non-interpolating RK approximation. */
enum {
    NM_BC_COEFFICIENT = 0,  /* NMAP's way: prescribe the nodal coefficient d_I */
    NM_BC_COLLOCATION = 1   /* prescribe u^h(x_I) = sum_J Psi_J(x_I) d_J: the boundary
                               coefficients are solved from the collocation equations
                               (a transformation applied to the constrained rows only) */
};

typedef struct {
    double kinetic;      /* 1/2 sum m v.v */
    double internal;     /* internal work: sum of 1/2 (f_int^n + f_int^{n+1}) . dd */
    double external;     /* external work, including reaction work on prescribed dofs */
    double damping;      /* work of the mass-proportional damping forces */
    double kinetic0;     /* initial kinetic energy */
    double stabilization;/* work of the nodal-integration stabilization forces (part of
                            internal; 0 without stabilization) */
    double hourglass;    /* work of the particle-mode control forces (hourglass.h; part of
                            internal; 0 without it) */
    double contact;      /* work of the penalty contact's pair forces (contact_penalty.h;
                            part of internal; 0 without it) */
    double error;        /* |KE + Wint + Wdamp - KE0 - Wext| / max(KE, Wint, Wext, KE0) */
} nm_energy;

struct nm_semilag;   /* semilag.h */

typedef struct {
    /* what the solver works on (not owned) */
    const nm_control *ctl;
    const nm_model *mdl;
    const nm_material *mats;   /* [ctl->nmat] */
    const nm_smooth *sm;       /* smoothed gradients on the initial configuration */
    int n;
    int bc_mode;               /* NM_BC_* */
    /* semi-Lagrangian state (LSEMI = 1, owned); NULL in a Lagrangian run, which
     * allocates none of it */
    struct nm_semilag *sl;
    /* the integration points this rank computes (distribute.h, parallel.h; force.c
     * builds it at the first force, one rank in the serial build) */
    struct nm_dist *dist;

    /* time */
    double t, dt;              /* current time and step */
    int step, nstep;           /* steps done / to do (an estimate when variable_dt) */
    int variable_dt;           /* dt re-estimated every step (semi-Lagrangian; Lagrangian
                                  once the deformation bound falls below TIMS(3)); the
                                  loop then ends when t reaches TIMS(2) */
    double lag_dt_crit0;       /* Lagrangian: 2/omega_max of the initial operator (0: off) */
    double lag_safety;         /* Lagrangian: safety factor of the step bound */
    double lag_dt_bound;       /* Lagrangian: the current bound (see integrate.c) */
    int variable_from;         /* step at which the Lagrangian step became variable, -1 */
    double dt_min, dt_max;     /* smallest and largest step taken */
    double fscale, dscale;     /* FCURVE(2)-FCURVE(1), DCURVE(2)-DCURVE(1) */

    /* nodal unknowns and forces, [3n] */
    double *d, *v, *a;
    double *fint;              /* internal force at the current state */
    double *fext;              /* external force (NULL when there is none) */
    double *minv;              /* [n] 1 / lumped mass */
    double *damp;              /* [n] mass-proportional damping coefficient DAMP of the node */
    int has_damping;

    /* integration-point state */
    double *F;                 /* [9n] deformation gradient, row-major */
    double *sig;               /* [6n] Cauchy stress, Voigt */
    double *eps;               /* [6n] total strain (rotated sum of increments) */
    double *P;                 /* [9n] first Piola-Kirchhoff stress J sigma F^-T (work array) */
    double *hist;              /* material history (NULL when no model needs any) */
    int *hist_off;             /* [n+1] offsets into hist (NULL with hist) */

    /* nodal output fields (values of the approximation at the nodes) */
    double *u_node, *v_node;   /* [3n] u^h(X_I), v^h(X_I) */

    nm_energy en;
    double *fint_old;          /* [3n] internal force of the previous step (energy ledger) */
    double *fext_old;          /* [3n] or NULL */
    double *work;              /* [9n] step scratch: previous d and v, predicted v */
} nm_solver;

/* Allocate the state, apply initial conditions, compute f_int and a at t = TIMS(1).
 * dt is the step to use (already checked against the stable step). */
int nm_solver_init(nm_solver *s, const nm_control *c, const nm_model *m,
                   const nm_material *mats, const nm_smooth *sm, double dt, int bc_mode);
/* The same with the semi-Lagrangian options (semilag.h; NULL for the defaults of
 * nm_semilag_resolve_options and a fixed dt).  Ignored when LSEMI = 0. */
struct nm_semilag_options;
int nm_solver_init_ex(nm_solver *s, const nm_control *c, const nm_model *m,
                      const nm_material *mats, const nm_smooth *sm, double dt, int bc_mode,
                      const struct nm_semilag_options *semilag_options);
/* 1 when the run has reached its end (step count, or TIMS(2) with a variable step). */
int nm_solver_done(const nm_solver *s);
/* One explicit Newmark step (beta = 0, GAMMA).  NM_ERR on instability, with a message
 * naming the node, the step and the value. */
int nm_solver_step(nm_solver *s);
/* Fill u_node and v_node (u^h and v^h at the nodes) for output. */
void nm_solver_nodal_fields(nm_solver *s);
void nm_solver_free(nm_solver *s);

/* Internal force of the Lagrangian SCNI discretization (force.c):
 *   F_L = I + sum_I d_I (x) b_I(X_L);  Hughes-Winget stress update;
 *   f_I = sum_L V0_L P_L b_I(X_L),  P = J sigma F^-T  (eq. 27 pulled back with eq. 12).
 * Updates F, sig, eps, hist in place. */
int nm_force_lagrangian(nm_solver *s, const double *d, double *fint);
/* The distributed build (parallel.h): 1 when this rank computes point L (always 1 with
 * one rank); share every point's F, stress, strain and history with every rank (before
 * output: rank 0 writes them); free the distribution. */
int nm_force_owns_point(const nm_solver *s, int L);
void nm_force_share_points(nm_solver *s);
/* The same for the files rank 0 alone writes: only rank 0 receives the other ranks'
 * points (nothing else reads them between the re-cuts and re-estimates, which share them
 * with every rank themselves). */
void nm_force_gather_points(nm_solver *s);
void nm_force_dist_free(nm_solver *s);

/* Internal force of the semi-Lagrangian SNNI discretization (force_semilag.c): shape
 * functions and cells on x = X + d, incremental Hughes-Winget update, cell volumes
 * carried with det of the incremental deformation gradient, f_I = sum_L V_L sigma_L b_I. */
int nm_force_semilag(nm_solver *s, const double *d, double *fint);
/* MPI: every point's semi-Lagrangian state (stresses, histories, V, h, stabilization
 * stresses and stress points, particle-mode forces) from its owner to every rank. */
void nm_force_semilag_share_points(nm_solver *s);
/* The same to rank 0 alone (for the files it writes: output, restart; the re-cut and
 * the re-estimate share the state with every rank themselves). */
void nm_force_semilag_gather_points(nm_solver *s);

#endif
