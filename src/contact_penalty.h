/* contact_penalty.h - a short-reach particle-pair penalty contact, an option of the
 * semi-Lagrangian path (--contact-method=penalty; issue 8, VALIDATION.md 4c session 8).
 *
 * With the kernel contact (contact.h, the default) the RK rows of contact points span both
 * bodies, and the contact is a soft field of the supports' reach.  With this option:
 *  - no kernel coupling: every point's row holds its own body's nodes only
 *    (nm_contact_set_own_rows: nm_contact_select then releases every other-body node);
 *  - between particles I, J of different bodies closer than r_I + r_J (r = the contact
 *    radius, half the initial spacing V0^(1/3), times --penalty-radius) a repulsive pair
 *    force of magnitude F(delta), delta = r_I + r_J - |x_I - x_J| the overlap:
 *      hertz  (default; LAMMPS MACHDYN smd/hertz):  F = (16/15) K sqrt(R) delta^(3/2),
 *             R = r_I r_J / (r_I + r_J), stored energy U = (2/5) F delta, tangent 1.5 F/delta;
 *      linear: F = k delta, k = K (r_I + r_J) (a bulk column of one spacing), U = k delta^2/2;
 *    K = coef x the harmonic mean of the two particles' bulk moduli (--penalty-coef);
 *  - direction e (unit, from I towards J): the centre line (x_J - x_I)/|x_J - x_I|
 *    (--penalty-dir=line, a central, conservative force), or the surface normal
 *    (--penalty-dir=normal): e = (n_I - n_J)/|n_I - n_J|, n_I the kernel-density normal of
 *    I's body at x_I, outward (contact.h nm_contact_density_normal_ball), so that a
 *    lattice plate does not act as a bumpy surface; falls back to the centre line where a
 *    normal is undefined.  Frictionless.  Physical forces -F e on I and +F e on J: the sum
 *    is zero exactly (momentum); the normal direction is not central (angular momentum
 *    and path independence are not exact; the ledger records the work done);
 *    or (--penalty-dir=normal-gap) a flat-surface potential: e = (m_I - m_J)/|m_I - m_J|
 *    from the bodies' OWN density normals m = -grad rho_own/|...| (so that the other
 *    body's lattice does not tilt it), the overlap measured along it,
 *    delta = s - e.(x_J - x_I), and a lateral weight
 *    w(rho) = A W(rho/Rw) / (integral of W dA), rho the distance of x_J - x_I across e,
 *    W the radial cubic B-spline, Rw = 2 initial spacings, A the initial spacing squared:
 *    U = w G(delta) (G the law's energy), forces -dU/dx with e held fixed.  Summed over a
 *    square lattice w is 1 to +-0.4 %, so a particle pressed on a lattice plate feels
 *    F(delta) whatever its place over it (no bumps), and the force is conservative where
 *    e is constant; pairs within sqrt(s^2 + Rw^2); falls back to the centre line.
 *  - (--penalty-dir=master; session 9) a master-surface potential: of the pair's two
 *    bodies one is the master (the body whose nodes are all fixed in x, y and z; else the
 *    one with more particles; else the lower body index) and e is the master node's own
 *    outward density normal n_M alone (the other body's shape, its corners and lattice do
 *    not enter), delta = s - e.d and U = w G(delta) as normal-gap, w on the master's
 *    lattice spacing; only master nodes on their body's surface take part.  With a fixed
 *    master n is constant and the force is the exact -grad U: the contact stores energy
 *    while in contact and returns it at separation, and a flat lattice plate is flat.
 *    A moving master's normal is recomputed every evaluation and held fixed in the
 *    derivative (not an exact potential there).
 * The pairs come from the semi-Lagrangian candidate lists (O(N)): a pair in contact is in
 * one of the two lists whenever the supports reach the contact distance (r_I + r_J, one
 * spacing; normal-gap: sqrt(s^2 + Rw^2), 2.24 spacings; the Taylor bar's are 2.5).  Each unordered pair is taken once: at the smaller
 * index, or at the one whose list holds the other.
 * The forces enter f_int (f_int += F e at I, -F e at J) and, for the energy ledger, their
 * own array (history.csv column "contact", part of the internal work).  The stable step
 * takes the pair springs' Gershgorin bound omega^2 <= max_I sum_J k_IJ (1/m_I +
 * 1/sqrt(m_I m_J)) (timestep.h nm_dt_with_penalty), fixed nodes left out.
 */
#ifndef NM_CONTACT_PENALTY_H
#define NM_CONTACT_PENALTY_H

#include "contact.h"
#include "material.h"
#include "model.h"
#include "neighbor.h"

enum { NM_CMETHOD_KERNEL = 0, NM_CMETHOD_PENALTY = 1 };
enum { NM_PLAW_HERTZ = 0, NM_PLAW_LINEAR = 1 };
enum { NM_PDIR_LINE = 0, NM_PDIR_NORMAL = 1, NM_PDIR_NORMAL_GAP = 2, NM_PDIR_MASTER = 3 };

typedef struct {
    int method;       /* NM_CMETHOD_*: 0 the kernel contact (default) */
    int law;          /* NM_PLAW_* */
    int dir;          /* NM_PDIR_* */
    double coef;      /* stiffness factor on the bulk modulus (0: 1) */
    double radius;    /* contact radius in half initial spacings (0: 1) */
} nm_penalty_options;

typedef struct nm_penalty nm_penalty;

/* The pair law: force magnitude for the overlap delta > 0 of a pair with stiffness K
 * (pressure units), reduced radius R and reach s = r_I + r_J; *energy the stored energy,
 * *stiff dF/ddelta (either may be NULL).  0 for delta <= 0. */
double nm_penalty_law(int law, double K, double R, double s, double delta, double *energy, double *stiff);

/* NULL and NM_OK when o->method is the kernel contact. */
int nm_penalty_create(const nm_penalty_options *o, const nm_model *m, const nm_material *mats, nm_penalty **out);
void nm_penalty_destroy(nm_penalty *p);

/* The pair forces at positions x [3n] over the candidate lists cand (rows with another
 * body's nodes marked in mixed [n], may be NULL: all), added to fint [3n]; ct gives the
 * bodies and the density normal.  Keeps this evaluation's forces for the ledger (the
 * previous one's in the old array). */
void nm_penalty_forces(nm_penalty *p, const nm_contact *ct, const nm_csr *cand, const unsigned char *mixed,
                       const double *x, double *fint);
/* The ledger's view: this and the previous evaluation's pair forces [3n]. */
const double *nm_penalty_fnow(const nm_penalty *p);
const double *nm_penalty_fold(const nm_penalty *p);
/* Before the first evaluation of a resumed run: the last evaluation's forces f [3n] and
 * spring bound omega2, from the restart state (the ledger's trapezoid and the next step
 * need them; a fresh run has none). */
void nm_penalty_restore(nm_penalty *p, const double *f, double omega2);
/* omega^2 bound of the pair springs of the last evaluation (0: no pair). */
double nm_penalty_omega2(const nm_penalty *p);

typedef struct {
    int pairs;            /* pairs in contact at the last evaluation */
    int pairs_max;        /* most over the run */
    double overlap_max;   /* deepest overlap over the run, in units of r_I + r_J */
    double energy;        /* stored energy of the pairs at the last evaluation */
    double fallbacks;     /* pair-evaluations of --penalty-dir=normal on the centre line */
    int law, dir;
    double coef, radius;
} nm_penalty_stats;
void nm_penalty_get_stats(const nm_penalty *p, nm_penalty_stats *st);
const char *nm_penalty_law_name(int law);
const char *nm_penalty_dir_name(int dir);

#endif
