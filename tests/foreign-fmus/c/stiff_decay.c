/* stiff_decay: x' = -lambda x by one explicit Euler step per fmi2DoStep, which is stable only for
 * h <= max_step. A longer step is refused: fmi2Discard without termination, nothing computed
 * (fmi2LastSuccessfulTime = the step's start). The FMU declares canHandleVariableCommunication-
 * StepSize and canGetAndSetFMUstate, so a master can restore the state and retry in pieces. */
#define MODEL_GUID "{d5b2e7f9-foreign-stiff-decay}"
typedef struct { double x0, lambda, max_step, x; } Model;
#include "fmu_common.h"
#ifdef SLEEP_IN_STEP_MS
#include <time.h>
#endif

enum { VR_X = 0, VR_X0 = 1, VR_LAMBDA = 2, VR_MAX_STEP = 3 };

static void model_start(Model *m) {
    m->x0 = 1;
    m->lambda = 7;
    m->max_step = 0.05;
    m->x = m->x0;
}
static fmi2Status model_step(Model *m, double t, double h, double *last, int *terminated, char *msg) {
    (void)terminated;
    if (h > m->max_step * (1 + 1e-9)) {
        *last = t;
        snprintf(msg, 256, "step h = %.17g s at t = %.17g s is longer than max_step = %.17g s: discarded", h, t, m->max_step);
        return fmi2Discard;
    }
    m->x = m->x * (1 - m->lambda * h);
#ifdef SLEEP_IN_STEP_MS
    /* The slow build (stiff_decay_slow.so): every step blocks for SLEEP_IN_STEP_MS of wall time,
     * so a real-time master must report each step as late. */
    struct timespec d = {SLEEP_IN_STEP_MS / 1000, (SLEEP_IN_STEP_MS % 1000) * 1000000L};
    while (nanosleep(&d, &d) != 0) {
    }
#endif
    return fmi2OK;
}
static int model_get_real(const Model *m, fmi2ValueReference vr, double *v) {
    switch (vr) {
    case VR_X: *v = m->x; return 1;
    case VR_X0: *v = m->x0; return 1;
    case VR_LAMBDA: *v = m->lambda; return 1;
    case VR_MAX_STEP: *v = m->max_step; return 1;
    default: return 0;
    }
}
static int model_set_real(Model *m, fmi2ValueReference vr, double v) {
    switch (vr) {
    case VR_X0: m->x0 = v; m->x = v; return 1;
    case VR_LAMBDA: m->lambda = v; return 1;
    case VR_MAX_STEP: if (!(v > 0)) return 0; m->max_step = v; return 1;
    default: return 0;
    }
}
static int model_get_int(const Model *m, fmi2ValueReference vr, int *v) { (void)m; (void)vr; (void)v; return 0; }
static int model_set_int(Model *m, fmi2ValueReference vr, int v) { (void)m; (void)vr; (void)v; return 0; }
static int model_get_bool(const Model *m, fmi2ValueReference vr, int *v) { (void)m; (void)vr; (void)v; return 0; }
static int model_set_bool(Model *m, fmi2ValueReference vr, int v) { (void)m; (void)vr; (void)v; return 0; }
static int model_get_string(const Model *m, fmi2ValueReference vr, const char **v) { (void)m; (void)vr; (void)v; return 0; }
static int model_set_string(Model *m, fmi2ValueReference vr, const char *v) { (void)m; (void)vr; (void)v; return 0; }
