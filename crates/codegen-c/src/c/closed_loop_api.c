/* The input of the last closed_loop_rhs call (NaN after a rank loss). */
static double closed_loop_u[POINCARE_CL_NU_ALLOC];

/* z' = F(t, z) into dz (POINCARE_NX values) with params (POINCARE_NP values). Returns
 * CLOSED_LOOP_OK, or CLOSED_LOOP_RANK_LOSS (see closed_loop_status_message) with dz NaN. */
int closed_loop_rhs(double t, const double *z, const double *params, double *dz)
{
    return closed_loop_rhs_u(t, z, params, dz, closed_loop_u);
}

/* The input u (POINCARE_CL_NU values) computed by the last closed_loop_rhs call. */
const double *closed_loop_last_input(void)
{
    return closed_loop_u;
}
