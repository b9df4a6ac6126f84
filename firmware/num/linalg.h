/*
 * linalg.h - fixed-size dense linear algebra, no allocation.
 *
 * Matrices are row-major arrays of real_t. LU factorisation with partial
 * pivoting for n <= LA_MAX; a zero pivot is RRR_E_SINGULAR, and a pivot
 * ratio below the caller's threshold is RRR_E_ILL_COND, never NaN.
 */
#ifndef RRR_LINALG_H
#define RRR_LINALG_H

#include "num/real.h"
#include "num/rrr_error.h"

#define LA_MAX 9

typedef struct {
    real_t lu[LA_MAX * LA_MAX]; /* L (unit lower, below diagonal) and U, row-major n x n */
    int piv[LA_MAX];            /* row i of PA is row piv[i] of A */
    int n;
    int sign;     /* +1 or -1: the permutation's parity */
    real_t rcond; /* min|u_ii| / max|u_ii|: a cheap conditioning measure */
} rrr_la_lu_t;

/*
 * Factor the n x n matrix A (row-major) as PA = LU. rcond_min is the smallest
 * acceptable pivot ratio (0 accepts anything non-singular). On error lu->rcond
 * still tells how bad the matrix was.
 */
rrr_err_t rrr_la_lu_factor(rrr_la_lu_t *lu, const real_t *A, int n, real_t rcond_min);

/* Solve A X = B in place: B is n x nrhs, row-major. */
void rrr_la_lu_solve(const rrr_la_lu_t *lu, real_t *B, int nrhs);

/* Solve A^T X = B in place with the same factorisation. */
void rrr_la_lu_solve_t(const rrr_la_lu_t *lu, real_t *B, int nrhs);

/* Determinant of the factored matrix. */
real_t rrr_la_lu_det(const rrr_la_lu_t *lu);

/* The inverse of a 3x3 matrix (row-major) by its adjugate: one division, no pivoting, for the
 * small well-scaled matrices of the tick (A, M_theta). *det receives det A. RRR_E_SINGULAR
 * when det A is zero or not finite, or an entry of the inverse is not finite (Ainv then holds
 * no usable value). */
rrr_err_t rrr_la_inv3(const real_t A[9], real_t Ainv[9], real_t *det);

/* y = A x for a 3x3 row-major A (inline: the tick's small products). */
static inline void rrr_la_mat3_vec(const real_t A[9], const real_t x[3], real_t y[3])
{
    for (int i = 0; i < 3; i++)
        y[i] = rr_dot3(A[3 * i], x[0], A[3 * i + 1], x[1], A[3 * i + 2], x[2]);
}

/* y = A x for an m x n row-major A. */
void rrr_la_matvec(const real_t *A, int m, int n, const real_t *x, real_t *y);

/* y = A^T x for an m x n row-major A (y has n entries). */
void rrr_la_matvec_t(const real_t *A, int m, int n, const real_t *x, real_t *y);

/* Infinity norm of a vector. */
real_t rrr_la_norm_inf(const real_t *x, int n);

#endif /* RRR_LINALG_H */
