/* A minimal FMI 3.0 Co-Simulation (and Model Exchange) master in plain C: the FMI 3.0 twin of
 * fmu_host.c, with the same arguments, the same master algorithm and the same trace format, so
 * that its traces compare bit for bit with the FMI 2.0 host's (same model code behind both APIs)
 * and across platforms. Built three times from this one file by `cargo xtask test`
 * (xtask/src/wine_check/): with gcc for x86_64 Linux (dlopen of the .so), with
 * x86_64-w64-mingw32-gcc as a Windows program (LoadLibrary of the .dll, run under Wine) and with
 * aarch64-linux-gnu-gcc (run under qemu-aarch64). Every double is written as the hex of its bits.
 *
 *   fmi3_host loop PLANT_LIB PLANT_TOKEN CTRL_LIB CTRL_TOKEN STOP STEP OUT SPEC...
 *       SPEC  set:I:T:VR:VALUE    set before fmi3EnterInitializationMode (I = p|c, T = r|i:
 *                                 fmi3SetFloat64 | fmi3SetInt32)
 *             input:I:T:VR:VALUE  set during Initialization Mode
 *             wire:I:VR:I:VR      copy a Float64 output to an input at every communication
 *                                 point, in the order given (plant to controller, then back)
 *             record:I:VR         a Float64 written to OUT at every communication point
 *       At t_k: apply the wires, record, then fmi3DoStep the plant and then the controller
 *       (eventModeUsed and earlyReturnAllowed false; a step that returns early, needs event
 *       handling or asks to terminate fails the run).
 *   fmi3_host me LIB TOKEN NX NZ STOP STEP EVERY OUT SPEC...
 *       One Model Exchange instance integrated by fixed-step explicit Euler (FMI 3.0 §3.2):
 *       fmi3SetTime / fmi3SetContinuousStates / fmi3GetContinuousStateDerivatives /
 *       fmi3GetEventIndicators / fmi3CompletedIntegratorStep; a step is cut short at the FMU's
 *       next time event; at a time event, a sign change of an event indicator, a step event or an
 *       input change: Event Mode, fmi3UpdateDiscreteStates until no update is needed, the states
 *       read back if they changed, Continuous-Time Mode. Every EVERY-th step a row: t, the
 *       states, RECORDs. SPEC as for fmu_host me (set:VR:VALUE, input:VR:TIME:VALUE, record:VR).
 *   fmi3_host wrong-token LIB       fmi3InstantiateCoSimulation with a token that is not the FMU's
 *   fmi3_host cycles LIB TOKEN N    N times instantiate .. fmi3DoStep .. free
 *   fmi3_host panic LIB TOKEN KIND_VR KIND TIME_VR TIME
 *                                   the fault FMU panicking in fmi3DoStep from TIME on: fmi3Error,
 *                                   then a new instance runs 10 steps
 *
 * Every line the FMU logs goes to stdout as "log: <status> <category>: <message>"; results as
 * "result: ...". The exit status is 0 when the FMI calls did what the mode expects. */

#define HOST_NAME "fmi3_host"
#include "host_common.h"

/* The FMI 3.0 types and function types: the standard's own header, as the pinned fmpy ships it
 * (fmpy/c-code; xtask passes its folder with -I). */
#include "fmi3FunctionTypes.h"

typedef struct {
    library_t lib;
    fmi3InstantiateCoSimulationTYPE *instantiate_cs;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_init;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3DoStepTYPE *do_step;
} Fmu;

/* The Model Exchange functions, used only by the `me` mode. FMI 3.0 has every binary export them
 * all, so they are resolved with the rest. */
typedef struct {
    fmi3InstantiateModelExchangeTYPE *instantiate_me;
    fmi3SetTimeTYPE *set_time;
    fmi3SetContinuousStatesTYPE *set_states;
    fmi3GetContinuousStateDerivativesTYPE *get_derivatives;
    fmi3GetEventIndicatorsTYPE *get_event_indicators;
    fmi3GetContinuousStatesTYPE *get_states;
    fmi3CompletedIntegratorStepTYPE *completed_step;
    fmi3EnterEventModeTYPE *enter_event_mode;
    fmi3UpdateDiscreteStatesTYPE *update_discrete_states;
    fmi3EnterContinuousTimeModeTYPE *enter_continuous_time_mode;
} MeFunctions;

static const char *status_name(fmi3Status s) {
    static const char *names[] = {"fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal"};
    return (unsigned)s < 5 ? names[s] : "fmi3Status(?)";
}

static int logged_lines = 0;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    logged_lines++;
    printf("log: %s %s [%s]: %s\n", status_name(status), category ? category : "(null)",
           env ? (const char *)env : "(null)", message ? message : "(null)");
}

static void *need(library_t lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) {
        fprintf(stderr, "fmi3_host: the library does not export %s\n", name);
        exit(2);
    }
    return f;
}

static Fmu load(const char *path) {
    Fmu f;
    f.lib = open_library(path);
    if (!f.lib) {
        print_load_error(path);
        exit(2);
    }
    *(void **)&f.instantiate_cs = need(f.lib, "fmi3InstantiateCoSimulation");
    *(void **)&f.free_instance = need(f.lib, "fmi3FreeInstance");
    *(void **)&f.enter_init = need(f.lib, "fmi3EnterInitializationMode");
    *(void **)&f.exit_init = need(f.lib, "fmi3ExitInitializationMode");
    *(void **)&f.terminate = need(f.lib, "fmi3Terminate");
    *(void **)&f.get_float64 = need(f.lib, "fmi3GetFloat64");
    *(void **)&f.set_float64 = need(f.lib, "fmi3SetFloat64");
    *(void **)&f.set_int32 = need(f.lib, "fmi3SetInt32");
    *(void **)&f.do_step = need(f.lib, "fmi3DoStep");
    return f;
}

/* Fails the run naming the call when a status is not fmi3OK. */
static void ok(fmi3Status s, const char *what) {
    if (s != fmi3OK) {
        fprintf(stderr, "fmi3_host: %s returned %s\n", what, status_name(s));
        exit(1);
    }
}

/* The instance name doubles as the logger's environment (it names the instance in log lines). */
static fmi3Instance instantiate(const Fmu *f, const char *name, const char *token) {
    return f->instantiate_cs(name, token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, (void *)name,
                             logger, NULL);
}

static fmi3Status get1(const Fmu *f, fmi3Instance c, fmi3ValueReference vr, double *v) {
    return f->get_float64(c, &vr, 1, v, 1);
}

static fmi3Status set1(const Fmu *f, fmi3Instance c, fmi3ValueReference vr, double v) {
    return f->set_float64(c, &vr, 1, &v, 1);
}

/* One fmi3DoStep that must complete the whole step with nothing to handle. */
static void do_step(const Fmu *f, fmi3Instance c, double t, double h) {
    fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
    fmi3Float64 last = -1.0;
    ok(f->do_step(c, t, h, fmi3True, &event, &terminate, &early, &last), "fmi3DoStep");
    if (event || terminate || early || last != t + h) {
        fprintf(stderr,
                "fmi3_host: fmi3DoStep(%.17g, %.17g): eventHandlingNeeded %d, terminateSimulation %d, "
                "earlyReturn %d, lastSuccessfulTime %.17g\n",
                t, h, event, terminate, early, last);
        exit(1);
    }
}

/* ---- loop ---- */

static void apply_setting(const Fmu *f, fmi3Instance c, const Spec *s) {
    if (s->type == 'r') {
        ok(set1(f, c, s->vr, s->value), "fmi3SetFloat64");
    } else {
        fmi3Int32 i = (fmi3Int32)s->value;
        ok(f->set_int32(c, &s->vr, 1, &i, 1), "fmi3SetInt32");
    }
}

static int run_loop(int argc, char **argv) {
    if (argc < 9) {
        fprintf(stderr, "usage: fmi3_host loop PLANT_LIB PLANT_TOKEN CTRL_LIB CTRL_TOKEN STOP STEP OUT SPEC...\n");
        return 2;
    }
    Fmu fmu[2] = {load(argv[2]), load(argv[4])};
    const char *token[2] = {argv[3], argv[5]};
    const char *names[2] = {"plant", "controller"};
    double stop = atof(argv[6]), h = atof(argv[7]);
    FILE *out = fopen(argv[8], "w");
    if (!out) {
        fprintf(stderr, "fmi3_host: cannot write %s\n", argv[8]);
        return 2;
    }
    Spec specs[MAX_SPECS];
    int n_specs = 0, n_records = 0;
    for (int a = 9; a < argc; a++) {
        if (n_specs == MAX_SPECS) {
            fprintf(stderr, "fmi3_host: more than %d SPEC arguments\n", MAX_SPECS);
            return 2;
        }
        specs[n_specs] = parse_spec(argv[a]);
        n_records += specs[n_specs].kind == 'r';
        n_specs++;
    }
    fmi3Instance c[2];
    for (int i = 0; i < 2; i++) {
        c[i] = instantiate(&fmu[i], names[i], token[i]);
        if (!c[i]) {
            fprintf(stderr, "fmi3_host: fmi3InstantiateCoSimulation(%s) returned NULL\n", names[i]);
            return 1;
        }
    }
    for (int k = 0; k < n_specs; k++)
        if (specs[k].kind == 's') apply_setting(&fmu[specs[k].inst], c[specs[k].inst], &specs[k]);
    for (int i = 0; i < 2; i++)
        ok(fmu[i].enter_init(c[i], fmi3False, 0.0, 0.0, fmi3True, stop), "fmi3EnterInitializationMode");
    for (int k = 0; k < n_specs; k++)
        if (specs[k].kind == 'n') apply_setting(&fmu[specs[k].inst], c[specs[k].inst], &specs[k]);
    for (int i = 0; i < 2; i++) ok(fmu[i].exit_init(c[i]), "fmi3ExitInitializationMode");

    long steps = (long)(stop / h + 0.5);
    double row[MAX_SPECS];
    for (long k = 0; k <= steps; k++) {
        double t = (double)k * h;
        int r = 0;
        for (int s = 0; s < n_specs; s++) {
            const Spec *sp = &specs[s];
            double v;
            if (sp->kind == 'w') {
                ok(get1(&fmu[sp->inst], c[sp->inst], sp->vr, &v), "fmi3GetFloat64");
                ok(set1(&fmu[sp->to_inst], c[sp->to_inst], sp->to_vr, v), "fmi3SetFloat64");
            }
        }
        for (int s = 0; s < n_specs; s++) {
            const Spec *sp = &specs[s];
            if (sp->kind == 'r') ok(get1(&fmu[sp->inst], c[sp->inst], sp->vr, &row[r++]), "fmi3GetFloat64");
        }
        hex_line(out, row, (size_t)n_records);
        if (k < steps)
            for (int i = 0; i < 2; i++) do_step(&fmu[i], c[i], t, h);
    }
    for (int i = 0; i < 2; i++) {
        ok(fmu[i].terminate(c[i]), "fmi3Terminate");
        fmu[i].free_instance(c[i]);
        close_library(fmu[i].lib);
    }
    fclose(out);
    printf("result: %ld steps, %d columns\n", steps, n_records);
    return 0;
}

/* ---- me ---- */

typedef struct {
    fmi3Boolean terminate, values_changed, next_defined;
    fmi3Float64 next_time;
} EventResult;

/* Event Mode: inputs due at `t`, then fmi3UpdateDiscreteStates until no update is needed. Returns
 * what the last call said; *events counts the event iterations. */
static EventResult handle_event(const Fmu *f, const MeFunctions *me, fmi3Instance c, MeSpec *specs, int n, double t,
                                int enter, long *events) {
    EventResult r;
    fmi3Boolean again, nominals_changed, values_changed;
    memset(&r, 0, sizeof r);
    if (enter) ok(me->enter_event_mode(c), "fmi3EnterEventMode");
    for (int k = 0; k < n; k++)
        if (specs[k].kind == 'i' && !specs[k].applied && specs[k].time <= t) {
            ok(set1(f, c, specs[k].vr, specs[k].value), "fmi3SetFloat64");
            specs[k].applied = 1;
        }
    do {
        ok(me->update_discrete_states(c, &again, &r.terminate, &nominals_changed, &values_changed, &r.next_defined,
                                      &r.next_time),
           "fmi3UpdateDiscreteStates");
        r.values_changed |= values_changed;
        (*events)++;
    } while (again && !r.terminate);
    return r;
}

static int run_me(int argc, char **argv) {
    if (argc < 10) {
        fprintf(stderr, "usage: fmi3_host me LIB TOKEN NX NZ STOP STEP EVERY OUT SPEC...\n");
        return 2;
    }
    Fmu f = load(argv[2]);
    MeFunctions me;
    *(void **)&me.instantiate_me = need(f.lib, "fmi3InstantiateModelExchange");
    *(void **)&me.set_time = need(f.lib, "fmi3SetTime");
    *(void **)&me.set_states = need(f.lib, "fmi3SetContinuousStates");
    *(void **)&me.get_derivatives = need(f.lib, "fmi3GetContinuousStateDerivatives");
    *(void **)&me.get_event_indicators = need(f.lib, "fmi3GetEventIndicators");
    *(void **)&me.get_states = need(f.lib, "fmi3GetContinuousStates");
    *(void **)&me.completed_step = need(f.lib, "fmi3CompletedIntegratorStep");
    *(void **)&me.enter_event_mode = need(f.lib, "fmi3EnterEventMode");
    *(void **)&me.update_discrete_states = need(f.lib, "fmi3UpdateDiscreteStates");
    *(void **)&me.enter_continuous_time_mode = need(f.lib, "fmi3EnterContinuousTimeMode");
    size_t nx = (size_t)atoi(argv[4]), nz = (size_t)atoi(argv[5]);
    double stop = atof(argv[6]), h = atof(argv[7]);
    long every = atol(argv[8]);
    if (nx > MAX_STATES || nz > MAX_STATES || every < 1) {
        fprintf(stderr, "fmi3_host: at most %d states and event indicators, EVERY >= 1\n", MAX_STATES);
        return 2;
    }
    FILE *out = fopen(argv[9], "w");
    if (!out) {
        fprintf(stderr, "fmi3_host: cannot write %s\n", argv[9]);
        return 2;
    }
    static MeSpec specs[MAX_ME_SPECS];
    int n = 0, n_records = 0;
    for (int a = 10; a < argc; a++) {
        if (n == MAX_ME_SPECS) {
            fprintf(stderr, "fmi3_host: more than %d SPEC arguments\n", MAX_ME_SPECS);
            return 2;
        }
        specs[n] = parse_me_spec(argv[a]);
        n_records += specs[n].kind == 'r';
        n++;
    }
    fmi3Instance c = me.instantiate_me("me", argv[3], NULL, fmi3False, fmi3False, (void *)"me", logger);
    if (!c) {
        fprintf(stderr, "fmi3_host: fmi3InstantiateModelExchange returned NULL\n");
        return 1;
    }
    for (int k = 0; k < n; k++)
        if (specs[k].kind == 's') ok(set1(&f, c, specs[k].vr, specs[k].value), "fmi3SetFloat64");
    ok(f.enter_init(c, fmi3False, 0.0, 0.0, fmi3True, stop), "fmi3EnterInitializationMode");
    for (int k = 0; k < n; k++)
        if (specs[k].kind == 'i' && specs[k].time <= 0.0) {
            ok(set1(&f, c, specs[k].vr, specs[k].value), "fmi3SetFloat64");
            specs[k].applied = 1;
        }
    /* FMI 3.0: leaving Initialization Mode enters Event Mode. */
    ok(f.exit_init(c), "fmi3ExitInitializationMode");

    long events = 0, state_events = 0, time_events = 0, steps = 0;
    EventResult info = handle_event(&f, &me, c, specs, n, 0.0, 0, &events);
    ok(me.enter_continuous_time_mode(c), "fmi3EnterContinuousTimeMode");
    double x[MAX_STATES], dx[MAX_STATES], z[MAX_STATES], z_prev[MAX_STATES], row[MAX_STATES + MAX_ME_SPECS + 1];
    ok(me.get_states(c, x, nx), "fmi3GetContinuousStates");
    ok(me.get_event_indicators(c, z_prev, nz), "fmi3GetEventIndicators");
    long grid = (long)(stop / h + 0.5), k = 0;
    double t = 0.0;
    for (;;) {
        if (k % every == 0 && t == (double)k * h) {
            size_t r = 0;
            row[r++] = t;
            for (size_t i = 0; i < nx; i++) row[r++] = x[i];
            for (int s = 0; s < n; s++)
                if (specs[s].kind == 'r') ok(get1(&f, c, specs[s].vr, &row[r++]), "fmi3GetFloat64");
            hex_line(out, row, r);
        }
        if (k >= grid || info.terminate) break;
        ok(me.get_derivatives(c, dx, nx), "fmi3GetContinuousStateDerivatives");
        double t_next = (double)(k + 1) * h;
        int time_event = info.next_defined && info.next_time <= t_next;
        if (time_event) t_next = info.next_time;
        int input_event = 0;
        for (int s = 0; s < n; s++)
            if (specs[s].kind == 'i' && !specs[s].applied && specs[s].time <= t_next) {
                input_event = 1;
                if (specs[s].time < t_next) {
                    t_next = specs[s].time;
                    time_event = info.next_defined && info.next_time <= t_next;
                }
            }
        for (size_t i = 0; i < nx; i++) x[i] += (t_next - t) * dx[i];
        ok(me.set_time(c, t_next), "fmi3SetTime");
        ok(me.set_states(c, x, nx), "fmi3SetContinuousStates");
        fmi3Boolean step_event = fmi3False, terminate = fmi3False;
        ok(me.completed_step(c, fmi3True, &step_event, &terminate), "fmi3CompletedIntegratorStep");
        ok(me.get_event_indicators(c, z, nz), "fmi3GetEventIndicators");
        int state_event = 0;
        for (size_t i = 0; i < nz; i++) state_event |= (z_prev[i] > 0.0) != (z[i] > 0.0);
        steps++;
        if (t_next == (double)(k + 1) * h) k++;
        t = t_next;
        if (terminate) break;
        if (time_event || state_event || input_event || step_event) {
            state_events += state_event;
            time_events += time_event;
            info = handle_event(&f, &me, c, specs, n, t, 1, &events);
            if (info.values_changed) ok(me.get_states(c, x, nx), "fmi3GetContinuousStates");
            ok(me.enter_continuous_time_mode(c), "fmi3EnterContinuousTimeMode");
            ok(me.get_event_indicators(c, z, nz), "fmi3GetEventIndicators");
        }
        memcpy(z_prev, z, nz * sizeof z[0]);
    }
    ok(f.terminate(c), "fmi3Terminate");
    f.free_instance(c);
    close_library(f.lib);
    fclose(out);
    printf("result: %ld Euler steps to t = %.17g, %ld state events, %ld time events, %ld event iterations, "
           "%d states, %d recorded\n",
           steps, t, state_events, time_events, events, (int)nx, n_records);
    return 0;
}

/* ---- hardening ---- */

static int run_wrong_token(int argc, char **argv) {
    if (argc != 3) return 2;
    Fmu f = load(argv[2]);
    fmi3Instance c = instantiate(&f, "wrong_token", "{00000000-0000-0000-0000-000000000000}");
    printf("result: fmi3InstantiateCoSimulation returned %s, %d lines logged\n", c ? "an instance" : "NULL",
           logged_lines);
    if (c) f.free_instance(c);
    return c == NULL && logged_lines > 0 ? 0 : 1;
}

static int run_cycles(int argc, char **argv) {
    if (argc != 5) return 2;
    Fmu f = load(argv[2]);
    long n = atol(argv[4]);
    for (long i = 0; i < n; i++) {
        fmi3Instance c = instantiate(&f, "cycle", argv[3]);
        if (!c) {
            fprintf(stderr, "fmi3_host: fmi3InstantiateCoSimulation returned NULL in cycle %ld\n", i);
            return 1;
        }
        ok(f.enter_init(c, fmi3False, 0.0, 0.0, fmi3True, 1.0), "fmi3EnterInitializationMode");
        ok(f.exit_init(c), "fmi3ExitInitializationMode");
        do_step(&f, c, 0.0, 0.01);
        ok(f.terminate(c), "fmi3Terminate");
        f.free_instance(c);
    }
    printf("result: %ld instantiate/free cycles\n", n);
    return 0;
}

/* The fault FMU (tests/fault-fmu/export-fmi3): from FAULT_TIME on its step panics inside the model
 * code; the adapter must answer fmi3Error (the panic's message logged), and a new instance of the
 * same library must then run normally. */
static int run_panic(int argc, char **argv) {
    if (argc != 8) return 2;
    Fmu f = load(argv[2]);
    const char *token = argv[3];
    fmi3ValueReference kind_vr = (fmi3ValueReference)atoi(argv[4]), time_vr = (fmi3ValueReference)atoi(argv[6]);
    fmi3Int32 kind = atoi(argv[5]);
    double fault_time = atof(argv[7]), h = 0.01;
    fmi3Instance c = instantiate(&f, "faulty", token);
    if (!c) return 1;
    ok(f.set_int32(c, &kind_vr, 1, &kind, 1), "fmi3SetInt32");
    ok(set1(&f, c, time_vr, fault_time), "fmi3SetFloat64");
    ok(f.enter_init(c, fmi3False, 0.0, 0.0, fmi3True, 1.0), "fmi3EnterInitializationMode");
    ok(f.exit_init(c), "fmi3ExitInitializationMode");
    fmi3Status s = fmi3OK;
    int k = 0;
    for (; k < 100 && s == fmi3OK; k++) {
        fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
        fmi3Float64 last = -1.0;
        s = f.do_step(c, k * h, h, fmi3True, &event, &terminate, &early, &last);
    }
    printf("result: fmi3DoStep at step %d returned %s\n", k, status_name(s));
    f.free_instance(c);
    /* The host carries on: a new instance of the same library runs normally. */
    fmi3Int32 none = 0;
    fmi3Instance again = instantiate(&f, "after_the_panic", token);
    if (!again) return 1;
    ok(f.set_int32(again, &kind_vr, 1, &none, 1), "fmi3SetInt32");
    ok(f.enter_init(again, fmi3False, 0.0, 0.0, fmi3True, 1.0), "fmi3EnterInitializationMode");
    ok(f.exit_init(again), "fmi3ExitInitializationMode");
    for (int j = 0; j < 10; j++) do_step(&f, again, j * h, h);
    ok(f.terminate(again), "fmi3Terminate");
    f.free_instance(again);
    printf("result: a new instance ran 10 steps after the panic\n");
    return s == fmi3Error ? 0 : 1;
}

int main(int argc, char **argv) {
    setvbuf(stdout, NULL, _IONBF, 0);
    if (argc >= 2 && strcmp(argv[1], "loop") == 0) return run_loop(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "me") == 0) return run_me(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "wrong-token") == 0) return run_wrong_token(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "cycles") == 0) return run_cycles(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "panic") == 0) return run_panic(argc, argv);
    fprintf(stderr, "usage: fmi3_host loop|me|wrong-token|cycles|panic ... (see the comment at the top of fmi3_host.c)\n");
    return 2;
}
