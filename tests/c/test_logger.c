/* A C-variadic fmi2CallbackLogger for the tests: formats the message as printf would and hands
 * the result to a Rust sink. Messages longer than the buffer are cut, never overrun. */
#include <stdarg.h>
#include <stdio.h>

void ehra_test_log_sink(void *env, const char *instance, int status, const char *category, const char *message);

void ehra_test_logger(void *env, const char *instance, int status, const char *category, const char *format, ...) {
    char buffer[8192];
    va_list args;
    va_start(args, format);
    vsnprintf(buffer, sizeof buffer, format ? format : "(null format)", args);
    va_end(args);
    ehra_test_log_sink(env, instance ? instance : "(null)", status, category ? category : "(null)", buffer);
}
