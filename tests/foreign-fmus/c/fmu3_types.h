/* The types the FMI 3.0 test FMUs' `Model` and variable tables use (see fmu3_common.h). */
#ifndef FMU3_TYPES_H
#define FMU3_TYPES_H
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

typedef enum { T_F32, T_F64, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_I64, T_U64, T_BOOL, T_STR, T_BIN, T_ENUM } VarType;
typedef enum { C_PARAMETER, C_INPUT, C_OUTPUT } Causality;
typedef struct {
    fmi3ValueReference vr;
    VarType type;
    Causality causality;
    size_t offset; /* offsetof(Model, field) */
    const char *name;
} Var;

#define STR_CAP 256
typedef struct { char s[STR_CAP]; } Str;
#define BIN_CAP 64
typedef struct { size_t n; fmi3Byte b[BIN_CAP]; } Bin;

#endif
