/*
 * Bad calls through the C boundary: null component, null arrays with n > 0, NaN values,
 * unknown value references, negative steps. Each must return fmi2Error (never crash) and
 * log a message; the instance must stay usable through fmi2Reset.
 * Build: cc -std=c11 -Wall -Wextra -Werror -Iinclude bad_calls.c -lwormgear_fmu
 * Run:   ./bad_calls GUID
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "wormgear.h"

static int logged = 0;
static char last[512];

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category;
    va_list args;
    va_start(args, message);
    vsnprintf(last, sizeof last, message, args);
    va_end(args);
    logged++;
}

static int failures = 0;

static void expect(int ok, const char *what) {
    if (!ok) { fprintf(stderr, "FAILED: %s (last message: %s)\n", what, last); failures++; }
    else printf("ok: %s\n", what);
}

/* The call returned fmi2Error and logged something mentioning `needle`. */
static void expect_error(fmi2Status s, const char *needle, const char *what) {
    expect(s == fmi2Error && strstr(last, needle) != NULL, what);
}

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: bad_calls GUID\n"); return 2; }
    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    fmi2ValueReference vr = 103; /* mesh_force */
    fmi2Real value = 0.0;

    expect(fmi2DoStep(NULL, 0.0, 1e-5, fmi2True) == fmi2Error, "null component is refused");
    expect(fmi2GetReal(NULL, &vr, 1, &value) == fmi2Error, "null component in a getter is refused");
    expect(fmi2Instantiate("x", fmi2CoSimulation, "{wrong}", NULL, &cb, fmi2False, fmi2False) == NULL,
           "a wrong GUID gives NULL");
    expect(strstr(last, "GUID") != NULL, "... with a message naming the GUID");
    fmi2Component me = fmi2Instantiate("x", fmi2ModelExchange, argv[1], NULL, &cb, fmi2False, fmi2False);
    expect(me != NULL, "Model Exchange instantiates");
    expect(fmi2DoStep(me, 0.0, 1e-5, fmi2True) == fmi2Error, "... and refuses a Co-Simulation step");
    expect(strstr(last, "illegal call sequence") != NULL, "... as an illegal call sequence");
    fmi2FreeInstance(me);
    expect(fmi2Instantiate("x", (fmi2Type)7, argv[1], NULL, &cb, fmi2False, fmi2False) == NULL,
           "an unknown fmuType is refused");

    fmi2Component c = fmi2Instantiate("bad", fmi2CoSimulation, argv[1], NULL, &cb, fmi2False, fmi2False);
    expect(c != NULL, "instantiate");
    expect(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK, "setup");
    expect(fmi2EnterInitializationMode(c) == fmi2OK, "enter initialization");
    expect(fmi2ExitInitializationMode(c) == fmi2OK, "exit initialization");

    expect_error(fmi2GetReal(c, NULL, 1, &value), "null", "null vr array with n = 1");
    fmi2Reset(c);
    expect(fmi2EnterInitializationMode(c) == fmi2OK && fmi2ExitInitializationMode(c) == fmi2OK, "usable after reset");
    expect_error(fmi2GetReal(c, &vr, 1, NULL), "null", "null value array with n = 1");
    fmi2Reset(c);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    expect(fmi2GetReal(c, NULL, 0, NULL) == fmi2OK, "null arrays with n = 0 are fine");

    fmi2ValueReference load = 5; /* load_torque, an input */
    fmi2Real nan = NAN;
    expect_error(fmi2SetReal(c, &load, 1, &nan), "finite", "NaN input value");
    fmi2Reset(c);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    fmi2ValueReference unknown = 4242;
    expect_error(fmi2GetReal(c, &unknown, 1, &value), "unknown", "unknown value reference");
    fmi2Reset(c);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    expect_error(fmi2DoStep(c, 0.0, -1e-5, fmi2True), "> 0", "negative step");
    fmi2Reset(c);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    expect_error(fmi2DoStep(c, 0.5, 1e-5, fmi2True), "does not match", "communication point != instance time");
    fmi2Reset(c);
    expect_error(fmi2DoStep(c, 0.0, 1e-5, fmi2True), "illegal call sequence", "doStep before initialization");
    expect(fmi2GetFMUstate(c, NULL) == fmi2Error, "null FMUstate pointer");
    fmi2FMUstate st = NULL;
    expect(fmi2DeSerializeFMUstate(c, "garbage", 7, &st) == fmi2Error && st == NULL, "garbage state bytes");
    expect(fmi2CancelStep(c) == fmi2Error && strstr(last, "illegal call sequence") != NULL &&
               strstr(last, "synchronous") != NULL,
           "cancelStep is never allowed (no step is ever in progress)");
    fmi2Reset(c);
    expect(fmi2EnterInitializationMode(c) == fmi2OK && fmi2ExitInitializationMode(c) == fmi2OK &&
           fmi2DoStep(c, 0.0, 1e-5, fmi2True) == fmi2OK, "usable again after all of it");
    /* FMU states still held when the instance is freed are freed with it (valgrind runs this
     * file with --errors-for-leak-kinds=definite: a leak fails the run). */
    fmi2FMUstate held[3] = {NULL, NULL, NULL};
    int saved = 0;
    for (int i = 0; i < 3; i++) saved += fmi2GetFMUstate(c, &held[i]) == fmi2OK && held[i] != NULL;
    expect(saved == 3 && held[0] != held[1] && held[1] != held[2], "three FMU states held");
    fmi2FreeInstance(c);
    fmi2FreeInstance(c); /* a second free of the same pointer is ignored, not followed */
    fmi2FreeInstance(NULL);
    expect(fmi2DoStep(c, 0.0, 1e-5, fmi2True) == fmi2Error, "a freed instance is refused, not followed");
    printf("%d messages logged, %d failures\n", logged, failures);
    return failures == 0 ? 0 : 1;
}
