/* A minimal FMI 2.0 Co-Simulation (and Model Exchange) master in plain C, built twice from this one file: with gcc for
 * Linux (it dlopens the FMUs' .so) and with x86_64-w64-mingw32-gcc as a real Windows program (it
 * LoadLibrary's the .dll; run under Wine by `cargo xtask test`). The same source on both sides
 * makes the two traces comparable bit for bit: every double is written as the hex of its bits.
 *
 * It knows nothing of the models: the caller (xtask/src/wine_check.rs) resolves variable names
 * to value references from the variable tables and passes them as arguments.
 *
 *   fmu_host loop PLANT_LIB PLANT_GUID CTRL_LIB CTRL_GUID STOP STEP OUT SPEC...
 *       SPEC  set:I:T:VR:VALUE    set before fmi2EnterInitializationMode (I = p|c, T = r|i)
 *             input:I:T:VR:VALUE  set during initialization mode
 *             wire:I:VR:I:VR      copy a Real output to an input at every communication point,
 *                                 in the order given (plant to controller, then back)
 *             record:I:VR         a Real written to OUT at every communication point
 *       The master of SPEC §4 (tests/python/test_harness_vs_fmpy.py): at t_k, apply the wires,
 *       record, then fmi2DoStep the plant and then the controller.
 *   fmu_host me LIB GUID NX NZ STOP STEP EVERY OUT SPEC...
 *       One Model Exchange instance integrated by fixed-step explicit Euler (FMI 2.0 §3.2.4):
 *       fmi2SetTime / fmi2SetContinuousStates / fmi2GetDerivatives / fmi2GetEventIndicators /
 *       fmi2CompletedIntegratorStep; a step is cut short at the FMU's next time event; at a time
 *       event, a sign change of an event indicator, a step event or an input change: event mode,
 *       fmi2NewDiscreteStates until no new discrete states are needed, the states read back if
 *       they changed, continuous-time mode. Every EVERY-th step a row: t, the states, RECORDs.
 *       SPEC  set:VR:VALUE          a Real set before fmi2EnterInitializationMode
 *             input:VR:TIME:VALUE   a Real input, VALUE from TIME on (TIME 0: during
 *                                   initialization mode; later: at an event at that time)
 *             record:VR             a Real written to OUT with every row
 *   fmu_host wrong-guid LIB       fmi2Instantiate with a GUID that is not the FMU's
 *   fmu_host panic LIB GUID KIND_VR KIND TIME_VR TIME
 *                                 steps a fault FMU into its panic, then frees it and runs a new one
 *   fmu_host cycles LIB GUID N    N times instantiate .. doStep .. free
 *
 * Every line the FMU logs goes to stdout as "log: <status> <category>: <message>"; results as
 * "result: ...". The exit status is 0 when the FMI calls did what the mode expects. */
#include <stdarg.h>

#define HOST_NAME "fmu_host"
#include "host_common.h"

/* The FMI 2.0 types and function types: the standard's own header, as the pinned fmpy ships it
 * (fmpy/c-code; xtask passes its folder with -I). */
#include "fmi2FunctionTypes.h"

typedef struct {
    library_t lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2DoStepTYPE *do_step;
} Fmu;

/* The Model Exchange functions, resolved only by the `me` mode (a CS-only FMU has none). */
typedef struct {
    fmi2SetTimeTYPE *set_time;
    fmi2SetContinuousStatesTYPE *set_states;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2GetEventIndicatorsTYPE *get_event_indicators;
    fmi2GetContinuousStatesTYPE *get_states;
    fmi2CompletedIntegratorStepTYPE *completed_step;
    fmi2EnterEventModeTYPE *enter_event_mode;
    fmi2NewDiscreteStatesTYPE *new_discrete_states;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous_time_mode;
} MeFunctions;

static const char *status_name(fmi2Status s) {
    static const char *names[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
    return (unsigned)s < 6 ? names[s] : "fmi2Status(?)";
}

static int logged_lines = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String format, ...) {
    char message[4096];
    va_list args;
    (void)env;
    va_start(args, format);
    vsnprintf(message, sizeof message, format ? format : "(null format)", args);
    va_end(args);
    logged_lines++;
    printf("log: %s %s [%s]: %s\n", status_name(status), category ? category : "(null)", instance ? instance : "(null)",
           message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *need(library_t lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_host: the library does not export %s\n", name);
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
    *(void **)&f.instantiate = need(f.lib, "fmi2Instantiate");
    *(void **)&f.free_instance = need(f.lib, "fmi2FreeInstance");
    *(void **)&f.setup_experiment = need(f.lib, "fmi2SetupExperiment");
    *(void **)&f.enter_init = need(f.lib, "fmi2EnterInitializationMode");
    *(void **)&f.exit_init = need(f.lib, "fmi2ExitInitializationMode");
    *(void **)&f.terminate = need(f.lib, "fmi2Terminate");
    *(void **)&f.get_real = need(f.lib, "fmi2GetReal");
    *(void **)&f.set_real = need(f.lib, "fmi2SetReal");
    *(void **)&f.set_integer = need(f.lib, "fmi2SetInteger");
    *(void **)&f.do_step = need(f.lib, "fmi2DoStep");
    return f;
}

/* Fails the run naming the call when a status is not fmi2OK. */
static void ok(fmi2Status s, const char *what) {
    if (s != fmi2OK) {
        fprintf(stderr, "fmu_host: %s returned %s\n", what, status_name(s));
        exit(1);
    }
}

static fmi2Component instantiate(const Fmu *f, const char *name, const char *guid) {
    return f->instantiate(name, fmi2CoSimulation, guid, "file:///fmu_host/resources", &callbacks, 0, 0);
}

/* ---- loop ---- */

static void apply_setting(const Fmu *f, fmi2Component c, const Spec *s) {
    if (s->type == 'r') {
        ok(f->set_real(c, &s->vr, 1, &s->value), "fmi2SetReal");
    } else {
        fmi2Integer i = (fmi2Integer)s->value;
        ok(f->set_integer(c, &s->vr, 1, &i), "fmi2SetInteger");
    }
}

static int run_loop(int argc, char **argv) {
    if (argc < 9) {
        fprintf(stderr, "usage: fmu_host loop PLANT_LIB PLANT_GUID CTRL_LIB CTRL_GUID STOP STEP OUT SPEC...\n");
        return 2;
    }
    Fmu fmu[2] = {load(argv[2]), load(argv[4])};
    const char *guid[2] = {argv[3], argv[5]};
    const char *names[2] = {"plant", "controller"};
    double stop = atof(argv[6]), h = atof(argv[7]);
    FILE *out = fopen(argv[8], "w");
    if (!out) {
        fprintf(stderr, "fmu_host: cannot write %s\n", argv[8]);
        return 2;
    }
    Spec specs[MAX_SPECS];
    int n_specs = 0, n_records = 0;
    for (int a = 9; a < argc; a++) {
        if (n_specs == MAX_SPECS) {
            fprintf(stderr, "fmu_host: more than %d SPEC arguments\n", MAX_SPECS);
            return 2;
        }
        specs[n_specs] = parse_spec(argv[a]);
        n_records += specs[n_specs].kind == 'r';
        n_specs++;
    }
    fmi2Component c[2];
    for (int i = 0; i < 2; i++) {
        c[i] = instantiate(&fmu[i], names[i], guid[i]);
        if (!c[i]) {
            fprintf(stderr, "fmu_host: fmi2Instantiate(%s) returned NULL\n", names[i]);
            return 1;
        }
        ok(fmu[i].setup_experiment(c[i], 0, 0.0, 0.0, 1, stop), "fmi2SetupExperiment");
    }
    for (int k = 0; k < n_specs; k++)
        if (specs[k].kind == 's') apply_setting(&fmu[specs[k].inst], c[specs[k].inst], &specs[k]);
    for (int i = 0; i < 2; i++) ok(fmu[i].enter_init(c[i]), "fmi2EnterInitializationMode");
    for (int k = 0; k < n_specs; k++)
        if (specs[k].kind == 'n') apply_setting(&fmu[specs[k].inst], c[specs[k].inst], &specs[k]);
    for (int i = 0; i < 2; i++) ok(fmu[i].exit_init(c[i]), "fmi2ExitInitializationMode");

    long steps = (long)(stop / h + 0.5);
    double row[MAX_SPECS];
    for (long k = 0; k <= steps; k++) {
        double t = (double)k * h;
        int r = 0;
        for (int s = 0; s < n_specs; s++) {
            const Spec *sp = &specs[s];
            double v;
            if (sp->kind == 'w') {
                ok(fmu[sp->inst].get_real(c[sp->inst], &sp->vr, 1, &v), "fmi2GetReal");
                ok(fmu[sp->to_inst].set_real(c[sp->to_inst], &sp->to_vr, 1, &v), "fmi2SetReal");
            }
        }
        for (int s = 0; s < n_specs; s++) {
            const Spec *sp = &specs[s];
            if (sp->kind == 'r') ok(fmu[sp->inst].get_real(c[sp->inst], &sp->vr, 1, &row[r++]), "fmi2GetReal");
        }
        hex_line(out, row, (size_t)n_records);
        if (k < steps)
            for (int i = 0; i < 2; i++) ok(fmu[i].do_step(c[i], t, h, 1), "fmi2DoStep");
    }
    for (int i = 0; i < 2; i++) {
        ok(fmu[i].terminate(c[i]), "fmi2Terminate");
        fmu[i].free_instance(c[i]);
        close_library(fmu[i].lib);
    }
    fclose(out);
    printf("result: %ld steps, %d columns\n", steps, n_records);
    return 0;
}

/* ---- me ---- */

/* Event mode: inputs due at `t`, then fmi2NewDiscreteStates until none is needed. Returns the last
 * event info; *events counts the event iterations. */
static fmi2EventInfo handle_event(const Fmu *f, const MeFunctions *me, fmi2Component c, MeSpec *specs, int n,
                                  double t, int enter, long *events) {
    fmi2EventInfo info;
    if (enter) ok(me->enter_event_mode(c), "fmi2EnterEventMode");
    for (int k = 0; k < n; k++)
        if (specs[k].kind == 'i' && !specs[k].applied && specs[k].time <= t) {
            ok(f->set_real(c, &specs[k].vr, 1, &specs[k].value), "fmi2SetReal");
            specs[k].applied = 1;
        }
    do {
        ok(me->new_discrete_states(c, &info), "fmi2NewDiscreteStates");
        (*events)++;
    } while (info.newDiscreteStatesNeeded && !info.terminateSimulation);
    return info;
}

static int run_me(int argc, char **argv) {
    if (argc < 10) {
        fprintf(stderr, "usage: fmu_host me LIB GUID NX NZ STOP STEP EVERY OUT SPEC...\n");
        return 2;
    }
    Fmu f = load(argv[2]);
    MeFunctions me;
    *(void **)&me.set_time = need(f.lib, "fmi2SetTime");
    *(void **)&me.set_states = need(f.lib, "fmi2SetContinuousStates");
    *(void **)&me.get_derivatives = need(f.lib, "fmi2GetDerivatives");
    *(void **)&me.get_event_indicators = need(f.lib, "fmi2GetEventIndicators");
    *(void **)&me.get_states = need(f.lib, "fmi2GetContinuousStates");
    *(void **)&me.completed_step = need(f.lib, "fmi2CompletedIntegratorStep");
    *(void **)&me.enter_event_mode = need(f.lib, "fmi2EnterEventMode");
    *(void **)&me.new_discrete_states = need(f.lib, "fmi2NewDiscreteStates");
    *(void **)&me.enter_continuous_time_mode = need(f.lib, "fmi2EnterContinuousTimeMode");
    size_t nx = (size_t)atoi(argv[4]), nz = (size_t)atoi(argv[5]);
    double stop = atof(argv[6]), h = atof(argv[7]);
    long every = atol(argv[8]);
    if (nx > MAX_STATES || nz > MAX_STATES || every < 1) {
        fprintf(stderr, "fmu_host: at most %d states and event indicators, EVERY >= 1\n", MAX_STATES);
        return 2;
    }
    FILE *out = fopen(argv[9], "w");
    if (!out) {
        fprintf(stderr, "fmu_host: cannot write %s\n", argv[9]);
        return 2;
    }
    static MeSpec specs[MAX_ME_SPECS];
    int n = 0, n_records = 0;
    for (int a = 10; a < argc; a++) {
        if (n == MAX_ME_SPECS) {
            fprintf(stderr, "fmu_host: more than %d SPEC arguments\n", MAX_ME_SPECS);
            return 2;
        }
        specs[n] = parse_me_spec(argv[a]);
        n_records += specs[n].kind == 'r';
        n++;
    }
    fmi2Component c = f.instantiate("me", fmi2ModelExchange, argv[3], "file:///fmu_host/resources", &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "fmu_host: fmi2Instantiate(fmi2ModelExchange) returned NULL\n");
        return 1;
    }
    ok(f.setup_experiment(c, 0, 0.0, 0.0, 1, stop), "fmi2SetupExperiment");
    for (int k = 0; k < n; k++)
        if (specs[k].kind == 's') ok(f.set_real(c, &specs[k].vr, 1, &specs[k].value), "fmi2SetReal");
    ok(f.enter_init(c), "fmi2EnterInitializationMode");
    for (int k = 0; k < n; k++)
        if (specs[k].kind == 'i' && specs[k].time <= 0.0) {
            ok(f.set_real(c, &specs[k].vr, 1, &specs[k].value), "fmi2SetReal");
            specs[k].applied = 1;
        }
    ok(f.exit_init(c), "fmi2ExitInitializationMode");

    long events = 0, state_events = 0, time_events = 0, steps = 0;
    fmi2EventInfo info = handle_event(&f, &me, c, specs, n, 0.0, 0, &events);
    ok(me.enter_continuous_time_mode(c), "fmi2EnterContinuousTimeMode");
    double x[MAX_STATES], dx[MAX_STATES], z[MAX_STATES], z_prev[MAX_STATES], row[MAX_STATES + MAX_ME_SPECS + 1];
    ok(me.get_states(c, x, nx), "fmi2GetContinuousStates");
    ok(me.get_event_indicators(c, z_prev, nz), "fmi2GetEventIndicators");
    long grid = (long)(stop / h + 0.5), k = 0;
    double t = 0.0;
    for (;;) {
        if (k % every == 0 && t == (double)k * h) {
            size_t r = 0;
            row[r++] = t;
            for (size_t i = 0; i < nx; i++) row[r++] = x[i];
            for (int s = 0; s < n; s++)
                if (specs[s].kind == 'r') ok(f.get_real(c, &specs[s].vr, 1, &row[r++]), "fmi2GetReal");
            hex_line(out, row, r);
        }
        if (k >= grid || info.terminateSimulation) break;
        ok(me.get_derivatives(c, dx, nx), "fmi2GetDerivatives");
        double t_next = (double)(k + 1) * h;
        int time_event = info.nextEventTimeDefined && info.nextEventTime <= t_next;
        if (time_event) t_next = info.nextEventTime;
        int input_event = 0;
        for (int s = 0; s < n; s++)
            if (specs[s].kind == 'i' && !specs[s].applied && specs[s].time <= t_next) {
                input_event = 1;
                if (specs[s].time < t_next) {
                    t_next = specs[s].time;
                    time_event = info.nextEventTimeDefined && info.nextEventTime <= t_next;
                }
            }
        for (size_t i = 0; i < nx; i++) x[i] += (t_next - t) * dx[i];
        ok(me.set_time(c, t_next), "fmi2SetTime");
        ok(me.set_states(c, x, nx), "fmi2SetContinuousStates");
        fmi2Boolean step_event = fmi2False, terminate = fmi2False;
        ok(me.completed_step(c, fmi2True, &step_event, &terminate), "fmi2CompletedIntegratorStep");
        ok(me.get_event_indicators(c, z, nz), "fmi2GetEventIndicators");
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
            if (info.valuesOfContinuousStatesChanged) ok(me.get_states(c, x, nx), "fmi2GetContinuousStates");
            ok(me.enter_continuous_time_mode(c), "fmi2EnterContinuousTimeMode");
            ok(me.get_event_indicators(c, z, nz), "fmi2GetEventIndicators");
        }
        memcpy(z_prev, z, nz * sizeof z[0]);
    }
    ok(f.terminate(c), "fmi2Terminate");
    f.free_instance(c);
    close_library(f.lib);
    fclose(out);
    printf("result: %ld Euler steps to t = %.17g, %ld state events, %ld time events, %ld event iterations, "
           "%d states, %d recorded\n",
           steps, t, state_events, time_events, events, (int)nx, n_records);
    return 0;
}

/* ---- hardening ---- */

static int run_wrong_guid(int argc, char **argv) {
    if (argc != 3) return 2;
    Fmu f = load(argv[2]);
    fmi2Component c = instantiate(&f, "wrong_guid", "{00000000-0000-0000-0000-000000000000}");
    printf("result: fmi2Instantiate returned %s, %d lines logged\n", c ? "an instance" : "NULL", logged_lines);
    if (c) f.free_instance(c);
    return c == NULL && logged_lines > 0 ? 0 : 1;
}

static int run_panic(int argc, char **argv) {
    if (argc != 8) return 2;
    Fmu f = load(argv[2]);
    const char *guid = argv[3];
    fmi2ValueReference kind_vr = (fmi2ValueReference)atoi(argv[4]), time_vr = (fmi2ValueReference)atoi(argv[6]);
    fmi2Integer kind = atoi(argv[5]);
    double fault_time = atof(argv[7]), h = 0.01;
    fmi2Component c = instantiate(&f, "faulty", guid);
    if (!c) return 1;
    ok(f.setup_experiment(c, 0, 0.0, 0.0, 1, 1.0), "fmi2SetupExperiment");
    ok(f.set_integer(c, &kind_vr, 1, &kind), "fmi2SetInteger");
    ok(f.set_real(c, &time_vr, 1, &fault_time), "fmi2SetReal");
    ok(f.enter_init(c), "fmi2EnterInitializationMode");
    ok(f.exit_init(c), "fmi2ExitInitializationMode");
    fmi2Status s = fmi2OK;
    int k = 0;
    for (; k < 100 && s == fmi2OK; k++) s = f.do_step(c, k * h, h, 1);
    printf("result: fmi2DoStep at step %d returned %s\n", k, status_name(s));
    f.free_instance(c);
    /* The host carries on: a new instance of the same library runs normally. */
    fmi2Integer none = 0;
    fmi2Component again = instantiate(&f, "after_the_panic", guid);
    if (!again) return 1;
    ok(f.setup_experiment(again, 0, 0.0, 0.0, 1, 1.0), "fmi2SetupExperiment");
    ok(f.set_integer(again, &kind_vr, 1, &none), "fmi2SetInteger");
    ok(f.enter_init(again), "fmi2EnterInitializationMode");
    ok(f.exit_init(again), "fmi2ExitInitializationMode");
    for (int j = 0; j < 10; j++) ok(f.do_step(again, j * h, h, 1), "fmi2DoStep after the panic");
    ok(f.terminate(again), "fmi2Terminate");
    f.free_instance(again);
    printf("result: a new instance ran 10 steps after the panic\n");
    return s == fmi2Error ? 0 : 1;
}

static int run_cycles(int argc, char **argv) {
    if (argc != 5) return 2;
    Fmu f = load(argv[2]);
    long n = atol(argv[4]);
    for (long i = 0; i < n; i++) {
        fmi2Component c = instantiate(&f, "cycle", argv[3]);
        if (!c) {
            fprintf(stderr, "fmu_host: fmi2Instantiate returned NULL in cycle %ld\n", i);
            return 1;
        }
        ok(f.setup_experiment(c, 0, 0.0, 0.0, 1, 1.0), "fmi2SetupExperiment");
        ok(f.enter_init(c), "fmi2EnterInitializationMode");
        ok(f.exit_init(c), "fmi2ExitInitializationMode");
        ok(f.do_step(c, 0.0, 0.01, 1), "fmi2DoStep");
        ok(f.terminate(c), "fmi2Terminate");
        f.free_instance(c);
    }
    printf("result: %ld instantiate/free cycles\n", n);
    return 0;
}

int main(int argc, char **argv) {
    setvbuf(stdout, NULL, _IONBF, 0);
    if (argc >= 2 && strcmp(argv[1], "loop") == 0) return run_loop(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "me") == 0) return run_me(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "wrong-guid") == 0) return run_wrong_guid(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "panic") == 0) return run_panic(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "cycles") == 0) return run_cycles(argc, argv);
    fprintf(stderr, "usage: fmu_host loop|me|wrong-guid|panic|cycles ... (see the comment at the top of fmu_host.c)\n");
    return 2;
}
