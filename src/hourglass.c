/* hourglass.c - particle-mode control of the semi-Lagrangian nodal integration (see
 * hourglass.h for the equations).
 *
 * Calls: nothing but arithmetic.
 */
#include "hourglass.h"

double nm_hourglass_stiffness(double c, double M, double V, double h)
{
    return c * M * V / (h * h);
}

void nm_hourglass_increment(double H[3], const double Q[9], double k, const double duL[3], int nnb,
                            const double *psi, const double *du)
{
    double del[3], Hr[3];
    int j, i;
    for (i = 0; i < 3; i++) del[i] = duL[i];
    for (j = 0; j < nnb; j++)
        for (i = 0; i < 3; i++) del[i] -= psi[j] * du[3 * j + i];
    for (i = 0; i < 3; i++) Hr[i] = Q[3 * i] * H[0] + Q[3 * i + 1] * H[1] + Q[3 * i + 2] * H[2];
    for (i = 0; i < 3; i++) H[i] = Hr[i] + k * del[i];
}

void nm_hourglass_share(const double H[3], int L, int I, double psi, double st[3])
{
    double w = (I == L ? 1.0 : 0.0) - psi;
    st[0] = w * H[0];
    st[1] = w * H[1];
    st[2] = w * H[2];
}
