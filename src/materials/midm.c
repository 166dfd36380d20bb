/* midm.c - the microcrack-informed tension damage (MIDM) of the multiscale AFC (type 5):
 * the damage law d_t(kappa) of a cell of size L, and the unilateral degradation of the
 * effective stress by principal directions (docs/physics.md 2.3-2.4).  A
 * RECONSTRUCTION: the Ren et al. (2011) curve is not public; the default law is the
 * energy-bridged exponential softening whose dissipation per unit volume is G_c/L (the
 * crack-band reading of the paper's scaling), the alternative the dilute single-crack
 * cell of physics.md 2.3.  Declarations and equations in afc.h.
 * Calls: libm only. */
#include <math.h>
#include "materials/afc.h"

static const double PI = 3.14159265358979323846;

/* ---------------------------------------------------------------- eigen (Jacobi) */

void nm_sym_eigen(const double s[6], double w[3], double V[9])
{
    double A[3][3];
    int i, j, k, sweep;
    A[0][0] = s[0]; A[1][1] = s[1]; A[2][2] = s[2];
    A[0][1] = A[1][0] = s[3];
    A[1][2] = A[2][1] = s[4];
    A[0][2] = A[2][0] = s[5];
    for (i = 0; i < 9; i++) V[i] = (i % 4 == 0) ? 1.0 : 0.0;
    for (sweep = 0; sweep < 50; sweep++) {
        double off = fabs(A[0][1]) + fabs(A[1][2]) + fabs(A[0][2]);
        double diag = fabs(A[0][0]) + fabs(A[1][1]) + fabs(A[2][2]);
        if (off <= 1e-300 || off <= 1e-14 * diag) break;
        for (i = 0; i < 2; i++)
            for (j = i + 1; j < 3; j++) {
                double th, t, cs, sn, tau;
                /* an element below round-off of its diagonal pair is dropped (Numerical
                 * Recipes' rule), so that the sweeps end */
                if (fabs(A[i][j]) <= 1e-15 * (fabs(A[i][i]) + fabs(A[j][j]))) { A[i][j] = A[j][i] = 0.0; continue; }
                th = (A[j][j] - A[i][i]) / (2.0 * A[i][j]);
                t = (th >= 0.0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
                cs = 1.0 / sqrt(t * t + 1.0);
                sn = t * cs;
                tau = sn / (1.0 + cs);
                {
                    double aij = A[i][j];
                    A[i][i] -= t * aij;
                    A[j][j] += t * aij;
                    A[i][j] = A[j][i] = 0.0;
                    for (k = 0; k < 3; k++) {
                        if (k == i || k == j) continue;
                        {
                            double aki = A[k][i], akj = A[k][j];
                            A[k][i] = A[i][k] = aki - sn * (akj + tau * aki);
                            A[k][j] = A[j][k] = akj + sn * (aki - tau * akj);
                        }
                    }
                    for (k = 0; k < 3; k++) {
                        double vki = V[3 * k + i], vkj = V[3 * k + j];
                        V[3 * k + i] = vki - sn * (vkj + tau * vki);
                        V[3 * k + j] = vkj + sn * (vki - tau * vkj);
                    }
                }
            }
    }
    for (i = 0; i < 3; i++) w[i] = A[i][i];
    /* ascending order, columns of V alongside */
    for (i = 0; i < 2; i++)
        for (j = i + 1; j < 3; j++)
            if (w[j] < w[i]) {
                double t = w[i];
                w[i] = w[j]; w[j] = t;
                for (k = 0; k < 3; k++) {
                    t = V[3 * k + i]; V[3 * k + i] = V[3 * k + j]; V[3 * k + j] = t;
                }
            }
}

/* out = sum_i f_i v_i v_i^T, v_i = column i of V (a tensor from its principal values). */
void nm_sym_compose(const double f[3], const double V[9], double out[6])
{
    int i;
    out[0] = out[1] = out[2] = out[3] = out[4] = out[5] = 0.0;
    for (i = 0; i < 3; i++) {
        double x = V[i], y = V[3 + i], z = V[6 + i];
        out[0] += f[i] * x * x;
        out[1] += f[i] * y * y;
        out[2] += f[i] * z * z;
        out[3] += f[i] * x * y;
        out[4] += f[i] * y * z;
        out[5] += f[i] * x * z;
    }
}

/* physics.md 2.4: unilateral degradation of principal values, f = (1 - d) w+ + w-. */
void nm_midm_degrade_principal(const double w[3], double d, double f[3])
{
    int i;
    for (i = 0; i < 3; i++) f[i] = w[i] > 0.0 ? (1.0 - d) * w[i] : w[i];
}

/* physics.md 2.4: unilateral degradation, sigma = (1 - d) sigma+ + sigma-. */
void nm_midm_degrade(const double sig_eff[6], double d, double out[6], double *s1)
{
    double w[3], V[9], f[3];
    nm_sym_eigen(sig_eff, w, V);
    *s1 = w[2];
    nm_midm_degrade_principal(w, d, f);
    nm_sym_compose(f, V, out);
}

/* ---------------------------------------------------------------- MIDM damage */

/* midm_ligament=bounded: a cracked point's principal stresses are bounded by its cracked
 * strength (1 - d~) Fc (afc.c rankine_cut); the MIDM law's uniaxial stress (1 - d) E kappa
 * is then carried as (1 - d~) Fc (docs/notes/materials.md, "The cracked point"). */
double nm_midm_ligament_damage(const nm_afc_const *c, double d, double kappa)
{
    double k0 = c->Fc / c->E, r;
    if (!(d > 0.0) || !(kappa > k0)) return d > 0.0 ? d : 0.0;
    r = (1.0 - d) * kappa / k0;
    return r >= 1.0 ? 0.0 : r <= 0.0 ? 1.0 : 1.0 - r;
}

double nm_midm_softening_strain(const nm_afc_const *c, double L)
{
    double k0 = c->Fc / c->E;
    return c->gc / (L * c->Fc) - 0.5 * k0;
}

/* Dilute single-crack cell (physics.md 2.3), plane stress (E' = E), crack 2a in a cell L:
 *   D(a) = 2 pi a^2 / (L^2 + 2 pi a^2),  eps_c(a) = (1 + 2 pi a^2/L^2) sqrt(G_c / (pi E a)).
 * a0 from eps_c(a0) = kappa0 on the falling branch a < a* = L/sqrt(6 pi) (a0 = a* when
 * the cell is too small to crack at Fc); once kappa >= eps_c(a0) the crack stands at the
 * rising-branch root of eps_c(a) = kappa (the unstable jump), and the cell is severed
 * (D = 1) when kappa exceeds eps_c(L/2). */
static double griffith_eps(const nm_afc_const *c, double a, double L)
{
    double r = 2.0 * PI * a * a / (L * L);
    return (1.0 + r) * sqrt(c->gc / (PI * c->E * a));
}

static double griffith_damage(const nm_afc_const *c, double kappa, double L)
{
    double astar = L / sqrt(6.0 * PI), k0 = c->Fc / c->E, lo, hi, a0, a;
    int it;
    if (griffith_eps(c, astar, L) >= k0) {
        a0 = astar;
    } else {
        lo = 1e-12 * L; hi = astar;        /* eps_c falls on (0, a*] */
        for (it = 0; it < 200; it++) {
            double mid = 0.5 * (lo + hi);
            if (griffith_eps(c, mid, L) > k0) lo = mid; else hi = mid;
        }
        a0 = 0.5 * (lo + hi);
    }
    if (kappa < griffith_eps(c, a0, L)) return 0.0;
    if (kappa >= griffith_eps(c, 0.5 * L, L)) return 1.0;
    lo = astar; hi = 0.5 * L;              /* eps_c rises on [a*, L/2] */
    for (it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (griffith_eps(c, mid, L) < kappa) lo = mid; else hi = mid;
    }
    a = lo;
    if (a < a0) a = a0;
    return 2.0 * PI * a * a / (L * L + 2.0 * PI * a * a);
}

double nm_midm_damage(const nm_afc_const *c, double kappa, double L)
{
    double k0 = c->Fc / c->E, kf, d;
    if (!(kappa > k0)) return 0.0;
    if (c->midm_law == 1) return griffith_damage(c, kappa, L);
    kf = nm_midm_softening_strain(c, L);
    if (!(kf > 1e-3 * k0)) kf = 1e-3 * k0;   /* cell larger than 2 E G_c / Fc^2: brittle */
    d = 1.0 - (k0 / kappa) * exp(-(kappa - k0) / kf);
    return d < 0.0 ? 0.0 : d > 1.0 ? 1.0 : d;
}
