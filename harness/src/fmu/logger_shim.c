/* The FMI 2.0 logger callback is C-variadic, which stable Rust cannot define. This shim formats
 * the FMU's message with vsnprintf and hands the finished text to a Rust sink whose address is
 * the first field of the component environment (see logger.rs: LoggerEnv, #[repr(C)]). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*harness_sink)(const void *env, const char *instance, int status, const char *category,
                             const char *message);
typedef struct { harness_sink sink; } harness_logger_env;

void harness_fmi2_logger(void *env, const char *instance, int status, const char *category,
                         const char *format, ...) {
    char small[1024];
    char *text = small;
    va_list ap, ap2;
    va_start(ap, format);
    va_copy(ap2, ap);
    int n = vsnprintf(small, sizeof small, format ? format : "", ap);
    if (n >= (int)sizeof small) {
        char *big = malloc((size_t)n + 1);
        if (big) { vsnprintf(big, (size_t)n + 1, format, ap2); text = big; }
    } else if (n < 0) {
        text = (char *)"(the FMU passed a message that vsnprintf could not format)";
    }
    va_end(ap2);
    va_end(ap);
    if (env) {
        ((harness_logger_env *)env)->sink(env, instance, status, category, text);
    } else {
        fprintf(stderr, "[fmu %s] %s\n", instance ? instance : "?", text);
    }
    if (text != small && n >= (int)sizeof small) free(text);
}
