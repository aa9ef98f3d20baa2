/* The FMI 3.0 Co-Simulation plumbing shared by the FMI 3.0 test FMUs in this folder (test only).
 *
 * Like fmu_common.h for FMI 2.0: plain C against the standard's own header (fmi3Functions.h, as
 * the pinned fmpy ships it; build.rs finds it with the `fmi-headers` crate), so that a definition
 * whose signature differs from the standard's does not compile, and none of the project's Rust
 * export code is involved.
 *
 * A model file includes fmu3_types.h, defines `Model` (plain data: the FMU state is a copy) and
 * MODEL_TOKEN, includes this header, then defines the hooks declared below, among them
 * vars_table (value reference, type, causality, offset into Model of each variable). The
 * getters and setters are generic over that table;
 * they check the value reference, the type, the causality against the state, and the array
 * lengths, and log a message that names what was wrong. */
#include "fmu3_types.h"

/* The hooks a model provides. */
/* Its variables: *n entries. */
static const Var *vars_table(size_t *n);
static void model_start(Model *m);
/* Called when Initialization Mode is left (outputs calculated from the parameters). */
static void model_initialize(Model *m);
/* Advance from t by h. `early_allowed`: the importer allowed an early return. Returns fmi3OK
 * (having set *reached, the time the step got to; *early or *terminate) or fmi3Discard (the
 * model is unchanged); `msg` (256 bytes) may receive a message for the log. */
static fmi3Status model_step(Model *m, double t, double h, int early_allowed, double *reached, int *early,
                             int *terminate, char *msg);
/* Extra check of a value being set (range, NaN): returns 0 and fills msg to refuse it. */
static int model_check(const Model *m, const Var *v, const void *value, char *msg);

typedef enum { S_INSTANTIATED, S_INITIALIZATION, S_STEP, S_TERMINATED, S_ERROR } State;
static const char *state_name(State s) {
    switch (s) {
    case S_INSTANTIATED: return "Instantiated";
    case S_INITIALIZATION: return "Initialization Mode";
    case S_STEP: return "Step Mode";
    case S_TERMINATED: return "Terminated";
    default: return "the error state";
    }
}

#define SNAPSHOT_MAGIC 0x33464d55u /* "UMF3" */
typedef struct {
    uint32_t magic;
    Model m;
    double time;
    int terminate_requested;
    State state;
} Snapshot;

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char name[128];
    int early_allowed;
    Snapshot s;
} Instance;

static void say(Instance *c, fmi3Status st, const char *msg) {
    if (c && c->log) c->log(c->env, st, st == fmi3OK ? "logEvents" : "logStatusError", msg);
}
static fmi3Status fail(Instance *c, const char *fn, const char *what) {
    char msg[512];
    snprintf(msg, sizeof msg, "%s: %s", fn, what);
    say(c, fmi3Error, msg);
    return fmi3Error;
}

FMI3_Export const char *fmi3GetVersion(void) { return "3.0"; }
FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    (void)on; (void)n; (void)cats;
    return c ? fmi3OK : fmi3Error;
}

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean vis,
                                                      fmi3Boolean log, fmi3InstanceEnvironment env,
                                                      fmi3LogMessageCallback cb) {
    (void)name; (void)token; (void)res; (void)vis; (void)log;
    if (cb) cb(env, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: this FMU is Co-Simulation only");
    return NULL;
}
FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String res,
                                                           fmi3Boolean vis, fmi3Boolean log,
                                                           fmi3InstanceEnvironment env, fmi3LogMessageCallback cb,
                                                           fmi3ClockUpdateCallback cu,
                                                           fmi3LockPreemptionCallback lp,
                                                           fmi3UnlockPreemptionCallback up) {
    (void)name; (void)token; (void)res; (void)vis; (void)log; (void)cu; (void)lp; (void)up;
    if (cb) cb(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU is Co-Simulation only");
    return NULL;
}

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
                                                     fmi3Boolean vis, fmi3Boolean logging, fmi3Boolean eventModeUsed,
                                                     fmi3Boolean earlyReturnAllowed,
                                                     const fmi3ValueReference req[], size_t nreq,
                                                     fmi3InstanceEnvironment env, fmi3LogMessageCallback cb,
                                                     fmi3IntermediateUpdateCallback iu) {
    (void)res; (void)vis; (void)logging; (void)req; (void)nreq; (void)iu;
    const char *why = NULL;
    if (!name) why = "instanceName is NULL";
    else if (!token || strcmp(token, MODEL_TOKEN) != 0) why = "instantiationToken does not match the modelDescription's";
    else if (eventModeUsed) why = "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode is not declared)";
    if (why) {
        if (cb) {
            char msg[256];
            snprintf(msg, sizeof msg, "fmi3InstantiateCoSimulation: %s", why);
            cb(env, fmi3Error, "logStatusError", msg);
        }
        return NULL;
    }
    Instance *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->env = env;
    c->log = cb;
    c->early_allowed = earlyReturnAllowed ? 1 : 0;
    strncpy(c->name, name, sizeof c->name - 1);
    c->s.magic = SNAPSHOT_MAGIC;
    c->s.state = S_INSTANTIATED;
    model_start(&c->s.m);
    return c;
}

FMI3_Export void fmi3FreeInstance(fmi3Instance c) { free(c); }

#define INSTANCE(FN)                                                   \
    Instance *i = instance;                                            \
    if (!i) return fmi3Error;                                          \
    const char *fn_ = FN; (void)fn_;
#define REQUIRE_STATE(COND)                                                                      \
    if (!(COND)) {                                                                               \
        char what_[128];                                                                         \
        snprintf(what_, sizeof what_, "not allowed in %s", state_name(i->s.state));              \
        return fail(i, fn_, what_);                                                              \
    }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean tolDefined, fmi3Float64 tol,
                                                   fmi3Float64 start, fmi3Boolean stopDefined, fmi3Float64 stop) {
    INSTANCE("fmi3EnterInitializationMode");
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    REQUIRE_STATE(i->s.state == S_INSTANTIATED);
    i->s.time = start;
    i->s.state = S_INITIALIZATION;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    INSTANCE("fmi3ExitInitializationMode");
    REQUIRE_STATE(i->s.state == S_INITIALIZATION);
    model_initialize(&i->s.m);
    i->s.state = S_STEP;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    INSTANCE("fmi3EnterEventMode");
    return fail(i, fn_, "this FMU has no Event Mode (hasEventMode is not declared)");
}
FMI3_Export fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    INSTANCE("fmi3EnterStepMode");
    return fail(i, fn_, "this FMU has no Event Mode (hasEventMode is not declared)");
}
FMI3_Export fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c,
                                                fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f) {
    INSTANCE("fmi3UpdateDiscreteStates");
    (void)a; (void)b; (void)c; (void)d; (void)e; (void)f;
    return fail(i, fn_, "this FMU has no Event Mode (hasEventMode is not declared)");
}
FMI3_Export fmi3Status fmi3Terminate(fmi3Instance instance) {
    INSTANCE("fmi3Terminate");
    /* Co-Simulation without Event Mode: the simulation ends from Step Mode only. */
    REQUIRE_STATE(i->s.state == S_STEP);
    i->s.state = S_TERMINATED;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3Reset(fmi3Instance instance) {
    INSTANCE("fmi3Reset");
    memset(&i->s, 0, sizeof i->s);
    i->s.magic = SNAPSHOT_MAGIC;
    i->s.state = S_INSTANTIATED;
    model_start(&i->s.m);
    return fmi3OK;
}

/* ---- the generic getters and setters over VARS ---- */
static const char *type_name(VarType t) {
    static const char *names[] = {"Float32", "Float64", "Int8",    "UInt8",  "Int16", "UInt16", "Int32",
                                  "UInt32",  "Int64",   "UInt64",  "Boolean", "String", "Binary", "Int64 (Enumeration)"};
    return names[t];
}
static const Var *lookup(Instance *i, const char *fn, fmi3ValueReference vr, VarType t) {
    char what[256];
    size_t nvars = 0;
    const Var *VARS = vars_table(&nvars);
    for (size_t k = 0; k < nvars; k++) {
        if (VARS[k].vr != vr) continue;
        VarType vt = VARS[k].type == T_ENUM ? T_I64 : VARS[k].type;
        if (vt != t) {
            snprintf(what, sizeof what, "value reference %u (%s) is a %s variable, not %s", (unsigned)vr, VARS[k].name,
                     type_name(VARS[k].type), type_name(t));
            fail(i, fn, what);
            return NULL;
        }
        return &VARS[k];
    }
    snprintf(what, sizeof what, "unknown value reference %u", (unsigned)vr);
    fail(i, fn, what);
    return NULL;
}
static int may_get(Instance *i, const char *fn) {
    if (i->s.state == S_INITIALIZATION || i->s.state == S_STEP || i->s.state == S_TERMINATED) return 1;
    char what[128];
    snprintf(what, sizeof what, "getting a value is not allowed in %s", state_name(i->s.state));
    fail(i, fn, what);
    return 0;
}
static int may_set(Instance *i, const char *fn, const Var *v) {
    char what[256];
    const char *why = NULL;
    if (v->causality == C_OUTPUT) why = "is an output: it cannot be set";
    else if (i->s.state == S_ERROR || i->s.state == S_TERMINATED) why = "cannot be set after the simulation ended";
    else if (v->causality == C_PARAMETER && i->s.state == S_STEP) why = "is a fixed parameter: it cannot be set in Step Mode";
    if (!why) return 1;
    snprintf(what, sizeof what, "value reference %u (%s) %s (%s)", (unsigned)v->vr, v->name, why, state_name(i->s.state));
    fail(i, fn, what);
    return 0;
}
static int counts_match(Instance *i, const char *fn, const fmi3ValueReference vr[], size_t nvr, const void *values,
                        size_t nvalues) {
    char what[128];
    if (nvr > 0 && (!vr || !values)) return fail(i, fn, "valueReferences or values is NULL"), 0;
    if (nvr != nvalues) {
        snprintf(what, sizeof what, "nValues = %zu but nValueReferences = %zu (every variable is a scalar)", nvalues, nvr);
        fail(i, fn, what);
        return 0;
    }
    return 1;
}

#define NUMERIC_GETSET(TY, CT, TAG)                                                                            \
    FMI3_Export fmi3Status fmi3Get##TY(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CT v[], \
                                       size_t nv) {                                                            \
        INSTANCE("fmi3Get" #TY);                                                                               \
        if (!may_get(i, fn_) || !counts_match(i, fn_, vr, nvr, v, nv)) return fmi3Error;                       \
        for (size_t k = 0; k < nvr; k++) {                                                                     \
            const Var *var = lookup(i, fn_, vr[k], TAG);                                                       \
            if (!var) return fmi3Error;                                                                        \
            memcpy(&v[k], (const char *)&i->s.m + var->offset, sizeof(CT));                                    \
        }                                                                                                      \
        return fmi3OK;                                                                                         \
    }                                                                                                          \
    FMI3_Export fmi3Status fmi3Set##TY(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,       \
                                       const CT v[], size_t nv) {                                              \
        INSTANCE("fmi3Set" #TY);                                                                               \
        if (!counts_match(i, fn_, vr, nvr, v, nv)) return fmi3Error;                                           \
        for (size_t k = 0; k < nvr; k++) {                                                                     \
            const Var *var = lookup(i, fn_, vr[k], TAG);                                                       \
            if (!var || !may_set(i, fn_, var)) return fmi3Error;                                               \
            char msg[256] = "";                                                                                \
            if (!model_check(&i->s.m, var, &v[k], msg)) return fail(i, fn_, msg);                              \
            memcpy((char *)&i->s.m + var->offset, &v[k], sizeof(CT));                                          \
        }                                                                                                      \
        return fmi3OK;                                                                                         \
    }
NUMERIC_GETSET(Float32, fmi3Float32, T_F32)
NUMERIC_GETSET(Float64, fmi3Float64, T_F64)
NUMERIC_GETSET(Int8, fmi3Int8, T_I8)
NUMERIC_GETSET(UInt8, fmi3UInt8, T_U8)
NUMERIC_GETSET(Int16, fmi3Int16, T_I16)
NUMERIC_GETSET(UInt16, fmi3UInt16, T_U16)
NUMERIC_GETSET(Int32, fmi3Int32, T_I32)
NUMERIC_GETSET(UInt32, fmi3UInt32, T_U32)
NUMERIC_GETSET(Int64, fmi3Int64, T_I64)
NUMERIC_GETSET(UInt64, fmi3UInt64, T_U64)
NUMERIC_GETSET(Boolean, fmi3Boolean, T_BOOL)

FMI3_Export fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3String v[],
                                     size_t nv) {
    INSTANCE("fmi3GetString");
    if (!may_get(i, fn_) || !counts_match(i, fn_, vr, nvr, v, nv)) return fmi3Error;
    for (size_t k = 0; k < nvr; k++) {
        const Var *var = lookup(i, fn_, vr[k], T_STR);
        if (!var) return fmi3Error;
        v[k] = ((const Str *)((const char *)&i->s.m + var->offset))->s;
    }
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                     const fmi3String v[], size_t nv) {
    INSTANCE("fmi3SetString");
    if (!counts_match(i, fn_, vr, nvr, v, nv)) return fmi3Error;
    for (size_t k = 0; k < nvr; k++) {
        const Var *var = lookup(i, fn_, vr[k], T_STR);
        if (!var || !may_set(i, fn_, var)) return fmi3Error;
        char what[256];
        if (!v[k]) {
            snprintf(what, sizeof what, "value for %s is NULL", var->name);
            return fail(i, fn_, what);
        }
        if (strlen(v[k]) >= STR_CAP) {
            snprintf(what, sizeof what, "value for %s is %zu bytes long, at most %d are allowed", var->name, strlen(v[k]),
                     STR_CAP - 1);
            return fail(i, fn_, what);
        }
        strcpy(((Str *)((char *)&i->s.m + var->offset))->s, v[k]);
    }
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                                     fmi3Binary v[], size_t nv) {
    INSTANCE("fmi3GetBinary");
    if (!may_get(i, fn_) || !counts_match(i, fn_, vr, nvr, v, nv)) return fmi3Error;
    if (nvr > 0 && !sizes) return fail(i, fn_, "valueSizes is NULL");
    for (size_t k = 0; k < nvr; k++) {
        const Var *var = lookup(i, fn_, vr[k], T_BIN);
        if (!var) return fmi3Error;
        const Bin *b = (const Bin *)((const char *)&i->s.m + var->offset);
        sizes[k] = b->n;
        v[k] = b->b;
    }
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                     const size_t sizes[], const fmi3Binary v[], size_t nv) {
    INSTANCE("fmi3SetBinary");
    if (!counts_match(i, fn_, vr, nvr, v, nv)) return fmi3Error;
    if (nvr > 0 && !sizes) return fail(i, fn_, "valueSizes is NULL");
    for (size_t k = 0; k < nvr; k++) {
        const Var *var = lookup(i, fn_, vr[k], T_BIN);
        if (!var || !may_set(i, fn_, var)) return fmi3Error;
        char what[256];
        if (sizes[k] > BIN_CAP || (sizes[k] > 0 && !v[k])) {
            snprintf(what, sizeof what, "value for %s: %zu bytes (at most %d, and not NULL)", var->name, sizes[k], BIN_CAP);
            return fail(i, fn_, what);
        }
        Bin *b = (Bin *)((char *)&i->s.m + var->offset);
        b->n = sizes[k];
        if (sizes[k]) memcpy(b->b, v[k], sizes[k]);
    }
    return fmi3OK;
}

/* ---- the step ---- */
FMI3_Export fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                                  fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                                  fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    INSTANCE("fmi3DoStep");
    (void)noSetPrior;
    REQUIRE_STATE(i->s.state == S_STEP);
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime)
        return fail(i, fn_, "an output argument is NULL");
    char msg[256] = "";
    if (i->s.terminate_requested) return fail(i, fn_, "the FMU requested to terminate the simulation: only fmi3Terminate is allowed");
    if (!(h > 0) || fabs(t - i->s.time) > 1e-9 * (1 + fabs(t))) {
        snprintf(msg, sizeof msg, "step (%.17g, %.17g) does not continue from t = %.17g with h > 0", t, h, i->s.time);
        return fail(i, fn_, msg);
    }
    double reached = t + h;
    int early = 0, terminate = 0;
    fmi3Status s = model_step(&i->s.m, t, h, i->early_allowed, &reached, &early, &terminate, msg);
    *eventHandlingNeeded = fmi3False;
    if (s == fmi3Discard) {
        *terminateSimulation = fmi3False;
        *earlyReturn = fmi3False;
        *lastSuccessfulTime = t;
        say(i, fmi3Discard, msg);
        return fmi3Discard;
    }
    i->s.time = reached;
    i->s.terminate_requested = terminate;
    *terminateSimulation = terminate ? fmi3True : fmi3False;
    *earlyReturn = early ? fmi3True : fmi3False;
    *lastSuccessfulTime = reached;
    if (msg[0]) say(i, fmi3OK, msg);
    return fmi3OK;
}

/* ---- the FMU state: a copy of the snapshot; serialised as its bytes, checked by magic and size ---- */
FMI3_Export fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *st) {
    INSTANCE("fmi3GetFMUState");
    if (!st) return fail(i, fn_, "FMUState is NULL");
    if (!*st) *st = malloc(sizeof(Snapshot));
    if (!*st) return fail(i, fn_, "out of memory");
    memcpy(*st, &i->s, sizeof(Snapshot));
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState st) {
    INSTANCE("fmi3SetFMUState");
    if (!st || ((const Snapshot *)st)->magic != SNAPSHOT_MAGIC) return fail(i, fn_, "not an FMU state of this FMU");
    memcpy(&i->s, st, sizeof(Snapshot));
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *st) {
    INSTANCE("fmi3FreeFMUState");
    if (st) {
        free(*st);
        *st = NULL;
    }
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState st, size_t *n) {
    INSTANCE("fmi3SerializedFMUStateSize");
    if (!st || !n) return fail(i, fn_, "FMUState or size is NULL");
    *n = sizeof(Snapshot);
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState st, fmi3Byte b[], size_t n) {
    INSTANCE("fmi3SerializeFMUState");
    if (!st || !b || n < sizeof(Snapshot)) return fail(i, fn_, "FMUState or buffer is NULL, or the buffer is too small");
    memcpy(b, st, sizeof(Snapshot));
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte b[], size_t n, fmi3FMUState *st) {
    INSTANCE("fmi3DeserializeFMUState");
    uint32_t magic = 0;
    if (b && n >= sizeof magic) memcpy(&magic, b, sizeof magic);
    if (!b || !st || n != sizeof(Snapshot) || magic != SNAPSHOT_MAGIC)
        return fail(i, fn_, "the bytes are not a serialised FMU state of this FMU (size or magic number)");
    if (!*st) *st = malloc(sizeof(Snapshot));
    if (!*st) return fail(i, fn_, "out of memory");
    memcpy(*st, b, sizeof(Snapshot));
    return fmi3OK;
}

/* ---- everything else: not supported by these Co-Simulation test FMUs (their modelDescription
 * declares none of it: no Model Exchange, clocks, dependencies, derivatives or Configuration
 * Mode); each refuses with fmi3Error and a message naming the function ---- */
#define UNSUPPORTED(FN)                                                          \
    {                                                                            \
        INSTANCE(FN);                                                            \
        return fail(i, fn_, "not supported by this FMU (see its modelDescription)"); \
    }
#define U(x) (void)(x)
FMI3_Export fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) UNSUPPORTED("fmi3EnterConfigurationMode")
FMI3_Export fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) UNSUPPORTED("fmi3ExitConfigurationMode")
FMI3_Export fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) UNSUPPORTED("fmi3EnterContinuousTimeMode")
FMI3_Export fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) UNSUPPORTED("fmi3EvaluateDiscreteStates")
FMI3_Export fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference c, fmi3Float64 t) {
    U(c); U(t); UNSUPPORTED("fmi3ActivateModelPartition") }
FMI3_Export fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean n, fmi3Boolean *e, fmi3Boolean *t) {
    U(n); U(e); U(t); UNSUPPORTED("fmi3CompletedIntegratorStep") }
FMI3_Export fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[],
                                                    size_t ns, fmi3Float64 o[], size_t no) {
    U(u); U(nu); U(k); U(nk); U(s); U(ns); U(o); U(no); UNSUPPORTED("fmi3GetDirectionalDerivative") }
FMI3_Export fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                                const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[],
                                                size_t ns, fmi3Float64 o[], size_t no) {
    U(u); U(nu); U(k); U(nk); U(s); U(ns); U(o); U(no); UNSUPPORTED("fmi3GetAdjointDerivative") }
FMI3_Export fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Clock v[]) {
    U(vr); U(n); U(v); UNSUPPORTED("fmi3GetClock") }
FMI3_Export fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Clock v[]) {
    U(vr); U(n); U(v); UNSUPPORTED("fmi3SetClock") }
FMI3_Export fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 d[], size_t n) {
    U(d); U(n); UNSUPPORTED("fmi3GetContinuousStateDerivatives") }
FMI3_Export fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    U(x); U(n); UNSUPPORTED("fmi3GetContinuousStates") }
FMI3_Export fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t n) {
    U(x); U(n); UNSUPPORTED("fmi3SetContinuousStates") }
FMI3_Export fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    U(x); U(n); UNSUPPORTED("fmi3GetNominalsOfContinuousStates") }
FMI3_Export fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t n) {
    U(z); U(n); UNSUPPORTED("fmi3GetEventIndicators") }
FMI3_Export fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    U(n); UNSUPPORTED("fmi3GetNumberOfContinuousStates") }
FMI3_Export fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    U(n); UNSUPPORTED("fmi3GetNumberOfEventIndicators") }
FMI3_Export fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 t) { U(t); UNSUPPORTED("fmi3SetTime") }
FMI3_Export fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr, size_t *n) {
    U(vr); U(n); UNSUPPORTED("fmi3GetNumberOfVariableDependencies") }
FMI3_Export fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference d, size_t e[],
                                                   fmi3ValueReference ind[], size_t ei[], fmi3DependencyKind k[],
                                                   size_t n) {
    U(d); U(e); U(ind); U(ei); U(k); U(n); UNSUPPORTED("fmi3GetVariableDependencies") }
FMI3_Export fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                                const fmi3Int32 o[], fmi3Float64 v[], size_t nv) {
    U(vr); U(nvr); U(o); U(v); U(nv); UNSUPPORTED("fmi3GetOutputDerivatives") }
FMI3_Export fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                              fmi3Float64 iv[], fmi3IntervalQualifier q[]) {
    U(vr); U(n); U(iv); U(q); UNSUPPORTED("fmi3GetIntervalDecimal") }
FMI3_Export fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                               fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[]) {
    U(vr); U(n); U(c); U(r); U(q); UNSUPPORTED("fmi3GetIntervalFraction") }
FMI3_Export fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                           fmi3Float64 s[]) {
    U(vr); U(n); U(s); UNSUPPORTED("fmi3GetShiftDecimal") }
FMI3_Export fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                            fmi3UInt64 c[], fmi3UInt64 r[]) {
    U(vr); U(n); U(c); U(r); UNSUPPORTED("fmi3GetShiftFraction") }
FMI3_Export fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                              const fmi3Float64 iv[]) {
    U(vr); U(n); U(iv); UNSUPPORTED("fmi3SetIntervalDecimal") }
FMI3_Export fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                               const fmi3UInt64 c[], const fmi3UInt64 r[]) {
    U(vr); U(n); U(c); U(r); UNSUPPORTED("fmi3SetIntervalFraction") }
FMI3_Export fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                           const fmi3Float64 s[]) {
    U(vr); U(n); U(s); UNSUPPORTED("fmi3SetShiftDecimal") }
FMI3_Export fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                            const fmi3UInt64 c[], const fmi3UInt64 r[]) {
    U(vr); U(n); U(c); U(r); UNSUPPORTED("fmi3SetShiftFraction") }
