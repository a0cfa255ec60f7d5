/* Solves A z = b in place for a small dense m x m system (A row-major, overwritten by its
 * LU factors; b overwritten by z) by Gaussian elimination with partial pivoting.
 * Returns 0, or -1 when a pivot is exactly zero or not finite (singular A). */
static int poincare_lu_solve(int m, double *A, double *b)
{
    int i, j, k;
    for (k = 0; k < m; ++k) {
        int piv = k;
        double best = fabs(A[k * m + k]);
        for (i = k + 1; i < m; ++i) {
            double v = fabs(A[i * m + k]);
            if (v > best) { best = v; piv = i; }
        }
        if (!(best > 0.0) || !isfinite(best)) return -1;
        if (piv != k) {
            for (j = 0; j < m; ++j) {
                double tmp = A[k * m + j]; A[k * m + j] = A[piv * m + j]; A[piv * m + j] = tmp;
            }
            { double tmp = b[k]; b[k] = b[piv]; b[piv] = tmp; }
        }
        for (i = k + 1; i < m; ++i) {
            double l = A[i * m + k] / A[k * m + k];
            A[i * m + k] = l;
            for (j = k + 1; j < m; ++j) A[i * m + j] -= l * A[k * m + j];
            b[i] -= l * b[k];
        }
    }
    for (i = m - 1; i >= 0; --i) {
        double s = b[i];
        for (j = i + 1; j < m; ++j) s -= A[i * m + j] * b[j];
        b[i] = s / A[i * m + i];
    }
    return 0;
}
