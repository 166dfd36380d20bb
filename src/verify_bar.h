/* verify_bar.h - the elastic wave bar's exact solution (d'Alembert, method of images;
 * reference-data.md section 2a) and the comparison of a run against it.
 *
 * Bar fixed at one end (xi = 0) and free at the other (xi = L), initial uniform
 * velocity W0 along xi, E/rho wave speed c.  Extending the initial velocity oddly about
 * xi = 0 and evenly about xi = L gives a 4L-periodic square wave sq(s), so
 *     v(xi, t) = W0/2 [sq(xi + ct) + sq(xi - ct)]
 *     u(xi, t) = W0/(2c) [tri(xi + ct) - tri(xi - ct)],   tri(s) = integral_0^s sq.
 */
#ifndef NM_VERIFY_BAR_H
#define NM_VERIFY_BAR_H

#include <stdio.h>
#include "case.h"
#include "solver.h"

double nm_bar_exact_u(double xi, double t, double L, double c, double W0);
double nm_bar_exact_v(double xi, double t, double L, double c, double W0);

typedef struct {
    int axis;               /* bar axis (0, 1, 2) */
    double L, c, W0;        /* length, bar wave speed sqrt(E/rho), initial velocity along xi */
    double x_fixed, e;      /* coordinate of the fixed end; e = +1 or -1 maps x to xi */
    int nfree, nmid;        /* nodes averaged at the free end and at mid-length */
    int *free_nodes, *mid_nodes;
    double xi_mid;
    /* accumulated error sums: [0] free end, [1] mid point */
    double su2[2], se_u2[2], sv2[2], se_v2[2];
    int nsample;
    int nfixed;             /* nodes of the fixed end */
    int *fixed_nodes;
    double fixed_slip_max;  /* largest |u^h| at a fixed node: the essential condition holds on
                               the coefficients, not on the approximation (coefficient method) */
    FILE *csv;              /* history of both points, or NULL */
} nm_barcheck;

/* Recognize the bar: one material, elastic, all fixed nodes at one end of the longest
 * axis, uniform initial velocity along it.  NM_ERR naming what does not fit. */
int nm_barcheck_init(nm_barcheck *b, const nm_case *cs, const char *csv_path);
void nm_barcheck_sample(nm_barcheck *b, const nm_solver *s);
/* Relative L2 errors over the history: u and v at the free end and the mid point. */
void nm_barcheck_errors(const nm_barcheck *b, double err_u[2], double err_v[2]);
/* Largest |u^h(X_B)| over the fixed nodes and the history, relative to the exact
 * free-end amplitude W0 L / c: what imposing the condition on the coefficients costs. */
double nm_barcheck_fixed_slip(const nm_barcheck *b);
/* The comparison as nmap --verify=wavebar prints it (errors, fixed-end slip, wall time). */
void nm_barcheck_report(FILE *f, const nm_barcheck *b, double wall);
void nm_barcheck_free(nm_barcheck *b);

#endif
