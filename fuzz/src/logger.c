/*
 * The importer's logger for the fuzzer. FMI 2.0's fmi2CallbackLogger is C-variadic (the message
 * is a printf format), which Rust cannot define; this one formats the message as an importer
 * would and hands the text to fuzz_log_record (src/logger.rs) for the checks.
 *
 * This FMU promises to pass every message as a format with no conversions (each '%' doubled),
 * so no variadic argument is ever read: a lone '%' is reported instead of formatted.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

void fuzz_log_record(void *env, const char *instance_name, int status, const char *category,
                     const char *text, int format_ok);

void fuzz_logger(void *env, const char *instance_name, int status, const char *category,
                 const char *message, ...) {
    char text[8192];
    int format_ok = message != NULL;
    for (const char *p = message; format_ok && *p; p++) {
        if (*p == '%') {
            if (p[1] == '%') p++;
            else format_ok = 0;
        }
    }
    if (format_ok) {
        va_list args;
        va_start(args, message);
        vsnprintf(text, sizeof text, message, args);
        va_end(args);
    } else {
        text[0] = '\0';
    }
    fuzz_log_record(env, instance_name, status, category, message ? text : NULL, format_ok);
}
