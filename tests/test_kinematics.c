/* test_kinematics.c - Hughes-Winget increments and the Piola transform. */
#include <math.h>
#include <string.h>
#include "harness.h"
#include "kinematics.h"
#include "linalg.h"

static void rotation_about(const double axis[3], double angle, double R[9])
{
    double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double x = axis[0] / n, y = axis[1] / n, z = axis[2] / n, c = cos(angle), s = sin(angle), C = 1 - c;
    R[0] = c + x * x * C;     R[1] = x * y * C - z * s; R[2] = x * z * C + y * s;
    R[3] = y * x * C + z * s; R[4] = c + y * y * C;     R[5] = y * z * C - x * s;
    R[6] = z * x * C - y * s; R[7] = z * y * C + x * s; R[8] = c + z * z * C;
}

/* For a rigid rotation F0 = I -> F1 = R the Hughes-Winget increment is exactly a
 * rotation: (R - I)((R + I)/2)^-1 is skew (Cayley), so deps = 0 and Q = R. */
NM_TEST(hughes_winget_rigid_rotation_is_exact)
{
    double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, R[9], deps[6], Q[9];
    double axis[3] = {0.3, -1.0, 0.7};
    int k, rc;
    rotation_about(axis, 0.4, R);
    rc = nm_hw_increment(I, R, deps, Q);
    CHECK(rc == 0, "rc %d", rc);
    for (k = 0; k < 6; k++) CHECK(fabs(deps[k]) < 1e-15, "deps[%d] = %g", k, deps[k]);
    for (k = 0; k < 9; k++) CHECK(fabs(Q[k] - R[k]) < 1e-14, "Q[%d] = %.17g, R = %.17g", k, Q[k], R[k]);
}

/* A uniaxial stretch increment gives deps = ln-free midpoint strain (F1-F0)/Fmid. */
NM_TEST(hughes_winget_stretch_increment)
{
    double F0[9] = {1.1, 0, 0, 0, 1, 0, 0, 0, 1}, F1[9] = {1.2, 0, 0, 0, 1, 0, 0, 0, 1}, deps[6], Q[9];
    int k;
    nm_hw_increment(F0, F1, deps, Q);
    CHECK_NEAR(deps[0], 0.1 / 1.15, 1e-15);
    for (k = 1; k < 6; k++) CHECK(deps[k] == 0.0, "deps[%d] = %g", k, deps[k]);
    CHECK(Q[0] == 1.0 && Q[4] == 1.0 && Q[8] == 1.0 && Q[1] == 0.0, "Q not identity");
}

/* Rotating a stress by Q keeps its invariants; P = J sigma F^-T for F = R gives R sigma. */
NM_TEST(stress_rotation_and_piola)
{
    double R[9], axis[3] = {1, 2, 3}, s[6] = {5, -2, 1, 0.5, -0.25, 1.5}, s0[6], P[9];
    double tr0, tr1, J;
    memcpy(s0, s, sizeof s);
    rotation_about(axis, 1.1, R);
    nm_rotate_voigt(R, s);
    tr0 = s0[0] + s0[1] + s0[2];
    tr1 = s[0] + s[1] + s[2];
    CHECK_NEAR(tr1, tr0, 1e-14);
    /* Piola of sigma with F = R: J = 1, P = sigma R (R^-T = R) */
    J = nm_piola_from_cauchy(R, s0, P);
    CHECK_NEAR(J, 1.0, 1e-14);
    CHECK_NEAR(P[0], s0[0] * R[0] + s0[3] * R[3] + s0[5] * R[6], 1e-13);   /* (sigma R)_00 */
}

/* Smallest singular value: a rotated stretch diag(0.5, 1.2, 2) gives 0.5; I gives 1;
 * a simple shear [1 g 0; 0 1 0; 0 0 1] gives sqrt(1 + g^2/2 - g sqrt(1 + g^2/4)). */
NM_TEST(smallest_singular_value_of_F)
{
    double R[9], U[9] = {0.5, 0, 0, 0, 1.2, 0, 0, 0, 2.0}, F[9], axis[3] = {1, -2, 0.5};
    double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, S[9] = {1, 0.8, 0, 0, 1, 0, 0, 0, 1}, g = 0.8;
    rotation_about(axis, 0.7, R);
    nm_mul3(R, U, F);
    CHECK_NEAR(nm_smallest_singular_value(F), 0.5, 1e-13);
    CHECK_NEAR(nm_smallest_singular_value(I), 1.0, 1e-15);
    CHECK_NEAR(nm_smallest_singular_value(S), sqrt(1 + g * g / 2 - g * sqrt(1 + g * g / 4)), 1e-13);
}
