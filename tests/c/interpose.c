/*
 * Issue 29, defect 1: a binary must run its own model, whatever else the process has loaded.
 *
 * Loads every PRELOAD first with global binding (dlopen RTLD_NOW | RTLD_GLOBAL on Linux,
 * LoadLibrary on Windows): a stub exporting `fmi_registered_fmu` (the symbol 543e885's FMU
 * binaries looked their model up by, through the dynamic linker), the other FMUs of the same
 * layer and the C library. Then it loads TARGET as an importer does (RTLD_LOCAL), and
 * instantiates it through FMI 2.0 (Co-Simulation) with its own GUID and through FMI 3.0
 * (Co-Simulation) with the same token, initializes and steps each once. On 543e885 the
 * FMI 2.0 instantiation failed with "GUID ... does not match this binary's {another's}".
 *
 * The standard's headers (fmpy's c-code) declare the function types.
 * Build: cc -std=c11 -I<fmpy>/c-code interpose.c -ldl   (Windows: x86_64-w64-mingw32-gcc)
 * Run:   interpose TARGET GUID STEP [PRELOAD...]    (prints one line per API, "ok" at the end)
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_global(const char *path) { return LoadLibraryA(path); }
static Library open_local(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_global(const char *path) { return dlopen(path, RTLD_NOW | RTLD_GLOBAL); }
static Library open_local(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library lib, const char *name) { return dlsym(lib, name); }
#endif

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                 fmi2String message, ...) {
    (void)env;
    (void)name;
    fprintf(stderr, "[fmi2 %d %s] %s\n", (int)status, category, message);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[fmi3 %d %s] %s\n", (int)status, category, message);
}

#define NEED(type, name)                                              \
    type *name = (type *)symbol(lib, #name);                          \
    if (!name) {                                                      \
        fprintf(stderr, "%s does not export %s\n", argv[1], #name); \
        return 1;                                                     \
    }

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: interpose TARGET GUID STEP [PRELOAD...]\n");
        return 2;
    }
    const char *guid = argv[2];
    double h = atof(argv[3]);
    for (int k = 4; k < argc; k++) {
        if (!open_global(argv[k])) {
            fprintf(stderr, "cannot preload %s\n", argv[k]);
            return 2;
        }
        printf("preloaded %s\n", argv[k]);
    }
    Library lib = open_local(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 2;
    }
    NEED(fmi2InstantiateTYPE, fmi2Instantiate)
    NEED(fmi2SetupExperimentTYPE, fmi2SetupExperiment)
    NEED(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode)
    NEED(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode)
    NEED(fmi2DoStepTYPE, fmi2DoStep)
    NEED(fmi2FreeInstanceTYPE, fmi2FreeInstance)
    NEED(fmi3InstantiateCoSimulationTYPE, fmi3InstantiateCoSimulation)
    NEED(fmi3EnterInitializationModeTYPE, fmi3EnterInitializationMode)
    NEED(fmi3ExitInitializationModeTYPE, fmi3ExitInitializationMode)
    NEED(fmi3DoStepTYPE, fmi3DoStep)
    NEED(fmi3FreeInstanceTYPE, fmi3FreeInstance)

    fmi2CallbackFunctions cb = {logger2, NULL, NULL, NULL, NULL};
    fmi2Component c = fmi2Instantiate("interpose", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate with the binary's own GUID failed\n");
        return 1;
    }
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
        fmi2EnterInitializationMode(c) != fmi2OK || fmi2ExitInitializationMode(c) != fmi2OK ||
        fmi2DoStep(c, 0.0, h, fmi2True) != fmi2OK) {
        fprintf(stderr, "FMI 2.0: set-up or step failed\n");
        return 1;
    }
    fmi2FreeInstance(c);
    printf("fmi2: instantiated with its own GUID, stepped\n");

    fmi3Instance i = fmi3InstantiateCoSimulation("interpose", guid, "", fmi3False, fmi3False, fmi3False, fmi3False,
                                                 NULL, 0, NULL, logger3, NULL);
    if (!i) {
        fprintf(stderr, "fmi3InstantiateCoSimulation with the binary's own token failed\n");
        return 1;
    }
    fmi3Boolean event = fmi3False, early = fmi3False, terminate = fmi3False;
    fmi3Float64 last = 0.0;
    if (fmi3EnterInitializationMode(i, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK ||
        fmi3ExitInitializationMode(i) != fmi3OK ||
        fmi3DoStep(i, 0.0, h, fmi3True, &event, &terminate, &early, &last) != fmi3OK) {
        fprintf(stderr, "FMI 3.0: set-up or step failed\n");
        return 1;
    }
    fmi3FreeInstance(i);
    printf("fmi3: instantiated with its own token, stepped\n");
    printf("ok\n");
    return 0;
}
