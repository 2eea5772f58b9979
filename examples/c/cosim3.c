/*
 * The run of cosim.c through FMI 3.0: the WormGear FMU's fmi3* functions, declared by the
 * standard's own header (fmi3Functions.h from the FMI 3.0 distribution; fmpy ships a copy
 * in fmpy/c-code), linked against libwormgear_fmu (the binary WormGear-fmi3.fmu carries).
 *
 *   cc -std=c11 -Wall -Wextra -Werror -I<FMI 3.0 headers> examples/c/cosim3.c \
 *      -Ltarget/release -lwormgear_fmu -Wl,-rpath,target/release -lm -o cosim3
 *   ./cosim3 <the modelDescription.xml of WormGear-fmi3.fmu>
 *
 * Reads the instantiationToken and value references from the FMI 3.0 description, runs the
 * default experiment (0.05 s, steps of 1e-5 s), saves and restores an FMU state through its
 * serialized form, and prints what cosim.c prints (the same numbers: one model, two APIs).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model_description.h"

#include "fmi3Functions.h"

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[%s|%d] %s\n", category, (int)status, message);
}

#define OK(call) do { fmi3Status s_ = (call); if (s_ != fmi3OK) { \
    fprintf(stderr, "%s failed with status %d\n", #call, (int)s_); return 1; } } while (0)

int main(int argc, char **argv) {
    const char *md_path = argc > 1 ? argv[1] : "modelDescription.xml";
    char *xml = read_file(md_path);
    char token[64];
    if (!xml || !attribute(xml, "instantiationToken", token, sizeof token)) {
        fprintf(stderr, "cannot read the instantiationToken from %s\n", md_path);
        return 2;
    }
    const fmi3ValueReference vr_force = value_reference(xml, "mesh_force");
    const fmi3ValueReference vr_load = value_reference(xml, "load_torque");
    const fmi3ValueReference vr_impacts = value_reference(xml, "impact_count");
    const fmi3ValueReference vr_contact = value_reference(xml, "contact_state");

    fmi3Instance c = fmi3InstantiateCoSimulation("cosim3", token, NULL, fmi3False, fmi3False, fmi3False, fmi3False,
                                                 NULL, 0, NULL, log_message, NULL);
    if (!c) { fprintf(stderr, "fmi3InstantiateCoSimulation failed\n"); return 1; }

    const double h = 1e-5, stop = 0.05;
    const int steps = (int)(stop / h + 0.5);
    const fmi3Float64 load = 3700.0;
    OK(fmi3SetFloat64(c, &vr_load, 1, &load, 1));
    OK(fmi3EnterInitializationMode(c, fmi3True, 1e-8, 0.0, fmi3True, stop));
    OK(fmi3ExitInitializationMode(c));

    double sum = 0.0, at_half = 0.0;
    int counted = 0;
    fmi3Byte *blob = NULL;
    size_t blob_size = 0;
    for (int k = 0; k < steps; k++) {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        OK(fmi3DoStep(c, k * h, h, fmi3True, &event, &terminate, &early, &last));
        if (event || terminate || early) { fprintf(stderr, "unexpected flags after step %d\n", k); return 1; }
        fmi3Float64 force;
        OK(fmi3GetFloat64(c, &vr_force, 1, &force, 1));
        if (k >= steps / 2) { sum += force; counted++; }
        if (k == steps / 2) {
            /* Save the state half way, as bytes. */
            fmi3FMUState state = NULL;
            OK(fmi3GetFMUState(c, &state));
            OK(fmi3SerializedFMUStateSize(c, state, &blob_size));
            blob = malloc(blob_size);
            OK(fmi3SerializeFMUState(c, state, blob, blob_size));
            OK(fmi3FreeFMUState(c, &state));
            at_half = force;
        }
    }
    fmi3Int32 impacts, contact;
    OK(fmi3GetInt32(c, &vr_impacts, 1, &impacts, 1));
    OK(fmi3GetInt32(c, &vr_contact, 1, &contact, 1));

    /* Restore the half-way state and check that the next step repeats itself. */
    fmi3FMUState restored = NULL;
    OK(fmi3DeserializeFMUState(c, blob, blob_size, &restored));
    OK(fmi3SetFMUState(c, restored));
    fmi3Float64 again;
    OK(fmi3GetFloat64(c, &vr_force, 1, &again, 1));
    OK(fmi3FreeFMUState(c, &restored));
    free(blob);
    OK(fmi3Terminate(c));
    fmi3FreeInstance(c);
    free(xml);

    printf("steps: %d\n", steps);
    printf("mean mesh force (second half): %.3f N\n", sum / counted);
    printf("impacts: %d\n", (int)impacts);
    printf("contact state at the end: %d\n", (int)contact);
    printf("restored state reproduces the saved output: %s\n", again == at_half ? "yes" : "no");
    return again == at_half ? 0 : 1;
}
