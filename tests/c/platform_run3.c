/*
 * The FMI 3.0 counterpart of platform_run.c: one FMU binary loaded at run time, its fmi3*
 * functions looked up by name (declared by the standard's fmi3Functions.h, fmpy's copy), and
 * driven through the default experiment in Co-Simulation, then at its start in Model
 * Exchange. The same source is built for Linux and (mingw-w64) for Windows under Wine; the
 * test compares what each prints, which must be the same bytes, and the rows with what
 * platform_run.c prints through FMI 2.0:
 *
 *   - every Float64 output after every step, as IEEE bits (the rows of platform_run.c);
 *   - Model Exchange at the initial point: the 16 states, their derivatives and the 14 event
 *     indicators, as IEEE bits.
 *
 * Build: cc -std=c11 -I<fmpy>/c-code platform_run3.c -ldl -lm   (Windows: x86_64-w64-mingw32-gcc)
 * Run:   platform_run3 LIBRARY TOKEN START STOP STEP TOLERANCE VR...
 */
#define __USE_MINGW_ANSI_STDIO 1
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <fcntl.h>
#include <io.h>
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library lib, const char *name) { return dlsym(lib, name); }
#endif

#define FUNCTIONS(X) \
    X(InstantiateCoSimulation) X(InstantiateModelExchange) X(FreeInstance) X(EnterInitializationMode) \
    X(ExitInitializationMode) X(Terminate) X(GetFloat64) X(DoStep) X(EnterContinuousTimeMode) \
    X(GetContinuousStates) X(GetContinuousStateDerivatives) X(GetEventIndicators)
#define FIELD(name) fmi3##name##TYPE *name;
#define LOOKUP(name) \
    if (!(f->name = (fmi3##name##TYPE *)symbol(lib, "fmi3" #name))) { fprintf(stderr, "missing fmi3%s\n", #name); return 0; }
typedef struct { FUNCTIONS(FIELD) } Fmi;

static int load(Fmi *f, Library lib) {
    FUNCTIONS(LOOKUP)
    return 1;
}

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[%s|%d] %s\n", category, (int)status, message);
}

static uint64_t bits(double v) {
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

static double from_bits(const char *hex) {
    uint64_t b = strtoull(hex, NULL, 16);
    double v;
    memcpy(&v, &b, sizeof v);
    return v;
}

static void print_bits(const char *label, const double *v, size_t n) {
    printf("%s", label);
    for (size_t j = 0; j < n; j++) printf(" %016llx", (unsigned long long)bits(v[j]));
    printf("\n");
}

int main(int argc, char **argv) {
#ifdef _WIN32
    _setmode(_fileno(stdout), _O_BINARY);
#endif
    if (argc < 8) {
        fprintf(stderr, "usage: platform_run3 LIBRARY TOKEN START STOP STEP TOLERANCE VR...\n");
        return 2;
    }
    Library lib = open_library(argv[1]);
    Fmi f;
    if (!lib) { fprintf(stderr, "cannot load %s\n", argv[1]); return 1; }
    if (!load(&f, lib)) return 1;
    const char *token = argv[2];
    double start = from_bits(argv[3]), stop = from_bits(argv[4]), step = from_bits(argv[5]), tol = from_bits(argv[6]);
    size_t n = (size_t)(argc - 7);
    fmi3ValueReference *vrs = malloc(n * sizeof *vrs);
    double *v = malloc(n * sizeof *v);
    for (size_t j = 0; j < n; j++) vrs[j] = (fmi3ValueReference)strtoul(argv[7 + j], NULL, 10);

    fmi3Instance c = f.InstantiateCoSimulation("run3", token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL,
                                               0, NULL, log_message, NULL);
    if (!c || f.EnterInitializationMode(c, fmi3True, tol, start, fmi3True, stop) != fmi3OK ||
        f.ExitInitializationMode(c) != fmi3OK) {
        fprintf(stderr, "cannot initialize the FMU\n");
        return 1;
    }
    long steps = lround((stop - start) / step);
    for (long k = 0; k <= steps; k++) {
        if (f.GetFloat64(c, vrs, n, v, n) != fmi3OK) { fprintf(stderr, "fmi3GetFloat64 failed\n"); return 1; }
        char label[32];
        snprintf(label, sizeof label, "%ld", k);
        print_bits(label, v, n);
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        if (k < steps && f.DoStep(c, start + (double)k * step, step, fmi3True, &event, &terminate, &early, &last) != fmi3OK) {
            fprintf(stderr, "fmi3DoStep failed at step %ld\n", k);
            return 1;
        }
    }
    f.Terminate(c);
    f.FreeInstance(c);

    fmi3Instance m = f.InstantiateModelExchange("me3", token, NULL, fmi3False, fmi3False, NULL, log_message);
    double x[16], dx[16], z[14];
    if (!m || f.EnterInitializationMode(m, fmi3False, 0.0, start, fmi3False, 0.0) != fmi3OK ||
        f.ExitInitializationMode(m) != fmi3OK || f.EnterContinuousTimeMode(m) != fmi3OK ||
        f.GetContinuousStates(m, x, 16) != fmi3OK || f.GetContinuousStateDerivatives(m, dx, 16) != fmi3OK ||
        f.GetEventIndicators(m, z, 14) != fmi3OK) {
        fprintf(stderr, "Model Exchange failed\n");
        return 1;
    }
    print_bits("states", x, 16);
    print_bits("derivatives", dx, 16);
    print_bits("indicators", z, 14);
    f.FreeInstance(m);
    free(vrs);
    free(v);
    return 0;
}
