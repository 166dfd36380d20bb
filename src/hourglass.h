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
 * Its internal forces are the conjugates of delta_L (so its work is that of a spring and
 * the energy ledger records it as stabilization work):
 *     f_I += (delta_IL - Psi_I) H_L,
 * which sum to zero over the row (momentum is exact).  At a kernel-contact point the
 * other body's nodes enter delta with their projected increments du'_J = dbar + (n (x) n
 * + beta P_t)(du_J - dbar) (force_semilag.c), and the forces are the conjugates of that:
 *     other body J:  f_J += -Psi_J (n (x) n + beta P_t) H_L,
 *     own body I:    f_I += (delta_IL - Psi_I) H_L - (Psi_I / w_own) S_o (1 - beta) P_t H_L,
 * with S_o = sum_J Psi_J over the other body and w_own = sum_own Psi_I.
 * c is the user's coefficient (--hourglass); its default is chosen in VALIDATION.md 4c.
 */
#ifndef NM_HOURGLASS_H
#define NM_HOURGLASS_H

/* k_L = c M V / h^2. */
double nm_hourglass_stiffness(double c, double M, double V, double h);

/* H <- Q H + k delta with delta = duL - sum_k psi[k] du[3k] over the nnb row entries. */
void nm_hourglass_increment(double H[3], const double Q[9], double k, const double duL[3], int nnb,
                            const double *psi, const double *du);

/* The conjugate forces of H added to f[3k] (and, when fstab != NULL, to the nodes'
 * stabilization forces fstab[3 nb[k]]).  other[k] != 0 marks another body's node of a
 * contact point (other == NULL: no contact); n, w_own, beta as in the header. */
void nm_hourglass_forces(const double H[3], int L, int nnb, const int *nb, const double *psi,
                         const unsigned char *other, const double n[3], double w_own, double beta,
                         double *f, double *fstab);

#endif
