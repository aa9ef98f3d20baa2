/* The FMI 2.0 logger callback is C-variadic, which stable Rust cannot define. This shim formats
 * the FMU's message with vsnprintf and hands the finished text to a Rust sink whose address is
 * the first field of the component environment (see logger.rs: LoggerEnv, #[repr(C)]).
 *
 * A `%n` conversion in the format makes printf *write* through the matching argument. No log
 * message needs it, and a buggy FMU that passes a message containing "%n" as the format (with no
 * argument) would make vsnprintf write through whatever the next variadic slot holds: memory
 * corruption in the master. So a format with any `%n` conversion (`%n`, `%hhn`, `%5$ln`, ...) is
 * never formatted: its raw text is passed through, prefixed by REFUSED_NOTE. Other conversions
 * with missing arguments cannot be detected from C (the FMU's contract is that they match). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*harness_sink)(const void *env, const char *instance, int status, const char *category,
                             const char *message);
typedef struct { harness_sink sink; } harness_logger_env;

#define REFUSED_NOTE "(the harness did not format this message: its format has a %n conversion) "

/* Whether `format` has a %n conversion: after each '%', skip positional index, flags, width,
 * precision and length modifiers (conservatively: any of those characters), then look at the
 * conversion character. "%%" is a literal percent. */
static int has_percent_n(const char *format) {
    for (const char *p = format; *p; p++) {
        if (*p != '%') continue;
        p++;
        if (*p == '%') continue;
        while (*p && strchr("0123456789$-+ #'I*.hlLqjzZt", *p)) p++;
        if (*p == 'n') return 1;
        if (!*p) return 0;
    }
    return 0;
}

void harness_fmi2_logger(void *env, const char *instance, int status, const char *category,
                         const char *format, ...) {
    char small[1024];
    char *text = small;
    int heap = 0;
    if (!format) format = "";
    if (has_percent_n(format)) {
        size_t len = strlen(REFUSED_NOTE) + strlen(format) + 1;
        char *buf = len <= sizeof small ? small : malloc(len);
        if (buf) {
            strcpy(buf, REFUSED_NOTE);
            strcat(buf, format);
            text = buf;
            heap = buf != small;
        } else {
            text = (char *)REFUSED_NOTE;
        }
    } else {
        va_list ap, ap2;
        va_start(ap, format);
        va_copy(ap2, ap);
        int n = vsnprintf(small, sizeof small, format, ap);
        if (n >= (int)sizeof small) {
            char *big = malloc((size_t)n + 1);
            if (big) {
                vsnprintf(big, (size_t)n + 1, format, ap2);
                text = big;
                heap = 1;
            }
        } else if (n < 0) {
            text = (char *)"(the FMU passed a message that vsnprintf could not format)";
        }
        va_end(ap2);
        va_end(ap);
    }
    if (env) {
        ((harness_logger_env *)env)->sink(env, instance, status, category, text);
    } else {
        fprintf(stderr, "[fmu %s] %s\n", instance ? instance : "?", text);
    }
    if (heap) free(text);
}
