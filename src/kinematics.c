/* kinematics.c - see kinematics.h (Hughes and Winget 1980, IJNME 15:1862-1867). */
#include <math.h>
#include "kinematics.h"
#include "linalg.h"

void nm_hw_from_gradient(const double Lh[9], double deps[6], double Q[9])
{
    /* S = dW/2 = skew(L^)/2 with a = S_01, b = S_02, c = S_12.  The Cayley transform has
     * the closed form  Q = (I - S)^-1 (I + S) = I + k (S + S^2),  k = 2 / (1 + a^2 + b^2 + c^2),
     * S^2 = [-a^2-b^2, -bc, ac; -bc, -a^2-c^2, -ab; ac, -ab, -b^2-c^2]. */
    double a = 0.25 * (Lh[1] - Lh[3]);
    double b = 0.25 * (Lh[2] - Lh[6]);
    double c = 0.25 * (Lh[5] - Lh[7]);
    double k = 2.0 / (1.0 + a * a + b * b + c * c);
    deps[0] = Lh[0];
    deps[1] = Lh[4];
    deps[2] = Lh[8];
    deps[3] = 0.5 * (Lh[1] + Lh[3]);
    deps[4] = 0.5 * (Lh[5] + Lh[7]);
    deps[5] = 0.5 * (Lh[2] + Lh[6]);
    Q[0] = 1.0 - k * (a * a + b * b);
    Q[1] = k * (a - b * c);
    Q[2] = k * (b + a * c);
    Q[3] = k * (-a - b * c);
    Q[4] = 1.0 - k * (a * a + c * c);
    Q[5] = k * (c - a * b);
    Q[6] = k * (-b + a * c);
    Q[7] = k * (-c - a * b);
    Q[8] = 1.0 - k * (b * b + c * c);
}

int nm_hw_increment(const double F0[9], const double F1[9], double deps[6], double Q[9])
{
    double Fm[9], Fminv[9], dF[9], Lh[9];
    int k;
    for (k = 0; k < 9; k++) {
        Fm[k] = 0.5 * (F0[k] + F1[k]);
        dF[k] = F1[k] - F0[k];
    }
    if (nm_inv3(Fm, Fminv) != 0) return -1;
    nm_mul3(dF, Fminv, Lh);
    nm_hw_from_gradient(Lh, deps, Q);
    return 0;
}

void nm_rotate_voigt(const double Q[9], double s[6])
{
    /* T = Q S (S symmetric, Voigt xx yy zz xy yz xz), then (T Q^T)_ij for i <= j */
    double T[9];
    int i;
    for (i = 0; i < 3; i++) {
        const double *q = Q + 3 * i;
        T[3 * i + 0] = q[0] * s[0] + q[1] * s[3] + q[2] * s[5];
        T[3 * i + 1] = q[0] * s[3] + q[1] * s[1] + q[2] * s[4];
        T[3 * i + 2] = q[0] * s[5] + q[1] * s[4] + q[2] * s[2];
    }
    s[0] = T[0] * Q[0] + T[1] * Q[1] + T[2] * Q[2];
    s[1] = T[3] * Q[3] + T[4] * Q[4] + T[5] * Q[5];
    s[2] = T[6] * Q[6] + T[7] * Q[7] + T[8] * Q[8];
    s[3] = T[0] * Q[3] + T[1] * Q[4] + T[2] * Q[5];
    s[4] = T[3] * Q[6] + T[4] * Q[7] + T[5] * Q[8];
    s[5] = T[0] * Q[6] + T[1] * Q[7] + T[2] * Q[8];
}

double nm_piola_from_cauchy(const double F[9], const double sig[6], double P[9])
{
    /* J F^-T = adj(F)^T (the cofactor matrix), so P_ij = sigma_ik adj_jk: no division. */
    double A[9], J = nm_adj3(F, A);
    int i, j;
    if (J == 0.0) return 0.0;
    for (i = 0; i < 3; i++) {
        double s0 = i == 0 ? sig[0] : i == 1 ? sig[3] : sig[5];
        double s1 = i == 0 ? sig[3] : i == 1 ? sig[1] : sig[4];
        double s2 = i == 0 ? sig[5] : i == 1 ? sig[4] : sig[2];
        for (j = 0; j < 3; j++) P[3 * i + j] = s0 * A[3 * j] + s1 * A[3 * j + 1] + s2 * A[3 * j + 2];
    }
    return J;
}

double nm_smallest_singular_value(const double F[9])
{
    double C[6], q, p1, p2, p, B[6], r, phi, lmin;
    int i;
    /* C = F^T F, Voigt order 00 11 22 01 12 02 */
    C[0] = F[0] * F[0] + F[3] * F[3] + F[6] * F[6];
    C[1] = F[1] * F[1] + F[4] * F[4] + F[7] * F[7];
    C[2] = F[2] * F[2] + F[5] * F[5] + F[8] * F[8];
    C[3] = F[0] * F[1] + F[3] * F[4] + F[6] * F[7];
    C[4] = F[1] * F[2] + F[4] * F[5] + F[7] * F[8];
    C[5] = F[0] * F[2] + F[3] * F[5] + F[6] * F[8];
    q = (C[0] + C[1] + C[2]) / 3.0;
    p1 = C[3] * C[3] + C[4] * C[4] + C[5] * C[5];
    p2 = (C[0] - q) * (C[0] - q) + (C[1] - q) * (C[1] - q) + (C[2] - q) * (C[2] - q) + 2.0 * p1;
    if (p2 <= 1e-30 * q * q) {
        lmin = q;   /* C is a multiple of I */
    } else {
        p = sqrt(p2 / 6.0);
        for (i = 0; i < 6; i++) B[i] = (i < 3 ? C[i] - q : C[i]) / p;
        r = 0.5 * (B[0] * (B[1] * B[2] - B[4] * B[4]) - B[3] * (B[3] * B[2] - B[4] * B[5])
                   + B[5] * (B[3] * B[4] - B[1] * B[5]));
        if (r < -1.0) r = -1.0;
        if (r > 1.0) r = 1.0;
        phi = acos(r) / 3.0;
        lmin = q + 2.0 * p * cos(phi + 2.0943951023931954923);   /* + 2 pi / 3 */
    }
    return lmin > 0.0 ? sqrt(lmin) : 0.0;
}
