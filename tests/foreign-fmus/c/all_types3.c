/* all_types3: every FMI 3.0 scalar type as a parameter, an input and an output (test only).
 *
 * For each type T there is a fixed parameter `start_T`, a discrete input `inc_T` and a discrete
 * output `y_T`. Initialization Mode sets y_T = start_T; each fmi3DoStep then applies
 * y_T = y_T (+) inc_T once, where (+) is
 *   Float32/Float64   IEEE addition in the type (2^24 and 2^53 are crossed: rounding shows),
 *   Int8 ... UInt64    addition modulo 2^bits (wrap-around; Int64/UInt64 beyond 2^53),
 *   Boolean            exclusive or,
 *   String             concatenation (refused by the step once 255 bytes would be exceeded),
 *   Binary             bytewise addition modulo 256 of inc (repeated) onto y (length of y kept).
 * The Enumeration output `y_mode` (type Mode: 1 = low, 2 = mid, 3 = high) starts at the
 * parameter `start_mode` and advances to the next item each step (3 is followed by 1). */
#include "fmu3_types.h"
#define MODEL_TOKEN "{f3a11e7a-0000-4000-8000-a11e79e5f3f3}"
typedef struct {
    fmi3Float32 start_f32, inc_f32, y_f32;
    fmi3Float64 start_f64, inc_f64, y_f64;
    fmi3Int8 start_i8, inc_i8, y_i8;
    fmi3UInt8 start_u8, inc_u8, y_u8;
    fmi3Int16 start_i16, inc_i16, y_i16;
    fmi3UInt16 start_u16, inc_u16, y_u16;
    fmi3Int32 start_i32, inc_i32, y_i32;
    fmi3UInt32 start_u32, inc_u32, y_u32;
    fmi3Int64 start_i64, inc_i64, y_i64;
    fmi3UInt64 start_u64, inc_u64, y_u64;
    fmi3Boolean start_bool, inc_bool, y_bool;
    Str start_str, inc_str, y_str;
    Bin start_bin, inc_bin, y_bin;
    fmi3Int64 start_mode, y_mode;
} Model;
#include "fmu3_common.h"

#define TRIPLE(TAG, F, NAME)                                                  \
    {1 + TAG, TAG, C_PARAMETER, offsetof(Model, start_##F), "start_" NAME}, \
    {101 + TAG, TAG, C_INPUT, offsetof(Model, inc_##F), "inc_" NAME},       \
    {201 + TAG, TAG, C_OUTPUT, offsetof(Model, y_##F), "y_" NAME}
/* Value references: start_T = 1 + T, inc_T = 101 + T, y_T = 201 + T (T = 0 for Float32 ...
 * 12 for Binary), start_mode = 14, y_mode = 214. */
static const Var VARS[] = {
    TRIPLE(T_F32, f32, "f32"),  TRIPLE(T_F64, f64, "f64"),  TRIPLE(T_I8, i8, "i8"),
    TRIPLE(T_U8, u8, "u8"),     TRIPLE(T_I16, i16, "i16"),  TRIPLE(T_U16, u16, "u16"),
    TRIPLE(T_I32, i32, "i32"),  TRIPLE(T_U32, u32, "u32"),  TRIPLE(T_I64, i64, "i64"),
    TRIPLE(T_U64, u64, "u64"),  TRIPLE(T_BOOL, bool, "bool"), TRIPLE(T_STR, str, "str"),
    TRIPLE(T_BIN, bin, "bin"),
    {14, T_ENUM, C_PARAMETER, offsetof(Model, start_mode), "start_mode"},
    {214, T_ENUM, C_OUTPUT, offsetof(Model, y_mode), "y_mode"},
};
static const Var *vars_table(size_t *n) { *n = sizeof VARS / sizeof VARS[0]; return VARS; }

static void set_bin(Bin *b, const char *bytes, size_t n) { b->n = n; memcpy(b->b, bytes, n); }

/* The start values, as in xml/all_types3.xml. */
static void model_start(Model *m) {
    memset(m, 0, sizeof *m);
    m->start_f32 = 16777200.0f; m->inc_f32 = 3.0f;
    m->start_f64 = 9007199254740980.0; m->inc_f64 = 3.0;
    m->start_i8 = 120; m->inc_i8 = 5;
    m->start_u8 = 250; m->inc_u8 = 3;
    m->start_i16 = 32760; m->inc_i16 = 7;
    m->start_u16 = 65530; m->inc_u16 = 4;
    m->start_i32 = 2147483640; m->inc_i32 = 5;
    m->start_u32 = 4294967290u; m->inc_u32 = 3;
    m->start_i64 = INT64_C(9223372036854775800); m->inc_i64 = 3;
    m->start_u64 = UINT64_C(18446744073709551610); m->inc_u64 = 3;
    m->start_bool = fmi3False; m->inc_bool = fmi3True;
    strcpy(m->start_str.s, "s"); strcpy(m->inc_str.s, "ab");
    set_bin(&m->start_bin, "\x00\x7f\xff", 3); set_bin(&m->inc_bin, "\x01\x80", 2);
    m->start_mode = 2;
}
static void model_initialize(Model *m) {
    m->y_f32 = m->start_f32; m->y_f64 = m->start_f64;
    m->y_i8 = m->start_i8; m->y_u8 = m->start_u8; m->y_i16 = m->start_i16; m->y_u16 = m->start_u16;
    m->y_i32 = m->start_i32; m->y_u32 = m->start_u32; m->y_i64 = m->start_i64; m->y_u64 = m->start_u64;
    m->y_bool = m->start_bool; m->y_str = m->start_str; m->y_bin = m->start_bin; m->y_mode = m->start_mode;
}
/* Wrap-around addition without signed overflow (undefined in C): through the unsigned type. */
#define WRAP_ADD(S, U, a, b) ((S)(U)((U)(a) + (U)(b)))
static fmi3Status model_step(Model *m, double t, double h, int early_allowed, double *reached, int *early,
                             int *terminate, char *msg) {
    (void)t; (void)h; (void)early_allowed; (void)reached; (void)early; (void)terminate;
    size_t ls = strlen(m->y_str.s), li = strlen(m->inc_str.s);
    if (ls + li >= STR_CAP) {
        snprintf(msg, 256, "y_str would exceed %d bytes: step discarded", STR_CAP - 1);
        return fmi3Discard;
    }
    m->y_f32 = m->y_f32 + m->inc_f32;
    m->y_f64 = m->y_f64 + m->inc_f64;
    m->y_i8 = WRAP_ADD(int8_t, uint8_t, m->y_i8, m->inc_i8);
    m->y_u8 = (uint8_t)(m->y_u8 + m->inc_u8);
    m->y_i16 = WRAP_ADD(int16_t, uint16_t, m->y_i16, m->inc_i16);
    m->y_u16 = (uint16_t)(m->y_u16 + m->inc_u16);
    m->y_i32 = WRAP_ADD(int32_t, uint32_t, m->y_i32, m->inc_i32);
    m->y_u32 = m->y_u32 + m->inc_u32;
    m->y_i64 = WRAP_ADD(int64_t, uint64_t, m->y_i64, m->inc_i64);
    m->y_u64 = m->y_u64 + m->inc_u64;
    m->y_bool = m->y_bool != m->inc_bool;
    memcpy(m->y_str.s + ls, m->inc_str.s, li + 1);
    if (m->inc_bin.n)
        for (size_t k = 0; k < m->y_bin.n; k++) m->y_bin.b[k] = (fmi3Byte)(m->y_bin.b[k] + m->inc_bin.b[k % m->inc_bin.n]);
    m->y_mode = m->y_mode % 3 + 1;
    return fmi3OK;
}
static int model_check(const Model *m, const Var *v, const void *value, char *msg) {
    (void)m;
    if (v->type == T_F32 && isnan(*(const float *)value)) return snprintf(msg, 256, "%s: NaN is not allowed", v->name), 0;
    if (v->type == T_F64 && isnan(*(const double *)value)) return snprintf(msg, 256, "%s: NaN is not allowed", v->name), 0;
    if (v->type == T_ENUM) {
        int64_t e = *(const int64_t *)value;
        if (e < 1 || e > 3)
            return snprintf(msg, 256, "%s = %lld is not an item of Mode (1, 2, 3)", v->name, (long long)e), 0;
    }
    return 1;
}
