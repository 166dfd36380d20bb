/* linalg.c - small dense linear algebra (see linalg.h): the Cholesky factorization
 * and solve of the RK moment matrix (manual eqs. 8-9, at most 10 x 10), its 1-norm
 * condition number, and 3x3 tensor helpers.  Row-major storage.  Calls only libm.
 */
#include <math.h>
#include "linalg.h"

/* A = L L^T, column by column (left-looking):
 *   L_kk = sqrt(A_kk - sum_{m<k} L_km^2),
 *   L_ik = (A_ik - sum_{m<k} L_im L_km) / L_kk   (i > k).
 * The pivot d_k = A_kk - sum L_km^2 is compared with tol * max_j A_jj: a pivot that
 * small (or negative, or NaN) means A is singular or numerically indefinite. */
int nm_chol_factor(int n, double *a, double tol)
{
    int i, j, k;
    double dmax = 0.0, thresh;
    for (j = 0; j < n; j++)
        if (a[j * n + j] > dmax) dmax = a[j * n + j];
    thresh = tol * dmax;
    for (k = 0; k < n; k++) {
        double *rk = a + k * n;
        double d = rk[k], lkk;
        for (j = 0; j < k; j++) d -= rk[j] * rk[j];
        if (!(d > thresh) || !(d > 0.0)) return -1 - k;
        lkk = sqrt(d);
        rk[k] = lkk;
        for (i = k + 1; i < n; i++) {
            double *ri = a + i * n;
            double s = ri[k];
            for (j = 0; j < k; j++) s -= ri[j] * rk[j];
            ri[k] = s / lkk;
        }
    }
    /* clear the strict upper triangle so that l is exactly L */
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) a[i * n + j] = 0.0;
    return 0;
}

/* Forward substitution L y = b, then back substitution L^T x = y. */
static void chol_solve(int n, const double *l, double *b)
{
    int i, j;
    for (i = 0; i < n; i++) {
        const double *ri = l + i * n;
        double s = b[i];
        for (j = 0; j < i; j++) s -= ri[j] * b[j];
        b[i] = s / ri[i];
    }
    for (i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (j = i + 1; j < n; j++) s -= l[j * n + i] * b[j];
        b[i] = s / l[i * n + i];
    }
}

void nm_chol_solve(int n, const double *l, double *b)
{
    chol_solve(n, l, b);
}

/* C = A^-1 column by column, C e_c = solve(e_c): chol_solve with n = 4 known, unrolled
 * by the compiler (the operations and their order those of nm_chol_solve). */
void nm_chol_inverse4(const double l[16], double c[16])
{
    int r, k;
    for (k = 0; k < 4; k++) {
        double t[4];
        for (r = 0; r < 4; r++) t[r] = r == k ? 1.0 : 0.0;
        chol_solve(4, l, t);
        for (r = 0; r < 4; r++) c[4 * r + k] = t[r];
    }
}

/* rcond = 1 / (|A|_1 |A^-1|_1), |B|_1 = max column sum of |B_ij|.  A^-1 is formed one
 * column at a time (A^-1 e_j), which is exact (up to rounding) for these small n. */
double nm_chol_rcond(int n, const double *a, const double *l)
{
    double col[NM_LA_MAX];
    double anorm = 0.0, inorm = 0.0;
    int i, j;
    if (n < 1 || n > NM_LA_MAX) return 0.0;
    for (j = 0; j < n; j++) {
        double s = 0.0;
        for (i = 0; i < n; i++) s += fabs(a[i * n + j]);
        if (s > anorm) anorm = s;
    }
    for (j = 0; j < n; j++) {
        double s = 0.0;
        for (i = 0; i < n; i++) col[i] = (i == j) ? 1.0 : 0.0;
        nm_chol_solve(n, l, col);
        for (i = 0; i < n; i++) s += fabs(col[i]);
        if (s > inorm) inorm = s;
    }
    if (!(anorm > 0.0) || !(inorm > 0.0)) return 0.0;
    return 1.0 / (anorm * inorm);
}

double nm_det3(const double m[9])
{
    return m[0] * (m[4] * m[8] - m[5] * m[7])
         - m[1] * (m[3] * m[8] - m[5] * m[6])
         + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

double nm_adj3(const double m[9], double c[9])
{
    c[0] = m[4] * m[8] - m[5] * m[7];
    c[1] = m[2] * m[7] - m[1] * m[8];
    c[2] = m[1] * m[5] - m[2] * m[4];
    c[3] = m[5] * m[6] - m[3] * m[8];
    c[4] = m[0] * m[8] - m[2] * m[6];
    c[5] = m[2] * m[3] - m[0] * m[5];
    c[6] = m[3] * m[7] - m[4] * m[6];
    c[7] = m[1] * m[6] - m[0] * m[7];
    c[8] = m[0] * m[4] - m[1] * m[3];
    return m[0] * c[0] + m[1] * c[3] + m[2] * c[6];
}

/* inv = adj(m) / det(m); singular when det is 0 (or 1/det overflows / is NaN). */
int nm_inv3(const double m[9], double inv[9])
{
    double c[9], det, r;
    int i;
    det = nm_adj3(m, c);
    if (det == 0.0) return -1;
    r = 1.0 / det;
    if (!(fabs(r) <= 1.7976931348623157e308)) return -1;   /* inf or NaN */
    for (i = 0; i < 9; i++) inv[i] = c[i] * r;
    return 0;
}

void nm_mul3(const double a[9], const double b[9], double c[9])
{
    double t[9];
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    for (i = 0; i < 9; i++) c[i] = t[i];
}

void nm_mul3t(const double a[9], const double b[9], double c[9])
{
    double t[9];
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1]
                         + a[3 * i + 2] * b[3 * j + 2];
    for (i = 0; i < 9; i++) c[i] = t[i];
}
