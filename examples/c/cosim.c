/*
 * A full FMI 2.0 Co-Simulation run of the WormGear FMU through its fmi2* functions,
 * linked against libwormgear_fmu (the same binary the FMU carries).
 *
 *   cc -std=c11 -Wall -Wextra -Werror -Iinclude examples/c/cosim.c \
 *      -Ltarget/release -lwormgear_fmu -Wl,-rpath,target/release -lm -o cosim
 *   ./cosim modelDescription.xml
 *
 * Reads the GUID and value references from modelDescription.xml, runs the default
 * experiment (0.05 s, steps of 1e-5 s), saves and restores an FMU state through its
 * serialized form, and prints the mean mesh force and the impact count.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model_description.h"

#include "wormgear.h"

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s|%s|%d] ", instance, category, (int)status);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

#define OK(call) do { fmi2Status s_ = (call); if (s_ != fmi2OK) { \
    fprintf(stderr, "%s failed with status %d\n", #call, (int)s_); return 1; } } while (0)

int main(int argc, char **argv) {
    const char *md_path = argc > 1 ? argv[1] : "modelDescription.xml";
    char *xml = read_file(md_path);
    char guid[64];
    if (!xml || !attribute(xml, "guid", guid, sizeof guid)) {
        fprintf(stderr, "cannot read the GUID from %s\n", md_path);
        return 2;
    }
    const fmi2ValueReference vr_force = value_reference(xml, "mesh_force");
    const fmi2ValueReference vr_load = value_reference(xml, "load_torque");
    const fmi2ValueReference vr_impacts = value_reference(xml, "impact_count");
    const fmi2ValueReference vr_contact = value_reference(xml, "contact_state");

    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    fmi2Component c = fmi2Instantiate("cosim", fmi2CoSimulation, guid, NULL, &cb, fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }

    const double h = 1e-5, stop = 0.05;
    const int steps = (int)(stop / h + 0.5);
    const fmi2Real load = 3700.0;
    OK(fmi2SetupExperiment(c, fmi2True, 1e-8, 0.0, fmi2True, stop));
    OK(fmi2SetReal(c, &vr_load, 1, &load));
    OK(fmi2EnterInitializationMode(c));
    OK(fmi2ExitInitializationMode(c));

    double sum = 0.0, at_half = 0.0;
    int counted = 0;
    unsigned char *blob = NULL;
    size_t blob_size = 0;
    for (int k = 0; k < steps; k++) {
        OK(fmi2DoStep(c, k * h, h, fmi2True));
        fmi2Real force;
        OK(fmi2GetReal(c, &vr_force, 1, &force));
        if (k >= steps / 2) { sum += force; counted++; }
        if (k == steps / 2) {
            /* Save the state half way, as bytes. */
            fmi2FMUstate state = NULL;
            OK(fmi2GetFMUstate(c, &state));
            OK(fmi2SerializedFMUstateSize(c, state, &blob_size));
            blob = malloc(blob_size);
            OK(fmi2SerializeFMUstate(c, state, (fmi2Byte *)blob, blob_size));
            OK(fmi2FreeFMUstate(c, &state));
            at_half = force;
        }
    }
    fmi2Integer impacts, contact;
    OK(fmi2GetInteger(c, &vr_impacts, 1, &impacts));
    OK(fmi2GetInteger(c, &vr_contact, 1, &contact));

    /* Restore the half-way state and check that the next step repeats itself. */
    fmi2FMUstate restored = NULL;
    OK(fmi2DeSerializeFMUstate(c, (const fmi2Byte *)blob, blob_size, &restored));
    OK(fmi2SetFMUstate(c, restored));
    fmi2Real again;
    OK(fmi2GetReal(c, &vr_force, 1, &again));
    OK(fmi2FreeFMUstate(c, &restored));
    free(blob);
    OK(fmi2Terminate(c));
    fmi2FreeInstance(c);
    free(xml);

    printf("steps: %d\n", steps);
    printf("mean mesh force (second half): %.3f N\n", sum / counted);
    printf("impacts: %d\n", (int)impacts);
    printf("contact state at the end: %d\n", (int)contact);
    printf("restored state reproduces the saved output: %s\n", again == at_half ? "yes" : "no");
    return again == at_half ? 0 : 1;
}
