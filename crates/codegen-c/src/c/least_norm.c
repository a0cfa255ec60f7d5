/* Least-norm solve of D u = b for the m x p matrix D (row-major), by Cholesky of the Gram
 * matrix: u = D^T (D D^T)^-1 b when m <= p (the least-norm solution), u = (D^T D)^-1 D^T b
 * when m > p (the least-squares one); both are D^+ b for a D of full rank.
 *
 * A pivot d_i of the factorization is the squared length of row i of D (column i when m > p)
 * outside the span of the rows before it. The matrix counts as rank deficient when a pivot is
 * not finite (NaN entries), or d_i <= POINCARE_PIVOT_RTOL * G_ii (G_ii the squared length of
 * that row; by default a row within a relative 1e-6 of the span of the rows before it, the
 * finest test the rounding of G allows), or d_i <= POINCARE_ROW_RTOL^2 * max_k G_kk (by
 * default a remaining part shorter than 1e-10 of the longest row, the numeric runtime's
 * relative rank tolerance). */

#ifndef POINCARE_PIVOT_RTOL
#define POINCARE_PIVOT_RTOL 1e-12
#endif
#ifndef POINCARE_ROW_RTOL
#define POINCARE_ROW_RTOL 1e-10
#endif

#define POINCARE_LN_M POINCARE_CL_M
#define POINCARE_LN_P POINCARE_CL_NU
#define POINCARE_LN_N (POINCARE_LN_M <= POINCARE_LN_P ? POINCARE_LN_M : POINCARE_LN_P)
#define POINCARE_LN_N_ALLOC (POINCARE_LN_N > 0 ? POINCARE_LN_N : 1)

/* Returns 0, or the 1-based index of the first pivot that failed the rank test. */
static int poincare_least_norm(const double *D, const double *b, double *u)
{
    const int m = POINCARE_LN_M, p = POINCARE_LN_P, n = POINCARE_LN_N, wide = m <= p;
    double G[POINCARE_LN_N_ALLOC * POINCARE_LN_N_ALLOC], w[POINCARE_LN_N_ALLOC], gmax = 0.0;
    int i, j, k;
    /* G = D D^T (wide) or D^T D (tall), lower triangle; w = b (wide) or D^T b (tall). */
    for (i = 0; i < n; ++i) {
        for (j = 0; j <= i; ++j) {
            double s = 0.0;
            if (wide)
                for (k = 0; k < p; ++k) s += D[i * p + k] * D[j * p + k];
            else
                for (k = 0; k < m; ++k) s += D[k * p + i] * D[k * p + j];
            G[i * n + j] = s;
        }
        if (wide) w[i] = b[i];
        else {
            double s = 0.0;
            for (k = 0; k < m; ++k) s += D[k * p + i] * b[k];
            w[i] = s;
        }
    }
    for (i = 0; i < n; ++i) gmax = fmax(gmax, G[i * n + i]);
    /* G = L L^T in place (lower triangle). */
    for (i = 0; i < n; ++i) {
        double d = G[i * n + i];
        for (k = 0; k < i; ++k) d -= G[i * n + k] * G[i * n + k];
        if (!isfinite(d) || !(d > POINCARE_PIVOT_RTOL * G[i * n + i])
            || !(d > POINCARE_ROW_RTOL * POINCARE_ROW_RTOL * gmax))
            return i + 1;
        d = sqrt(d);
        G[i * n + i] = d;
        for (j = i + 1; j < n; ++j) {
            double s = G[j * n + i];
            for (k = 0; k < i; ++k) s -= G[j * n + k] * G[i * n + k];
            G[j * n + i] = s / d;
        }
    }
    /* w = G^-1 w: forward then backward substitution. */
    for (i = 0; i < n; ++i) {
        for (k = 0; k < i; ++k) w[i] -= G[i * n + k] * w[k];
        w[i] /= G[i * n + i];
    }
    for (i = n - 1; i >= 0; --i) {
        for (k = i + 1; k < n; ++k) w[i] -= G[k * n + i] * w[k];
        w[i] /= G[i * n + i];
    }
    if (wide)
        for (j = 0; j < p; ++j) {
            double s = 0.0;
            for (i = 0; i < m; ++i) s += D[i * p + j] * w[i];
            u[j] = s;
        }
    else
        for (j = 0; j < p; ++j) u[j] = w[j];
    return 0;
}
