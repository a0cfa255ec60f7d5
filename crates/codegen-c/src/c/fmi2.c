/* ---- FMI 2.0 Model Exchange interface -----------------------------------------------------
 * Value references: states 0..NX-1, their derivatives NX..2NX-1, parameters 2NX..2NX+NP-1,
 * inputs 2NX+NP..2NX+NP+NU-1, outputs 2NX+NP+NU..2NX+NP+NU+NY-1 (the order of
 * modelDescription.xml). No event indicators.
 *
 * The right-hand side is called through POINCARE_RHS_Y(t, x, u, p, dx, y), an int status (0
 * when it succeeded) that also computes the NY outputs y; a file whose right-hand side can fail
 * or that has outputs defines it, POINCARE_RHS_MESSAGE(status) and POINCARE_NY before this. */

#ifndef POINCARE_RHS_Y
#define POINCARE_RHS_Y(t, x, u, p, dx, y) (rhs(t, x, u, p, dx), 0)
#define POINCARE_RHS_MESSAGE(status) "the right-hand side failed"
#define POINCARE_NY 0
#endif
#define POINCARE_NY_ALLOC (POINCARE_NY > 0 ? POINCARE_NY : 1)

#define POINCARE_VR_DER POINCARE_NX
#define POINCARE_VR_PAR (2 * POINCARE_NX)
#define POINCARE_VR_INP (2 * POINCARE_NX + POINCARE_NP)
#define POINCARE_VR_END (2 * POINCARE_NX + POINCARE_NP + POINCARE_NU)
#define POINCARE_VR_OUT_END (POINCARE_VR_END + POINCARE_NY)

enum { POINCARE_INSTANTIATED, POINCARE_INITIALIZATION, POINCARE_EVENT, POINCARE_CONTINUOUS, POINCARE_TERMINATED };

/* Everything an FMU state snapshot must restore. */
typedef struct {
    double time;
    double x[POINCARE_NX_ALLOC];
    double p[POINCARE_NP_ALLOC];
    double u[POINCARE_NU_ALLOC];
    int mode;
} poincare_fmu_data;

typedef struct {
    const fmi2CallbackFunctions *cb;
    char *name;
    int logging;
    poincare_fmu_data d;
    double dx[POINCARE_NX_ALLOC];
    double y[POINCARE_NY_ALLOC];
    int status; /* of the last right-hand side evaluation */
    int dirty;  /* dx, y and status are stale */
} poincare_fmu;

static void poincare_fmu_log(poincare_fmu *c, fmi2Status status, const char *msg)
{
    if (c && c->cb && c->cb->logger && (c->logging || status >= fmi2Error))
        c->cb->logger(c->cb->componentEnvironment, c->name ? c->name : "", status,
                      status >= fmi2Error ? "logStatusError" : "logAll", "%s", msg);
}

static void *poincare_fmu_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size)
{
    return cb && cb->allocateMemory ? cb->allocateMemory(n, size) : calloc(n, size);
}

static void poincare_fmu_free(const fmi2CallbackFunctions *cb, void *p)
{
    if (!p) return;
    if (cb && cb->freeMemory) cb->freeMemory(p);
    else free(p);
}

static void poincare_fmu_defaults(poincare_fmu *c)
{
    int i;
    c->d.time = 0.0;
    for (i = 0; i < POINCARE_NX; ++i) c->d.x[i] = poincare_fmu_x_start[i];
    for (i = 0; i < POINCARE_NP; ++i) c->d.p[i] = poincare_fmu_p_start[i];
    for (i = 0; i < POINCARE_NU; ++i) c->d.u[i] = poincare_fmu_u_start[i];
    c->d.mode = POINCARE_INSTANTIATED;
    c->dirty = 1;
}

/* Evaluates the right-hand side when stale; returns 0, or logs the failure and returns -1. */
static int poincare_fmu_update(poincare_fmu *c)
{
    if (c->dirty) {
        c->status = POINCARE_RHS_Y(c->d.time, c->d.x, c->d.u, c->d.p, c->dx, c->y);
        c->dirty = 0;
    }
    if (c->status == 0) return 0;
    poincare_fmu_log(c, fmi2Error, POINCARE_RHS_MESSAGE(c->status));
    return -1;
}

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    (void)n;
    (void)cats;
    if (!comp) return fmi2Error;
    ((poincare_fmu *)comp)->logging = on ? 1 : 0;
    return fmi2OK;
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                                          const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging)
{
    poincare_fmu *c;
    (void)location;
    (void)visible;
    if (!name) name = "";
    if (type != fmi2ModelExchange) {
        if (cb && cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "this FMU supports Model Exchange only");
        return NULL;
    }
    if (!guid || strcmp(guid, POINCARE_FMU_GUID) != 0) {
        if (cb && cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "GUID %s does not match " POINCARE_FMU_GUID, guid ? guid : "(null)");
        return NULL;
    }
    c = (poincare_fmu *)poincare_fmu_alloc(cb, 1, sizeof(poincare_fmu));
    if (!c) return NULL;
    memset(c, 0, sizeof *c);
    c->cb = cb;
    c->name = (char *)poincare_fmu_alloc(cb, strlen(name) + 1, 1);
    if (c->name) strcpy(c->name, name);
    c->logging = logging ? 1 : 0;
    poincare_fmu_defaults(c);
    return c;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component comp)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    const fmi2CallbackFunctions *cb;
    if (!c) return;
    cb = c->cb;
    poincare_fmu_free(cb, c->name);
    poincare_fmu_free(cb, c);
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean tol_defined, fmi2Real tol,
                                           fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    (void)tol_defined;
    (void)tol;
    (void)stop_defined;
    (void)stop;
    if (!c) return fmi2Error;
    c->d.time = start;
    c->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    if (!comp) return fmi2Error;
    ((poincare_fmu *)comp)->d.mode = POINCARE_INITIALIZATION;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    if (!comp) return fmi2Error;
    ((poincare_fmu *)comp)->d.mode = POINCARE_EVENT;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component comp)
{
    if (!comp) return fmi2Error;
    ((poincare_fmu *)comp)->d.mode = POINCARE_TERMINATED;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component comp)
{
    if (!comp) return fmi2Error;
    poincare_fmu_defaults((poincare_fmu *)comp);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t n, fmi2Real value[])
{
    poincare_fmu *c = (poincare_fmu *)comp;
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < n; ++i) {
        unsigned int r = vr[i];
        if (r < POINCARE_VR_DER) value[i] = c->d.x[r];
        else if (r < POINCARE_VR_PAR) {
            if (poincare_fmu_update(c) != 0) return fmi2Error;
            value[i] = c->dx[r - POINCARE_VR_DER];
        }
        else if (r < POINCARE_VR_INP) value[i] = c->d.p[r - POINCARE_VR_PAR];
        else if (r < POINCARE_VR_END) value[i] = c->d.u[r - POINCARE_VR_INP];
        else if (r < POINCARE_VR_OUT_END) {
            if (poincare_fmu_update(c) != 0) return fmi2Error;
            value[i] = c->y[r - POINCARE_VR_END];
        }
        else {
            poincare_fmu_log(c, fmi2Error, "fmi2GetReal: unknown value reference");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t n, const fmi2Real value[])
{
    poincare_fmu *c = (poincare_fmu *)comp;
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < n; ++i) {
        unsigned int r = vr[i];
        if (r < POINCARE_VR_DER) c->d.x[r] = value[i];
        else if (r >= POINCARE_VR_PAR && r < POINCARE_VR_INP) {
            /* Parameters are fixed: settable only before initialization ends. */
            if (c->d.mode != POINCARE_INSTANTIATED && c->d.mode != POINCARE_INITIALIZATION) {
                poincare_fmu_log(c, fmi2Error, "fmi2SetReal: parameters are fixed after initialization");
                return fmi2Error;
            }
            c->d.p[r - POINCARE_VR_PAR] = value[i];
        }
        else if (r >= POINCARE_VR_INP && r < POINCARE_VR_END) c->d.u[r - POINCARE_VR_INP] = value[i];
        else {
            poincare_fmu_log(c, fmi2Error, "fmi2SetReal: value reference is not settable");
            return fmi2Error;
        }
    }
    c->dirty = 1;
    return fmi2OK;
}

/* The model has no integer, boolean or string variables: only empty requests succeed. */
#define POINCARE_NO_VARIABLES(fn, T)                                                             \
    FMI2_EXPORT fmi2Status fn(fmi2Component comp, const fmi2ValueReference vr[], size_t n, T value) \
    {                                                                                            \
        (void)vr;                                                                                \
        (void)value;                                                                             \
        if (!comp) return fmi2Error;                                                             \
        if (n == 0) return fmi2OK;                                                               \
        poincare_fmu_log((poincare_fmu *)comp, fmi2Error, #fn ": the model has no such variables"); \
        return fmi2Error;                                                                        \
    }
POINCARE_NO_VARIABLES(fmi2GetInteger, fmi2Integer *)
POINCARE_NO_VARIABLES(fmi2GetBoolean, fmi2Boolean *)
POINCARE_NO_VARIABLES(fmi2GetString, fmi2String *)
POINCARE_NO_VARIABLES(fmi2SetInteger, const fmi2Integer *)
POINCARE_NO_VARIABLES(fmi2SetBoolean, const fmi2Boolean *)
POINCARE_NO_VARIABLES(fmi2SetString, const fmi2String *)

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *state)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    if (!c || !state) return fmi2Error;
    if (!*state) *state = poincare_fmu_alloc(c->cb, 1, sizeof(poincare_fmu_data));
    if (!*state) return fmi2Error;
    memcpy(*state, &c->d, sizeof(poincare_fmu_data));
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate state)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    if (!c || !state) return fmi2Error;
    memcpy(&c->d, state, sizeof(poincare_fmu_data));
    c->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *state)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    if (!c || !state) return fmi2Error;
    poincare_fmu_free(c->cb, *state);
    *state = NULL;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate state, size_t *size)
{
    (void)state;
    if (!comp || !size) return fmi2Error;
    *size = sizeof(poincare_fmu_data);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    if (!comp || !state || size < sizeof(poincare_fmu_data)) return fmi2Error;
    memcpy(bytes, state, sizeof(poincare_fmu_data));
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte bytes[], size_t size,
                                               fmi2FMUstate *state)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    if (!c || !state || size != sizeof(poincare_fmu_data)) return fmi2Error;
    if (!*state) *state = poincare_fmu_alloc(c->cb, 1, sizeof(poincare_fmu_data));
    if (!*state) return fmi2Error;
    memcpy(*state, bytes, sizeof(poincare_fmu_data));
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp, const fmi2ValueReference vu[], size_t nu,
                                                    const fmi2ValueReference vk[], size_t nk,
                                                    const fmi2Real dvk[], fmi2Real dvu[])
{
    (void)vu;
    (void)nu;
    (void)vk;
    (void)nk;
    (void)dvk;
    (void)dvu;
    poincare_fmu_log((poincare_fmu *)comp, fmi2Error, "directional derivatives are not provided");
    return fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component comp)
{
    if (!comp) return fmi2Error;
    ((poincare_fmu *)comp)->d.mode = POINCARE_EVENT;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component comp, fmi2EventInfo *info)
{
    if (!comp || !info) return fmi2Error;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->isDefinedNextEventTime = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component comp)
{
    if (!comp) return fmi2Error;
    ((poincare_fmu *)comp)->d.mode = POINCARE_CONTINUOUS;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component comp, fmi2Boolean no_set_prior,
                                                   fmi2Boolean *enter_event_mode, fmi2Boolean *terminate)
{
    (void)no_set_prior;
    if (!comp || !enter_event_mode || !terminate) return fmi2Error;
    *enter_event_mode = fmi2False;
    *terminate = fmi2False;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetTime(fmi2Component comp, fmi2Real time)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    if (!c) return fmi2Error;
    c->d.time = time;
    c->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component comp, const fmi2Real x[], size_t n)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    size_t i;
    if (!c || n != POINCARE_NX) return fmi2Error;
    for (i = 0; i < n; ++i) c->d.x[i] = x[i];
    c->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component comp, fmi2Real dx[], size_t n)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    size_t i;
    if (!c || n != POINCARE_NX) return fmi2Error;
    if (poincare_fmu_update(c) != 0) return fmi2Error;
    for (i = 0; i < n; ++i) {
        if (!isfinite(c->dx[i])) {
            poincare_fmu_log(c, fmi2Error, "the right-hand side is not finite (singular mass matrix?)");
            return fmi2Error;
        }
        dx[i] = c->dx[i];
    }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component comp, fmi2Real indicators[], size_t n)
{
    (void)indicators;
    return comp && n == 0 ? fmi2OK : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component comp, fmi2Real x[], size_t n)
{
    poincare_fmu *c = (poincare_fmu *)comp;
    size_t i;
    if (!c || n != POINCARE_NX) return fmi2Error;
    for (i = 0; i < n; ++i) x[i] = c->d.x[i];
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component comp, fmi2Real nominals[], size_t n)
{
    size_t i;
    if (!comp || n != POINCARE_NX) return fmi2Error;
    for (i = 0; i < n; ++i) nominals[i] = 1.0;
    return fmi2OK;
}
