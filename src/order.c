/* order.c - particle-order figures of a configuration (see order.h).
 *
 * Calls: neighbor.c (point grid over the initial positions), linalg.c (3x3 inverse and
 * determinant), mem.c, error.c.
 */
#include <math.h>
#include <string.h>
#include "error.h"
#include "linalg.h"
#include "mem.h"
#include "neighbor.h"
#include "order.h"

/* The axis that the unit vector e is closest to. */
static int closest_axis(const double e[3])
{
    double a0 = fabs(e[0]), a1 = fabs(e[1]), a2 = fabs(e[2]);
    return a0 >= a1 && a0 >= a2 ? 0 : a1 >= a2 ? 1 : 2;
}

/* F = (sum dx (x) dX)(sum dX (x) dX)^-1 over I's neighbours; 0 when degenerate. */
static int fit_gradient(int I, int nnb, const int *nb, const double *X0, const double *x, double *det)
{
    double A[9] = {0}, B[9] = {0}, Binv[9], F[9], scale = 0.0;
    int k, i, j, cnt = 0;
    for (k = 0; k < nnb; k++) {
        int J = nb[k];
        double dX[3], dx[3];
        if (J == I) continue;
        for (i = 0; i < 3; i++) {
            dX[i] = X0[3 * (size_t)J + i] - X0[3 * (size_t)I + i];
            dx[i] = x[3 * (size_t)J + i] - x[3 * (size_t)I + i];
        }
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                A[3 * i + j] += dx[i] * dX[j];
                B[3 * i + j] += dX[i] * dX[j];
            }
        scale += dX[0] * dX[0] + dX[1] * dX[1] + dX[2] * dX[2];
        cnt++;
    }
    if (cnt < 3 || !(scale > 0.0)) return 0;
    /* a neighbour spread flatter than 1e-3 of its mean (a line or a plane) is not fitted */
    if (!(nm_det3(B) > 1e-3 * pow(scale / 3.0, 3.0)) || nm_inv3(B, Binv) != 0) return 0;
    nm_mul3(A, Binv, F);
    *det = nm_det3(F);
    return 1;
}

int nm_order_measure(const nm_model *m, const double *x, nm_order_stats *st)
{
    int n = m->n, I, cap = 256, *nb;
    double *X0, hmax = 0.0;
    nm_grid *g;
    nm_kernel kern = {1, 0};
    memset(st, 0, sizeof *st);
    st->det_min = HUGE_VAL;
    st->det_min_node = -1;
    if (n < 2) return NM_OK;
    X0 = nm_alloc(3 * (size_t)n, sizeof(double), "order: initial positions");
    for (I = 0; I < 3 * n; I++) X0[I] = m->X[I] + m->u0[I];
    for (I = 0; I < n; I++) {
        double h = cbrt(m->vol[I]);
        if (!(h > 0.0) || !isfinite(h)) {
            nm_free(X0);
            return nm_fail(NULL, 0, "order: node %d has volume %g, expected > 0", I + 1, m->vol[I]);
        }
        if (h > hmax) hmax = h;
    }
    g = nm_grid_build(n, X0, NULL, &kern, 1.5 * hmax);
    if (!g) {
        nm_free(X0);
        return NM_ERR;
    }
    nb = nm_alloc((size_t)cap, sizeof(int), "order: neighbours");
    for (I = 0; I < n; I++) {
        double hI = cbrt(m->vol[I]), det;
        int cnt = nm_grid_within(g, X0 + 3 * (size_t)I, 1.5 * hI, nb, cap), k, kk = 0;
        if (cnt > cap) {
            while (cap < cnt) cap *= 2;
            nm_free(nb);
            nb = nm_alloc((size_t)cap, sizeof(int), "order: neighbours");
            cnt = nm_grid_within(g, X0 + 3 * (size_t)I, 1.5 * hI, nb, cap);
        }
        for (k = 0; k < cnt; k++)   /* same body only */
            if (m->body[nb[k]] == m->body[I]) nb[kk++] = nb[k];
        cnt = kk;
        if (fit_gradient(I, cnt, nb, X0, x, &det)) {
            st->fitted++;
            if (det <= 0.0) st->det_nonpositive++;
            if (det < st->det_min) { st->det_min = det; st->det_min_node = I; }
        }
        for (k = 0; k < cnt; k++) {   /* each pair once: J > I */
            int J = nb[k], i, ax;
            double dX[3], e[3], r = 0.0, proj = 0.0, hJ = cbrt(m->vol[J]), hmin;
            if (J <= I) continue;
            hmin = hI < hJ ? hI : hJ;
            for (i = 0; i < 3; i++) {
                dX[i] = X0[3 * (size_t)J + i] - X0[3 * (size_t)I + i];
                r += dX[i] * dX[i];
            }
            r = sqrt(r);
            if (!(r < 1.25 * hmin)) continue;
            for (i = 0; i < 3; i++) e[i] = dX[i] / r;
            for (i = 0; i < 3; i++) proj += (x[3 * (size_t)J + i] - x[3 * (size_t)I + i]) * e[i];
            ax = closest_axis(e);
            st->pairs++;
            st->pairs_axis[ax]++;
            if (proj <= 0.0) {
                st->inverted++;
                st->inverted_axis[ax]++;
                if (-proj / hmin > st->depth_max) st->depth_max = -proj / hmin;
            }
        }
    }
    nm_free(nb);
    nm_grid_destroy(g);
    nm_free(X0);
    if (st->fitted == 0) st->det_min = 0.0;
    return NM_OK;
}
