/* What the FMI 2.0 host (fmu_host.c) and the FMI 3.0 host (fmi3_host.c) share, whatever the FMI
 * version: loading a library (LoadLibrary on Windows, dlopen elsewhere), the trace line (every
 * double as the hex of its bits) and the SPEC arguments of the loop and me modes. Value
 * references are uint32_t, the type both fmi2ValueReference and fmi3ValueReference are on every
 * platform built here. Define HOST_NAME (the program's name in its messages) before including. */
#ifndef HOST_COMMON_H
#define HOST_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef HOST_NAME
#error "define HOST_NAME before including host_common.h"
#endif

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library_t;
static library_t open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(library_t lib, const char *name) { return (void *)GetProcAddress(lib, name); }
static void close_library(library_t lib) { FreeLibrary(lib); }
static void print_load_error(const char *path) {
    fprintf(stderr, HOST_NAME ": LoadLibrary(%s) failed: error %lu\n", path, (unsigned long)GetLastError());
}
#else
#include <dlfcn.h>
typedef void *library_t;
static library_t open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library_t lib, const char *name) { return dlsym(lib, name); }
static void close_library(library_t lib) { dlclose(lib); }
static void print_load_error(const char *path) { fprintf(stderr, HOST_NAME ": dlopen(%s) failed: %s\n", path, dlerror()); }
#endif

static void hex_line(FILE *out, const double *values, size_t n) {
    for (size_t i = 0; i < n; i++) {
        uint64_t bits;
        memcpy(&bits, &values[i], sizeof bits);
        fprintf(out, i ? " %016llx" : "%016llx", (unsigned long long)bits);
    }
    fputc('\n', out);
}

enum { MAX_SPECS = 64 };
typedef struct {
    char kind; /* 's' set, 'n' input, 'w' wire, 'r' record */
    int inst, to_inst;
    char type;
    uint32_t vr, to_vr;
    double value;
} Spec;

static int instance_index(char c) {
    if (c == 'p') return 0;
    if (c == 'c') return 1;
    fprintf(stderr, HOST_NAME ": instance '%c' is neither p nor c\n", c);
    exit(2);
}

static Spec parse_spec(const char *arg) {
    Spec s;
    char i1, i2, t;
    unsigned vr1, vr2;
    double v;
    memset(&s, 0, sizeof s);
    if (sscanf(arg, "set:%c:%c:%u:%lf", &i1, &t, &vr1, &v) == 4 || sscanf(arg, "input:%c:%c:%u:%lf", &i1, &t, &vr1, &v) == 4) {
        s.kind = arg[0] == 's' ? 's' : 'n';
        s.inst = instance_index(i1);
        s.type = t;
        s.vr = vr1;
        s.value = v;
        if (t != 'r' && t != 'i') {
            fprintf(stderr, HOST_NAME ": '%s': the type is neither r nor i\n", arg);
            exit(2);
        }
    } else if (sscanf(arg, "wire:%c:%u:%c:%u", &i1, &vr1, &i2, &vr2) == 4) {
        s.kind = 'w';
        s.inst = instance_index(i1);
        s.vr = vr1;
        s.to_inst = instance_index(i2);
        s.to_vr = vr2;
    } else if (sscanf(arg, "record:%c:%u", &i1, &vr1) == 2) {
        s.kind = 'r';
        s.inst = instance_index(i1);
        s.vr = vr1;
    } else {
        fprintf(stderr, HOST_NAME ": cannot read the argument '%s'\n", arg);
        exit(2);
    }
    return s;
}

enum { MAX_STATES = 16, MAX_ME_SPECS = 1024 };

typedef struct {
    char kind; /* 's' set, 'i' input, 'r' record */
    uint32_t vr;
    double time, value;
    int applied;
} MeSpec;

static MeSpec parse_me_spec(const char *arg) {
    MeSpec s;
    unsigned vr;
    memset(&s, 0, sizeof s);
    if (sscanf(arg, "set:%u:%lf", &vr, &s.value) == 2) {
        s.kind = 's';
    } else if (sscanf(arg, "input:%u:%lf:%lf", &vr, &s.time, &s.value) == 3) {
        s.kind = 'i';
    } else if (sscanf(arg, "record:%u", &vr) == 1) {
        s.kind = 'r';
    } else {
        fprintf(stderr, HOST_NAME ": cannot read the argument '%s'\n", arg);
        exit(2);
    }
    s.vr = vr;
    return s;
}

#endif
