/* linalg.c - fixed-size dense linear algebra, no allocation (linalg.h). */
#include "num/linalg.h"

rrr_err_t rrr_la_lu_factor(rrr_la_lu_t *lu, const real_t *A, int n, real_t rcond_min)
{
    if (n < 1 || n > LA_MAX)
        return RRR_E_ARG;
    lu->n = n;
    lu->sign = 1;
    lu->rcond = RR(0.0);
    for (int i = 0; i < n * n; i++) {
        if (!rr_isfinite(A[i]))
            return RRR_E_NONFINITE;
        lu->lu[i] = A[i];
    }
    for (int i = 0; i < n; i++)
        lu->piv[i] = i;

    real_t *a = lu->lu;
    real_t umax = RR(0.0), umin = RR(0.0);
    for (int k = 0; k < n; k++) {
        int p = k;
        real_t best = rr_fabs(a[k * n + k]);
        for (int i = k + 1; i < n; i++) {
            real_t v = rr_fabs(a[i * n + k]);
            if (v > best) {
                best = v;
                p = i;
            }
        }
        if (best == RR(0.0))
            return RRR_E_SINGULAR;
        if (p != k) {
            for (int j = 0; j < n; j++) {
                real_t t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
            int t = lu->piv[k];
            lu->piv[k] = lu->piv[p];
            lu->piv[p] = t;
            lu->sign = -lu->sign;
        }
        if (k == 0 || best > umax)
            umax = best;
        if (k == 0 || best < umin)
            umin = best;
        for (int i = k + 1; i < n; i++) {
            real_t l = rr_div(a[i * n + k], a[k * n + k]);
            a[i * n + k] = l;
            for (int j = k + 1; j < n; j++)
                a[i * n + j] = rr_sub(a[i * n + j], rr_mul(l, a[k * n + j]));
        }
    }
    for (int i = 0; i < n * n; i++)
        if (!rr_isfinite(a[i]))
            return RRR_E_ILL_COND; /* fixed point: a factor out of range (growth or a tiny pivot) */
    lu->rcond = rr_div(umin, umax);
    /* A pivot at rounding level relative to the largest one is numerically zero. */
    if (lu->rcond < (real_t)(16 * RR_EPS))
        return RRR_E_SINGULAR;
    if (lu->rcond < rcond_min)
        return RRR_E_ILL_COND;
    return RRR_OK;
}

void rrr_la_lu_solve(const rrr_la_lu_t *lu, real_t *B, int nrhs)
{
    const int n = lu->n;
    const real_t *a = lu->lu;
    real_t x[LA_MAX];
    for (int c = 0; c < nrhs; c++) {
        for (int i = 0; i < n; i++)
            x[i] = B[lu->piv[i] * nrhs + c];
        for (int i = 1; i < n; i++)
            for (int j = 0; j < i; j++)
                x[i] = rr_sub(x[i], rr_mul(a[i * n + j], x[j]));
        for (int i = n - 1; i >= 0; i--) {
            for (int j = i + 1; j < n; j++)
                x[i] = rr_sub(x[i], rr_mul(a[i * n + j], x[j]));
            x[i] = rr_div(x[i], a[i * n + i]);
        }
        for (int i = 0; i < n; i++)
            B[i * nrhs + c] = x[i];
    }
}

void rrr_la_lu_solve_t(const rrr_la_lu_t *lu, real_t *B, int nrhs)
{
    /* A^T = U^T L^T P, so A^T x = b is U^T w = b, L^T z = w, x = P^T z. */
    const int n = lu->n;
    const real_t *a = lu->lu;
    real_t w[LA_MAX];
    for (int c = 0; c < nrhs; c++) {
        for (int i = 0; i < n; i++) {
            w[i] = B[i * nrhs + c];
            for (int j = 0; j < i; j++)
                w[i] = rr_sub(w[i], rr_mul(a[j * n + i], w[j]));
            w[i] = rr_div(w[i], a[i * n + i]);
        }
        for (int i = n - 2; i >= 0; i--)
            for (int j = i + 1; j < n; j++)
                w[i] = rr_sub(w[i], rr_mul(a[j * n + i], w[j]));
        for (int i = 0; i < n; i++)
            B[lu->piv[i] * nrhs + c] = w[i];
    }
}

real_t rrr_la_lu_det(const rrr_la_lu_t *lu)
{
    real_t d = rr_from_int(lu->sign);
    for (int i = 0; i < lu->n; i++)
        d = rr_mul(d, lu->lu[i * lu->n + i]);
    return d;
}

void rrr_la_matvec(const real_t *A, int m, int n, const real_t *x, real_t *y)
{
    for (int i = 0; i < m; i++) {
        real_t s = RR(0.0);
        for (int j = 0; j < n; j++)
            s = rr_add(s, rr_mul(A[i * n + j], x[j]));
        y[i] = s;
    }
}

void rrr_la_matvec_t(const real_t *A, int m, int n, const real_t *x, real_t *y)
{
    for (int j = 0; j < n; j++)
        y[j] = RR(0.0);
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++)
            y[j] = rr_add(y[j], rr_mul(A[i * n + j], x[i]));
}

real_t rrr_la_norm_inf(const real_t *x, int n)
{
    real_t m = RR(0.0);
    for (int i = 0; i < n; i++) {
        real_t v = rr_fabs(x[i]);
        if (!rr_isfinite(v))
            return v; /* NaN or infinity is never hidden by the norm */
        if (v > m)
            m = v;
    }
    return m;
}

rrr_err_t rrr_la_inv3(const real_t a[9], real_t Ainv[9], real_t *det)
{
    const real_t c00 = rr_dot2(a[4], a[8], rr_neg(a[5]), a[7]), c01 = rr_dot2(a[5], a[6], rr_neg(a[3]), a[8]),
                 c02 = rr_dot2(a[3], a[7], rr_neg(a[4]), a[6]);
    const real_t d = rr_dot3(a[0], c00, a[1], c01, a[2], c02);
    *det = d;
    if (!rr_isfinite(d) || d == RR(0.0))
        return RRR_E_SINGULAR;
    /* one division (an int64 division in software on a Cortex-M3), nine products */
    const real_t inv = rr_div(RR(1.0), d);
    Ainv[0] = rr_mul(c00, inv);
    Ainv[3] = rr_mul(c01, inv);
    Ainv[6] = rr_mul(c02, inv);
    Ainv[1] = rr_mul(rr_dot2(a[2], a[7], rr_neg(a[1]), a[8]), inv);
    Ainv[4] = rr_mul(rr_dot2(a[0], a[8], rr_neg(a[2]), a[6]), inv);
    Ainv[7] = rr_mul(rr_dot2(a[1], a[6], rr_neg(a[0]), a[7]), inv);
    Ainv[2] = rr_mul(rr_dot2(a[1], a[5], rr_neg(a[2]), a[4]), inv);
    Ainv[5] = rr_mul(rr_dot2(a[2], a[3], rr_neg(a[0]), a[5]), inv);
    Ainv[8] = rr_mul(rr_dot2(a[0], a[4], rr_neg(a[1]), a[3]), inv);
    /* one test for the nine: a NaN or infinity (an overflow in fixed point) reaches the sum, and
     * a sum that overflows has entries too big to trust anyway */
    real_t sum = RR(0.0);
    for (int k = 0; k < 9; k++)
        sum = rr_add(sum, rr_fabs(Ainv[k]));
    return rr_isfinite(sum) ? RRR_OK : RRR_E_SINGULAR;
}
