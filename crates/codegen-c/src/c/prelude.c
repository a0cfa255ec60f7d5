/* Numeric helpers with the semantics of the poincare expression engine. Declared
 * `static inline` so that unused ones cost nothing and raise no warning. */

/* sign(x): 1, -1, 0 for zero, NaN for NaN. */
static inline double poincare_sign(double x)
{
    if (x > 0.0) return 1.0;
    if (x < 0.0) return -1.0;
    if (x == 0.0) return 0.0;
    return x;
}

/* x^n by binary powering from the lowest bit, then a reciprocal for n < 0: the exact
 * operation sequence of the engine's integer power. */
static inline double poincare_powi(double x, int n)
{
    unsigned int bits = n < 0 ? 0u - (unsigned int)n : (unsigned int)n;
    double p = x, r = 1.0;
    for (;;) {
        if (bits & 1u) r *= p;
        bits >>= 1;
        if (bits == 0u) break;
        p *= p;
    }
    return n < 0 ? 1.0 / r : r;
}

/* b^e: integer exponents up to 64 by poincare_powi, 1/2 by sqrt, otherwise pow. */
static inline double poincare_pow(double b, double e)
{
    if (e == trunc(e) && fabs(e) <= 64.0) return poincare_powi(b, (int)e);
    if (e == 0.5) return sqrt(b);
    return pow(b, e);
}
