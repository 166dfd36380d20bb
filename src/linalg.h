/* linalg.h - the project's own small dense linear algebra: the RK moment matrices
 * (1x1, 4x4 or 10x10, symmetric positive definite when a node has enough neighbours)
 * and 3x3 tensor helpers.  No BLAS/LAPACK. */
#ifndef NM_LINALG_H
#define NM_LINALG_H

#define NM_LA_MAX 10   /* largest moment matrix: quadratic basis in 3-D */

/* Cholesky factorization A = L L^T of an n x n symmetric matrix stored row-major in
 * a[n*n] (only the lower triangle is read; L overwrites it).  Pivot check: fails
 * (returns -1-k for the failing column k) if a pivot d_k <= tol * max_j A_jj, which
 * flags singular or numerically indefinite matrices.  Returns 0 on success. */
int nm_chol_factor(int n, double *a, double tol);

/* Solve L L^T x = b in place (b overwritten by x) with the factor from nm_chol_factor. */
void nm_chol_solve(int n, const double *l, double *b);
/* The inverse of a 4x4 A = L L^T from its factor l (row-major), the columns of nm_chol_solve
 * applied to e_0..e_3, to the byte. */
void nm_chol_inverse4(const double l[16], double c[16]);

/* Reciprocal condition number estimate in the 1-norm, rcond = 1 / (|A|_1 |A^-1|_1),
 * from the original matrix a (row-major, full) and its Cholesky factor l.  For n <= 10
 * it forms A^-1 column by column, so the estimate is exact in the 1-norm. */
double nm_chol_rcond(int n, const double *a, const double *l);

/* 3x3 helpers, row-major m[3*i+j]. */
double nm_det3(const double m[9]);
double nm_adj3(const double m[9], double adj[9]);     /* adjugate (= det m^-1); returns det */
int nm_inv3(const double m[9], double inv[9]);        /* 0 ok, -1 singular */
void nm_mul3(const double a[9], const double b[9], double c[9]);     /* c = a b */
void nm_mul3t(const double a[9], const double b[9], double c[9]);    /* c = a b^T */

#endif
