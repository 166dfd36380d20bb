/* kinematics.h - incremental objective kinematics (Hughes and Winget 1980).
 *
 * From the deformation gradients at the two ends of a step:
 *   F_mid = (F_n + F_{n+1}) / 2
 *   L^    = (F_{n+1} - F_n) F_mid^-1      (incremental displacement gradient at mid-step)
 *   deps  = sym L^,  dW = skew L^
 *   Q     = (I - dW/2)^-1 (I + dW/2)      (orthogonal: the Cayley transform of dW)
 * and the rotated stress sigma_rot = Q sigma_n Q^T on which the material update acts.
 */
#ifndef NM_KINEMATICS_H
#define NM_KINEMATICS_H

/* deps in Voigt order xx yy zz xy yz xz with tensor shear components; Q row-major.
 * Returns 0, or -1 when F_mid is singular. */
int nm_hw_increment(const double F0[9], const double F1[9], double deps[6], double Q[9]);

/* Same from the incremental displacement gradient L^ = d(du)/dx_mid directly (the
 * semi-Lagrangian path, which has no total F). */
void nm_hw_from_gradient(const double Lh[9], double deps[6], double Q[9]);

/* s <- Q s Q^T for a symmetric tensor in Voigt storage. */
void nm_rotate_voigt(const double Q[9], double s[6]);

/* P = J sigma F^-T (first Piola-Kirchhoff) from Cauchy sigma (Voigt) and F; returns J,
 * or 0 when F is singular (P untouched). */
double nm_piola_from_cauchy(const double F[9], const double sig[6], double P[9]);

/* Smallest singular value of F: the square root of the smallest eigenvalue of F^T F,
 * from the closed-form eigenvalues of a symmetric 3x3 matrix (trigonometric method). */
double nm_smallest_singular_value(const double F[9]);

#endif
