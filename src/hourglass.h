/* hourglass.h - particle-mode control of the semi-Lagrangian nodal integration: a
 * penalty on each particle's departure from the RK interpolant of its neighbours
 * (after the hourglass control of Ganzenmueller 2015, CMAME 286, for total-Lagrangian
 * SPH, where the departure is x_ij - F X_ij; here it is the RK form of the same idea).
 *
 * At point L (= particle L) with row nodes I, values Psi_I(x_L) and increments du_I of
 * this step,
 *     delta_L = du_L - sum_I Psi_I(x_L) du_I                          (the departure)
 * is zero for every linear field (the RK functions reproduce it: sum_I Psi_I d_I = d_L
 * when d_I = A x_I + b), so uniform strain and rigid motion feel nothing; the odd-even
 * particle modes that nodal integration cannot see (and particles passing each other)
 * make it of the order of du itself.  A restoring force of stiffness
 *     k_L = c M V_L / h_L^2,     M = lambda + 2 G (the P-wave modulus),
 * is accumulated incrementally, like a stress, and turned with the step's rotation Q:
 *     H_L <- Q H_L + k_L delta_L.
 * Its internal forces are the conjugates of delta_L, so its work is that of a spring
 * (the energy ledger's "hourglass" column):
 *     f_I += (delta_IL - Psi_I) H_L,
 * which sum to zero over the row (momentum is exact).  At a kernel-contact point the
 * other body's nodes enter delta with their projected increments
 * (nm_contact_node_increment) and the forces take the conjugate projection
 * (nm_contact_project_share, nm_contact_share_rest), as the stress forces do.
 * c is the user's coefficient (--hourglass); its default is chosen in VALIDATION.md 4c.
 */
#ifndef NM_HOURGLASS_H
#define NM_HOURGLASS_H

/* k_L = c M V / h^2. */
double nm_hourglass_stiffness(double c, double M, double V, double h);

/* H <- Q H + k delta with delta = duL - sum_k psi[k] du[3k] over the nnb row entries. */
void nm_hourglass_increment(double H[3], const double Q[9], double k, const double duL[3], int nnb,
                            const double *psi, const double *du);

/* Row entry I's share of the force, st = (delta_IL - psi_I) H. */
void nm_hourglass_share(const double H[3], int L, int I, double psi, double st[3]);

#endif
