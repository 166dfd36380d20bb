/* kernel.h - window (kernel) functions of the RK approximation, manual eq. 3.
 *
 * ISPLINE 1-5 are cardinal B-splines of degree 1-5 with rectangular support (the
 * tensor product of 1-D splines, Chen et al. 1996); ISPLINE 6-10 the same splines with
 * spherical support, phi(|z|/a).
 *
 * Support size convention (NMAP-C's decision, see docs/decisions.md): the number given
 * in input_dila.dat or DCJP, times the body's scaling factor, is the knot spacing of the
 * cardinal B-spline.  A degree-k spline spans k+1 knot intervals, so its support
 * half-width is a = (k+1)/2 * size.  For a spherical kernel the radius is
 * (k+1)/2 * max(size_x, size_y, size_z).
 */
#ifndef NM_KERNEL_H
#define NM_KERNEL_H

typedef struct {
    int degree;     /* 1..5 */
    int spherical;  /* 0 rectangular (tensor product), 1 spherical */
} nm_kernel;

/* Kernel of ISPLINE 1..10; returns 0 for a valid code, -1 otherwise. */
int nm_kernel_from_ispline(int ispline, nm_kernel *k);

/* (degree+1)/2: the support half-width in units of the knot spacing. */
double nm_support_factor(int degree);

/* 1-D cardinal B-spline of the given degree scaled to the support [-1, 1]:
 * returns w(t) and, if dw != NULL, dw/dt.  w(t) = 0 for |t| >= 1. */
double nm_bspline(int degree, double t, double *dw);

/* Window phi_a(z) at z = x - x_I with half-widths a[3] (spherical: a[0] is the radius).
 * If grad != NULL it receives d phi / d x (3 components).  Returns 0 outside. */
double nm_window(const nm_kernel *k, const double z[3], const double a[3], double grad[3]);

/* 1 when z lies strictly inside the support. */
int nm_in_support(const nm_kernel *k, const double z[3], const double a[3]);

#endif
