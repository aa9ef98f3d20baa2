/* early_return3: a counter of internal time events at t_k = k * period (k = 1, 2, ...).
 * Outputs: `count` (Int32), the number of events so far, and `since` (Float64), the time since
 * the last event (0 before the first: the time since t = 0).
 * A step (t, t + h) with an event t_k strictly inside it (t_k < t + h - 1e-12) returns
 * early at the first such event when the importer allowed it (earlyReturnAllowed at
 * instantiation): earlyReturn = true, lastSuccessfulTime = t_k, count incremented, since = 0.
 * Without that permission the FMU completes the step, counting every event it crossed. */
#include "fmu3_types.h"
#define MODEL_TOKEN "{f3ea51e3-0000-4000-8000-000000000003}"
typedef struct { double period, since, last_event; fmi3Int32 count; } Model;
#include "fmu3_common.h"

static const Var VARS[] = {
    {0, T_I32, C_OUTPUT, offsetof(Model, count), "count"},
    {1, T_F64, C_OUTPUT, offsetof(Model, since), "since"},
    {2, T_F64, C_PARAMETER, offsetof(Model, period), "period"},
};
static const Var *vars_table(size_t *n) { *n = sizeof VARS / sizeof VARS[0]; return VARS; }

static void model_start(Model *m) {
    memset(m, 0, sizeof *m);
    m->period = 0.37;
}
static void model_initialize(Model *m) {
    m->count = 0;
    m->last_event = 0;
    m->since = 0;
}
static fmi3Status model_step(Model *m, double t, double h, int early_allowed, double *reached, int *early,
                             int *terminate, char *msg) {
    (void)t; (void)terminate;
    double end = t + h;
    for (;;) {
        double next = (m->count + 1) * m->period;
        if (next >= end - 1e-12) break;
        m->count++;
        m->last_event = next;
        if (early_allowed) {
            m->since = 0;
            *reached = next;
            *early = 1;
            snprintf(msg, 256, "event %d at t = %.17g: early return", (int)m->count, next);
            return fmi3OK;
        }
    }
    m->since = end - m->last_event;
    return fmi3OK;
}
static int model_check(const Model *m, const Var *v, const void *value, char *msg) {
    (void)m;
    double x = *(const double *)value;
    if (!(x > 0)) return snprintf(msg, 256, "%s = %g: must be > 0", v->name, x), 0;
    return 1;
}
