/* discard3: x' = -lambda x, one explicit Euler step per fmi3DoStep: x <- x + h (-lambda x).
 * A step longer than max_step is refused with fmi3Discard (lastSuccessfulTime = the step's start,
 * the model unchanged, terminateSimulation = false): the importer may retry shorter steps.
 * Declares canHandleVariableCommunicationStepSize, canGetAndSetFMUState, canSerializeFMUState. */
#include "fmu3_types.h"
#define MODEL_TOKEN "{f3d15ca3-0000-4000-8000-000000000003}"
typedef struct { double x0, lambda, max_step, x; } Model;
#include "fmu3_common.h"

static const Var VARS[] = {
    {0, T_F64, C_OUTPUT, offsetof(Model, x), "x"},
    {1, T_F64, C_PARAMETER, offsetof(Model, x0), "x0"},
    {2, T_F64, C_PARAMETER, offsetof(Model, lambda), "lambda"},
    {3, T_F64, C_PARAMETER, offsetof(Model, max_step), "max_step"},
};
static const Var *vars_table(size_t *n) { *n = sizeof VARS / sizeof VARS[0]; return VARS; }

static void model_start(Model *m) {
    m->x0 = 1.0;
    m->lambda = 7.0;
    m->max_step = 0.05;
    m->x = m->x0;
}
static void model_initialize(Model *m) { m->x = m->x0; }
static fmi3Status model_step(Model *m, double t, double h, int early_allowed, double *reached, int *early,
                             int *terminate, char *msg) {
    (void)t; (void)early_allowed; (void)reached; (void)early; (void)terminate;
    if (h > m->max_step * (1 + 1e-12)) {
        snprintf(msg, 256, "step size %.17g exceeds max_step = %.17g: step discarded", h, m->max_step);
        return fmi3Discard;
    }
    m->x = m->x + h * (-m->lambda * m->x);
    return fmi3OK;
}
static int model_check(const Model *m, const Var *v, const void *value, char *msg) {
    (void)m;
    double x = *(const double *)value;
    if (isnan(x) || (v->vr != 1 && !(x > 0)))
        return snprintf(msg, 256, "%s = %g: must be a number (and > 0 but for x0)", v->name, x), 0;
    return 1;
}
