/* ---- Driver: adaptive Dormand-Prince 5(4) integration, CSV output ----------------------
 *
 * Usage: ./model [key=value ...]   (also read, one per line, from file=PATH; '#' comments);
 * ./model --help lists the keys and the names of the states, parameters and inputs.
 *   t0=, tf=             start and end time
 *   n=                   number of equal output intervals on [t0, tf] (n+1 rows)
 *   times=a,b,...        explicit output times instead of n (repeatable; nondecreasing)
 *   rtol=, atol=         error tolerances (per component: atol + rtol*|x_i|)
 *   max_steps=           step budget
 *   x0=a,b,...           whole initial state; x.NAME= one state
 *   p=a,b,...            whole parameter vector; p.NAME= one parameter
 *   u=a,b,...            constant inputs; u.NAME= one input (defaults fixed at generation)
 *   out=PATH             CSV file (standard output when absent)
 * Exit status: 0 success, 2 bad arguments, 3 integration failure (including a failing
 * right-hand side), 4 output error.
 *
 * The right-hand side is called through POINCARE_RHS(t, x, u, p, dx), an int status (0 when
 * it succeeded); a file whose right-hand side can fail defines it, and
 * POINCARE_RHS_MESSAGE(status), before this driver. */

#ifndef POINCARE_RHS
#define POINCARE_RHS(t, x, u, p, dx) (rhs(t, x, u, p, dx), 0)
#define POINCARE_RHS_MESSAGE(status) "the right-hand side failed"
#endif

typedef struct {
    double t0, tf, rtol, atol;
    long n, max_steps;
    double *times;
    long n_times, cap_times;
    const char *out;
    double x0[POINCARE_NX_ALLOC];
    int x0_set[POINCARE_NX_ALLOC];
    double p[POINCARE_NP_ALLOC];
    int p_set[POINCARE_NP_ALLOC];
    double u[POINCARE_NU_ALLOC];
} poincare_config;

static void poincare_fail(int code, const char *what, const char *detail)
{
    fprintf(stderr, "error: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    exit(code);
}

static double poincare_number(const char *key, const char *s)
{
    char *end;
    double v;
    while (*s == ' ' || *s == '\t') ++s;
    v = strtod(s, &end);
    while (*end == ' ' || *end == '\t') ++end;
    if (end == s || *end != '\0') poincare_fail(2, "not a number", key);
    return v;
}

/* Reads one number of a comma-separated list at *s and moves past it (and its comma). */
static double poincare_next(const char *key, const char **s)
{
    char *end;
    double v = strtod(*s, &end);
    if (end == *s) poincare_fail(2, "bad list entry", key);
    while (*end == ' ' || *end == '\t') ++end;
    if (*end == ',') ++end;
    else if (*end != '\0') poincare_fail(2, "bad list entry", key);
    *s = end;
    return v;
}

/* Parses a list of exactly n numbers into v. */
static void poincare_list(const char *key, const char *s, double *v, int n)
{
    int k = 0;
    while (*s) {
        if (k == n) poincare_fail(2, "too many values", key);
        v[k++] = poincare_next(key, &s);
    }
    if (k != n) poincare_fail(2, "too few values", key);
}

static int poincare_find(const char *const *names, int n, const char *name)
{
    int i;
    for (i = 0; i < n; ++i)
        if (strcmp(names[i], name) == 0) return i;
    return -1;
}

static void poincare_push_time(poincare_config *c, double v)
{
    if (c->n_times == c->cap_times) {
        long cap = c->cap_times ? 2 * c->cap_times : 64;
        double *t = (double *)realloc(c->times, (size_t)cap * sizeof(double));
        if (!t) poincare_fail(2, "out of memory", "times");
        c->times = t;
        c->cap_times = cap;
    }
    c->times[c->n_times++] = v;
}

static void poincare_read_file(poincare_config *c, const char *path);

static void poincare_arg(poincare_config *c, const char *arg)
{
    const char *eq = strchr(arg, '=');
    char key[256];
    const char *val;
    size_t klen;
    int i;
    if (!eq) poincare_fail(2, "expected key=value", arg);
    klen = (size_t)(eq - arg);
    if (klen == 0 || klen >= sizeof key) poincare_fail(2, "bad key", arg);
    memcpy(key, arg, klen);
    key[klen] = '\0';
    val = eq + 1;
    if (strcmp(key, "t0") == 0) c->t0 = poincare_number(key, val);
    else if (strcmp(key, "tf") == 0) c->tf = poincare_number(key, val);
    else if (strcmp(key, "rtol") == 0) c->rtol = poincare_number(key, val);
    else if (strcmp(key, "atol") == 0) c->atol = poincare_number(key, val);
    else if (strcmp(key, "n") == 0) c->n = (long)poincare_number(key, val);
    else if (strcmp(key, "max_steps") == 0) c->max_steps = (long)poincare_number(key, val);
    else if (strcmp(key, "out") == 0) {
        char *copy = (char *)malloc(strlen(val) + 1);
        if (!copy) poincare_fail(2, "out of memory", key);
        strcpy(copy, val);
        c->out = copy;
    }
    else if (strcmp(key, "file") == 0) poincare_read_file(c, val);
    else if (strcmp(key, "times") == 0) {
        while (*val) poincare_push_time(c, poincare_next(key, &val));
    }
    else if (strcmp(key, "x0") == 0) {
        poincare_list(key, val, c->x0, POINCARE_NX);
        for (i = 0; i < POINCARE_NX; ++i) c->x0_set[i] = 1;
    }
    else if (strcmp(key, "p") == 0) {
        poincare_list(key, val, c->p, POINCARE_NP);
        for (i = 0; i < POINCARE_NP; ++i) c->p_set[i] = 1;
    }
    else if (strcmp(key, "u") == 0) poincare_list(key, val, c->u, POINCARE_NU);
    else if (strncmp(key, "x.", 2) == 0 && (i = poincare_find(poincare_state_names, POINCARE_NX, key + 2)) >= 0) {
        c->x0[i] = poincare_number(key, val);
        c->x0_set[i] = 1;
    }
    else if (strncmp(key, "p.", 2) == 0 && (i = poincare_find(poincare_param_names, POINCARE_NP, key + 2)) >= 0) {
        c->p[i] = poincare_number(key, val);
        c->p_set[i] = 1;
    }
    else if (strncmp(key, "u.", 2) == 0 && (i = poincare_find(poincare_input_names, POINCARE_NU, key + 2)) >= 0)
        c->u[i] = poincare_number(key, val);
    else poincare_fail(2, "unknown key (see the comment at the top of the driver)", key);
}

/* Reads key=value lines of any length. */
static void poincare_read_file(poincare_config *c, const char *path)
{
    FILE *f = fopen(path, "r");
    size_t cap = 256, len = 0;
    char *line;
    int ch;
    if (!f) poincare_fail(2, "cannot open input file", path);
    line = (char *)malloc(cap);
    if (!line) poincare_fail(2, "out of memory", path);
    for (;;) {
        ch = fgetc(f);
        if (ch == EOF || ch == '\n') {
            char *s = line, *e;
            line[len] = '\0';
            while (*s == ' ' || *s == '\t') ++s;
            e = s + strlen(s);
            while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) *--e = '\0';
            if (*s && *s != '#') poincare_arg(c, s);
            len = 0;
            if (ch == EOF) break;
            continue;
        }
        if (len + 1 >= cap) {
            char *grown = (char *)realloc(line, cap * 2);
            if (!grown) poincare_fail(2, "out of memory", path);
            line = grown;
            cap *= 2;
        }
        line[len++] = (char)ch;
    }
    free(line);
    fclose(f);
}

/* Weighted RMS norm of v with scale atol + rtol*max(|a_i|, |b_i|). */
static double poincare_norm(const double *v, const double *a, const double *b, double rtol, double atol)
{
    double s = 0.0;
    int i;
    for (i = 0; i < POINCARE_NX; ++i) {
        double sc = atol + rtol * fmax(fabs(a[i]), fabs(b[i]));
        double q = v[i] / sc;
        s += q * q;
    }
    return POINCARE_NX > 0 ? sqrt(s / POINCARE_NX) : 0.0;
}

typedef struct {
    const double *u, *p;
    double rtol, atol;
    long steps, max_steps;
    double h; /* proposed next step, 0 before the first */
    double k[7][POINCARE_NX_ALLOC];
    int have_k1; /* k[0] holds f(t, x) (first same as last) */
} poincare_solver;

/* dx = f(t, x). Returns 0, or 3 after printing why the right-hand side failed, where, and the
 * state there. */
static int poincare_eval(const poincare_solver *s, double t, const double *x, double *dx)
{
    int status = POINCARE_RHS(t, x, s->u, s->p, dx), i;
    if (status == 0) return 0;
    fprintf(stderr, "error: %s at t = %.17g, state", POINCARE_RHS_MESSAGE(status), t);
    for (i = 0; i < POINCARE_NX; ++i) fprintf(stderr, "%s%.17g", i ? ", " : " ", x[i]);
    fputc('\n', stderr);
    return 3;
}

/* Hairer's starting step: a small explicit Euler probe of the local scale, into *h.
 * Returns 0, or 3 when the probe's right-hand side failed. */
static int poincare_initial_step(poincare_solver *s, double t, const double *x, double span, double *h)
{
    double f1[POINCARE_NX_ALLOC], x1[POINCARE_NX_ALLOC], d[POINCARE_NX_ALLOC];
    double d0, d1, d2, h0, h1;
    int i;
    d0 = poincare_norm(x, x, x, s->rtol, s->atol);
    d1 = poincare_norm(s->k[0], x, x, s->rtol, s->atol);
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = fmin(h0, span);
    for (i = 0; i < POINCARE_NX; ++i) x1[i] = x[i] + h0 * s->k[0][i];
    if (poincare_eval(s, t + h0, x1, f1) != 0) return 3;
    for (i = 0; i < POINCARE_NX; ++i) d[i] = (f1[i] - s->k[0][i]) / h0;
    d2 = poincare_norm(d, x, x, s->rtol, s->atol);
    h1 = fmax(d1, d2) <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / fmax(d1, d2), 0.2);
    *h = fmin(fmin(100.0 * h0, h1), span);
    return 0;
}

/* Advances x from t to exactly t_end. Returns 0, or 3 after printing why it failed. */
static int poincare_advance(poincare_solver *s, double *t, double *x, double t_end)
{
    static const double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    static const double a21 = 1.0 / 5;
    static const double a31 = 3.0 / 40, a32 = 9.0 / 40;
    static const double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    static const double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                        a54 = -212.0 / 729;
    static const double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                        a65 = -5103.0 / 18656;
    static const double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                        b6 = 11.0 / 84;
    static const double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                        e6 = 22.0 / 525, e7 = -1.0 / 40;
    double y[POINCARE_NX_ALLOC], x1[POINCARE_NX_ALLOC], err[POINCARE_NX_ALLOC];
    int i;
    if (!s->have_k1) {
        if (poincare_eval(s, *t, x, s->k[0]) != 0) return 3;
        s->have_k1 = 1;
        for (i = 0; i < POINCARE_NX; ++i)
            if (!isfinite(s->k[0][i])) {
                fprintf(stderr, "error: right-hand side not finite at t = %.17g\n", *t);
                return 3;
            }
    }
    if (s->h <= 0.0 && t_end > *t && poincare_initial_step(s, *t, x, t_end - *t, &s->h) != 0) return 3;
    while (*t < t_end) {
        double h = s->h, en;
        int last = 0;
        if (*t + h >= t_end) { h = t_end - *t; last = 1; }
        if (++s->steps > s->max_steps) {
            fprintf(stderr, "error: more than %ld steps before t = %.17g\n", s->max_steps, *t);
            return 3;
        }
        for (i = 0; i < POINCARE_NX; ++i) y[i] = x[i] + h * a21 * s->k[0][i];
        if (poincare_eval(s, *t + c2 * h, y, s->k[1]) != 0) return 3;
        for (i = 0; i < POINCARE_NX; ++i) y[i] = x[i] + h * (a31 * s->k[0][i] + a32 * s->k[1][i]);
        if (poincare_eval(s, *t + c3 * h, y, s->k[2]) != 0) return 3;
        for (i = 0; i < POINCARE_NX; ++i)
            y[i] = x[i] + h * (a41 * s->k[0][i] + a42 * s->k[1][i] + a43 * s->k[2][i]);
        if (poincare_eval(s, *t + c4 * h, y, s->k[3]) != 0) return 3;
        for (i = 0; i < POINCARE_NX; ++i)
            y[i] = x[i] + h * (a51 * s->k[0][i] + a52 * s->k[1][i] + a53 * s->k[2][i] + a54 * s->k[3][i]);
        if (poincare_eval(s, *t + c5 * h, y, s->k[4]) != 0) return 3;
        for (i = 0; i < POINCARE_NX; ++i)
            y[i] = x[i] + h * (a61 * s->k[0][i] + a62 * s->k[1][i] + a63 * s->k[2][i] + a64 * s->k[3][i]
                               + a65 * s->k[4][i]);
        if (poincare_eval(s, *t + h, y, s->k[5]) != 0) return 3;
        for (i = 0; i < POINCARE_NX; ++i)
            x1[i] = x[i] + h * (b1 * s->k[0][i] + b3 * s->k[2][i] + b4 * s->k[3][i] + b5 * s->k[4][i]
                                + b6 * s->k[5][i]);
        if (poincare_eval(s, *t + h, x1, s->k[6]) != 0) return 3;
        for (i = 0; i < POINCARE_NX; ++i)
            err[i] = h * (e1 * s->k[0][i] + e3 * s->k[2][i] + e4 * s->k[3][i] + e5 * s->k[4][i]
                          + e6 * s->k[5][i] + e7 * s->k[6][i]);
        en = poincare_norm(err, x, x1, s->rtol, s->atol);
        if (!isfinite(en)) en = 1e10; /* a non-finite stage: retry with a much smaller step */
        if (en <= 1.0) {
            double fac = en > 0.0 ? 0.9 * pow(en, -0.2) : 5.0;
            *t = last ? t_end : *t + h;
            for (i = 0; i < POINCARE_NX; ++i) {
                x[i] = x1[i];
                s->k[0][i] = s->k[6][i];
            }
            /* A step shortened to land on an output time does not shrink the next one. */
            if (!last || h >= s->h) s->h = h * fmin(5.0, fmax(0.2, fac));
        } else {
            s->h = h * fmax(0.2, 0.9 * pow(en, -0.2));
        }
        if (s->h < 16.0 * DBL_EPSILON * fmax(fabs(*t), 1.0)) {
            fprintf(stderr, "error: step size too small at t = %.17g\n", *t);
            return 3;
        }
    }
    return 0;
}

static int poincare_write_row(FILE *out, double t, const double *x)
{
    int i;
    if (fprintf(out, "%.17g", t) < 0) return -1;
    for (i = 0; i < POINCARE_NX; ++i)
        if (fprintf(out, ",%.17g", x[i]) < 0) return -1;
    return fputc('\n', out) == EOF ? -1 : 0;
}

/* What --help prints: the keys, and the names of the states, parameters and inputs with their
 * defaults ("required" where the file has none). */
static void poincare_help(const char *program)
{
    int i;
    printf("usage: %s [key=value ...]   (also read, one per line, from file=PATH)\n"
           "  t0=, tf=         start and end time (defaults 0, %.10g)\n"
           "  n=               number of equal output intervals (default %ld)\n"
           "  times=a,b,...    explicit output times instead of n\n"
           "  rtol=, atol=     error tolerances (defaults %g, %g)\n"
           "  max_steps=       step budget\n"
           "  x0=a,b,... or x.NAME=   initial state\n"
           "  p=a,b,... or p.NAME=    parameters\n"
           "  u=a,b,... or u.NAME=    constant inputs\n"
           "  out=PATH         CSV file (standard output when absent)\n"
           "exit status: 0 success, 2 bad arguments, 3 integration failure, 4 output error\n",
           program, (double)POINCARE_DEFAULT_TF, (long)POINCARE_DEFAULT_N, (double)POINCARE_DEFAULT_RTOL,
           (double)POINCARE_DEFAULT_ATOL);
    printf("states:");
    for (i = 0; i < POINCARE_NX; ++i) {
        if (poincare_x0_given[i]) printf(" %s=%.10g", poincare_state_names[i], poincare_x0_default[i]);
        else printf(" %s (required)", poincare_state_names[i]);
    }
    printf("\nparameters:");
    for (i = 0; i < POINCARE_NP; ++i) {
        if (poincare_p_given[i]) printf(" %s=%.10g", poincare_param_names[i], poincare_p_default[i]);
        else printf(" %s (required)", poincare_param_names[i]);
    }
    printf("\ninputs:");
    for (i = 0; i < POINCARE_NU; ++i) printf(" %s=%.10g", poincare_input_names[i], poincare_u_default[i]);
    printf("\n");
}

int main(int argc, char **argv)
{
    poincare_config c;
    poincare_solver s;
    FILE *out;
    double t, x[POINCARE_NX_ALLOC];
    long k;
    int i, rc = 0;
    memset(&c, 0, sizeof c);
    c.t0 = 0.0;
    c.tf = POINCARE_DEFAULT_TF;
    c.rtol = POINCARE_DEFAULT_RTOL;
    c.atol = POINCARE_DEFAULT_ATOL;
    c.n = POINCARE_DEFAULT_N;
    c.max_steps = 10000000L;
    for (i = 0; i < POINCARE_NX; ++i) {
        c.x0[i] = poincare_x0_default[i];
        c.x0_set[i] = poincare_x0_given[i];
    }
    for (i = 0; i < POINCARE_NP; ++i) {
        c.p[i] = poincare_p_default[i];
        c.p_set[i] = poincare_p_given[i];
    }
    for (i = 0; i < POINCARE_NU; ++i) c.u[i] = poincare_u_default[i];
    for (i = 1; i < argc; ++i)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "help") == 0) {
            poincare_help(argv[0]);
            return 0;
        }
    for (i = 1; i < argc; ++i) poincare_arg(&c, argv[i]);
    for (i = 0; i < POINCARE_NX; ++i)
        if (!c.x0_set[i]) poincare_fail(2, "no initial value for state", poincare_state_names[i]);
    for (i = 0; i < POINCARE_NP; ++i)
        if (!c.p_set[i]) poincare_fail(2, "no value for parameter", poincare_param_names[i]);
    if (!(c.rtol >= 0.0) || !(c.atol >= 0.0) || !(c.rtol + c.atol > 0.0))
        poincare_fail(2, "tolerances must be nonnegative, not both zero", NULL);
    if (c.n_times == 0) {
        if (c.n < 1) poincare_fail(2, "n must be at least 1", NULL);
        if (!(c.tf >= c.t0)) poincare_fail(2, "tf must not be before t0", NULL);
        for (k = 0; k <= c.n; ++k)
            poincare_push_time(&c, k == c.n ? c.tf : c.t0 + (c.tf - c.t0) * (double)k / (double)c.n);
    }
    for (k = 0; k < c.n_times; ++k)
        if (!(c.times[k] >= (k ? c.times[k - 1] : c.t0)))
            poincare_fail(2, "output times must be nondecreasing and not before t0", NULL);
    out = c.out ? fopen(c.out, "w") : stdout;
    if (!out) poincare_fail(4, "cannot open output file", c.out);
    fputs(POINCARE_CSV_HEADER "\n", out);
    memset(&s, 0, sizeof s);
    s.u = c.u;
    s.p = c.p;
    s.rtol = c.rtol;
    s.atol = c.atol;
    s.max_steps = c.max_steps;
    t = c.t0;
    for (i = 0; i < POINCARE_NX; ++i) x[i] = c.x0[i];
    for (k = 0; k < c.n_times && rc == 0; ++k) {
        rc = poincare_advance(&s, &t, x, c.times[k]);
        if (rc == 0 && poincare_write_row(out, t, x) != 0) rc = 4;
    }
    if (out != stdout && fclose(out) != 0 && rc == 0) rc = 4;
    if (rc == 4) fprintf(stderr, "error: writing the output failed\n");
    free(c.times);
    return rc;
}
