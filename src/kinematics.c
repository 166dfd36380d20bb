/* kinematics.c - see kinematics.h (Hughes and Winget 1980, IJNME 15:1862-1867). */
#include "kinematics.h"
#include "linalg.h"

void nm_hw_from_gradient(const double Lh[9], double deps[6], double Q[9])
{
    double w01 = 0.5 * (Lh[1] - Lh[3]);   /* skew part dW_ij = (L_ij - L_ji)/2 */
    double w12 = 0.5 * (Lh[5] - Lh[7]);
    double w02 = 0.5 * (Lh[2] - Lh[6]);
    double A[9], B[9], Ainv[9];
    deps[0] = Lh[0];
    deps[1] = Lh[4];
    deps[2] = Lh[8];
    deps[3] = 0.5 * (Lh[1] + Lh[3]);
    deps[4] = 0.5 * (Lh[5] + Lh[7]);
    deps[5] = 0.5 * (Lh[2] + Lh[6]);
    /* A = I - dW/2, B = I + dW/2, with dW = [0 w01 w02; -w01 0 w12; -w02 -w12 0] */
    A[0] = 1.0;        A[1] = -0.5 * w01; A[2] = -0.5 * w02;
    A[3] = 0.5 * w01;  A[4] = 1.0;        A[5] = -0.5 * w12;
    A[6] = 0.5 * w02;  A[7] = 0.5 * w12;  A[8] = 1.0;
    B[0] = 1.0;        B[1] = 0.5 * w01;  B[2] = 0.5 * w02;
    B[3] = -0.5 * w01; B[4] = 1.0;        B[5] = 0.5 * w12;
    B[6] = -0.5 * w02; B[7] = -0.5 * w12; B[8] = 1.0;
    nm_inv3(A, Ainv);   /* I - skew is never singular: det = 1 + |w|^2/4 */
    nm_mul3(Ainv, B, Q);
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

static void voigt_to_full(const double s[6], double m[9])
{
    m[0] = s[0]; m[1] = s[3]; m[2] = s[5];
    m[3] = s[3]; m[4] = s[1]; m[5] = s[4];
    m[6] = s[5]; m[7] = s[4]; m[8] = s[2];
}

void nm_rotate_voigt(const double Q[9], double s[6])
{
    double S[9], QS[9], R[9];
    voigt_to_full(s, S);
    nm_mul3(Q, S, QS);
    nm_mul3t(QS, Q, R);
    s[0] = R[0];
    s[1] = R[4];
    s[2] = R[8];
    s[3] = 0.5 * (R[1] + R[3]);
    s[4] = 0.5 * (R[5] + R[7]);
    s[5] = 0.5 * (R[2] + R[6]);
}

double nm_piola_from_cauchy(const double F[9], const double sig[6], double P[9])
{
    double Finv[9], S[9];
    double J = nm_det3(F);
    int i, j;
    if (J == 0.0 || nm_inv3(F, Finv) != 0) return 0.0;
    voigt_to_full(sig, S);
    /* P_ij = J sigma_ik Finv_jk */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            P[3 * i + j] = J * (S[3 * i + 0] * Finv[3 * j + 0] + S[3 * i + 1] * Finv[3 * j + 1]
                                + S[3 * i + 2] * Finv[3 * j + 2]);
    return J;
}
