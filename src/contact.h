/* contact.h - kernel contact between bodies (manual eqs. 32-37, physics.md 5.4).
 *
 * Contact acts inside the semi-Lagrangian nodal integration (force_semilag.c), at each
 * integration point L, through two hooks:
 *
 *  1. nm_contact_select: which nodes of OTHER bodies join L's RK neighbour set this step
 *     (natural kernel contact, eq. 34: the overlapping kernels of two bodies in contact
 *     act like one continuum, a "gap element", while the interface is in compression or
 *     the bodies approach; a separating, non-compressed pair is released);
 *  2. the kinematic contact of ICONTACT 2, 3 (nm_contact_frame_at and the functions
 *     after it): in the frame of the contact normal (nm_contact_normal: level-set normal
 *     eqs. 35-37 for ICONTACT = 2, nodal orientation for ICONTACT = 3) and with
 *     mu = mean of the two bodies' FRIC_COEFF, the other body's nodes enter L's strain
 *     with their normal motion and a Coulomb stick fraction beta of the tangential one,
 *     and L's forces are the exact conjugates of that strain.  force_semilag.c does the
 *     integration and calls these; contact.c never calls a material model (the
 *     stick-fraction search takes the trial update as a callback).
 *     nm_contact_record_kinematic keeps the statistics.
 *  ICONTACT 1, and points of ICONTACT 2, 3 without a frame, keep the raw forces of
 *     natural kernel contact; nm_contact_record_raw records them (docs/notes/contact.md).
 *
 * A scene with one body, or ICONTACT = 0, creates no contact object (NULL) and does no
 * contact work at all.
 * The exact rules (tolerances, coincident points, weights) are in contact.c's header and
 * docs/notes/contact.md.
 */
#ifndef NM_CONTACT_H
#define NM_CONTACT_H

#include "control.h"
#include "model.h"

typedef struct nm_contact nm_contact;

/* NULL (and NM_OK) when the scene needs no contact. */
int nm_contact_create(const nm_control *c, const nm_model *m, nm_contact **out);
void nm_contact_destroy(nm_contact *ct);

/* Point L (0-based, body m->body[L]) with ncand candidate nodes cand[] (any body; those of
 * L's own body are always kept and their keep[] is set to 1).  x: current positions [3n],
 * v: velocities [3n], sig_prev: stresses of the previous step [6n] (Voigt).  Writes keep[k]. */
void nm_contact_select(const nm_contact *ct, int L, int ncand, const int *cand,
                       const double *x, const double *v, const double *sig_prev,
                       unsigned char *keep);

/* A point L whose row nb[0..nnb-1] (after selection; psi, grad: its shape values and
 * smoothed gradients, f[3k]: the contributions it adds to node nb[k]) meets another body
 * but is not projected: ICONTACT 1 (natural kernel contact), or ICONTACT 2, 3 where
 * nm_contact_frame_at found no frame.  Changes nothing; records the statistics (ICONTACT
 * 1: the normal and tangential force sent to each other body; no frame: skipped). */
void nm_contact_record_raw(nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                           const double *grad, const double *f);

/* Sum over all points of |normal contact force| of the last step, and the largest ratio
 * |f_t| / (mu |f_n|) met (<= 1 when Coulomb holds): for tests and the log. */
double nm_contact_normal_force(const nm_contact *ct);
double nm_contact_max_friction_ratio(const nm_contact *ct);
void nm_contact_begin_step(nm_contact *ct);   /* reset the per-step statistics */

/* --- additions (contact.c) --------------------------------------------------------- */

/* Sign convention of f: f_k is the INTERNAL force contribution (it enters
 * m a = f_ext - f_int), so the physical force L exerts on node k is -f_k.  With the
 * outward normal n of L's body, the contact force L sends to the other body
 * F = sum_{k in other body} f_k is compressive when F.n < 0 and tensile when F.n > 0. */

/* Current positions [3n] for the nodal-orientation normal (ICONTACT = 3); call once per
 * step before the point calls (the pointer is kept, not copied).  Without it ICONTACT = 3
 * falls back to the level-set normal and counts the point in stats.fallbacks. */
void nm_contact_set_positions(nm_contact *ct, const double *x);

/* Initial particle volumes [n] for the density normal's weights (pointer kept, not
 * copied; constant over the run, so that the normal does not depend on the point order). */
void nm_contact_set_volumes(nm_contact *ct, const double *vol);

/* Which contact normal the kinematic contact and the statistics use: NM_CNORMAL_DEFAULT,
 * the ICONTACT's own (2: level set, 3: nodal orientation), or one of the others whatever
 * ICONTACT says (command line --contact-normal; contact.c's header has the formulas). */
enum { NM_CNORMAL_DEFAULT = 0, NM_CNORMAL_LEVELSET = 1, NM_CNORMAL_ORIENTATION = 2, NM_CNORMAL_DENSITY = 3 };
void nm_contact_set_normal_kind(nm_contact *ct, int kind);

/* on = 1: nm_contact_select releases every node of another body, so that each point's row
 * holds its own body's nodes only (the penalty contact of contact_penalty.h acts instead). */
void nm_contact_set_own_rows(nm_contact *ct, int on);

/* The kernel-density normal at node L (outward from L's body, as --contact-normal=density)
 * over the nodes of cand[0..ncand-1] within R0 of x_L (a candidate list instead of a row;
 * needs nm_contact_set_positions); own_only = 1: -grad rho_own alone (L's body's own
 * surface normal).  Returns 1 when defined. */
int nm_contact_density_normal_ball(const nm_contact *ct, int L, int ncand, const int *cand, double R0, int own_only,
                                   double n[3]);

/* Statistics of one point treated by the kinematic contact of force_semilag.c
 * (ICONTACT 2, 3): F = V sigma g_other, the force L's integration would send to the other
 * bodies' nodes, of which n (n.F) + beta P_t F is transmitted (P_t = I - n n); mu of the
 * pair (the smallest met in the row).  Counts a slip when 0 < beta < 1 or (beta = 0 and
 * mu > 0), and keeps fn_sum, ft_sum and ratio_max. */
void nm_contact_record_kinematic(nm_contact *ct, const double F[3], const double n[3], double beta, double mu);

typedef struct {
    int points;          /* points whose list held nodes of another body */
    int pairs;           /* (point, other body) pairs processed */
    int tension;         /* unused since the force split went (kept at 0) */
    int slip;            /* kinematic points with beta < 1 (slip) */
    int fallbacks;       /* unprojected points whose preferred normal was undefined */
    int skipped;         /* ICONTACT 2, 3 points without a frame (raw forces), or ICONTACT 1
                            points without a normal or own-body node */
    double fn_sum;       /* sum of |F_n| transmitted (= nm_contact_normal_force) */
    double ft_sum;       /* sum of |F_t| transmitted */
    double ratio_max;    /* = nm_contact_max_friction_ratio */
} nm_contact_stats;

void nm_contact_get_stats(const nm_contact *ct, nm_contact_stats *st);
/* Replace the step's statistics (the MPI build: each rank's, combined by force_semilag.c). */
void nm_contact_set_stats(nm_contact *ct, const nm_contact_stats *st);
/* The contact normal at point L (outward normal of L's body):
 * level set for ICONTACT 1 and 2, nodal orientation for 3, each falling back to the
 * other.  Returns 1 when defined (0 also when the list holds no other-body node). */
int nm_contact_normal(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                      const double *grad, double n[3]);
/* mu of the pair of body sets (0-based), the mean of their FRIC_COEFF. */
double nm_contact_mu(const nm_contact *ct, int body_a, int body_b);
/* ICONTACT of the contact object (1, 2 or 3). */
int nm_contact_kind(const nm_contact *ct);
/* Body set (0-based) of node i as the contact object knows it. */
int nm_contact_body(const nm_contact *ct, int i);
/* The body sets of all nodes, [n] (nm_contact_body of each; for loops over a row). */
const int *nm_contact_bodies(const nm_contact *ct);

/* --- kinematic contact at a point (ICONTACT 2, 3; the header of contact.c) ---------
 * Called by force_semilag.c at each point L whose row meets another body.  Arrays:
 * d, dprev: displacements now and at the previous evaluation [3n]; nb, psi, grad: L's
 * row as in nm_contact_record_raw. */
typedef struct {
    int bL;           /* body set of L */
    double n[3];      /* contact normal, outward from L's body */
    double wown;      /* sum over L's own-body nodes of Psi_I(x_L), > 0 */
    double mu;        /* smallest friction coefficient of L's body with the row's others */
    double dbar[3];   /* L's own-body increment at x_L (nm_contact_own_increment) */
} nm_contact_frame;

/* 1 and the frame (dbar zero) when the row holds another body's nodes, the normal is
 * defined and the own-body nodes carry a positive share of the partition of unity. */
int nm_contact_frame_at(const nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                        const double *grad, nm_contact_frame *fr);
/* fr->dbar = sum_own Psi_I du_I / sum_own Psi_I, du = d - dprev. */
void nm_contact_own_increment(const nm_contact *ct, nm_contact_frame *fr, int nnb, const int *nb,
                              const double *psi, const double *d, const double *dprev);
/* du_I as L's approximation sees it: d_I - dprev_I, and for a node of another body in a
 * frame (fr != NULL) dbar + n (n.(du - dbar)) + beta P_t (du - dbar). */
void nm_contact_node_increment(const nm_contact *ct, const nm_contact_frame *fr, double beta, int I,
                               const double *d, const double *dprev, double du[3]);
/* G = sum_k du_k (x) grad_k with nm_contact_node_increment (fr may be NULL). */
void nm_contact_gradient(const nm_contact *ct, const nm_contact_frame *fr, double beta, int nnb, const int *nb,
                         const double *grad, const double *d, const double *dprev, double G[9]);
/* F = V S g_o, g_o = sum of the gradients of the nodes not of body bL (S Voigt). */
void nm_contact_other_force(const nm_contact *ct, int bL, int nnb, const int *nb, const double *grad,
                            const double *S, double V, double F[3]);
/* beta |P_t F| / (mu |n.F|) for n.F < 0; +inf for n.F >= 0 with beta |P_t F| > 0; 0 if that is 0. */
double nm_contact_coulomb_ratio(const double F[3], const double n[3], double beta, double mu);

/* One trial material update of the stick-fraction search: from the point's saved state
 * (the callback restores it), strain by G and give the updated stress and volume.
 * Returns NM_OK, or an error (cleared by the search, which then looks lower). */
typedef struct nm_contact_trial nm_contact_trial;
typedef int (*nm_contact_trial_fn)(nm_contact_trial *t, const double G[9], double sig[6], double *V);
/* The stick fraction beta in [0, 1] of a frictional frame (fr->mu > 0, fr->dbar set):
 * 1 if the full tangential motion keeps beta |P_t F| <= mu |n.F|, F the other-body force
 * of the trial stress; else bisection to 1e-6 (at most 40 trials). */
double nm_contact_stick_fraction(const nm_contact *ct, const nm_contact_frame *fr, int nnb, const int *nb,
                                 const double *grad, const double *d, const double *dprev,
                                 nm_contact_trial_fn trial, nm_contact_trial *t);

/* The forces conjugate to the projected kinematics.  project_share: a contribution st of
 * node J, if J is of another body, becomes n (n.st) + beta P_t st, and (1 - beta) P_t st
 * is added to rest (rest may be NULL).  share_rest: rest goes to L's own nodes,
 * f[3k] += (Psi_k / wown) rest, and the same into acc[3k] (per row entry, like f) when
 * acc is not NULL.
 * project_forces: the stress forces f[3k] = V sigma grad_k of the row made conjugate:
 * every other-body share projected, (1 - beta) P_t V sigma g_o to the own nodes. */
void nm_contact_project_share(const nm_contact *ct, const nm_contact_frame *fr, double beta, int J,
                              double st[3], double rest[3]);
void nm_contact_share_rest(const nm_contact *ct, const nm_contact_frame *fr, int nnb, const int *nb,
                           const double *psi, const double rest[3], double *f, double *acc);
void nm_contact_project_forces(const nm_contact *ct, const nm_contact_frame *fr, double beta, int nnb,
                               const int *nb, const double *psi, const double *grad, const double *S, double V,
                               double *f);

#endif
