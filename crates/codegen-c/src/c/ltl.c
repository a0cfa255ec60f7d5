/* Solves M z = b in place for the symmetric positive-definite m x m mass matrix (row-major,
 * lower triangle read, overwritten by its L^T L factor; b overwritten by z), eliminating from
 * the last row up over the structural pattern poincare_ltl_start/poincare_ltl_cols (row k's
 * columns below the diagonal, fill included): no fill for the inertia matrix of a tree.
 * Returns 0, or -1 when a pivot is not a positive finite number (M then holds partial
 * factors and must be evaluated again for another method). */
static int poincare_ltl_solve(int m, double *A, double *b)
{
    int k, a, c;
    for (k = m - 1; k >= 0; --k) {
        double d = A[k * m + k];
        if (!(d > 0.0) || !isfinite(d)) return -1;
        d = sqrt(d);
        A[k * m + k] = d;
        for (a = poincare_ltl_start[k]; a < poincare_ltl_start[k + 1]; ++a) A[k * m + poincare_ltl_cols[a]] /= d;
        for (a = poincare_ltl_start[k]; a < poincare_ltl_start[k + 1]; ++a) {
            int i = poincare_ltl_cols[a];
            double lki = A[k * m + i];
            A[i * m + i] -= lki * lki;
            for (c = a + 1; c < poincare_ltl_start[k + 1]; ++c)
                A[i * m + poincare_ltl_cols[c]] -= lki * A[k * m + poincare_ltl_cols[c]];
        }
    }
    for (k = m - 1; k >= 0; --k) {
        double y = b[k] / A[k * m + k];
        b[k] = y;
        for (a = poincare_ltl_start[k]; a < poincare_ltl_start[k + 1]; ++a)
            b[poincare_ltl_cols[a]] -= A[k * m + poincare_ltl_cols[a]] * y;
    }
    for (k = 0; k < m; ++k) {
        double s = b[k];
        for (a = poincare_ltl_start[k]; a < poincare_ltl_start[k + 1]; ++a)
            s -= A[k * m + poincare_ltl_cols[a]] * b[poincare_ltl_cols[a]];
        b[k] = s / A[k * m + k];
    }
    return 0;
}
