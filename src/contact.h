/* contact.h - kernel contact between bodies (manual eqs. 32-37, physics.md 5.4).
 *
 * Contact acts inside the semi-Lagrangian nodal integration (force_semilag.c), at each
 * integration point L, through two hooks:
 *
 *  1. nm_contact_select: which nodes of OTHER bodies join L's RK neighbour set this step
 *     (natural kernel contact, eq. 34: the overlapping kernels of two bodies in contact
 *     act like one continuum, a "gap element", while the interface is in compression or
 *     the bodies approach; a separating, non-compressed pair is released);
 *  2. the normal (nm_contact_normal: level-set normal eqs. 35-37 for ICONTACT = 2, nodal
 *     orientation for ICONTACT = 3) and mu = mean of the two bodies' FRIC_COEFF, with
 *     which force_semilag.c projects the kinematics of the other body's nodes (normal
 *     motion, and a Coulomb stick fraction of the tangential one) and forms the conjugate
 *     forces; nm_contact_record_kinematic keeps the statistics.
 *  nm_contact_adjust, the earlier force split (split the part of L's force contributions
 *     that acts on the other body into a normal component and a tangential one capped by
 *     Coulomb friction, the change put back on L's own body), is still used for ICONTACT
 *     = 1 (statistics only, no change) and where the kinematic frame is undefined.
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

/* Point L's neighbour list nb[0..nnb-1] (after selection), the smoothed gradients
 * grad[3k] = b_k(x_L) and shape values psi[k] = Psi_k(x_L) of that list, and the force
 * contributions f[3k] that L will add to node nb[k].  Adjusts f in place (ICONTACT 2, 3)
 * and accumulates the contact force statistics.  v: velocities. */
void nm_contact_adjust(nm_contact *ct, int L, int nnb, const int *nb, const double *psi,
                       const double *grad, const double *v, double *f);

/* Sum over all points of |normal contact force| of the last step, and the largest ratio
 * |f_t| / (mu |f_n|) met (<= 1 when Coulomb holds): for tests and the log. */
double nm_contact_normal_force(const nm_contact *ct);
double nm_contact_max_friction_ratio(const nm_contact *ct);
void nm_contact_begin_step(nm_contact *ct);   /* reset the per-step statistics */

/* --- additions (contact.c) --------------------------------------------------------- */

/* Sign convention of f in nm_contact_adjust: f_k is the INTERNAL force contribution
 * (it enters m a = f_ext - f_int), so the physical force L exerts on node k is -f_k.
 * With the outward normal n of L's body, the contact force L sends to the other body
 * F_c = sum_{k in other body} f_k is compressive when F_c.n < 0 and tensile (pulling the
 * bodies together, released) when F_c.n > 0. */

/* Current positions [3n] for the nodal-orientation normal (ICONTACT = 3); call once per
 * step before the adjust calls (the pointer is kept, not copied).  Without it ICONTACT = 3
 * falls back to the level-set normal and counts the point in stats.fallbacks. */
void nm_contact_set_positions(nm_contact *ct, const double *x);

/* Statistics of one point treated by the kinematic contact of force_semilag.c
 * (ICONTACT 2, 3): F = V sigma g_other, the force L's integration would send to the other
 * bodies' nodes, of which n (n.F) + beta P_t F is transmitted (P_t = I - n n); mu of the
 * pair (the smallest met in the row).  Counts a slip when 0 < beta < 1 or (beta = 0 and
 * mu > 0), and keeps fn_sum, ft_sum and ratio_max as nm_contact_adjust does. */
void nm_contact_record_kinematic(nm_contact *ct, const double F[3], const double n[3], double beta, double mu);

typedef struct {
    int points;          /* points whose list held nodes of another body (adjust calls) */
    int pairs;           /* (point, other body) pairs processed */
    int tension;         /* pairs whose normal force was tensile and was dropped */
    int slip;            /* pairs whose tangential force was capped (slip) */
    int fallbacks;       /* points whose preferred normal was undefined */
    int skipped;         /* points left unchanged (no normal, or no own-body node) */
    double fn_sum;       /* sum of |F_n| after the adjustment (= nm_contact_normal_force) */
    double ft_sum;       /* sum of |F_t| after the adjustment */
    double ratio_max;    /* = nm_contact_max_friction_ratio */
} nm_contact_stats;

void nm_contact_get_stats(const nm_contact *ct, nm_contact_stats *st);
/* The contact normal nm_contact_adjust uses at point L (outward normal of L's body):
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

#endif
