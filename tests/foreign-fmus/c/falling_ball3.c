/* falling_ball3: a ball dropped from h0 at t = 0 falls freely (exact solution, no solver); the
 * step in which it reaches the ground ends the simulation: fmi3DoStep returns fmi3OK with
 * terminateSimulation = true and lastSuccessfulTime = the impact time sqrt(2 h0 / g), the
 * outputs at that time (h = 0). Any further fmi3DoStep is refused (only fmi3Terminate). */
#include "fmu3_types.h"
#define MODEL_TOKEN "{f3ba11f3-0000-4000-8000-000000000003}"
typedef struct { double h0, g, h, v; } Model;
#include "fmu3_common.h"

static const Var VARS[] = {
    {0, T_F64, C_OUTPUT, offsetof(Model, h), "h"},
    {1, T_F64, C_OUTPUT, offsetof(Model, v), "v"},
    {2, T_F64, C_PARAMETER, offsetof(Model, h0), "h0"},
    {3, T_F64, C_PARAMETER, offsetof(Model, g), "g"},
};
static const Var *vars_table(size_t *n) { *n = sizeof VARS / sizeof VARS[0]; return VARS; }

static void at_time(Model *m, double t) {
    m->h = m->h0 - 0.5 * m->g * t * t;
    m->v = -m->g * t;
}
static void model_start(Model *m) {
    m->h0 = 1.0;
    m->g = 9.81;
    at_time(m, 0);
}
static void model_initialize(Model *m) { at_time(m, 0); }
static fmi3Status model_step(Model *m, double t, double h, int early_allowed, double *reached, int *early,
                             int *terminate, char *msg) {
    (void)early_allowed; (void)early;
    double t_hit = sqrt(2 * m->h0 / m->g);
    if (t + h < t_hit) {
        at_time(m, t + h);
        return fmi3OK;
    }
    m->h = 0;
    m->v = -m->g * t_hit;
    *reached = t_hit;
    *terminate = 1;
    snprintf(msg, 256, "the ball reached the ground at t = %.17g s: terminateSimulation", t_hit);
    return fmi3OK;
}
static int model_check(const Model *m, const Var *v, const void *value, char *msg) {
    (void)m;
    double x = *(const double *)value;
    if (!(x > 0)) return snprintf(msg, 256, "%s = %g: must be > 0", v->name, x), 0;
    return 1;
}
