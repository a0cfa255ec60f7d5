/* ---- The closed loop z' = F(t, z) on z = [x; th] -------------------------------------------
 * u = D(x, th)^+ (v(t, x) - c(x, th)) by the least-norm solve above, then the plant
 * x' = f(t, x, u) and the update th' = g(t, x, th, u) evaluated with u known. */

#define CLOSED_LOOP_OK 0
#define CLOSED_LOOP_RANK_LOSS 1

#define POINCARE_CL_NLAW (POINCARE_CL_M * POINCARE_CL_NU + 2 * POINCARE_CL_M)

/* z' into dz (POINCARE_NX values) and the input into u (POINCARE_CL_NU values) at (t, z), with
 * params (POINCARE_NP values); reentrant. Returns CLOSED_LOOP_OK, or CLOSED_LOOP_RANK_LOSS when
 * D lost rank, with dz and u set to NaN. */
POINCARE_CL_API int closed_loop_rhs_u(double t, const double *z, const double *params, double *dz, double *u)
{
    double law[POINCARE_CL_NLAW > 0 ? POINCARE_CL_NLAW : 1], b[POINCARE_CL_M_ALLOC];
    const double *c = law + POINCARE_CL_M * POINCARE_CL_NU, *v = c + POINCARE_CL_M;
    int i;
    poincare_cl_law(t, z, params, law);
    for (i = 0; i < POINCARE_CL_M; ++i) b[i] = v[i] - c[i];
    if (poincare_least_norm(law, b, u) != 0) {
        for (i = 0; i < POINCARE_NX; ++i) dz[i] = NAN;
        for (i = 0; i < POINCARE_CL_NU; ++i) u[i] = NAN;
        return CLOSED_LOOP_RANK_LOSS;
    }
    poincare_cl_dynamics(t, z, u, params, dz);
    return CLOSED_LOOP_OK;
}

/* What a status of closed_loop_rhs_u (or closed_loop_rhs) means. */
POINCARE_CL_API const char *closed_loop_status_message(int status)
{
    switch (status) {
    case CLOSED_LOOP_OK: return "ok";
    case CLOSED_LOOP_RANK_LOSS:
        return "rank loss: the decoupling matrix D lost rank in the least-norm solve u = D^+ (v - c)";
    default: return "unknown closed-loop status";
    }
}
