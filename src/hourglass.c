/* hourglass.c - particle-mode control of the semi-Lagrangian nodal integration (see
 * hourglass.h for the equations).
 *
 * Calls: nothing but arithmetic.
 */
#include <stddef.h>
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

void nm_hourglass_forces(const double H[3], int L, int nnb, const int *nb, const double *psi,
                         const unsigned char *other, const double n[3], double w_own, double beta,
                         double *f, double *fstab)
{
    double So = 0.0, Hn = 0.0, PtH[3];
    int j, i;
    if (other) {
        for (j = 0; j < nnb; j++)
            if (other[j]) So += psi[j];
        Hn = H[0] * n[0] + H[1] * n[1] + H[2] * n[2];
    }
    for (i = 0; i < 3; i++) PtH[i] = H[i] - Hn * (other ? n[i] : 0.0);
    for (j = 0; j < nnb; j++) {
        double fj[3];
        if (other && other[j]) {
            for (i = 0; i < 3; i++) fj[i] = -psi[j] * (Hn * n[i] + beta * PtH[i]);
        } else {
            double w = (nb[j] == L ? 1.0 : 0.0) - psi[j];
            for (i = 0; i < 3; i++) fj[i] = w * H[i];
            if (other)
                for (i = 0; i < 3; i++) fj[i] -= (psi[j] / w_own) * So * (1.0 - beta) * PtH[i];
        }
        for (i = 0; i < 3; i++) f[3 * j + i] += fj[i];
        if (fstab)
            for (i = 0; i < 3; i++) fstab[3 * (size_t)nb[j] + i] += fj[i];
    }
}
