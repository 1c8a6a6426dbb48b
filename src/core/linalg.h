/*
 * Internal to the core: small dense linear algebra for the fits and solvers (n <= 16).
 * Matrices are row-major arrays of doubles; nothing allocates. Not exported.
 */
#ifndef CATACAL_CORE_LINALG_H
#define CATACAL_CORE_LINALG_H

/** Largest n the routines accept. */
#define CATACAL__LA_MAX 16

/**
 * Cholesky factorisation of a symmetric positive definite n x n matrix, in place: the
 * lower triangle becomes L with A = L L^T (the strict upper triangle is zeroed).
 * @return 0, or -1 if A is not (numerically) positive definite or n is out of range.
 */
int catacal__la_cholesky(double *a, int n);

/** Solve L L^T x = b in place (b becomes x) with L from catacal__la_cholesky(). */
void catacal__la_cholesky_solve(const double *l, int n, double *b);

/**
 * Invert a symmetric positive definite matrix in place (via Cholesky).
 * @return 0 or -1 (not positive definite; @p a is then undefined).
 */
int catacal__la_spd_inverse(double *a, int n);

/**
 * Solve A x = b by Gaussian elimination with partial pivoting; A and b are overwritten
 * (b becomes x). @return 0, or -1 if A is singular to working precision.
 */
int catacal__la_solve(double *a, int n, double *b);

/**
 * Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations. @p a is
 * destroyed. Eigenvalues go to @p w in ascending order; eigenvector k (unit norm) is
 * column k of @p v (row-major n x n), i.e. v[i * n + k].
 * @return 0, or -1 if n is out of range or the sweeps did not converge.
 */
int catacal__la_sym_eigen(double *a, int n, double *w, double *v);

/**
 * Accumulate the normal matrix and right-hand side of one weighted least-squares row:
 * ata += wt * r r^T (upper and lower triangles), atb += wt * r * y.
 */
void catacal__la_accumulate(double *ata, double *atb, const double *row, double y, double wt,
                           int n);

#endif /* CATACAL_CORE_LINALG_H */
