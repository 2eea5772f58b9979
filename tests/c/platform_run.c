/*
 * One FMU binary driven as an importer drives it: loaded at run time (dlopen on Linux,
 * LoadLibrary and GetProcAddress on Windows), its fmi2* functions looked up by name. The
 * same source is built for every platform (gcc, and x86_64-w64-mingw32-gcc run under Wine),
 * and the test compares what each prints, which must be the same bytes:
 *
 *   - every Real output after every step of the default experiment, as IEEE bits;
 *   - the FMU state at the middle, serialized (its FNV-1a hash and size), restored into a
 *     second instance and stepped to the end again: every row the same bits;
 *   - bad calls (a null component, a call in the wrong state, a NaN), each refused with
 *     fmi2Error and a logged message.
 *
 * The experiment's numbers come as IEEE bits in hexadecimal, so that no platform's text
 * conversion is in the way.
 *
 * Build: cc -std=c11 -Iinclude platform_run.c -ldl -lm   (Windows: x86_64-w64-mingw32-gcc)
 * Run:   platform_run LIBRARY GUID START STOP STEP TOLERANCE VR...
 */
/* mingw's own printf, which knows %zu and %llx (msvcrt's does not). */
#define __USE_MINGW_ANSI_STDIO 1
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wormgear.h"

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

/* The functions, by the types the header declares them with. */
#define FUNCTIONS(X) \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment) X(fmi2EnterInitializationMode) \
    X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2GetReal) X(fmi2SetReal) X(fmi2DoStep) \
    X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) \
    X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate)
#define FIELD(name) __typeof__(&name) name;
#define LOOKUP(name) \
    if (!(f->name = (__typeof__(&name))symbol(lib, #name))) { fprintf(stderr, "missing %s\n", #name); return 0; }
typedef struct { FUNCTIONS(FIELD) } Fmi;

static int load(Fmi *f, Library lib) {
    FUNCTIONS(LOOKUP)
    return 1;
}

static int logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category; (void)message;
    logged++;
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

static uint64_t fnv1a(const unsigned char *p, size_t n) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

typedef struct {
    const char *guid;
    double start, stop, step, tolerance;
    const fmi2ValueReference *vrs;
    size_t n;
} Experiment;

static fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

static fmi2Component start(const Fmi *f, const Experiment *e) {
    fmi2Component c = f->fmi2Instantiate("run", fmi2CoSimulation, e->guid, "", &callbacks, fmi2False, fmi2False);
    if (!c || f->fmi2SetupExperiment(c, fmi2True, e->tolerance, e->start, fmi2True, e->stop) != fmi2OK ||
        f->fmi2EnterInitializationMode(c) != fmi2OK || f->fmi2ExitInitializationMode(c) != fmi2OK) {
        fprintf(stderr, "cannot initialize the FMU\n");
        exit(1);
    }
    return c;
}

/* Rows k0 ..= k1 of an experiment of `steps` steps, each followed by its step (but the last
 * row's), printed (or checked against `rows`). */
static int run_steps(const Fmi *f, fmi2Component c, const Experiment *e, long k0, long k1, long steps,
                     uint64_t *rows, int print) {
    double *v = malloc(e->n * sizeof *v);
    int same = 1;
    for (long k = k0; k <= k1; k++) {
        double t = e->start + (double)k * e->step;
        if (f->fmi2GetReal(c, e->vrs, e->n, v) != fmi2OK) { fprintf(stderr, "fmi2GetReal failed\n"); exit(1); }
        for (size_t j = 0; j < e->n; j++) {
            if (print) rows[k * e->n + j] = bits(v[j]);
            else if (rows[k * e->n + j] != bits(v[j])) same = 0;
        }
        if (print) {
            printf("%ld", k);
            for (size_t j = 0; j < e->n; j++) printf(" %016llx", (unsigned long long)bits(v[j]));
            printf("\n");
        }
        if (k < steps && f->fmi2DoStep(c, t, e->step, fmi2True) != fmi2OK) {
            fprintf(stderr, "fmi2DoStep failed at step %ld\n", k);
            exit(1);
        }
    }
    free(v);
    return same;
}

/* The default experiment; the state at its middle serialized, restored and run again. */
static void experiment(const Fmi *f, const Experiment *e) {
    long steps = lround((e->stop - e->start) / e->step), mid = steps / 2;
    uint64_t *rows = calloc((size_t)(steps + 1) * e->n, sizeof *rows);
    fmi2Component c = start(f, e);
    run_steps(f, c, e, 0, mid - 1, steps, rows, 1);
    /* The last row printed stepped to the middle: save the state there. */
    fmi2FMUstate s = NULL;
    size_t size = 0;
    if (f->fmi2GetFMUstate(c, &s) != fmi2OK || f->fmi2SerializedFMUstateSize(c, s, &size) != fmi2OK) exit(1);
    fmi2Byte *blob = malloc(size);
    if (f->fmi2SerializeFMUstate(c, s, blob, size) != fmi2OK) exit(1);
    printf("state %zu bytes, fnv1a %016llx\n", size, (unsigned long long)fnv1a((unsigned char *)blob, size));
    run_steps(f, c, e, mid, steps, steps, rows, 1);
    f->fmi2FreeFMUstate(c, &s);
    f->fmi2Terminate(c);
    f->fmi2FreeInstance(c);
    fmi2Component d = start(f, e);
    fmi2FMUstate r = NULL;
    int restored = f->fmi2DeSerializeFMUstate(d, blob, size, &r) == fmi2OK && f->fmi2SetFMUstate(d, r) == fmi2OK;
    int same = restored && run_steps(f, d, e, mid, steps, steps, rows, 0);
    printf("restored state: %s\n", same ? "every row the same bits" : "DIFFERENT");
    f->fmi2FreeFMUstate(d, &r);
    f->fmi2FreeInstance(d);
    free(blob);
    free(rows);
}

static void bad_calls(const Fmi *f, const Experiment *e) {
    fmi2Real value = 0.0, nan = NAN;
    int before = logged;
    printf("null component: %d\n", f->fmi2DoStep(NULL, 0.0, e->step, fmi2True));
    fmi2Component c = f->fmi2Instantiate("bad", fmi2CoSimulation, e->guid, "", &callbacks, fmi2False, fmi2False);
    before = logged;
    fmi2Status s = f->fmi2DoStep(c, 0.0, e->step, fmi2True);
    printf("DoStep before initialization: %d, logged %d\n", s, logged - before);
    f->fmi2FreeInstance(c);
    c = start(f, e);
    before = logged;
    fmi2ValueReference damping = 12; /* mesh_damping_ratio */
    s = f->fmi2SetReal(c, &damping, 1, &nan);
    printf("NaN value: %d, logged %d\n", s, logged - before);
    printf("getter after the error: %d\n", f->fmi2GetReal(c, e->vrs, 1, &value));
    f->fmi2FreeInstance(c);
}

int main(int argc, char **argv) {
#ifdef _WIN32
    /* "\n", not "\r\n": the output is compared byte for byte with the other platforms'. */
    _setmode(_fileno(stdout), _O_BINARY);
#endif
    if (argc < 8) {
        fprintf(stderr, "usage: platform_run LIBRARY GUID START STOP STEP TOLERANCE VR...\n");
        return 2;
    }
    Library lib = open_library(argv[1]);
    Fmi f;
    if (!lib) { fprintf(stderr, "cannot load %s\n", argv[1]); return 1; }
    if (!load(&f, lib)) return 1;
    size_t n = (size_t)(argc - 7);
    fmi2ValueReference *vrs = malloc(n * sizeof *vrs);
    for (size_t j = 0; j < n; j++) vrs[j] = (fmi2ValueReference)strtoul(argv[7 + j], NULL, 10);
    Experiment e = {argv[2], from_bits(argv[3]), from_bits(argv[4]), from_bits(argv[5]), from_bits(argv[6]), vrs, n};
    experiment(&f, &e);
    bad_calls(&f, &e);
    free(vrs);
    return 0;
}
